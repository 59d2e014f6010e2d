// Test and benchmark access to ClothSolver's internals, kept off its public interface:
// the finite-difference and ipctk tests evaluate the incremental potential of a frozen
// step, and benchmarks/cloth_vs_ipctk.py times one Newton iteration's contact work.
// The bindings expose it as dwnb._core.cloth.testing.
#pragma once
#include <vector>

#include "cloth/cloth_math.hpp"
#include "cloth/cloth_solver.hpp"

namespace dwnb::cloth {

struct ClothSolverTesting {
  // Freeze the step's data (xhat, lagged friction, kappa) at the solver's current state.
  static void begin_step(ClothSolver &solver, double kappa);
  // The incremental potential of the frozen step at cloth positions x (#V by 3), the
  // obstacles where they are. Gradient and Hessian (both triangles, bending and springs
  // included) are over the free DOFs; either may be null.
  static double incremental_potential(ClothSolver &solver, const double *x, Order order, bool project, VecX *gradient,
                                      std::vector<Triplet> *hessian);
  // The frozen step's potential with the augmented-Lagrangian term of kinematic_newton()
  // on obstacle vertices `obstacles` (indices into the obstacle vertices; targets and
  // multipliers #K by 3), at obstacle positions y (#O by 3) and cloth positions x. The
  // listed obstacle vertices are unknowns (numbered after the cloth's DOFs) for this call.
  static double kinematic_potential(ClothSolver &solver, const double *x, const double *y,
                                    const std::vector<std::int32_t> &obstacles, const double *targets,
                                    const double *lambdas, double stiffness, Order order, VecX *gradient,
                                    std::vector<Triplet> *hessian);
  // Lagged friction stencils of the frozen step.
  static int num_friction_stencils(const ClothSolver &solver);

  // The contact work of one Newton iteration at the current state, timed part by part:
  // broad phase, barrier value + gradient + PSD-projected Hessian of every stencil
  // (assembled into triplets, kappa = 1), and CCD of the step dx_cloth (#V by 3).
  struct ContactWork {
    double broad_phase = 0, barrier_and_hessian = 0, ccd = 0, barrier = 0, alpha = 1;
    double combined_sweep = 0;  // the solver's per-iteration sweep: CCD bound + line-search stencils at once
    int stencils = 0, sweep_candidates = 0;
  };
  static ContactWork time_contact_iteration(ClothSolver &solver, const double *dx_cloth);
};

}  // namespace dwnb::cloth
