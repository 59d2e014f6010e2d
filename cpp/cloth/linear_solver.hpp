// The Newton system's sparse Cholesky: the symbolic analysis (ordering and
// elimination tree) is kept while the sparsity pattern stays the same, across
// Newton iterations and time steps; only the numeric factorisation is redone.
// Auto: CHOLMOD's supernodal LL^T when the build found it (DWNB_HAVE_CHOLMOD) and the
// process's BLAS is an optimised one, else Eigen's SimplicialLDLT (AMD ordering).
#pragma once
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

#include "cloth/cloth_math.hpp"

namespace dwnb::cloth {

enum class LinearSolverKind { Auto = 0, SimplicialLDLT = 1, Cholmod = 2, CholmodSimplicial = 3 };

bool cholmod_available();
// Whether the BLAS this process uses is an optimised one (OpenBLAS, MKL, BLIS), not the reference.
bool optimized_blas_loaded();

class NewtonLinearSolver {
 public:
  NewtonLinearSolver(LinearSolverKind kind, bool reuse_symbolic);
  ~NewtonLinearSolver();
  // Solves H x = rhs for H symmetric positive definite, lower triangle stored.
  // False when the factorisation failed (not positive definite in round-off).
  bool solve(const Eigen::SparseMatrix<double> &H_lower, const VecX &rhs, VecX &x);
  int analyses() const { return analyses_; }
  int factorizations() const { return factorizations_; }
  LinearSolverKind kind() const { return kind_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LinearSolverKind kind_;
  bool reuse_;
  std::vector<int> outer_, inner_;  // the analysed pattern
  int analyses_ = 0, factorizations_ = 0;
};

}  // namespace dwnb::cloth
