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

int ClothSolverTesting::num_friction_stencils(const ClothSolver &s) { return static_cast<int>(s.friction_.size()); }

}  // namespace dwnb::cloth
