// ClothSolver: a Codim-IPC style implicit cloth solver. Each time step minimises
// the incremental potential
//
//   E(x) = 1/2 |x - xhat|_M^2 + dt^2 (membrane + bending + gravity + springs)
//          + kappa sum_c m_c b(d_c^2 - dmin^2, 2 dmin dhat + dhat^2) + friction (lagged),
//
// xhat = x_t + dt v_t, with projected Newton (per-element PSD projection, sparse
// LDLT), a line search bounded by additive CCD so no trajectory ever comes within
// the thickness dmin, adaptive barrier stiffness kappa, and convergence when the
// Newton step's largest velocity |p|_inf / dt falls below the tolerance, or when the
// Newton decrement's RMS velocity is below it with |p|_inf / dt under IPC's
// scene-scaled tolerance, or when the energy stalls (docs/cloth.md, "Convergence").
// Vocabulary, defaults and formulas: docs/cloth.md.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "cloth/bending.hpp"
#include "cloth/cloth_math.hpp"
#include "cloth/contact_potential.hpp"
#include "cloth/friction.hpp"
#include "cloth/linear_solver.hpp"
#include "cloth/membrane.hpp"
#include "cloth/solver_error.hpp"

#include "proximity/uniform_grid.hpp"

namespace dwnb::proximity {
class ProximityScene;
}  // namespace dwnb::proximity

namespace dwnb::cloth {

// Cotton, from Codim-IPC's cloth examples (docs/cloth.md gives the reasons).
struct ClothMaterial {
  double density = 472.6;         // kg/m^3
  double thickness = 0.318e-3;    // m; also the contact offset dmin
  double young_modulus = 0.821e6; // Pa
  double poisson_ratio = 0.243;
  double bending_stiffness = 1.169e-6;  // J; E h^3 / (24 (1 - nu^2)), half the plate modulus
  double strain_limit = 1.0608;   // largest principal stretch; <= 1 turns it off
  double friction = 0.2;          // Coulomb coefficient mu (cloth-cloth and cloth-obstacle)
  MembraneModel membrane_model = MembraneModel::TensionField;  // StVK's tension-field relaxation: no compression energy; convex, ~3x fewer Newton iterations
};

struct SolverSettings {
  double dt = 0.04;                                // s
  std::array<double, 3> gravity{0.0, -9.81, 0.0};  // m/s^2, y up
  double dhat = 1e-3;                              // m, barrier activation beyond the thickness
  bool self_collision = true;
  double newton_tolerance = 1e-3;  // m/s: stop when |p|_inf / dt is below it (always sufficient), or the decrement's RMS velocity (below)
  bool strict_convergence = false; // true: only the |p|_inf / dt test above (the old rule: no scene-scaled, no stall test)
  double newton_relative_tolerance = 1e-2;  // 1/s, IPC's eps_d: times the bounding-box diagonal, the largest |p|_inf / dt the decrement test accepts
  int stall_iterations = 3;           // this many full, uncut steps in a row with a tiny relative decrease and no contact change stop Newton
  double stall_relative_decrease = 1e-9;  // "tiny": (E_k - E_k+1) <= this * |E_k|
  int max_newton_iterations = 500;  // per kinematic stage; more is an error (StepFailed)
  double friction_velocity = 1e-3;  // m/s, eps_v: below it friction is smoothed to static
  double spring_stiffness = 1000;   // N/m per spring pair
  int max_kinematic_stages = 64;    // obstacle motion split into at most this many CCD-safe parts; more is an error (StepFailed)
  double ccd_eta = 0.9;             // ACCD's conservative rescaling
  bool check_intersections = false; // exact intersection test at the start of every step (CCD keeps a checked start intersection-free; callers certify end states)
  LinearSolverKind linear_solver = LinearSolverKind::Auto;  // Auto: CHOLMOD supernodal if built with it and the BLAS is optimised, else SimplicialLDLT
  bool reuse_symbolic = true;       // keep the Cholesky's symbolic analysis while the pattern is unchanged
  bool reuse_factorization = false; // solve with PCG preconditioned by the last factorisation first; refactorise when it stalls (measured: no gain in contact, docs/benchmarks.md)
  int pcg_max_iterations = 12;      // PCG iterations before a refactorisation
  double pcg_tolerance = 1e-4;      // PCG's relative residual
  int blas_threads = 1;             // OpenBLAS threads for CHOLMOD (0: as the process has it): one spins less
  int cholesky_ordering = 0;        // CHOLMOD's ordering: 0 its default, 1 AMD, 2 METIS, 3 NESDIS (LinearSolveOptions::ordering)
  bool exact_hessian_first = false; // try the unprojected Hessian first (PSD projection only when not PD): off, the cloth Hessian is rarely PD in contact
  // Kinematic motion inside Newton (IPC's treatment of scripted vertices,
  // kinematic_motion.cpp): kinematic vertices near the cloth become unknowns pulled to
  // their targets by an augmented-Lagrangian term, the barrier and CCD acting between
  // them and the cloth; far ones move straight to their targets after a CCD check.
  // Off, or where the augmented Lagrangian stalls, the motion is staged as before.
  bool kinematic_in_newton = true;
  int max_al_updates = 12;           // multiplier updates before the staged fallback takes over
  double al_reach = 0.999;           // a step's kinematic motion is done at this fraction (IPC's 99.9%)
  double al_stiffness = 1e5;         // initial penalty, times the average cloth vertex mass; doubled on slow progress
};

// The problem, flat row-major arrays.
struct ClothDescription {
  std::vector<double> vertices;          // #V by 3, m
  std::vector<std::int32_t> faces;       // #F by 3
  std::vector<double> rest_positions;    // #F by 3 by 2, each triangle's corners in its rest plane, m
  std::vector<double> velocities;        // #V by 3 or empty (at rest)
  std::vector<std::int32_t> fixed;       // kinematic cloth vertices (scripted or pinned)
  std::vector<std::int32_t> springs;     // #S by 2 vertex pairs joined by zero-length springs
  std::vector<double> obstacle_vertices; // #O by 3 (all obstacles merged), may be empty
  std::vector<std::int32_t> obstacle_faces;  // #G by 3 into obstacle_vertices
};

// What one step did and cost.
struct StepStats {
  int newton_iterations = 0;
  int ccd_limited_steps = 0;  // Newton iterations whose step CCD shortened
  int line_search_halvings = 0;
  int kinematic_stages = 0;
  int carried_stages = 0;  // kinematic stages that carried the cloth in contact along
  int al_updates = 0;      // augmented-Lagrangian multiplier updates of the kinematic motion (0: none needed)
  int al_vertices = 0;     // kinematic vertices that were unknowns of the Newton solve
  int staged_fallbacks = 0;  // steps whose kinematic motion fell back to CCD-limited stages
  int symbolic_analyses = 0;     // sparsity-pattern analyses of the Newton matrix (the rest only refactorise)
  int factorizations = 0;        // numeric Cholesky factorisations (the other Newton systems were solved by PCG)
  int pcg_iterations = 0;        // conjugate-gradient iterations, preconditioned by an earlier factorisation
  int projected_iterations = 0;  // Newton iterations that used the per-element PSD projection
  int decrement_stops = 0;    // Newton solves ended by the scene-scaled test (the rest: |p|_inf / dt, stall, or round-off)
  int stall_stops = 0;        // Newton solves ended by the stall test
  int num_contacts = 0;       // contact stencils active at the end of the step
  double min_distance = std::numeric_limits<double>::infinity();  // over active stencils, m
  double max_strain = 0;      // largest principal stretch over the triangles
  double max_speed = 0;       // largest cloth vertex speed at the end of the step, m/s
  double kappa = 0;           // barrier stiffness used
  double energy = 0;          // incremental potential at the end
  double time_factorization = 0;  // s, of time_solve: symbolic analyses and numeric factorisations
  double time_analysis = 0;       // s, of time_factorization: the symbolic analyses
  double time_assembly = 0, time_solve = 0, time_broad_phase = 0, time_ccd = 0, time_total = 0;  // s
};

// Called after each step of simulate(); returning false cancels the run.
using StepCallback = std::function<bool(int step, const StepStats &stats)>;

// Test and benchmark access to the solver's internals (solver_testing.hpp).
struct ClothSolverTesting;

class ClothSolver {
 public:
  ClothSolver(ClothDescription problem, ClothMaterial material, SolverSettings settings);
  ~ClothSolver();
  ClothSolver(const ClothSolver &) = delete;
  ClothSolver &operator=(const ClothSolver &) = delete;

  // Advances one time step. obstacle_t1 (#O by 3) and fixed_t1 (#fixed by 3) are
  // the kinematic positions at the end of the step; nullptr keeps them still.
  // carry (optional, 3 * num_vertices): a motion of the free cloth vertices over the
  // whole step that goes with the kinematic vertices' (for example the skin motion the
  // cloth would follow riding on a moving body). A kinematic stage that CCD cuts short
  // tries it (scaled to the part of the motion still to do) alongside its own.
  // Throws std::invalid_argument for non-finite targets, StepFailed for a step that
  // could not finish and SolverError for a start state that cannot be stepped from;
  // a step that throws leaves the solver as it was before it.
  StepStats step(const double *obstacle_t1, const double *fixed_t1, const double *carry = nullptr);
  // num_steps steps; obstacle_frames (#steps by #O by 3) and fixed_frames (#steps by
  // #fixed by 3) may be null. Cloth positions after each step go to frames_out.
  // Returns the per-step figures; stops early when the callback returns false.
  std::vector<StepStats> simulate(int num_steps, const double *obstacle_frames, const double *fixed_frames,
                                  std::vector<double> *frames_out, const StepCallback &callback, bool *cancelled);

  std::size_t num_vertices() const { return n_; }
  std::size_t num_obstacle_vertices() const { return m_; }
  std::size_t num_dofs() const { return ndof_; }
  std::vector<double> positions() const;   // #V by 3
  std::vector<double> velocities() const;  // #V by 3
  std::vector<double> obstacle_positions() const;
  void set_state(const double *positions, const double *velocities);  // checked like the constructor's input
  const std::vector<double> &masses() const { return mass_; }
  const std::vector<std::int32_t> &dof_map() const { return dof_; }  // vertex -> first DOF or -1
  double kappa() const { return kappa_; }
  // The Newton tolerance of the steps from now on (m/s, > 0): callers loosen it for
  // intermediate steps (sewing, a pose path) and restore it for the final settle.
  double newton_tolerance() const { return settings_.newton_tolerance; }
  void set_newton_tolerance(double tolerance);
  // The Coulomb coefficient of the steps from now on (>= 0; 0 turns friction off): the
  // drape retries a pose step that friction holds at the strain limit without it.
  double friction() const { return material_.friction; }
  void set_friction(double mu);

  // The largest alpha in [0, 1] such that moving cloth by alpha dx_cloth (#V by 3) and
  // obstacles by alpha dx_obstacles (#O by 3, may be null) keeps every pair farther than
  // the thickness: the CCD bound of the line search.
  double collision_free_step(const double *dx_cloth, const double *dx_obstacles);
  // The smallest distance over stencils within dmin + dhat at the current state (+inf if none).
  double current_min_distance() { return min_contact_distance(nullptr); }

 private:
  friend struct ClothSolverTesting;

  // What one evaluate() computes, from which stencils, and where its time goes. Every
  // caller says so explicitly: no member state decides what an evaluation includes.
  struct EvalRequest {
    Order order = Order::Value;
    bool project = false;     // per-element PSD projection of the Hessian
    bool lower_only = true;   // only the Hessian's lower triangle (what the Cholesky reads)
    // Leave bending and springs out of the Hessian: newton() adds their constant
    // Hessian (constant_hessian_) to every Newton matrix instead.
    bool skip_constant_hessian = false;
    // The contact stencils to evaluate (the sweep's candidates); null: a static sweep at X.
    const std::vector<ContactStencil> *candidates = nullptr;
    // Where the assembly time (and the static sweep's broad-phase time) is added; null: nowhere.
    StepStats *stats = nullptr;
  };
  struct EvalResult {
    double energy = 0;  // the incremental potential; +inf where it is not finite
    double min_distance = std::numeric_limits<double>::infinity();  // over active stencils
    int num_contacts = 0;           // active stencils
    VecX gradient;                  // over the free DOFs, when the order asks for it
    std::vector<Triplet> hessian;   // over the free DOFs, when the order asks for it
  };
  // The incremental potential at combined positions X (cloth then obstacles), with the
  // step's data (xhat, lagged friction, kappa) as they are. `out` is reused by callers
  // that evaluate in a loop, so its buffers keep their capacity.
  void evaluate(const std::vector<double> &X, const EvalRequest &request, EvalResult &out);
  // Energy only (line searches, feasibility checks).
  double energy(const std::vector<double> &X, const std::vector<ContactStencil> *candidates, StepStats *stats);

  // `stats` below: where the broad-phase (static sweeps) and CCD (swept) time of the
  // call is added, or null.
  void validate_and_setup(const ClothDescription &p);
  void build_hinges(const std::vector<double> &rest);
  void check_start_state(bool construction, StepStats *stats);
  double min_contact_distance(StepStats *stats);
  void collect_contacts(const std::vector<double> &X, std::vector<ContactStencil> &out, StepStats *stats);
  double ccd_step_bound(const std::vector<double> &X, const std::vector<double> &direction, StepStats *stats);
  // One broad-phase sweep over X -> X + P (P null: X alone): the CCD bound
  // (P given) and, when `contacts` is given, every stencil that comes within
  // dmin + dhat anywhere on the segment (a superset; exact distances decide later).
  double sweep(const std::vector<double> &X, const std::vector<double> *P, std::vector<ContactStencil> *contacts,
               StepStats *stats);
  void compute_kappa(StepStats *stats);
  std::vector<double> carried_motion(const std::vector<double> &D, StepStats *stats);
  StepStats step_once(const double *obstacle_t1, const double *fixed_t1, const double *carry);
  // The kinematic motion to `target` inside Newton (kinematic_motion.cpp); false when it
  // could not finish (the state is then CCD-safe, part of the way, for the staged motion).
  bool kinematic_newton(StepStats &stats, const std::vector<double> &target);
  void staged_motion(StepStats &stats, const std::vector<double> &target, const double *carry);
  void build_friction(StepStats *stats);
  void newton(StepStats &stats);
  double max_strain() const;

  ClothMaterial material_;
  SolverSettings settings_;
  MembraneMaterial membrane_;
  BarrierParams barrier_;
  std::size_t n_ = 0, m_ = 0, ndof_ = 0;
  std::vector<std::int32_t> faces_, obstacle_faces_;   // obstacle faces in combined indices
  std::vector<std::int32_t> cloth_edges_, obstacle_edges_;
  std::vector<double> cloth_edge_rest_sq_, obstacle_edge_rest_sq_;
  std::vector<MembraneRest> rest_;
  std::vector<Hinge> hinges_;
  std::vector<double> mass_;
  std::vector<std::int32_t> fixed_, springs_, dof_;
  // Seam representative of each combined vertex: vertices joined by springs (stitches,
  // meant to coincide) share one, and contact and intersection tests treat elements that
  // share a representative as adjacent, as they would be once the seam is sewn.
  std::vector<std::int32_t> seam_rep_;
  std::vector<double> X_, Xt_, V_, xhat_;  // X: combined (cloth then obstacles)
  std::vector<FrictionStencil> friction_;
  double kappa_ = 0, kappa_min_ = 0, kappa_max_ = 0, bbox_diagonal_ = 1, average_mass_ = 0, free_mass_ = 0;
  std::unique_ptr<proximity::ProximityScene> scene_;
  // Sweep broad phase: per element set (cloth vertices, edges, faces, obstacle
  // vertices, edges, faces) the boxes spanning the start and end of a step, and a
  // uniform grid over the set being queried (solver_ccd.cpp).
  struct SweepSets {
    std::array<proximity::BoxSet, 6> boxes;
    std::array<proximity::UniformGrid, 6> grids;  // a set's grid is rebuilt only when its boxes change
    std::array<bool, 6> changed{true, true, true, true, true, true};
    proximity::BoxSet scratch;
  };
  std::unique_ptr<SweepSets> sweep_sets_;
  std::unique_ptr<NewtonLinearSolver> linear_solver_, kinematic_linear_solver_;
  Eigen::SparseMatrix<double> constant_hessian_;  // bending + springs, lower triangle, free DOFs
  void build_constant_hessian();
  const Eigen::SparseMatrix<double> &constant_hessian();  // at the current ndof_ (padded for al_)
  Eigen::SparseMatrix<double> padded_constant_hessian_;
  // The augmented-Lagrangian unknowns of kinematic_newton(): combined vertex ids, their
  // targets and multipliers (3 each), the penalty and the weight (a mass, kg) of each.
  struct KinematicUnknowns {
    std::vector<std::int32_t> vertices;
    std::vector<double> target, lambda;
    double stiffness = 0, weight = 0;
  } al_;
  std::size_t ndof_cloth_ = 0;  // the free cloth DOFs; ndof_ is larger while al_ has vertices
  // Makes al_'s vertices unknowns (DOFs after the cloth's) for its lifetime; whatever
  // happens (an exception included), the solver ends with its own DOFs and no al_ vertices.
  struct KinematicUnknownsScope {
    ClothSolver &s;
    KinematicUnknownsScope(ClothSolver &solver, std::vector<std::int32_t> vertices, std::vector<double> target,
                           std::vector<double> lambda, double stiffness);
    ~KinematicUnknownsScope();
  };
  // The kinematic vertices that were unknowns in recent steps: kept as unknowns (held on
  // their targets when not near) so that the Newton matrix keeps its size and pattern
  // from step to step and its symbolic analysis is reused.
  std::vector<std::int32_t> al_slots_;
};

}  // namespace dwnb::cloth
