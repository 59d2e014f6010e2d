// ClothSolverTesting::time_contact_iteration: the contact work of one Newton
// iteration, timed part by part (benchmarks/cloth_vs_ipctk.py).
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <stdexcept>

#include "cloth/solver_testing.hpp"

namespace dwnb::cloth {

ClothSolverTesting::ContactWork ClothSolverTesting::time_contact_iteration(ClothSolver &s, const double *dx_cloth) {
  using Clock = std::chrono::steady_clock;
  auto secs = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  ContactWork w;
  std::vector<ContactStencil> contacts;
  const auto t0 = Clock::now();
  s.collect_contacts(s.X_, contacts, nullptr);
  const auto t1 = Clock::now();
  struct Local { double e = 0; VecX g; std::vector<Triplet> t; };
  tbb::enumerable_thread_specific<Local> locals([&] { Local l; l.g = VecX::Zero(static_cast<Eigen::Index>(s.ndof_)); return l; });
  tbb::parallel_for(std::size_t(0), contacts.size(), [&](std::size_t k) {
    Local &l = locals.local();
    const ContactStencil &c = contacts[k];
    const ContactValue cv = contact_potential(c, s.X_.data(), s.barrier_, Order::Hessian);
    if (cv.value == 0) return;
    l.e += cv.value;
    const std::array<bool, 4> free{s.dof_[c.v[0]] >= 0, s.dof_[c.v[1]] >= 0, s.dof_[c.v[2]] >= 0, s.dof_[c.v[3]] >= 0};
    const Mat<12> H = project_psd_free(cv.hessian, free);
    for (int a = 0; a < 4; ++a) {
      const int da = s.dof_[c.v[a]];
      if (da < 0) continue;
      l.g.segment<3>(da) += cv.gradient.segment<3>(3 * a);
      for (int b = 0; b < 4; ++b) {
        const int db = s.dof_[c.v[b]];
        if (db < 0) continue;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) l.t.emplace_back(da + i, db + j, H(3 * a + i, 3 * b + j));
      }
    }
  });
  VecX g = VecX::Zero(static_cast<Eigen::Index>(s.ndof_));
  std::vector<Triplet> trips;
  for (auto &l : locals) {
    w.barrier += l.e;
    g += l.g;
    trips.insert(trips.end(), l.t.begin(), l.t.end());
  }
  Eigen::SparseMatrix<double> H(static_cast<Eigen::Index>(s.ndof_), static_cast<Eigen::Index>(s.ndof_));
  H.setFromTriplets(trips.begin(), trips.end());
  const auto t2 = Clock::now();
  std::vector<double> P(s.X_.size(), 0.0);
  std::copy(dx_cloth, dx_cloth + 3 * s.n_, P.begin());
  w.alpha = s.ccd_step_bound(s.X_, P, nullptr);
  const auto t3 = Clock::now();
  // What the solver does per iteration: one sweep for the CCD bound and the
  // line search's stencils together.
  std::vector<ContactStencil> candidates;
  const double alpha_sweep = s.sweep(s.X_, &P, &candidates, nullptr);
  const auto t4 = Clock::now();
  w.combined_sweep = secs(t3, t4);
  w.sweep_candidates = static_cast<int>(candidates.size());
  if (alpha_sweep != w.alpha) throw std::logic_error("time_contact_iteration: the two CCD bounds differ");
  w.broad_phase = secs(t0, t1);
  w.barrier_and_hessian = secs(t1, t2);
  w.ccd = secs(t2, t3);
  w.stencils = static_cast<int>(contacts.size());
  return w;
}

}  // namespace dwnb::cloth
