// The Newton system: its matrix assembled straight into the values of the analysed
// sparsity pattern, and a sparse Cholesky whose symbolic analysis (ordering and
// elimination tree) is kept while the pattern stays the same, across Newton iterations
// and time steps. The last numeric factorisation is reused as the preconditioner of
// conjugate gradients on the next systems; it is refactorised only when PCG does not
// reach its tolerance in a few iterations (docs/cloth.md, "Linear solve").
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

struct LinearSolveOptions {
  bool reuse_symbolic = true;       // keep the analysis while the pattern fits in the analysed one
  bool reuse_factorization = false; // PCG preconditioned by the last factorisation before refactorising
  int pcg_max_iterations = 12;      // PCG gives up (and the matrix is refactorised) after this many
  double pcg_tolerance = 1e-4;      // PCG's stop: |H x - rhs| <= this |rhs|
  int blas_threads = 1;             // OpenBLAS threads CHOLMOD's BLAS may use (0: leave it as it is)
  int ordering = 0;                 // CHOLMOD's fill-reducing ordering: 0 its default (AMD, METIS where AMD fills badly), 1 AMD, 2 METIS, 3 NESDIS
};

// Sets the threads of the OpenBLAS behind libblas.so.3 (what CHOLMOD calls), if it is OpenBLAS.
void set_blas_threads(int threads);

class NewtonLinearSolver {
 public:
  NewtonLinearSolver(LinearSolverKind kind, LinearSolveOptions options);
  ~NewtonLinearSolver();

  // The n x n matrix H = lower (triplets, lower triangle, duplicates summed) + C (lower
  // triangle), laid into the analysed pattern's values; a triplet outside that pattern
  // grows the pattern (the next factorisation analyses it anew).
  void assemble(Eigen::Index n, const std::vector<Triplet> &lower, const Eigen::SparseMatrix<double> &C);
  double diagonal(Eigen::Index k) const;
  double max_abs_diagonal() const;  // +inf or NaN when an entry is not finite
  void shift_diagonal(double shift);

  // Solves H x = rhs for H symmetric positive definite. With allow_reuse (and
  // reuse_factorization), PCG preconditioned by the last factorisation runs first.
  // False when the factorisation failed (not positive definite in round-off).
  bool solve(const VecX &rhs, VecX &x, bool allow_reuse = true);

  int analyses() const { return analyses_; }
  int factorizations() const { return factorizations_; }
  int pcg_iterations() const { return pcg_iterations_; }  // all of them, failed runs included
  int pcg_solves() const { return pcg_solves_; }          // systems PCG solved without a new factorisation
  double time_factorization() const { return time_factorization_; }  // s, analyses included
  double time_analysis() const { return time_analysis_; }            // s, of time_factorization
  LinearSolverKind kind() const { return kind_; }

 private:
  bool factorize_and_solve(const VecX &rhs, VecX &x);
  bool pcg(const VecX &rhs, VecX &x);
  bool apply_factor(const VecX &r, VecX &z);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LinearSolverKind kind_;
  LinearSolveOptions options_;
  Eigen::SparseMatrix<double> H_;  // lower triangle, compressed, the analysed pattern (or a grown one)
  bool pattern_changed_ = true;    // H_'s pattern is not the one the factor's analysis has
  Eigen::Index factor_n_ = -1;     // size of the matrix last factorised (-1: none usable)
  int pcg_skip_ = 0, pcg_wait_ = 0;  // systems to factorise without trying PCG (after a PCG that failed)
  int analyses_ = 0, factorizations_ = 0, pcg_iterations_ = 0, pcg_solves_ = 0;
  double time_factorization_ = 0, time_analysis_ = 0;
};

}  // namespace dwnb::cloth
