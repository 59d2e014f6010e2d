// Kinematic motion inside Newton, after IPC's treatment of scripted (Dirichlet) vertices
// (docs/cloth.md, "Moving obstacles").
//
// The kinematic vertices that come near the cloth on their way to the step's targets
// become unknowns of the Newton solve, pulled towards their targets t by an augmented
// Lagrangian
//
//   E_AL(x) = sum_k  k_A w / 2 |x_k - t_k|^2  -  sqrt(w) lambda_k . (x_k - t_k),
//
// so the barrier and the CCD-bounded line search act between them and the cloth as
// they move: cloth resting on a moving body is pushed along by the barrier inside one
// solve, instead of the body advancing a CCD-safe fraction at a time with a full Newton
// solve after each. After each solve the multipliers are updated,
// lambda_k <- lambda_k - k_A sqrt(w) (x_k - t_k), and the penalty doubled when the
// motion still to do did not halve; the motion is done when every unknown has made
// al_reach (99.9%) of its way, and the unknowns are then set on their targets (a
// CCD-checked move of at most 0.1% of the step's motion; where cloth pressed against them
// blocks it, a staged move that carries that cloth along) and the cloth solved once more
// against the body where it belongs. Kinematic vertices far from the cloth move
// straight to their targets after a CCD check.
#include <algorithm>
#include <cmath>
#include <iterator>

#include "cloth/cloth_solver.hpp"

namespace dwnb::cloth {

ClothSolver::KinematicUnknownsScope::KinematicUnknownsScope(ClothSolver &solver, std::vector<std::int32_t> vertices,
                                                            std::vector<double> target, std::vector<double> lambda,
                                                            double stiffness)
    : s(solver) {
  s.al_.vertices = std::move(vertices);
  s.al_.target = std::move(target);
  s.al_.lambda = std::move(lambda);
  s.al_.stiffness = stiffness;
  s.al_.weight = s.average_mass_;
  for (auto v : s.al_.vertices) {
    s.dof_[v] = static_cast<std::int32_t>(s.ndof_);
    s.ndof_ += 3;
  }
}

ClothSolver::KinematicUnknownsScope::~KinematicUnknownsScope() {
  for (auto v : s.al_.vertices) s.dof_[v] = -1;
  s.ndof_ = s.ndof_cloth_;
  s.al_.vertices.clear();
}

bool ClothSolver::kinematic_newton(StepStats &st, const std::vector<double> &target) {
  const std::size_t N = n_ + m_;
  std::vector<double> D(X_.size(), 0.0);
  for (std::size_t i = 0; i < X_.size(); ++i) D[i] = dof_[i / 3] < 0 ? target[i] - X_[i] : 0.0;
  // The whole motion at once when CCD allows it (nothing in the way) and it leaves the
  // cloth within the strain limit (scripted cloth vertices could stretch it past).
  if (ccd_step_bound(X_, D, &st) >= 1) {
    const std::vector<double> X0 = X_;
    for (std::size_t i = 0; i < X_.size(); ++i)
      if (dof_[i / 3] < 0) X_[i] = target[i];
    if (std::isfinite(energy(X_, nullptr, &st))) {
      ++st.kinematic_stages;
      newton(st);
      return true;
    }
    X_ = X0;
  }
  // Near: the kinematic vertices of every stencil that comes within the barrier's reach
  // of the cloth along the motion; the rest move straight to their targets, as long as
  // CCD lets them (a blocked far vertex joins the near ones).
  std::vector<char> near(N, 0);
  // Scripted cloth vertices are always near: the cloth's elasticity ties them to their
  // neighbours, and straight to their targets they could stretch it past the strain limit.
  for (std::size_t v = 0; v < n_; ++v)
    if (dof_[v] < 0 && (D[3 * v] != 0 || D[3 * v + 1] != 0 || D[3 * v + 2] != 0)) near[v] = 1;
  auto add_near = [&](const std::vector<ContactStencil> &stencils) {
    int added = 0;
    for (const ContactStencil &c : stencils)
      for (auto v : c.v)
        if (dof_[v] < 0 && !near[v] && (D[3 * v] != 0 || D[3 * v + 1] != 0 || D[3 * v + 2] != 0)) {
          near[v] = 1;
          ++added;
        }
    return added;
  };
  std::vector<ContactStencil> stencils;
  sweep(X_, &D, &stencils, &st);
  add_near(stencils);
  std::vector<double> far(X_.size(), 0.0);
  bool far_free = false;
  for (int round = 0; round < 4 && !far_free; ++round) {
    for (std::size_t i = 0; i < X_.size(); ++i) far[i] = near[i / 3] ? 0.0 : D[i];
    std::vector<ContactStencil> blocking;
    const double a = sweep(X_, &far, &blocking, &st);
    far_free = a >= 1;
    if (!far_free && add_near(blocking) == 0) break;
  }
  if (!far_free) return false;
  for (std::size_t i = 0; i < X_.size(); ++i)
    if (far[i] != 0) X_[i] = target[i];
  if (!std::isfinite(energy(X_, nullptr, &st))) return false;  // (CCD-safe: the staged motion goes on from here)

  std::vector<std::int32_t> unknowns;
  for (std::size_t v = 0; v < N; ++v)
    if (near[v]) unknowns.push_back(static_cast<std::int32_t>(v));
  // The recent steps' unknowns stay unknowns (a far one is on its target already and is
  // held there), unless they have grown to twice this step's near set: then this step's.
  {
    std::vector<std::int32_t> merged;
    std::set_union(unknowns.begin(), unknowns.end(), al_slots_.begin(), al_slots_.end(), std::back_inserter(merged));
    if (merged.size() <= 2 * unknowns.size()) unknowns.swap(merged);
    al_slots_ = unknowns;
  }
  st.al_vertices += static_cast<int>(unknowns.size());
  double motion = 0;  // the largest distance an unknown has to go this step
  for (auto v : unknowns) motion = std::max(motion, std::sqrt(D[3 * v] * D[3 * v] + D[3 * v + 1] * D[3 * v + 1] +
                                                              D[3 * v + 2] * D[3 * v + 2]));
  auto still_to_go = [&]() {
    double worst = 0;
    for (std::size_t k = 0; k < unknowns.size(); ++k) {
      const auto v = unknowns[k];
      double r2 = 0;
      for (int j = 0; j < 3; ++j) r2 += (X_[3 * v + j] - target[3 * v + j]) * (X_[3 * v + j] - target[3 * v + j]);
      worst = std::max(worst, std::sqrt(r2));
    }
    return worst;
  };
  bool reached = false;
  {
    std::vector<double> targets(3 * unknowns.size());
    for (std::size_t k = 0; k < unknowns.size(); ++k)
      for (int j = 0; j < 3; ++j) targets[3 * k + j] = target[3 * unknowns[k] + j];
    KinematicUnknownsScope scope(*this, unknowns, std::move(targets), std::vector<double>(3 * unknowns.size(), 0.0),
                                 settings_.al_stiffness);
    double before = motion;
    for (int update = 0;; ++update) {
      ++st.kinematic_stages;
      newton(st);
      const double left = still_to_go();
      if (left <= (1 - settings_.al_reach) * motion) {
        reached = true;
        break;
      }
      if (update >= settings_.max_al_updates) break;
      // IPC's multiplier update, and a stiffer penalty where the motion still to do did not halve
      const double sw = std::sqrt(al_.weight);
      for (std::size_t k = 0; k < unknowns.size(); ++k)
        for (int j = 0; j < 3; ++j)
          al_.lambda[3 * k + j] -= al_.stiffness * sw * (X_[3 * unknowns[k] + j] - al_.target[3 * k + j]);
      if (left > 0.5 * before) al_.stiffness *= 2;
      before = left;
      ++st.al_updates;
    }
  }
  // (the unknowns are kinematic vertices again: the scope gave back their DOFs)
  if (!reached) return false;
  // The last 0.1%: onto the targets exactly, if CCD allows, and the cloth solved against
  // the body where it belongs.
  std::fill(D.begin(), D.end(), 0.0);
  for (auto v : unknowns)
    for (int j = 0; j < 3; ++j) D[3 * v + j] = target[3 * v + j] - X_[3 * v + j];
  if (ccd_step_bound(X_, D, &st) < 1) {
    // cloth pressed against the body at the thickness blocks even that: the staged motion
    // (which carries the cloth in contact along) finishes the last 0.1%
    staged_motion(st, target, nullptr);
    return true;
  }
  for (auto v : unknowns)
    for (int j = 0; j < 3; ++j) X_[3 * v + j] = target[3 * v + j];
  ++st.kinematic_stages;
  newton(st);
  return true;
}

}  // namespace dwnb::cloth
