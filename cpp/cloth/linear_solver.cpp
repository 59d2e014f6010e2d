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

namespace {

// H's values laid into the analysed pattern (outer, inner; CSC, sorted rows), with zeros
// where H has no entry. False when H has an entry the pattern lacks.
bool embed(const Eigen::SparseMatrix<double> &H, const std::vector<int> &outer, const std::vector<int> &inner,
           std::vector<double> &values) {
  values.assign(inner.size(), 0.0);
  const int n = static_cast<int>(H.cols());
  const int *ho = H.outerIndexPtr(), *hi = H.innerIndexPtr();
  const double *hv = H.valuePtr();
  for (int j = 0; j < n; ++j) {
    int p = outer[j];
    const int pe = outer[j + 1];
    for (int k = ho[j]; k < ho[j + 1]; ++k) {
      while (p < pe && inner[p] < hi[k]) ++p;
      if (p == pe || inner[p] != hi[k]) return false;
      values[p] = hv[k];
    }
  }
  return true;
}

// The union of the analysed pattern and H's.
void pattern_union(const Eigen::SparseMatrix<double> &H, std::vector<int> &outer, std::vector<int> &inner) {
  const int n = static_cast<int>(H.cols());
  const int *ho = H.outerIndexPtr(), *hi = H.innerIndexPtr();
  std::vector<int> o(n + 1, 0), in;
  in.reserve(inner.size() + H.nonZeros());
  for (int j = 0; j < n; ++j) {
    int a = outer[j], b = ho[j];
    const int ae = outer[j + 1], be = ho[j + 1];
    while (a < ae || b < be) {
      if (b == be || (a < ae && inner[a] < hi[b])) in.push_back(inner[a++]);
      else if (a == ae || hi[b] < inner[a]) in.push_back(hi[b++]);
      else { in.push_back(inner[a++]); ++b; }
    }
    o[j + 1] = static_cast<int>(in.size());
  }
  outer.swap(o);
  inner.swap(in);
}

}  // namespace

bool NewtonLinearSolver::solve(const Eigen::SparseMatrix<double> &H, const VecX &rhs, VecX &x) {
  // The symbolic analysis is kept while H's pattern fits in the analysed one: contacts
  // come and go between Newton iterations, and H's values are laid into the analysed
  // pattern with zeros for the missing ones. A new entry grows the pattern to the union
  // (analysed again), or restarts from H's own when the union has twice H's entries.
  const int n = static_cast<int>(H.cols()), nnz = static_cast<int>(H.nonZeros());
  bool analyse = !(reuse_ && analyses_ > 0 && static_cast<int>(outer_.size()) == n + 1);
  std::vector<double> values;
  if (!analyse && !embed(H, outer_, inner_, values)) {
    pattern_union(H, outer_, inner_);
    if (static_cast<int>(inner_.size()) > 2 * nnz) {
      outer_.assign(H.outerIndexPtr(), H.outerIndexPtr() + n + 1);
      inner_.assign(H.innerIndexPtr(), H.innerIndexPtr() + nnz);
    }
    embed(H, outer_, inner_, values);
    analyse = true;
  } else if (analyse) {
    outer_.assign(H.outerIndexPtr(), H.outerIndexPtr() + n + 1);
    inner_.assign(H.innerIndexPtr(), H.innerIndexPtr() + nnz);
    values.assign(H.valuePtr(), H.valuePtr() + nnz);
  }
  const Eigen::Map<const Eigen::SparseMatrix<double>> A(n, n, static_cast<int>(inner_.size()), outer_.data(),
                                                        inner_.data(), values.data());
  const Eigen::SparseMatrix<double> M = A;  // the solvers take a SparseMatrix
  auto run = [&](auto &solver) {
    if (analyse) {
      solver.analyzePattern(M);
      ++analyses_;
    }
    solver.factorize(M);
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
