// The element-BVH sweep shared by CCD and the contact broad phase. Boxes span each
// element's positions at X and X + P, grown by dmin / 2 (CCD alone) or by
// (dmin + dhat) / 2 (contact candidates too), so any pair that comes within that
// distance anywhere on the segment has overlapping boxes. Narrow phase inside
// Embree's parallel callback: additive CCD for moving pairs, and for candidates a
// conservative distance bound (the distance changes by at most the ACCD motion
// bound l_p along the segment) that drops pairs which can never become active.
// One sweep per Newton iteration gives the CCD step bound and the stencils every
// line-search trial and the next iteration evaluate.
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cloth/ccd.hpp"
#include "cloth/cloth_solver.hpp"
#include "proximity/element_bvh.hpp"
#include "proximity/triangle_mesh.hpp"

namespace dwnb::cloth {

namespace {
Vec3 row(const double *X, std::int32_t i) { return Vec3(X[3 * i], X[3 * i + 1], X[3 * i + 2]); }

// A bound on how much the stencil's distance can change along the segment.
double motion_bound(const std::array<std::int32_t, 4> &v, const std::vector<double> *P, ContactKind kind) {
  if (!P) return 0;
  std::array<Vec3, 4> d;
  for (int a = 0; a < 4; ++a) d[a] = row(P->data(), v[a]);
  if (kind == ContactKind::FaceVertex) return d[0].norm() + std::max({d[1].norm(), d[2].norm(), d[3].norm()});
  return std::max(d[0].norm(), d[1].norm()) + std::max(d[2].norm(), d[3].norm());
}

bool stencil_less(const ContactStencil &a, const ContactStencil &b) {
  if (a.kind != b.kind) return a.kind < b.kind;
  return a.v < b.v;
}
}  // namespace

double ClothSolver::sweep(const std::vector<double> &X, const std::vector<double> *P,
                          std::vector<ContactStencil> *contacts) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nt = n_ + m_;
  std::vector<double> &sv = swept_->vertices;
  for (std::size_t i = 0; i < 3 * nt; ++i) {
    sv[i] = X[i];
    sv[3 * nt + i] = P ? X[i] + (*P)[i] : X[i];
  }
  ++swept_version_;
  const double dmin = barrier_.dmin, eta = settings_.ccd_eta, active = barrier_.active_distance();
  const double margin = 0.5 * (contacts ? active : dmin);
  auto moving = [&](const std::array<std::int32_t, 4> &v) {
    if (!P) return false;
    for (auto i : v)
      if ((*P)[3 * i] != 0 || (*P)[3 * i + 1] != 0 || (*P)[3 * i + 2] != 0) return true;
    return false;
  };
  auto has_dof = [&](const std::array<std::int32_t, 4> &v) {
    for (auto i : v)
      if (dof_[i] >= 0) return true;
    return false;
  };
  double alpha = 1.0;
  if (contacts) contacts->clear();
  auto run = [&](proximity::ElementBVH &a, proximity::ElementBVH &b, ContactKind kind, bool self, bool a_cloth,
                 bool b_cloth) {
    a.update(margin, swept_version_);
    b.update(margin, swept_version_);
    const int ha = a.arity() / 2, hb = b.arity() / 2;  // the first half of each element is its start copy
    // Encoding of a kept pair's value: its time of impact if < 1, else 1 (a candidate only).
    const auto hits = proximity::collide(a, b, [&](std::uint32_t i, std::uint32_t j) {
      const std::int64_t *ea = a.element(i), *eb = b.element(j);
      if (self) {
        if (kind == ContactKind::EdgeEdge && i >= j) return -1.0;
        for (int p = 0; p < ha; ++p)
          for (int q = 0; q < hb; ++q)
            if (seam_rep_[ea[p]] == seam_rep_[eb[q]]) return -1.0;
      }
      std::array<std::int32_t, 4> v;
      int k = 0;
      for (int p = 0; p < ha; ++p) v[k++] = static_cast<std::int32_t>(ea[p]);
      for (int q = 0; q < hb; ++q) v[k++] = static_cast<std::int32_t>(eb[q]);
      double t = std::numeric_limits<double>::infinity();
      const bool mv = moving(v);
      if (mv) {
        std::array<Vec3, 4> x, dx;
        for (int c = 0; c < 4; ++c) {
          x[c] = row(X.data(), v[c]);
          dx[c] = row(P->data(), v[c]);
        }
        t = additive_ccd(x, dx, kind, dmin, 1.0, eta);
      }
      if (t < 1.0) return t;
      if (!contacts || !has_dof(v)) return -1.0;
      ContactStencil c;
      c.kind = kind;
      c.v = v;
      const double d2 = stencil_distance(c, X.data(), Order::Value).squared_distance;
      const double reach = active + motion_bound(v, P, kind);
      return d2 <= reach * reach ? 1.0 : -1.0;
    });
    for (const auto &h : hits) {
      alpha = std::min(alpha, h.squared_distance);
      if (!contacts) continue;
      const std::uint32_t i = h.i, j = h.j;
      const std::int64_t *ea = a.element(i), *eb = b.element(j);
      ContactStencil c;
      c.kind = kind;
      int k = 0;
      for (int p = 0; p < ha; ++p) c.v[k++] = static_cast<std::int32_t>(ea[p]);
      for (int q = 0; q < hb; ++q) c.v[k++] = static_cast<std::int32_t>(eb[q]);
      if (!has_dof(c.v)) continue;
      if (kind == ContactKind::EdgeEdge) {
        const double la = a_cloth ? cloth_edge_rest_sq_[i] : obstacle_edge_rest_sq_[i];
        const double lb = b_cloth ? cloth_edge_rest_sq_[j] : obstacle_edge_rest_sq_[j];
        c.eps_x = 1e-3 * la * lb;
      }
      contacts->push_back(c);
    }
  };
  if (m_) {
    run(*sv_, *of_, ContactKind::FaceVertex, false, true, false);
    run(*ov_, *sf_, ContactKind::FaceVertex, false, false, true);
    run(*se_, *oe_, ContactKind::EdgeEdge, false, true, false);
  }
  if (settings_.self_collision) {
    run(*sv_, *sf_, ContactKind::FaceVertex, true, true, true);
    run(*se_, *se_, ContactKind::EdgeEdge, true, true, true);
  }
  if (contacts) {  // a deterministic order, whatever the threads did
    tbb::parallel_sort(contacts->begin(), contacts->end(), stencil_less);
    contacts->erase(std::unique(contacts->begin(), contacts->end(),
                                [](const ContactStencil &x, const ContactStencil &y) { return x.kind == y.kind && x.v == y.v; }),
                    contacts->end());
  }
  if (active_stats_) {
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    (P ? active_stats_->time_ccd : active_stats_->time_broad_phase) += dt;
  }
  return alpha;
}

double ClothSolver::ccd_step_bound(const std::vector<double> &X, const std::vector<double> &P) {
  return sweep(X, &P, nullptr);
}

double ClothSolver::collision_free_step(const double *dx_cloth, const double *dx_obstacles) {
  std::vector<double> P(X_.size(), 0.0);
  for (std::size_t i = 0; i < 3 * n_; ++i) {
    if (!std::isfinite(dx_cloth[i])) throw std::invalid_argument("dx_cloth: not finite");
    P[i] = dx_cloth[i];
  }
  if (dx_obstacles) {
    for (std::size_t i = 0; i < 3 * m_; ++i) {
      if (!std::isfinite(dx_obstacles[i])) throw std::invalid_argument("dx_obstacles: not finite");
      P[3 * n_ + i] = dx_obstacles[i];
    }
  }
  return ccd_step_bound(X_, P);
}

}  // namespace dwnb::cloth
