// Bindings for cpp/cloth: the solver, its settings, enums, errors and figures, every
// energy kernel (for the finite-difference and ipctk tests), and the submodule
// `testing` (ClothSolverTesting). dwnb/cloth.py checks and converts dtypes and shapes
// first; here arrays must already be C-contiguous float64 / int64, and sizes are
// re-checked with messages naming the parameter.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings/bindings.hpp"
#include "bindings/ndarray.hpp"
#include "cloth/barrier.hpp"
#include "cloth/bending.hpp"
#include "cloth/ccd.hpp"
#include "cloth/cloth_solver.hpp"
#include "cloth/contact_potential.hpp"
#include "cloth/distance.hpp"
#include "cloth/friction.hpp"
#include "cloth/intersections.hpp"
#include "cloth/membrane.hpp"
#include "cloth/mollifier.hpp"
#include "cloth/solver_error.hpp"
#include "cloth/solver_testing.hpp"
#include "cloth/springs.hpp"

namespace nb = nanobind;

namespace dwnb::bindings {

namespace {
using namespace dwnb::cloth;
using Index2 = nb::ndarray<const std::int64_t, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;
using Index3 = nb::ndarray<const std::int64_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Index1 = nb::ndarray<const std::int64_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;
using Flat = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

template <class M>
nb::ndarray<nb::numpy, double> matrix(const M &m) {
  std::vector<double> v(static_cast<std::size_t>(m.rows() * m.cols()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v[i * m.cols() + j] = m(i, j);
  if (m.cols() == 1) return to_numpy(std::move(v), {static_cast<std::size_t>(m.rows())});
  return to_numpy(std::move(v), {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())});
}

std::vector<std::int32_t> to_int32(const std::int64_t *p, std::size_t n, const char *name) {
  std::vector<std::int32_t> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] < 0 || p[i] > std::numeric_limits<std::int32_t>::max()) {
      throw std::invalid_argument(std::string(name) + ": index " + std::to_string(p[i]) + " out of range");
    }
    out[i] = static_cast<std::int32_t>(p[i]);
  }
  return out;
}

// k points of a stencil as Vec3s, checking the row count.
std::array<Vec3, 4> points(const Rows3 &x, std::size_t k, const char *name) {
  if (x.shape(0) != k) {
    throw std::invalid_argument(std::string(name) + ": expected a (" + std::to_string(k) + ", 3) array, got (" +
                                std::to_string(x.shape(0)) + ", 3)");
  }
  std::array<Vec3, 4> p{};
  for (std::size_t i = 0; i < k; ++i) p[i] = Vec3(x(i, 0), x(i, 1), x(i, 2));
  return p;
}

Order to_order(int order) {
  if (order < 0 || order > 2) throw std::invalid_argument("order: expected 0, 1 or 2, got " + std::to_string(order));
  return static_cast<Order>(order);
}

template <int N>
nb::tuple element_tuple(const ElementValue<N> &e) {
  return nb::make_tuple(e.value, matrix(e.gradient), matrix(e.hessian));
}

nb::tuple distance_tuple(const StencilDistance &d, int type, int nv) {
  return nb::make_tuple(d.squared_distance, matrix(Eigen::VectorXd(d.gradient.head(3 * nv))),
                        matrix(Eigen::MatrixXd(d.hessian.topLeftCorner(3 * nv, 3 * nv))), type);
}

ContactKind to_kind(const std::string &k) {
  if (k == "face_vertex") return ContactKind::FaceVertex;
  if (k == "edge_edge") return ContactKind::EdgeEdge;
  throw std::invalid_argument("kind: expected 'face_vertex' or 'edge_edge', got '" + k + "'");
}

void define_kernels(nb::module_ &m) {
  m.def("point_triangle_distance", [](Rows3 x, int order) {
    const auto p = points(x, 4, "x");
    const auto type = point_triangle_type(p[0], p[1], p[2], p[3]);
    return distance_tuple(point_triangle_distance(p[0], p[1], p[2], p[3], type, to_order(order)), static_cast<int>(type), 4);
  }, nb::arg("x"), nb::arg("order") = 2, "x  (4, 3): p, t0, t1, t2. Returns (d^2, gradient (12,), hessian (12, 12), type)");
  m.def("edge_edge_distance", [](Rows3 x, int order) {
    const auto p = points(x, 4, "x");
    const auto type = edge_edge_type(p[0], p[1], p[2], p[3]);
    return distance_tuple(edge_edge_distance(p[0], p[1], p[2], p[3], type, to_order(order)), static_cast<int>(type), 4);
  }, nb::arg("x"), nb::arg("order") = 2, "x  (4, 3): ea0, ea1, eb0, eb1. Returns (d^2, gradient, hessian, type)");
  m.def("point_edge_distance", [](Rows3 x, int order) {
    const auto p = points(x, 3, "x");
    return distance_tuple(point_edge_distance(p[0], p[1], p[2], to_order(order)), 0, 3);
  }, nb::arg("x"), nb::arg("order") = 2, "x  (3, 3): p, e0, e1. Returns (d^2, gradient (9,), hessian (9, 9), 0)");
  m.def("barrier", &barrier, nb::arg("s"), nb::arg("shat"));
  m.def("cholmod_available", &cholmod_available, "whether this build has CHOLMOD (else SimplicialLDLT only)");
  m.def("optimized_blas_loaded", &optimized_blas_loaded,
        "whether the process's BLAS is OpenBLAS, MKL or BLIS (linear_solver='auto' then picks CHOLMOD supernodal)");
  m.def("barrier_first_derivative", &barrier_first_derivative, nb::arg("s"), nb::arg("shat"));
  m.def("barrier_second_derivative", &barrier_second_derivative, nb::arg("s"), nb::arg("shat"));
  m.def("contact_potential", [](const std::string &kind, Rows3 x, double dhat, double dmin, double eps_x, int order) {
    const auto p = points(x, 4, "x");
    std::vector<double> X;
    for (const auto &q : p) X.insert(X.end(), {q.x(), q.y(), q.z()});
    ContactStencil c;
    c.kind = to_kind(kind);
    c.v = {0, 1, 2, 3};
    c.eps_x = eps_x;
    const ContactValue v = contact_potential(c, X.data(), {dhat, dmin}, to_order(order));
    return nb::make_tuple(v.value, matrix(v.gradient), matrix(v.hessian), v.distance);
  }, nb::arg("kind"), nb::arg("x"), nb::arg("dhat"), nb::arg("dmin"), nb::arg("eps_x") = 0.0, nb::arg("order") = 2,
     "m * b(d^2 - dmin^2, 2 dmin dhat + dhat^2) of one stencil: (value, gradient (12,), hessian (12, 12), distance)");
  m.def("edge_edge_mollifier", [](Rows3 x, double eps_x, int order) {
    const auto p = points(x, 4, "x");
    const MollifierValue v = edge_edge_mollifier(p[0], p[1], p[2], p[3], eps_x, to_order(order));
    return nb::make_tuple(v.value, matrix(v.gradient), matrix(v.hessian));
  }, nb::arg("x"), nb::arg("eps_x"), nb::arg("order") = 2);
  m.def("membrane_energy", [](Rows3 x, Rows2 rest, double young_modulus, double poisson_ratio, double thickness,
                              double strain_limit, bool project, int order, MembraneModel model) {
    const auto p = points(x, 3, "x");
    if (rest.shape(0) != 3) throw std::invalid_argument("rest: expected a (3, 2) array");
    const MembraneRest r = membrane_rest(Vec2(rest(0, 0), rest(0, 1)), Vec2(rest(1, 0), rest(1, 1)),
                                         Vec2(rest(2, 0), rest(2, 1)), "rest");
    const MembraneMaterial mat{young_modulus, poisson_ratio, thickness, strain_limit, model};
    return element_tuple(membrane_energy(p[0], p[1], p[2], r, mat, to_order(order), project));
  }, nb::arg("x"), nb::arg("rest"), nb::arg("young_modulus"), nb::arg("poisson_ratio"), nb::arg("thickness"),
     nb::arg("strain_limit"), nb::arg("project") = false, nb::arg("order") = 2, nb::arg("model") = MembraneModel::StVK);
  m.def("max_stretch", [](Rows3 x, Rows2 rest) {
    const auto p = points(x, 3, "x");
    if (rest.shape(0) != 3) throw std::invalid_argument("rest: expected a (3, 2) array");
    const MembraneRest r = membrane_rest(Vec2(rest(0, 0), rest(0, 1)), Vec2(rest(1, 0), rest(1, 1)),
                                         Vec2(rest(2, 0), rest(2, 1)), "rest");
    return max_stretch(p[0], p[1], p[2], r);
  }, nb::arg("x"), nb::arg("rest"));
  m.def("bending_energy", [](Rows3 x, std::array<double, 5> rest_lengths, double stiffness, int order) {
    const auto p = points(x, 4, "x");
    Hinge h;
    if (!make_hinge(rest_lengths[0], rest_lengths[1], rest_lengths[2], rest_lengths[3], rest_lengths[4], h)) {
      throw std::invalid_argument("rest_lengths: degenerate hinge");
    }
    return element_tuple(bending_energy(p, h, stiffness, to_order(order)));
  }, nb::arg("x"), nb::arg("rest_lengths"), nb::arg("stiffness"), nb::arg("order") = 2,
     "x (4, 3): e0, e1, o0, o1; rest_lengths: |e0e1|, |e0o0|, |e1o0|, |e0o1|, |e1o1|");
  m.def("spring_energy", [](Rows3 x, double k, int order) {
    const auto p = points(x, 2, "x");
    return element_tuple(spring_energy(p[0], p[1], k, to_order(order)));
  }, nb::arg("x"), nb::arg("stiffness"), nb::arg("order") = 2);
  m.def("friction_potential", [](Rows3 dx, std::array<double, 4> weights, std::array<double, 3> normal,
                                 double normal_force, double mu, double eps, int order) {
    const auto d = points(dx, 4, "dx");
    FrictionStencil s;
    s.w = Vec<4>(weights[0], weights[1], weights[2], weights[3]);
    s.normal = Vec3(normal[0], normal[1], normal[2]).normalized();
    s.normal_force = normal_force;
    return element_tuple(friction_potential(d, s, mu, eps, to_order(order)));
  }, nb::arg("dx"), nb::arg("weights"), nb::arg("normal"), nb::arg("normal_force"), nb::arg("mu"), nb::arg("eps"),
     nb::arg("order") = 2);
  m.def("additive_ccd", [](const std::string &kind, Rows3 x, Rows3 dx, double dmin, double tmax, double eta) {
    return additive_ccd(points(x, 4, "x"), points(dx, 4, "dx"), to_kind(kind), dmin, tmax, eta);
  }, nb::arg("kind"), nb::arg("x"), nb::arg("dx"), nb::arg("dmin"), nb::arg("tmax") = 1.0, nb::arg("eta") = 0.9,
     "time of impact in [0, tmax] (or inf) of the stencil moving from x to x + dx, keeping distance > dmin");
  m.def("find_intersection", [](Rows3 vertices, Index3 faces, Rows3 obstacle_vertices, Index3 obstacle_faces, bool self,
                                std::optional<nb::ndarray<const std::int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>> rep) {
    const std::size_t n = vertices.shape(0), m2 = obstacle_vertices.shape(0);
    std::vector<double> X(vertices.data(), vertices.data() + 3 * n);
    X.insert(X.end(), obstacle_vertices.data(), obstacle_vertices.data() + 3 * m2);
    auto F = to_int32(faces.data(), 3 * faces.shape(0), "faces");
    auto G = to_int32(obstacle_faces.data(), 3 * obstacle_faces.shape(0), "obstacle_faces");
    for (auto i : F) if (static_cast<std::size_t>(i) >= n) throw std::invalid_argument("faces: index out of range");
    for (auto &i : G) {
      if (static_cast<std::size_t>(i) >= m2) throw std::invalid_argument("obstacle_faces: index out of range");
      i += static_cast<std::int32_t>(n);
    }
    std::vector<std::int32_t> reps;
    if (rep) {
      if (rep->shape(0) != n) throw std::invalid_argument("rep: expected one representative per cloth vertex");
      reps.resize(n + m2);
      for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t r = rep->data()[i];
        if (r < 0 || static_cast<std::size_t>(r) >= n) throw std::invalid_argument("rep: index out of range");
        reps[i] = static_cast<std::int32_t>(r);
      }
      for (std::size_t i = 0; i < m2; ++i) reps[n + i] = static_cast<std::int32_t>(n + i);
    }
    IntersectingPair r;
    {
      nb::gil_scoped_release release;
      r = find_intersection(X, F, G, self, rep ? &reps : nullptr);
    }
    return nb::make_tuple(r.face_a, r.face_b);
  }, nb::arg("vertices"), nb::arg("faces"), nb::arg("obstacle_vertices"), nb::arg("obstacle_faces"), nb::arg("self_test") = true,
     nb::arg("rep") = nb::none(),
     "exact test; (cloth face, other face) of one intersecting pair, or (-1, -1). Other faces >= #F are obstacle faces.");
}

void define_enums(nb::module_ &m) {
  nb::enum_<MembraneModel>(m, "MembraneModel", "ClothMaterial.membrane_model (docs/cloth.md, \"The potential\")")
      .value("StVK", MembraneModel::StVK, "St. Venant-Kirchhoff, compression too")
      .value("TensionField", MembraneModel::TensionField,
             "StVK relaxed over compressions: no compression energy, convex (the default)");
  nb::enum_<LinearSolverKind>(m, "LinearSolverKind", "SolverSettings.linear_solver: the Newton system's sparse Cholesky")
      .value("Auto", LinearSolverKind::Auto,
             "CHOLMOD supernodal when built with CHOLMOD and the BLAS is optimised, else SimplicialLDLT")
      .value("SimplicialLDLT", LinearSolverKind::SimplicialLDLT, "Eigen's SimplicialLDLT (AMD ordering)")
      .value("Cholmod", LinearSolverKind::Cholmod, "CHOLMOD's supernodal LL^T")
      .value("CholmodSimplicial", LinearSolverKind::CholmodSimplicial, "CHOLMOD's simplicial factorisation");
}

void define_errors(nb::module_ &m, nb::module_ &parent) {
  // StepFailed's translator is registered last so that it is tried first: a StepFailed
  // is also a SolverError and would otherwise reach Python as the base class.
  nb::exception<SolverError> solver_error(m, "SolverError", PyExc_RuntimeError);
  solver_error.attr("__doc__") = "The cloth solver cannot go on from its state (a RuntimeError; bad input is a ValueError).";
  nb::exception<StepFailed> step_failed(m, "StepFailed", solver_error);
  step_failed.attr("__doc__") =
      "A step that could not finish (Newton or kinematic-stage caps, no CCD-safe motion); the solver is as before it.";
  // Also dwnb._core.SolverError / StepFailed: solver failures are the core's one error family.
  parent.attr("SolverError") = solver_error;
  parent.attr("StepFailed") = step_failed;
}

void define_types(nb::module_ &m) {
  nb::class_<ClothMaterial>(m, "ClothMaterial")
      .def(nb::init<>())
      .def_rw("density", &ClothMaterial::density)
      .def_rw("thickness", &ClothMaterial::thickness)
      .def_rw("young_modulus", &ClothMaterial::young_modulus)
      .def_rw("poisson_ratio", &ClothMaterial::poisson_ratio)
      .def_rw("bending_stiffness", &ClothMaterial::bending_stiffness)
      .def_rw("strain_limit", &ClothMaterial::strain_limit)
      .def_rw("friction", &ClothMaterial::friction)
      .def_rw("membrane_model", &ClothMaterial::membrane_model);
  nb::class_<SolverSettings>(m, "SolverSettings")
      .def(nb::init<>())
      .def_rw("dt", &SolverSettings::dt)
      .def_rw("gravity", &SolverSettings::gravity)
      .def_rw("dhat", &SolverSettings::dhat)
      .def_rw("self_collision", &SolverSettings::self_collision)
      .def_rw("newton_tolerance", &SolverSettings::newton_tolerance)
      .def_rw("strict_convergence", &SolverSettings::strict_convergence)
      .def_rw("newton_relative_tolerance", &SolverSettings::newton_relative_tolerance)
      .def_rw("stall_iterations", &SolverSettings::stall_iterations)
      .def_rw("stall_relative_decrease", &SolverSettings::stall_relative_decrease)
      .def_rw("max_newton_iterations", &SolverSettings::max_newton_iterations)
      .def_rw("friction_velocity", &SolverSettings::friction_velocity)
      .def_rw("spring_stiffness", &SolverSettings::spring_stiffness)
      .def_rw("max_kinematic_stages", &SolverSettings::max_kinematic_stages)
      .def_rw("ccd_eta", &SolverSettings::ccd_eta)
      .def_rw("check_intersections", &SolverSettings::check_intersections)
      .def_rw("linear_solver", &SolverSettings::linear_solver)
      .def_rw("reuse_symbolic", &SolverSettings::reuse_symbolic)
      .def_rw("reuse_factorization", &SolverSettings::reuse_factorization)
      .def_rw("pcg_max_iterations", &SolverSettings::pcg_max_iterations)
      .def_rw("pcg_tolerance", &SolverSettings::pcg_tolerance)
      .def_rw("blas_threads", &SolverSettings::blas_threads)
      .def_rw("cholesky_ordering", &SolverSettings::cholesky_ordering)
      .def_rw("exact_hessian_first", &SolverSettings::exact_hessian_first)
      .def_rw("kinematic_in_newton", &SolverSettings::kinematic_in_newton)
      .def_rw("max_al_updates", &SolverSettings::max_al_updates)
      .def_rw("al_reach", &SolverSettings::al_reach)
      .def_rw("al_stiffness", &SolverSettings::al_stiffness);
  nb::class_<StepStats>(m, "StepStats")
      .def_ro("newton_iterations", &StepStats::newton_iterations)
      .def_ro("ccd_limited_steps", &StepStats::ccd_limited_steps)
      .def_ro("line_search_halvings", &StepStats::line_search_halvings)
      .def_ro("kinematic_stages", &StepStats::kinematic_stages)
      .def_ro("carried_stages", &StepStats::carried_stages)
      .def_ro("al_updates", &StepStats::al_updates)
      .def_ro("al_vertices", &StepStats::al_vertices)
      .def_ro("staged_fallbacks", &StepStats::staged_fallbacks)
      .def_ro("symbolic_analyses", &StepStats::symbolic_analyses)
      .def_ro("factorizations", &StepStats::factorizations)
      .def_ro("pcg_iterations", &StepStats::pcg_iterations)
      .def_ro("projected_iterations", &StepStats::projected_iterations)
      .def_ro("decrement_stops", &StepStats::decrement_stops)
      .def_ro("stall_stops", &StepStats::stall_stops)
      .def_ro("num_contacts", &StepStats::num_contacts)
      .def_ro("min_distance", &StepStats::min_distance)
      .def_ro("max_strain", &StepStats::max_strain)
      .def_ro("max_speed", &StepStats::max_speed)
      .def_ro("kappa", &StepStats::kappa)
      .def_ro("energy", &StepStats::energy)
      .def_ro("time_assembly", &StepStats::time_assembly)
      .def_ro("time_solve", &StepStats::time_solve)
      .def_ro("time_factorization", &StepStats::time_factorization)
      .def_ro("time_analysis", &StepStats::time_analysis)
      .def_ro("time_broad_phase", &StepStats::time_broad_phase)
      .def_ro("time_ccd", &StepStats::time_ccd)
      .def_ro("time_total", &StepStats::time_total);
}

const double *optional_rows(const std::optional<Flat> &a, std::size_t expected, const char *name, const char *shape) {
  if (!a) return nullptr;
  if (a->size() != expected) {
    throw std::invalid_argument(std::string(name) + ": expected " + shape + " = " + std::to_string(expected) +
                                " numbers, got " + std::to_string(a->size()));
  }
  return a->data();
}

void define_solver(nb::module_ &m) {
  nb::class_<ClothSolver>(m, "ClothSolver")
      .def("__init__",
           [](ClothSolver *self, Rows3 vertices, Index3 faces, Flat rest_positions, std::optional<Rows3> velocities,
              Index1 fixed, Index2 springs, Rows3 obstacle_vertices, Index3 obstacle_faces, ClothMaterial material,
              SolverSettings settings) {
             ClothDescription d;
             d.vertices.assign(vertices.data(), vertices.data() + 3 * vertices.shape(0));
             d.faces = to_int32(faces.data(), 3 * faces.shape(0), "faces");
             d.rest_positions.assign(rest_positions.data(), rest_positions.data() + rest_positions.size());
             if (velocities) d.velocities.assign(velocities->data(), velocities->data() + 3 * velocities->shape(0));
             d.fixed = to_int32(fixed.data(), fixed.shape(0), "fixed");
             d.springs = to_int32(springs.data(), 2 * springs.shape(0), "springs");
             d.obstacle_vertices.assign(obstacle_vertices.data(), obstacle_vertices.data() + 3 * obstacle_vertices.shape(0));
             d.obstacle_faces = to_int32(obstacle_faces.data(), 3 * obstacle_faces.shape(0), "obstacle_faces");
             nb::gil_scoped_release release;
             new (self) ClothSolver(std::move(d), material, settings);
           },
           nb::arg("vertices"), nb::arg("faces"), nb::arg("rest_positions"), nb::arg("velocities").none(),
           nb::arg("fixed"), nb::arg("springs"), nb::arg("obstacle_vertices"), nb::arg("obstacle_faces"),
           nb::arg("material"), nb::arg("settings"))
      .def("step",
           [](ClothSolver &s, std::optional<Flat> obstacle_vertices, std::optional<Flat> fixed_positions,
              std::optional<Flat> carry) {
             const double *o = optional_rows(obstacle_vertices, 3 * s.num_obstacle_vertices(), "obstacle_vertices", "#O by 3");
             const double *f = optional_rows(fixed_positions, 3 * (s.dof_map().size() - s.num_obstacle_vertices() - s.num_dofs() / 3),
                                             "fixed_positions", "#fixed by 3");
             const double *c = optional_rows(carry, 3 * s.num_vertices(), "carry", "#V by 3");
             nb::gil_scoped_release release;
             return s.step(o, f, c);
           },
           nb::arg("obstacle_vertices").none(), nb::arg("fixed_positions").none(), nb::arg("carry").none() = nb::none())
      .def("simulate",
           [](ClothSolver &s, int num_steps, std::optional<Flat> obstacle_frames, std::optional<Flat> fixed_frames,
              std::optional<nb::callable> callback) {
             if (num_steps < 0) throw std::invalid_argument("num_steps: expected >= 0");
             const std::size_t steps = static_cast<std::size_t>(num_steps);
             const std::size_t nfixed = s.dof_map().size() - s.num_obstacle_vertices() - s.num_dofs() / 3;
             const double *o = optional_rows(obstacle_frames, steps * 3 * s.num_obstacle_vertices(), "obstacle_frames", "#steps by #O by 3");
             const double *f = optional_rows(fixed_frames, steps * 3 * nfixed, "fixed_frames", "#steps by #fixed by 3");
             StepCallback cb;
             if (callback) {
               cb = [&callback](int step, const StepStats &st) {
                 nb::gil_scoped_acquire acquire;
                 nb::object r = (*callback)(step, st);
                 return r.is_none() || nb::cast<bool>(r);
               };
             }
             std::vector<double> frames;
             std::vector<StepStats> stats;
             bool cancelled = false;
             {
               nb::gil_scoped_release release;
               stats = s.simulate(num_steps, o, f, &frames, cb, &cancelled);
             }
             const std::size_t done = stats.size();
             return nb::make_tuple(to_numpy(std::move(frames), {done, s.num_vertices(), 3}), stats, cancelled);
           },
           nb::arg("num_steps"), nb::arg("obstacle_frames").none(), nb::arg("fixed_frames").none(),
           nb::arg("callback").none(),
           "returns (frames (#done, #V, 3), [StepStats], cancelled); callback(step, stats) -> False cancels")
      .def("positions", [](const ClothSolver &s) { return to_numpy(s.positions(), {s.num_vertices(), 3}); })
      .def("velocities", [](const ClothSolver &s) { return to_numpy(s.velocities(), {s.num_vertices(), 3}); })
      .def("obstacle_positions",
                   [](const ClothSolver &s) { return to_numpy(s.obstacle_positions(), {s.num_obstacle_vertices(), 3}); })
      .def("masses", [](const ClothSolver &s) { return to_numpy(std::vector<double>(s.masses()), {s.num_vertices()}); })
      .def("dof_map", [](const ClothSolver &s) {
        std::vector<std::int64_t> d(s.dof_map().begin(), s.dof_map().begin() + s.num_vertices());
        return to_numpy(std::move(d), {s.num_vertices()});
      })
      .def_prop_ro("num_dofs", &ClothSolver::num_dofs)
      .def_prop_ro("kappa", &ClothSolver::kappa)
      .def_prop_rw("newton_tolerance", &ClothSolver::newton_tolerance, &ClothSolver::set_newton_tolerance,
                   "m/s, the Newton tolerance of the steps from now on")
      .def_prop_rw("friction", &ClothSolver::friction, &ClothSolver::set_friction,
                   "the Coulomb coefficient of the steps from now on (0: off)")
      .def("current_min_distance", [](ClothSolver &s) {
        nb::gil_scoped_release release;
        return s.current_min_distance();
      })
      .def("collision_free_step",
           [](ClothSolver &s, Rows3 dx_cloth, std::optional<Rows3> dx_obstacles) {
             if (dx_cloth.shape(0) != s.num_vertices()) throw std::invalid_argument("dx_cloth: expected #V rows");
             if (dx_obstacles && dx_obstacles->shape(0) != s.num_obstacle_vertices()) {
               throw std::invalid_argument("dx_obstacles: expected #O rows");
             }
             nb::gil_scoped_release release;
             return s.collision_free_step(dx_cloth.data(), dx_obstacles ? dx_obstacles->data() : nullptr);
           },
           nb::arg("dx_cloth"), nb::arg("dx_obstacles").none())
      .def("set_state",
           [](ClothSolver &s, Rows3 positions, std::optional<Rows3> velocities) {
             if (positions.shape(0) != s.num_vertices()) throw std::invalid_argument("positions: expected #V rows");
             if (velocities && velocities->shape(0) != s.num_vertices()) throw std::invalid_argument("velocities: expected #V rows");
             nb::gil_scoped_release release;
             s.set_state(positions.data(), velocities ? velocities->data() : nullptr);
           },
           nb::arg("positions"), nb::arg("velocities").none());
}

// (energy, gradient, rows, cols, values): a potential's value, gradient and Hessian triplets.
nb::tuple potential_tuple(double e, const VecX &g, const std::vector<Triplet> &t) {
  std::vector<std::int64_t> r, c;
  std::vector<double> v;
  for (const auto &q : t) {
    r.push_back(q.row());
    c.push_back(q.col());
    v.push_back(q.value());
  }
  const std::size_t nt = v.size();
  std::vector<double> gv(g.data(), g.data() + g.size());
  const std::size_t ng = gv.size();
  return nb::make_tuple(e, to_numpy(std::move(gv), {ng}), to_numpy(std::move(r), {nt}), to_numpy(std::move(c), {nt}),
                        to_numpy(std::move(v), {nt}));
}

// dwnb._core.cloth.testing: ClothSolverTesting, functions taking the solver.
void define_testing(nb::module_ &m) {
  m.def("begin_step", [](ClothSolver &s, double kappa) { ClothSolverTesting::begin_step(s, kappa); },
        nb::arg("solver"), nb::arg("kappa"),
        "freeze the step's data (xhat, lagged friction, kappa) at the solver's current state");
  m.def("num_friction_stencils", &ClothSolverTesting::num_friction_stencils, nb::arg("solver"),
        "lagged friction stencils of the frozen step");
  m.def("incremental_potential",
        [](ClothSolver &s, Rows3 x, int order, bool project) {
          if (x.shape(0) != s.num_vertices()) throw std::invalid_argument("x: expected #V rows");
          VecX g;
          std::vector<Triplet> t;
          double e;
          {
            nb::gil_scoped_release release;
            e = ClothSolverTesting::incremental_potential(s, x.data(), to_order(order), project, &g, &t);
          }
          return potential_tuple(e, g, t);
        },
        nb::arg("solver"), nb::arg("x"), nb::arg("order") = 2, nb::arg("project") = false,
        "the frozen step's potential at cloth positions x (#V, 3): (energy, gradient (#dofs,), rows, cols, values), "
        "the Hessian's triplets (duplicates sum)");
  m.def("kinematic_potential",
        [](ClothSolver &s, Rows3 x, Rows3 y, nb::ndarray<const std::int64_t, nb::ndim<1>, nb::c_contig> obstacles,
           Rows3 targets, Rows3 lambdas, double stiffness, int order) {
          if (x.shape(0) != s.num_vertices()) throw std::invalid_argument("x: expected #V rows");
          if (y.shape(0) != s.num_obstacle_vertices()) throw std::invalid_argument("y: expected #O rows");
          const std::size_t k = obstacles.shape(0);
          if (targets.shape(0) != k || lambdas.shape(0) != k)
            throw std::invalid_argument("targets, lambdas: expected one row per obstacle vertex listed");
          std::vector<std::int32_t> ids(k);
          for (std::size_t i = 0; i < k; ++i) ids[i] = static_cast<std::int32_t>(obstacles(i));
          VecX g;
          std::vector<Triplet> t;
          double e;
          {
            nb::gil_scoped_release release;
            e = ClothSolverTesting::kinematic_potential(s, x.data(), y.data(), ids, targets.data(), lambdas.data(),
                                                        stiffness, to_order(order), &g, &t);
          }
          return potential_tuple(e, g, t);
        },
        nb::arg("solver"), nb::arg("x"), nb::arg("y"), nb::arg("obstacles"), nb::arg("targets"), nb::arg("lambdas"),
        nb::arg("stiffness"), nb::arg("order") = 2,
        "the frozen step's potential with the kinematic motion's augmented-Lagrangian term on the listed obstacle "
        "vertices (unknowns after the cloth's DOFs), at cloth x and obstacle y: (energy, gradient, rows, cols, values)");
  m.def("time_contact_iteration",
        [](ClothSolver &s, Rows3 dx_cloth) {
          if (dx_cloth.shape(0) != s.num_vertices()) throw std::invalid_argument("dx_cloth: expected #V rows");
          ClothSolverTesting::ContactWork w;
          {
            nb::gil_scoped_release release;
            w = ClothSolverTesting::time_contact_iteration(s, dx_cloth.data());
          }
          nb::dict d;
          d["broad_phase"] = w.broad_phase;
          d["barrier_and_hessian"] = w.barrier_and_hessian;
          d["ccd"] = w.ccd;
          d["barrier"] = w.barrier;
          d["alpha"] = w.alpha;
          d["stencils"] = w.stencils;
          d["combined_sweep"] = w.combined_sweep;
          d["sweep_candidates"] = w.sweep_candidates;
          return d;
        },
        nb::arg("solver"), nb::arg("dx_cloth"),
        "benchmark: seconds of each part of one iteration's contact work (kappa = 1)");
}
}  // namespace

void define_cloth(nb::module_ &parent) {
  nb::module_ m = parent.def_submodule("cloth", "Codim-IPC style cloth solver (cpp/cloth)");
  define_enums(m);  // first: the kernels' and settings' defaults are enum values
  define_errors(m, parent);
  define_kernels(m);
  define_types(m);
  define_solver(m);
  nb::module_ testing = m.def_submodule("testing", "test and benchmark access to the solver's internals (cpp/cloth/solver_testing.hpp)");
  define_testing(testing);
}

}  // namespace dwnb::bindings
