// ClothSolverTesting: the incremental potential of a frozen step, for the
// finite-difference and ipctk tests (time_contact_iteration: contact_benchmark.cpp).
#include "cloth/solver_testing.hpp"

#include <algorithm>

namespace dwnb::cloth {

void ClothSolverTesting::begin_step(ClothSolver &s, double kappa) {
  s.Xt_ = s.X_;
  s.xhat_.resize(3 * s.n_);
  for (std::size_t i = 0; i < 3 * s.n_; ++i) s.xhat_[i] = s.X_[i] + s.settings_.dt * s.V_[i];
  s.kappa_ = kappa;
  s.build_friction(nullptr);
}

double ClothSolverTesting::incremental_potential(ClothSolver &s, const double *x, Order order, bool project,
                                                 VecX *gradient, std::vector<Triplet> *hessian) {
  std::vector<double> X = s.X_;
  std::copy(x, x + 3 * s.n_, X.begin());
  ClothSolver::EvalRequest request;
  request.order = order;
  request.project = project;
  request.lower_only = false;
  ClothSolver::EvalResult out;
  s.evaluate(X, request, out);
  if (gradient) *gradient = std::move(out.gradient);  // empty when the order does not ask for it
  if (hessian) *hessian = std::move(out.hessian);
  return out.energy;
}

double ClothSolverTesting::kinematic_potential(ClothSolver &s, const double *x, const double *y,
                                               const std::vector<std::int32_t> &obstacles, const double *targets,
                                               const double *lambdas, double stiffness, Order order,
                                               VecX *gradient, std::vector<Triplet> *hessian) {
  std::vector<double> X(s.X_.size());
  std::copy(x, x + 3 * s.n_, X.begin());
  std::copy(y, y + 3 * s.m_, X.begin() + 3 * s.n_);
  const std::size_t k = obstacles.size();
  std::vector<std::int32_t> vertices;
  for (auto o : obstacles) {
    if (o < 0 || static_cast<std::size_t>(o) >= s.m_) throw std::invalid_argument("obstacles: index out of range");
    vertices.push_back(static_cast<std::int32_t>(s.n_) + o);
  }
  ClothSolver::KinematicUnknownsScope scope(s, std::move(vertices), std::vector<double>(targets, targets + 3 * k),
                                            std::vector<double>(lambdas, lambdas + 3 * k), stiffness);
  ClothSolver::EvalRequest request;
  request.order = order;
  request.lower_only = false;
  ClothSolver::EvalResult out;
  s.evaluate(X, request, out);
  if (gradient) *gradient = std::move(out.gradient);
  if (hessian) *hessian = std::move(out.hessian);
  return out.energy;
}

int ClothSolverTesting::num_friction_stencils(const ClothSolver &s) { return static_cast<int>(s.friction_.size()); }

}  // namespace dwnb::cloth
