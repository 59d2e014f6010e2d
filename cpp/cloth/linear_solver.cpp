#include "cloth/linear_solver.hpp"

#include <Eigen/SparseCholesky>
#ifdef DWNB_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace dwnb::cloth {

namespace {

// The BLAS CHOLMOD calls: Debian's libblas.so.3 (the alternatives pick which one) or, in
// the wheel, the copy auditwheel renamed into dwnb.libs/. A BLAS bundled elsewhere in the
// process (numpy's, torch's) is not one of them.
int collect_vendored_blas(dl_phdr_info *info, size_t, void *data) {
  const char *name = info->dlpi_name;
  if (name != nullptr && std::strstr(name, "dwnb.libs/") != nullptr && std::strstr(name, "blas") != nullptr)
    static_cast<std::vector<std::string> *>(data)->emplace_back(name);
  return 0;
}

std::vector<void *> cholmod_blas() {
  std::vector<void *> handles;
  if (void *system = dlopen("libblas.so.3", RTLD_LAZY | RTLD_NOLOAD)) {
    handles.push_back(system);
    return handles;
  }
  std::vector<std::string> names;
  dl_iterate_phdr(collect_vendored_blas, &names);
  for (const std::string &name : names)
    if (void *h = dlopen(name.c_str(), RTLD_LAZY | RTLD_NOLOAD)) handles.push_back(h);
  return handles;
}

}  // namespace

bool optimized_blas_loaded() {
  // the symbols OpenBLAS, MKL and BLIS export, looked up in CHOLMOD's BLAS and its
  // dependencies only
  bool found = false;
  const std::vector<void *> blas = cholmod_blas();
  for (void *where : blas)
    for (const char *symbol : {"openblas_get_config", "mkl_get_version", "bli_info_get_version_str"})
      found = found || dlsym(where, symbol) != nullptr;
  if (blas.empty())
    for (const char *symbol : {"openblas_get_config", "mkl_get_version", "bli_info_get_version_str"})
      found = found || dlsym(RTLD_DEFAULT, symbol) != nullptr;
  for (void *h : blas) dlclose(h);
  return found;
}

void set_blas_threads(int threads) {
  // With OpenBLAS its threads spin while they wait, and on the solver's supernodes (small,
  // and beside TBB's assembly threads) one thread was faster: 2.4x less wall time on the
  // sphere sweep (docs/benchmarks.md).
  if (threads <= 0) return;
  using SetThreads = void (*)(int);
  for (void *blas : cholmod_blas()) {
    if (auto f = reinterpret_cast<SetThreads>(dlsym(blas, "openblas_set_num_threads"))) f(threads);
    dlclose(blas);
  }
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

NewtonLinearSolver::NewtonLinearSolver(LinearSolverKind kind, LinearSolveOptions options)
    : impl_(std::make_unique<Impl>()), kind_(kind), options_(options) {
  // Supernodal CHOLMOD spends its time in BLAS: with an optimised BLAS it is the
  // fastest here; with Debian's reference BLAS Eigen's SimplicialLDLT beats it (docs/benchmarks.md).
  if (kind_ == LinearSolverKind::Auto) {
    kind_ = cholmod_available() && optimized_blas_loaded() ? LinearSolverKind::Cholmod : LinearSolverKind::SimplicialLDLT;
  }
  if ((kind_ == LinearSolverKind::Cholmod || kind_ == LinearSolverKind::CholmodSimplicial) && !cholmod_available()) {
    throw std::invalid_argument("linear_solver: CHOLMOD was not found when dwnb was built (install libsuitesparse-dev)");
  }
  if (kind_ == LinearSolverKind::Cholmod || kind_ == LinearSolverKind::CholmodSimplicial)
    set_blas_threads(options_.blas_threads);
#ifdef DWNB_HAVE_CHOLMOD
  impl_->cholmod.cholmod().print = 0;  // "not positive definite" is an answer here, not a warning
  impl_->cholmod_simplicial.cholmod().print = 0;
  if (options_.ordering > 0) {  // one method only, the one asked for (else CHOLMOD's default: AMD, METIS where AMD fills badly)
    static constexpr int kOrdering[] = {0, CHOLMOD_AMD, CHOLMOD_METIS, CHOLMOD_NESDIS};
    for (cholmod_common *c : {&impl_->cholmod.cholmod(), &impl_->cholmod_simplicial.cholmod()}) {
      c->nmethods = 1;
      c->method[0].ordering = kOrdering[options_.ordering];
      c->postorder = 1;
    }
  }
#endif
}

NewtonLinearSolver::~NewtonLinearSolver() = default;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Adds v at (r, c) of the compressed lower-triangular H; false when H's pattern lacks it.
inline bool add_at(Eigen::SparseMatrix<double> &H, int r, int c, double v) {
  const int *outer = H.outerIndexPtr(), *inner = H.innerIndexPtr();
  const int *b = inner + outer[c], *e = inner + outer[c + 1];
  const int *p = std::lower_bound(b, e, r);
  if (p == e || *p != r) return false;
  H.valuePtr()[p - inner] += v;
  return true;
}

// The union of the patterns of A and B (both compressed, same size), values zero.
Eigen::SparseMatrix<double> pattern_union(const Eigen::SparseMatrix<double> &A, const Eigen::SparseMatrix<double> &B) {
  const int n = static_cast<int>(A.cols());
  std::vector<int> o(n + 1, 0), in;
  in.reserve(A.nonZeros() + B.nonZeros());
  const int *ao = A.outerIndexPtr(), *ai = A.innerIndexPtr(), *bo = B.outerIndexPtr(), *bi = B.innerIndexPtr();
  for (int j = 0; j < n; ++j) {
    int a = ao[j], b = bo[j];
    const int ae = ao[j + 1], be = bo[j + 1];
    while (a < ae || b < be) {
      if (b == be || (a < ae && ai[a] < bi[b])) in.push_back(ai[a++]);
      else if (a == ae || bi[b] < ai[a]) in.push_back(bi[b++]);
      else { in.push_back(ai[a++]); ++b; }
    }
    o[j + 1] = static_cast<int>(in.size());
  }
  std::vector<double> zeros(in.size(), 0.0);
  return Eigen::Map<const Eigen::SparseMatrix<double>>(n, n, static_cast<Eigen::Index>(in.size()), o.data(), in.data(),
                                                       zeros.data());
}

}  // namespace

void NewtonLinearSolver::assemble(Eigen::Index n, const std::vector<Triplet> &lower, const Eigen::SparseMatrix<double> &C) {
  // Straight into the values of the pattern the factorisation analysed: no triplet
  // sort or compression per iteration. Contacts come and go between iterations; an
  // entry the pattern lacks grows it to the union (analysed again at the next
  // factorisation), or restarts from this matrix's own pattern when the union has
  // twice its entries.
  bool fits = H_.rows() == n && H_.isCompressed();
  if (fits) {
    std::fill(H_.valuePtr(), H_.valuePtr() + H_.nonZeros(), 0.0);
    for (int j = 0; j < C.outerSize() && fits; ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(C, j); it; ++it)
        if (!add_at(H_, static_cast<int>(it.row()), j, it.value())) {
          fits = false;
          break;
        }
    for (std::size_t k = 0; k < lower.size() && fits; ++k)
      fits = add_at(H_, static_cast<int>(lower[k].row()), static_cast<int>(lower[k].col()), lower[k].value());
    if (fits) return;
  }
  Eigen::SparseMatrix<double> fresh(n, n);
  fresh.setFromTriplets(lower.begin(), lower.end());
  fresh += C;
  fresh.makeCompressed();
  if (options_.reuse_symbolic && H_.rows() == n && H_.nonZeros() > 0) {
    Eigen::SparseMatrix<double> grown = pattern_union(H_, fresh);
    if (grown.nonZeros() <= 2 * fresh.nonZeros()) {
      for (int j = 0; j < fresh.outerSize(); ++j)
        for (Eigen::SparseMatrix<double>::InnerIterator it(fresh, j); it; ++it)
          add_at(grown, static_cast<int>(it.row()), j, it.value());
      fresh.swap(grown);
    }
  }
  H_.swap(fresh);
  pattern_changed_ = true;
}

double NewtonLinearSolver::diagonal(Eigen::Index k) const { return H_.coeff(k, k); }

double NewtonLinearSolver::max_abs_diagonal() const {
  double m = 0;
  for (Eigen::Index k = 0; k < H_.rows(); ++k) {
    const double d = std::abs(H_.coeff(k, k));
    if (!std::isfinite(d)) return d;
    m = std::max(m, d);
  }
  return m;
}

void NewtonLinearSolver::shift_diagonal(double shift) {
  for (Eigen::Index k = 0; k < H_.rows(); ++k) H_.coeffRef(k, k) += shift;  // the diagonal is always in the pattern
}

bool NewtonLinearSolver::solve(const VecX &rhs, VecX &x, bool allow_reuse) {
  // PCG first while it pays: after a system it could not solve, the next `pcg_skip_`
  // systems go straight to a factorisation (1, 3, 7 after failures in a row, at most
  // 15), so that where the matrix changes too much between iterations (contacts coming
  // and going) the wasted PCG iterations stay few.
  if (allow_reuse && options_.reuse_factorization && factor_n_ == H_.rows()) {
    if (pcg_wait_ > 0) {
      --pcg_wait_;
    } else if (pcg(rhs, x)) {
      ++pcg_solves_;
      pcg_skip_ = 0;
      return true;
    } else {
      pcg_skip_ = std::min(2 * pcg_skip_ + 1, 15);
      pcg_wait_ = pcg_skip_;
    }
  }
  return factorize_and_solve(rhs, x);
}

bool NewtonLinearSolver::factorize_and_solve(const VecX &rhs, VecX &x) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool analyse = pattern_changed_ || !options_.reuse_symbolic || analyses_ == 0;
  factor_n_ = -1;  // until the factorisation below succeeds
  auto run = [&](auto &solver) {
    if (analyse) {
      solver.analyzePattern(H_);
      ++analyses_;
      time_analysis_ += seconds_since(t0);
      pattern_changed_ = false;
    }
    solver.factorize(H_);
    ++factorizations_;
    time_factorization_ += seconds_since(t0);
    if (solver.info() != Eigen::Success) return false;
    if constexpr (std::is_same_v<std::decay_t<decltype(solver)>, decltype(impl_->ldlt)>) {
      // LDL^T also factorises indefinite matrices: positive definite needs D > 0.
      if (!(solver.vectorD().minCoeff() > 0)) return false;
    }
    factor_n_ = H_.rows();
    x = solver.solve(rhs);
    return solver.info() == Eigen::Success && x.allFinite();
  };
#ifdef DWNB_HAVE_CHOLMOD
  if (kind_ == LinearSolverKind::Cholmod) return run(impl_->cholmod);
  if (kind_ == LinearSolverKind::CholmodSimplicial) return run(impl_->cholmod_simplicial);
#endif
  return run(impl_->ldlt);
}

bool NewtonLinearSolver::apply_factor(const VecX &r, VecX &z) {
#ifdef DWNB_HAVE_CHOLMOD
  if (kind_ == LinearSolverKind::Cholmod) z = impl_->cholmod.solve(r);
  else if (kind_ == LinearSolverKind::CholmodSimplicial) z = impl_->cholmod_simplicial.solve(r);
  else z = impl_->ldlt.solve(r);
#else
  z = impl_->ldlt.solve(r);
#endif
  return z.allFinite();
}

bool NewtonLinearSolver::pcg(const VecX &b, VecX &x) {
  // Conjugate gradients on H x = b, preconditioned by the factorisation of an earlier
  // Newton matrix (same size; its pattern may differ). H is positive definite (the
  // projected Hessian plus the mass matrix), so every iterate from x = 0 is a descent
  // direction of the Newton model; a curvature that is not positive, or no convergence
  // in pcg_max_iterations, hands the system back to a fresh factorisation.
  const Eigen::Index n = H_.rows();
  x = VecX::Zero(n);
  const double bnorm = b.norm();
  if (!(bnorm > 0)) return std::isfinite(bnorm);
  const double stop = options_.pcg_tolerance * bnorm;
  const auto A = H_.selfadjointView<Eigen::Lower>();
  VecX r = b, z, p, Ap(n);
  if (!apply_factor(r, z)) return false;
  p = z;
  double rz = r.dot(z);
  if (!(rz > 0)) return false;
  for (int k = 0; k < options_.pcg_max_iterations; ++k) {
    // converging too slowly to make it within pcg_max_iterations: stop early
    if (k >= 3) {
      const double rate = std::pow(r.norm() / bnorm, 1.0 / k);
      if (!(rate < 1) || std::log(options_.pcg_tolerance) / std::log(rate) > options_.pcg_max_iterations) return false;
    }
    Ap.noalias() = A * p;
    const double pAp = p.dot(Ap);
    ++pcg_iterations_;
    if (!(pAp > 0)) return false;
    const double alpha = rz / pAp;
    x += alpha * p;
    r -= alpha * Ap;
    if (r.norm() <= stop) return x.allFinite();
    if (!apply_factor(r, z)) return false;
    const double rz_next = r.dot(z);
    if (!(rz_next > 0)) return false;
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return false;
}

}  // namespace dwnb::cloth
