#include "cloth/linear_solver.hpp"

#include <Eigen/SparseCholesky>
#ifdef DWNB_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <dlfcn.h>

#include <algorithm>
#include <stdexcept>
#include <type_traits>

namespace dwnb::cloth {

bool optimized_blas_loaded() {
  // CHOLMOD calls libblas.so.3 (Debian's alternatives pick which one): look for the
  // symbols OpenBLAS, MKL and BLIS export in it and its dependencies only, so that a
  // BLAS bundled elsewhere in the process (numpy's, torch's) does not count.
  void *blas = dlopen("libblas.so.3", RTLD_LAZY | RTLD_NOLOAD);
  void *where = blas ? blas : RTLD_DEFAULT;
  bool found = false;
  for (const char *symbol : {"openblas_get_config", "mkl_get_version", "bli_info_get_version_str"})
    found = found || dlsym(where, symbol) != nullptr;
  if (blas) dlclose(blas);
  return found;
}

bool cholmod_available() {
#ifdef DWNB_HAVE_CHOLMOD
  return true;
#else
  return false;
#endif
}

struct NewtonLinearSolver::Impl {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
#ifdef DWNB_HAVE_CHOLMOD
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholmod;
  Eigen::CholmodSimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholmod_simplicial;
#endif
};

NewtonLinearSolver::NewtonLinearSolver(LinearSolverKind kind, bool reuse_symbolic)
    : impl_(std::make_unique<Impl>()), kind_(kind), reuse_(reuse_symbolic) {
  // Supernodal CHOLMOD spends its time in BLAS: with an optimised BLAS it is the
  // fastest here; with Debian's reference BLAS Eigen's SimplicialLDLT beats it (docs/benchmarks.md).
  if (kind_ == LinearSolverKind::Auto) {
    kind_ = cholmod_available() && optimized_blas_loaded() ? LinearSolverKind::Cholmod : LinearSolverKind::SimplicialLDLT;
  }
  if ((kind_ == LinearSolverKind::Cholmod || kind_ == LinearSolverKind::CholmodSimplicial) && !cholmod_available()) {
    throw std::invalid_argument("linear_solver: CHOLMOD was not found when dwnb was built (install libsuitesparse-dev)");
  }
#ifdef DWNB_HAVE_CHOLMOD
  impl_->cholmod.cholmod().print = 0;  // "not positive definite" is an answer here, not a warning
  impl_->cholmod_simplicial.cholmod().print = 0;
#endif
}

NewtonLinearSolver::~NewtonLinearSolver() = default;

bool NewtonLinearSolver::solve(const Eigen::SparseMatrix<double> &H, const VecX &rhs, VecX &x) {
  const int n = static_cast<int>(H.cols()), nnz = static_cast<int>(H.nonZeros());
  const bool same = reuse_ && analyses_ > 0 && static_cast<int>(outer_.size()) == n + 1 &&
                    static_cast<int>(inner_.size()) == nnz &&
                    std::equal(outer_.begin(), outer_.end(), H.outerIndexPtr()) &&
                    std::equal(inner_.begin(), inner_.end(), H.innerIndexPtr());
  auto run = [&](auto &solver) {
    if (!same) {
      solver.analyzePattern(H);
      ++analyses_;
      outer_.assign(H.outerIndexPtr(), H.outerIndexPtr() + n + 1);
      inner_.assign(H.innerIndexPtr(), H.innerIndexPtr() + nnz);
    }
    solver.factorize(H);
    ++factorizations_;
    if (solver.info() != Eigen::Success) return false;
    if constexpr (std::is_same_v<std::decay_t<decltype(solver)>, decltype(impl_->ldlt)>) {
      // LDL^T also factorises indefinite matrices: positive definite needs D > 0.
      if (!(solver.vectorD().minCoeff() > 0)) return false;
    }
    x = solver.solve(rhs);
    return solver.info() == Eigen::Success && x.allFinite();
  };
#ifdef DWNB_HAVE_CHOLMOD
  if (kind_ == LinearSolverKind::Cholmod) return run(impl_->cholmod);
  if (kind_ == LinearSolverKind::CholmodSimplicial) return run(impl_->cholmod_simplicial);
#endif
  return run(impl_->ldlt);
}

}  // namespace dwnb::cloth
