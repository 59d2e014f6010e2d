// The incremental potential of one time step, its gradient over the free DOFs and
// its (per-element PSD-projected) Hessian, assembled in parallel.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cloth/cloth_solver.hpp"
#include "cloth/gravity.hpp"
#include "cloth/inertia.hpp"
#include "cloth/springs.hpp"

namespace dwnb::cloth {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Accumulator {
  double energy = 0;
  double min_distance = std::numeric_limits<double>::infinity();
  int contacts = 0;
  VecX gradient;
  std::vector<Triplet> triplets;
};

Vec3 row(const std::vector<double> &X, std::int32_t i) { return Vec3(X[3 * i], X[3 * i + 1], X[3 * i + 2]); }

// Adds one element over vertices v to the accumulator, scaled by `scale`.
template <int NV>
void scatter(Accumulator &acc, const std::array<std::int32_t, NV> &v, const ElementValue<3 * NV> &e, double scale,
             const std::vector<std::int32_t> &dof, bool gradient, bool hessian, bool lower_only) {
  acc.energy += scale * e.value;
  if (!gradient) return;
  std::array<std::int32_t, NV> d;
  for (int a = 0; a < NV; ++a) d[a] = dof[v[a]];
  for (int a = 0; a < NV; ++a) {
    if (d[a] >= 0) acc.gradient.template segment<3>(d[a]) += scale * e.gradient.template segment<3>(3 * a);
  }
  if (!hessian) return;
  for (int a = 0; a < NV; ++a) {
    if (d[a] < 0) continue;
    for (int b = 0; b < NV; ++b) {
      if (d[b] < 0) continue;
      if (lower_only && d[b] > d[a]) continue;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const int r = d[a] + i, c = d[b] + j;
          if (lower_only && c > r) continue;
          // zeros too: a pattern that depends only on the stencils keeps the symbolic analysis
          acc.triplets.emplace_back(r, c, scale * e.hessian(3 * a + i, 3 * b + j));
        }
    }
  }
}

template <int NV>
bool has_dof(const std::array<std::int32_t, NV> &v, const std::vector<std::int32_t> &dof) {
  for (auto i : v)
    if (dof[i] >= 0) return true;
  return false;
}
}  // namespace

void ClothSolver::collect_contacts(const std::vector<double> &X, std::vector<ContactStencil> &out, StepStats *stats) {
  // The pairs within dmin + dhat at X: the sweep with no motion.
  sweep(X, nullptr, &out, stats);
}

void ClothSolver::evaluate(const std::vector<double> &X, const EvalRequest &request, EvalResult &out) {
  std::vector<ContactStencil> own;
  if (!request.candidates) collect_contacts(X, own, request.stats);
  const std::vector<ContactStencil> &contacts = request.candidates ? *request.candidates : own;
  const auto t0 = std::chrono::steady_clock::now();
  const Order order = request.order;
  const bool project = request.project, lower_only = request.lower_only;
  const bool constant_hessian = !request.skip_constant_hessian;
  const bool g = wants_gradient(order), h = wants_hessian(order);
  const double dt2 = settings_.dt * settings_.dt;
  const Vec3 grav(settings_.gravity[0], settings_.gravity[1], settings_.gravity[2]);
  const double mu = material_.friction, eps_u = settings_.friction_velocity * settings_.dt;
  const std::size_t nf = faces_.size() / 3, nh = hinges_.size(), nc = contacts.size(), nfr = friction_.size();
  const std::size_t ns = springs_.size() / 2, nal = al_.vertices.size();
  // One flat index space over every element kind, so TBB balances them together.
  const std::size_t total = n_ + nf + nh + ns + nc + nfr + nal;
  // Fixed chunks, each with its own accumulator, summed in chunk order below: the sums
  // (and the triplets' order) depend on the element count alone, not on which thread took
  // which range, so a drape is bit-reproducible run to run (per-thread sums were not).
  const std::size_t chunk = std::max<std::size_t>(2048, (total + 31) / 32);
  std::vector<Accumulator> accs((total + chunk - 1) / chunk);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, accs.size(), 1), [&](const tbb::blocked_range<std::size_t> &r) {
    for (std::size_t ci = r.begin(); ci < r.end(); ++ci) {
      Accumulator &acc = accs[ci];
      if (g) acc.gradient = VecX::Zero(static_cast<Eigen::Index>(ndof_));
      for (std::size_t k = ci * chunk; k < std::min(total, (ci + 1) * chunk); ++k) {
        std::size_t i = k;
        if (i < n_) {  // inertia + gravity of a free vertex
          const std::int32_t d = dof_[i];
          // (a scripted vertex that is an unknown of the kinematic motion has neither: its AL term pulls it)
          if (d < 0 || static_cast<std::size_t>(d) >= ndof_cloth_) continue;
          const Vec3 x = row(X, static_cast<std::int32_t>(i)), xh(xhat_[3 * i], xhat_[3 * i + 1], xhat_[3 * i + 2]);
          Vec3 gi, gg;
          acc.energy += inertia_energy(x, xh, mass_[i], g ? &gi : nullptr) +
                        dt2 * gravity_energy(x, mass_[i], grav, g ? &gg : nullptr);
          if (g) acc.gradient.segment<3>(d) += gi + dt2 * gg;
          if (h) for (int j = 0; j < 3; ++j) acc.triplets.emplace_back(d + j, d + j, mass_[i]);
          continue;
        }
        i -= n_;
        if (i < nf) {  // membrane
          const std::array<std::int32_t, 3> v{faces_[3 * i], faces_[3 * i + 1], faces_[3 * i + 2]};
          if (!has_dof<3>(v, dof_)) continue;
          const auto e = membrane_energy(row(X, v[0]), row(X, v[1]), row(X, v[2]), rest_[i], membrane_, order, project);
          scatter<3>(acc, v, e, dt2, dof_, g, h, lower_only);
          continue;
        }
        i -= nf;
        if (i < nh) {  // bending
          const Hinge &hg = hinges_[i];
          if (!has_dof<4>(hg.v, dof_) || material_.bending_stiffness == 0) continue;
          const auto e = bending_energy({row(X, hg.v[0]), row(X, hg.v[1]), row(X, hg.v[2]), row(X, hg.v[3])}, hg,
                                        material_.bending_stiffness, order);
          scatter<4>(acc, hg.v, e, dt2, dof_, g, h && constant_hessian, lower_only);
          continue;
        }
        i -= nh;
        if (i < ns) {  // springs
          const std::array<std::int32_t, 2> v{springs_[2 * i], springs_[2 * i + 1]};
          if (!has_dof<2>(v, dof_)) continue;
          scatter<2>(acc, v, spring_energy(row(X, v[0]), row(X, v[1]), settings_.spring_stiffness, order), dt2, dof_, g,
                     h && constant_hessian, lower_only);
          continue;
        }
        i -= ns;
        if (i < nc) {  // contact barrier
          const ContactStencil &c = contacts[i];
          // most swept candidates are inactive: skip them on the bare distance
          if (barrier_.offset(stencil_squared_distance(c, X.data())) >= barrier_.activation()) continue;
          ContactValue cv = contact_potential(c, X.data(), barrier_, order);
          if (cv.distance < barrier_.active_distance()) {
            acc.min_distance = std::min(acc.min_distance, cv.distance);
            ++acc.contacts;
          }
          if (cv.value == 0 && (!g || cv.gradient.squaredNorm() == 0)) continue;
          ElementValue<12> e;
          e.value = cv.value;
          e.gradient = cv.gradient;
          if (h) {
            const std::array<bool, 4> free{dof_[c.v[0]] >= 0, dof_[c.v[1]] >= 0, dof_[c.v[2]] >= 0, dof_[c.v[3]] >= 0};
            e.hessian = project ? project_psd_free(cv.hessian, free) : cv.hessian;
          }
          scatter<4>(acc, c.v, e, kappa_, dof_, g, h, lower_only);
          continue;
        }
        i -= nc;
        if (i >= nfr) {  // augmented Lagrangian pulling a kinematic unknown to its target
          i -= nfr;
          const std::int32_t v = al_.vertices[i];
          const std::int32_t d = dof_[v];
          if (d < 0) continue;
          const double w = al_.weight, k = al_.stiffness, sw = std::sqrt(w);
          for (int j = 0; j < 3; ++j) {
            const double r = X[3 * v + j] - al_.target[3 * i + j], l = al_.lambda[3 * i + j];
            acc.energy += 0.5 * k * w * r * r - sw * l * r;
            if (g) acc.gradient[d + j] += k * w * r - sw * l;
            if (h) acc.triplets.emplace_back(d + j, d + j, k * w);
          }
          continue;
        }
        {  // lagged friction
          const FrictionStencil &s = friction_[i];
          std::array<Vec3, 4> dx;
          for (int a = 0; a < 4; ++a) dx[a] = row(X, s.v[a]) - row(Xt_, s.v[a]);
          scatter<4>(acc, s.v, friction_potential(dx, s, mu, eps_u, order), 1.0, dof_, g, h, lower_only);
        }
      }
    }
  });
  double energy = 0, dmin = std::numeric_limits<double>::infinity();
  int count = 0;
  // what the order does not ask for is left empty, never stale
  if (g) out.gradient = VecX::Zero(static_cast<Eigen::Index>(ndof_));
  else out.gradient.resize(0);
  out.hessian.clear();
  std::size_t ntrip = 0;
  for (auto &a : accs) ntrip += a.triplets.size();
  if (h) out.hessian.reserve(ntrip);
  for (auto &a : accs) {
    energy += a.energy;
    dmin = std::min(dmin, a.min_distance);
    count += a.contacts;
    if (g) out.gradient += a.gradient;
    if (h) out.hessian.insert(out.hessian.end(), a.triplets.begin(), a.triplets.end());
  }
  out.min_distance = dmin;
  out.num_contacts = count;
  if (request.stats) request.stats->time_assembly += seconds_since(t0);
  out.energy = std::isnan(energy) ? std::numeric_limits<double>::infinity() : energy;
}

double ClothSolver::energy(const std::vector<double> &X, const std::vector<ContactStencil> *candidates,
                           StepStats *stats) {
  EvalRequest request;
  request.candidates = candidates;
  request.stats = stats;
  EvalResult out;
  evaluate(X, request, out);
  return out.energy;
}

void ClothSolver::build_constant_hessian() {
  // Bending (quadratic hinges) and zero-length springs have constant Hessians:
  // assembled once, added to each Newton matrix instead of ~150 triplets per hinge.
  Accumulator acc;
  acc.gradient = VecX::Zero(static_cast<Eigen::Index>(ndof_));
  const double dt2 = settings_.dt * settings_.dt;
  // over the cloth's own DOFs (scripted vertices that are unknowns of the kinematic
  // motion for the moment are left out: their rows are not in this matrix)
  std::vector<std::int32_t> dof = dof_;
  for (auto &d : dof)
    if (d >= static_cast<std::int32_t>(ndof_)) d = -1;
  for (const Hinge &hg : hinges_) {
    if (!has_dof<4>(hg.v, dof) || material_.bending_stiffness == 0) continue;
    const auto e = bending_energy({row(X_, hg.v[0]), row(X_, hg.v[1]), row(X_, hg.v[2]), row(X_, hg.v[3])}, hg,
                                  material_.bending_stiffness, Order::Hessian);
    scatter<4>(acc, hg.v, e, dt2, dof, true, true, true);
  }
  for (std::size_t i = 0; i < springs_.size() / 2; ++i) {
    const std::array<std::int32_t, 2> v{springs_[2 * i], springs_[2 * i + 1]};
    if (!has_dof<2>(v, dof)) continue;
    scatter<2>(acc, v, spring_energy(row(X_, v[0]), row(X_, v[1]), settings_.spring_stiffness, Order::Hessian), dt2,
               dof, true, true, true);
  }
  constant_hessian_.resize(static_cast<Eigen::Index>(ndof_), static_cast<Eigen::Index>(ndof_));
  constant_hessian_.setFromTriplets(acc.triplets.begin(), acc.triplets.end());
}

const Eigen::SparseMatrix<double> &ClothSolver::constant_hessian() {
  // Built over the cloth's DOFs; the kinematic unknowns (numbered after them) have no
  // bending or springs, so the matrix is only padded with empty rows and columns.
  if (constant_hessian_.rows() != static_cast<Eigen::Index>(ndof_cloth_)) {
    const std::size_t keep = ndof_;
    ndof_ = ndof_cloth_;
    build_constant_hessian();
    ndof_ = keep;
  }
  if (ndof_ == ndof_cloth_) return constant_hessian_;
  if (padded_constant_hessian_.rows() != static_cast<Eigen::Index>(ndof_)) {
    padded_constant_hessian_ = constant_hessian_;
    padded_constant_hessian_.conservativeResize(static_cast<Eigen::Index>(ndof_), static_cast<Eigen::Index>(ndof_));
  }
  return padded_constant_hessian_;
}

double ClothSolver::min_contact_distance(StepStats *stats) {
  std::vector<ContactStencil> contacts;
  collect_contacts(X_, contacts, stats);
  double d = std::numeric_limits<double>::infinity();
  for (const auto &c : contacts) d = std::min(d, std::sqrt(stencil_distance(c, X_.data(), Order::Value).squared_distance));
  return d;
}

double ClothSolver::max_strain() const {
  double s = 0;
  for (std::size_t f = 0; f < faces_.size() / 3; ++f) {
    s = std::max(s, max_stretch(row(X_, faces_[3 * f]), row(X_, faces_[3 * f + 1]), row(X_, faces_[3 * f + 2]), rest_[f]));
  }
  return s;
}

}  // namespace dwnb::cloth
