// ClothSolver's construction: input validation (every failure names the array and
// the row at fault), rest shape, hinges, masses, edges and the broad-phase scene.
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "cloth/cloth_solver.hpp"
#include "cloth/inertia.hpp"
#include "cloth/intersections.hpp"
#include "proximity/proximity_scene.hpp"
#include "proximity/triangle_mesh.hpp"

namespace dwnb::cloth {

namespace {
[[noreturn]] void bad(const std::string &what) { throw std::invalid_argument(what); }

void check_finite(const std::vector<double> &a, std::size_t columns, const char *name) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) bad(std::string(name) + ": row " + std::to_string(i / columns) + " is not finite");
  }
}

void check_indices(const std::vector<std::int32_t> &a, std::size_t limit, const char *name, std::size_t columns) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] < 0 || static_cast<std::size_t>(a[i]) >= limit) {
      bad(std::string(name) + ": row " + std::to_string(i / columns) + " has index " + std::to_string(a[i]) +
          ", expected 0 <= index < " + std::to_string(limit));
    }
  }
}

void check_positive(double v, const char *name) {
  if (!(v > 0) || !std::isfinite(v)) bad(std::string(name) + ": expected a finite number > 0, got " + std::to_string(v));
}

proximity::TriangleMesh to_mesh(const double *V, std::size_t nv, const std::int32_t *F, std::size_t nf, const char *name) {
  std::vector<std::int64_t> f(F, F + 3 * nf);
  return proximity::make_triangle_mesh(V, nv, f.data(), nf, name);
}
}  // namespace

ClothSolver::ClothSolver(ClothDescription p, ClothMaterial material, SolverSettings settings)
    : material_(material), settings_(settings) {
  validate_and_setup(p);
  check_start_state(true, nullptr);
}

ClothSolver::~ClothSolver() = default;

void ClothSolver::validate_and_setup(const ClothDescription &p) {
  const ClothMaterial &mt = material_;
  check_positive(mt.density, "density");
  check_positive(mt.thickness, "thickness");
  check_positive(mt.young_modulus, "young_modulus");
  if (!(mt.poisson_ratio >= 0 && mt.poisson_ratio < 0.5)) bad("poisson_ratio: expected 0 <= nu < 0.5, got " + std::to_string(mt.poisson_ratio));
  if (!(mt.bending_stiffness >= 0) || !std::isfinite(mt.bending_stiffness)) bad("bending_stiffness: expected a finite number >= 0");
  if (!(mt.friction >= 0) || !std::isfinite(mt.friction)) bad("friction: expected a finite number >= 0");
  if (!std::isfinite(mt.strain_limit)) bad("strain_limit: expected a finite number");
  // an enum class still holds any integer a C++ caller casts into it
  const int model = static_cast<int>(mt.membrane_model), kind = static_cast<int>(settings_.linear_solver);
  if (model < 0 || model > 1) bad("membrane_model: expected StVK or TensionField, got " + std::to_string(model));
  if (kind < 0 || kind > 3) bad("linear_solver: expected a LinearSolverKind, got " + std::to_string(kind));
  check_positive(settings_.dt, "dt");
  check_positive(settings_.dhat, "dhat");
  check_positive(settings_.newton_tolerance, "newton_tolerance");
  check_positive(settings_.friction_velocity, "friction_velocity");
  if (!(settings_.spring_stiffness >= 0)) bad("spring_stiffness: expected a number >= 0");
  if (!(settings_.ccd_eta > 0 && settings_.ccd_eta < 1)) bad("ccd_eta: expected 0 < eta < 1");
  if (settings_.max_newton_iterations < 1) bad("max_newton_iterations: expected >= 1");
  if (settings_.pcg_max_iterations < 0) bad("pcg_max_iterations: expected >= 0");
  if (settings_.blas_threads < 0) bad("blas_threads: expected >= 0");
  if (settings_.cholesky_ordering < 0 || settings_.cholesky_ordering > 3) bad("cholesky_ordering: expected 0 to 3");
  if (!(settings_.pcg_tolerance > 0 && settings_.pcg_tolerance < 1)) bad("pcg_tolerance: expected 0 < tolerance < 1");
  for (double g : settings_.gravity) if (!std::isfinite(g)) bad("gravity: expected finite components");

  if (p.vertices.empty() || p.faces.empty()) bad("vertices, faces: empty cloth mesh");
  if (p.vertices.size() % 3) bad("vertices: expected #V by 3");
  if (p.faces.size() % 3) bad("faces: expected #F by 3");
  n_ = p.vertices.size() / 3;
  const std::size_t nf = p.faces.size() / 3;
  check_finite(p.vertices, 3, "vertices");
  check_indices(p.faces, n_, "faces", 3);
  if (p.rest_positions.size() != 6 * nf) {
    bad("rest_positions: expected #F by 3 by 2 = " + std::to_string(6 * nf) + " numbers, got " + std::to_string(p.rest_positions.size()));
  }
  check_finite(p.rest_positions, 6, "rest_positions");
  if (!p.velocities.empty() && p.velocities.size() != 3 * n_) bad("velocities: expected #V by 3");
  check_finite(p.velocities, 3, "velocities");
  check_indices(p.fixed, n_, "fixed", 1);
  check_indices(p.springs, n_, "springs", 2);
  for (std::size_t s = 0; s < p.springs.size() / 2; ++s) {
    if (p.springs[2 * s] == p.springs[2 * s + 1]) bad("springs: row " + std::to_string(s) + " joins a vertex to itself");
  }
  if (p.obstacle_vertices.size() % 3 || p.obstacle_faces.size() % 3) bad("obstacle_vertices, obstacle_faces: expected #O by 3 and #G by 3");
  m_ = p.obstacle_vertices.size() / 3;
  if ((m_ == 0) != p.obstacle_faces.empty()) bad("obstacle_vertices, obstacle_faces: give both or neither");

  faces_ = p.faces;
  // Rest shape: per-triangle 2D frames; a degenerate one is an error.
  rest_.reserve(nf);
  std::vector<double> areas(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const double *r = &p.rest_positions[6 * f];
    const std::string what = "rest_positions: face " + std::to_string(f);
    rest_.push_back(membrane_rest(Vec2(r[0], r[1]), Vec2(r[2], r[3]), Vec2(r[4], r[5]), what.c_str()));
    areas[f] = rest_.back().area;
  }
  membrane_ = {mt.young_modulus, mt.poisson_ratio, mt.thickness, mt.strain_limit, mt.membrane_model};
  barrier_ = {settings_.dhat, mt.thickness};
  mass_ = lumped_masses(n_, faces_, areas, mt.density * mt.thickness);
  for (std::size_t i = 0; i < n_; ++i) {
    if (!(mass_[i] > 0)) bad("faces: vertex " + std::to_string(i) + " belongs to no face (it would have no mass)");
  }

  // Kinematic vertices and the DOF map.
  fixed_ = p.fixed;
  std::sort(fixed_.begin(), fixed_.end());
  fixed_.erase(std::unique(fixed_.begin(), fixed_.end()), fixed_.end());
  if (fixed_.size() != p.fixed.size()) bad("fixed: repeated vertex indices");
  fixed_ = p.fixed;  // keep the caller's order: fixed_t1 rows follow it
  dof_.assign(n_ + m_, -1);
  std::vector<char> is_fixed(n_, 0);
  for (auto v : fixed_) is_fixed[v] = 1;
  ndof_ = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!is_fixed[i]) {
      dof_[i] = static_cast<std::int32_t>(ndof_);
      ndof_ += 3;
    }
  }
  ndof_cloth_ = ndof_;
  springs_ = p.springs;
  seam_rep_.resize(n_ + p.obstacle_vertices.size() / 3);
  for (std::size_t i = 0; i < seam_rep_.size(); ++i) seam_rep_[i] = static_cast<std::int32_t>(i);
  {
    auto find = [&](std::int32_t v) {
      while (seam_rep_[v] != v) v = seam_rep_[v] = seam_rep_[seam_rep_[v]];
      return v;
    };
    for (std::size_t s = 0; s < springs_.size() / 2; ++s) {
      const std::int32_t a = find(springs_[2 * s]), b = find(springs_[2 * s + 1]);
      if (a != b) seam_rep_[std::max(a, b)] = std::min(a, b);
    }
    for (std::size_t i = 0; i < seam_rep_.size(); ++i) seam_rep_[i] = find(static_cast<std::int32_t>(i));
  }

  // Combined positions: cloth then obstacles.
  X_ = p.vertices;
  X_.insert(X_.end(), p.obstacle_vertices.begin(), p.obstacle_vertices.end());
  Xt_ = X_;
  V_ = p.velocities.empty() ? std::vector<double>(3 * n_, 0.0) : p.velocities;
  check_finite(p.obstacle_vertices, 3, "obstacle_vertices");
  check_indices(p.obstacle_faces, m_, "obstacle_faces", 3);
  obstacle_faces_ = p.obstacle_faces;
  for (auto &v : obstacle_faces_) v += static_cast<std::int32_t>(n_);

  // Broad phase over the cloth (mesh 0) and the obstacles (mesh 1).
  std::vector<proximity::TriangleMesh> meshes;
  meshes.push_back(to_mesh(p.vertices.data(), n_, p.faces.data(), nf, "vertices"));
  if (m_) meshes.push_back(to_mesh(p.obstacle_vertices.data(), m_, p.obstacle_faces.data(), p.obstacle_faces.size() / 3, "obstacle_vertices"));
  scene_ = std::make_unique<proximity::ProximityScene>(std::move(meshes));

  // Edges (the scene's numbering) and their rest lengths for the mollifier.
  std::map<std::pair<std::int32_t, std::int32_t>, double> rest_len_sq;
  for (std::size_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      std::int32_t a = faces_[3 * f + k], b = faces_[3 * f + (k + 1) % 3];
      const double *ra = &p.rest_positions[6 * f + 2 * k], *rb = &p.rest_positions[6 * f + 2 * ((k + 1) % 3)];
      const double l2 = (ra[0] - rb[0]) * (ra[0] - rb[0]) + (ra[1] - rb[1]) * (ra[1] - rb[1]);
      rest_len_sq.emplace(std::make_pair(std::min(a, b), std::max(a, b)), l2);
    }
  }
  for (auto e : scene_->edges(0)) cloth_edges_.push_back(static_cast<std::int32_t>(e));
  for (std::size_t e = 0; e < cloth_edges_.size() / 2; ++e) {
    cloth_edge_rest_sq_.push_back(rest_len_sq.at({cloth_edges_[2 * e], cloth_edges_[2 * e + 1]}));
  }
  if (m_) {
    for (auto e : scene_->edges(1)) obstacle_edges_.push_back(static_cast<std::int32_t>(e + n_));
    for (std::size_t e = 0; e < obstacle_edges_.size() / 2; ++e) {
      const double *a = &X_[3 * obstacle_edges_[2 * e]], *b = &X_[3 * obstacle_edges_[2 * e + 1]];
      obstacle_edge_rest_sq_.push_back((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
  }
  build_hinges(p.rest_positions);

  // Scene scale and the barrier stiffness bounds (IPC's rule, docs/cloth.md).
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (std::size_t i = 0; i < n_ + m_; ++i) {
    const Vec3 x(X_[3 * i], X_[3 * i + 1], X_[3 * i + 2]);
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  bbox_diagonal_ = std::max((hi - lo).norm(), 1e-6);
  average_mass_ = 0;
  for (double m : mass_) average_mass_ += m;
  average_mass_ /= static_cast<double>(n_);
  free_mass_ = 0;  // the mass the Newton step moves (the decrement test's scale)
  for (std::size_t i = 0; i < n_; ++i)
    if (dof_[i] >= 0) free_mass_ += mass_[i];
  const double dmin = barrier_.dmin, shat = barrier_.activation();
  // ipctk's initial_barrier_stiffness: the barrier acts on squared distances, so its
  // curvature in d at d0 = 1e-8 L + dmin is 4 d0^2 b''(d0^2 - dmin^2).
  double d0_sq = std::pow(1e-8 * bbox_diagonal_ + dmin, 2), s0 = d0_sq - dmin * dmin;
  if (!(s0 > 0) || s0 >= shat) {
    s0 = 0.5 * shat;
    d0_sq = s0 + dmin * dmin;
  }
  kappa_min_ = 1e11 * average_mass_ / (4 * d0_sq * barrier_second_derivative(s0, shat));
  kappa_max_ = 100 * kappa_min_;
  kappa_ = kappa_min_;

  sweep_sets_ = std::make_unique<SweepSets>();
}

void ClothSolver::build_hinges(const std::vector<double> &rest) {
  // edge (a < b) -> the faces using it with their local corner of a, b and the opposite vertex
  struct Side { std::size_t face; int ka, kb, ko; };
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<Side>> sides;
  const std::size_t nf = faces_.size() / 3;
  for (std::size_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      std::int32_t a = faces_[3 * f + k], b = faces_[3 * f + k1];
      if (a < b) sides[{a, b}].push_back({f, k, k1, k2});
      else sides[{b, a}].push_back({f, k1, k, k2});
    }
  }
  auto len = [&](std::size_t f, int i, int j) {
    const double *r = &rest[6 * f];
    return std::hypot(r[2 * i] - r[2 * j], r[2 * i + 1] - r[2 * j + 1]);
  };
  for (const auto &[edge, s] : sides) {
    if (s.size() != 2) continue;  // boundary or non-manifold edge: no hinge
    const Side &a = s[0], &b = s[1];
    Hinge h;
    h.v = {edge.first, edge.second, faces_[3 * a.face + a.ko], faces_[3 * b.face + b.ko]};
    if (h.v[2] == h.v[3]) continue;
    const double le = 0.5 * (len(a.face, a.ka, a.kb) + len(b.face, b.ka, b.kb));
    if (make_hinge(le, len(a.face, a.ka, a.ko), len(a.face, a.kb, a.ko), len(b.face, b.ka, b.ko),
                   len(b.face, b.kb, b.ko), h)) {
      hinges_.push_back(h);
    }
  }
}

void ClothSolver::check_start_state(bool construction, StepStats *stats) {
  // Given (construction, set_state) it is bad input; reached by a step, the solver
  // cannot go on from there.
  auto fail = [&](const std::string &msg) {
    if (construction) throw std::invalid_argument(msg);
    throw SolverError(msg);
  };
  const IntersectingPair hit = find_intersection(X_, faces_, obstacle_faces_, settings_.self_collision, &seam_rep_);
  if (hit.face_b >= 0) {
    const std::size_t nf = faces_.size() / 3;
    const std::string b = hit.face_b >= static_cast<std::int64_t>(nf)
                              ? "obstacle face " + std::to_string(hit.face_b - nf)
                              : "cloth face " + std::to_string(hit.face_b);
    fail("cloth state intersects: cloth face " + std::to_string(hit.face_a) + " crosses " + b +
         " (CCD is never run from an intersecting state)");
  }
  const double d = min_contact_distance(stats);
  if (d <= barrier_.dmin) {
    fail("cloth state is within the thickness: a contact pair is " + std::to_string(d) + " m apart, thickness " +
         std::to_string(barrier_.dmin) + " m");
  }
}

void ClothSolver::set_newton_tolerance(double tolerance) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    bad("newton_tolerance: expected a finite number > 0, got " + std::to_string(tolerance));
  settings_.newton_tolerance = tolerance;
}

void ClothSolver::set_friction(double mu) {
  if (!(mu >= 0) || !std::isfinite(mu)) bad("friction: expected a finite number >= 0, got " + std::to_string(mu));
  material_.friction = mu;
}

std::vector<double> ClothSolver::positions() const { return {X_.begin(), X_.begin() + 3 * n_}; }
std::vector<double> ClothSolver::velocities() const { return V_; }
std::vector<double> ClothSolver::obstacle_positions() const { return {X_.begin() + 3 * n_, X_.end()}; }

void ClothSolver::set_state(const double *x, const double *v) {
  std::vector<double> xs(x, x + 3 * n_);
  check_finite(xs, 3, "positions");
  std::vector<double> old(X_.begin(), X_.begin() + 3 * n_);
  std::copy(xs.begin(), xs.end(), X_.begin());
  try {
    check_start_state(true, nullptr);
  } catch (...) {
    std::copy(old.begin(), old.end(), X_.begin());
    throw;
  }
  if (v) {
    std::vector<double> vs(v, v + 3 * n_);
    check_finite(vs, 3, "velocities");
    V_ = vs;
  }
}

}  // namespace dwnb::cloth
