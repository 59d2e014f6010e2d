// The sweep shared by CCD and the contact broad phase. Boxes span each element's
// positions at X and X + P, grown by dmin / 2 (CCD alone) or by (dmin + dhat) / 2
// (contact candidates too), so any pair that comes within that distance anywhere on
// the segment has overlapping boxes; a uniform grid (proximity/uniform_grid.hpp),
// rebuilt per sweep, finds them. Narrow phase in the same parallel loop: pairs
// sharing a vertex are skipped first, then additive CCD for moving pairs (bounded by
// the earliest impact found so far), and for candidates a
// conservative distance bound (the distance changes by at most the ACCD motion
// bound l_p along the segment) that drops pairs which can never become active.
// One sweep per Newton iteration gives the CCD step bound and the stencils every
// line-search trial and the next iteration evaluate.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cloth/ccd.hpp"
#include "cloth/cloth_solver.hpp"
#include "proximity/uniform_grid.hpp"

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
                          std::vector<ContactStencil> *contacts, StepStats *stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nt = n_ + m_;
  const double dmin = barrier_.dmin, eta = settings_.ccd_eta, active = barrier_.active_distance();
  const double margin = 0.5 * (contacts ? active : dmin);
  // Per-vertex boxes of the segment X -> X + P, then each element's box over its
  // vertices, grown by the margin: pairs within 2 margins anywhere on the segment overlap.
  SweepSets &ss = *sweep_sets_;
  std::vector<double> vlo(3 * nt), vhi(3 * nt);
  for (std::size_t i = 0; i < 3 * nt; ++i) {
    const double a = X[i], b = P ? X[i] + (*P)[i] : X[i];
    vlo[i] = std::min(a, b) - margin;
    vhi[i] = std::max(a, b) + margin;
  }
  auto element_boxes = [&](int set, const std::int32_t *elems, std::size_t count, int arity, std::int32_t offset) {
    proximity::BoxSet &out = ss.scratch;
    out.resize(count);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 512), [&](const tbb::blocked_range<std::size_t> &r) {
      for (std::size_t e = r.begin(); e < r.end(); ++e) {
        for (int k = 0; k < 3; ++k) {
          double lo = std::numeric_limits<double>::infinity(), hi = -lo;
          for (int a = 0; a < arity; ++a) {
            const std::size_t v = static_cast<std::size_t>(elems ? elems[arity * e + a] : static_cast<std::int32_t>(e) + offset);
            lo = std::min(lo, vlo[3 * v + k]);
            hi = std::max(hi, vhi[3 * v + k]);
          }
          out.lo[3 * e + k] = lo;
          out.hi[3 * e + k] = hi;
        }
      }
    });
    // static obstacles keep their boxes, and so their grid, from sweep to sweep
    proximity::BoxSet &kept = ss.boxes[set];
    if (kept.lo != out.lo || kept.hi != out.hi) {
      std::swap(kept, out);
      ss.changed[set] = true;
    }
  };
  enum Set { CV, CE, CF, OV, OE, OF };
  element_boxes(CV, nullptr, n_, 1, 0);
  element_boxes(CE, cloth_edges_.data(), cloth_edges_.size() / 2, 2, 0);
  element_boxes(CF, faces_.data(), faces_.size() / 3, 3, 0);
  if (m_) {
    element_boxes(OV, nullptr, m_, 1, static_cast<std::int32_t>(n_));
    element_boxes(OE, obstacle_edges_.data(), obstacle_edges_.size() / 2, 2, 0);
    element_boxes(OF, obstacle_faces_.data(), obstacle_faces_.size() / 3, 3, 0);
  }
  auto element = [&](int set, std::size_t i, int k) -> std::int32_t {
    switch (set) {
      case CV: return static_cast<std::int32_t>(i);
      case CE: return cloth_edges_[2 * i + k];
      case CF: return faces_[3 * i + k];
      case OV: return static_cast<std::int32_t>(n_ + i);
      case OE: return obstacle_edges_[2 * i + k];
      default: return obstacle_faces_[3 * i + k];
    }
  };
  auto arity = [](int set) { return set == CV || set == OV ? 1 : (set == CE || set == OE ? 2 : 3); };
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
  // The earliest time of impact so far, shared by the threads: ACCD of later pairs
  // stops at it (ipctk does the same), which does not change the minimum.
  std::atomic<double> earliest{1.0};
  struct Hit {
    std::array<std::int32_t, 4> v;
    ContactKind kind;
    double eps_x;
  };
  tbb::enumerable_thread_specific<std::vector<Hit>> found;
  auto run = [&](int sa, int sb, ContactKind kind, bool self) {
    const proximity::BoxSet &A = ss.boxes[sa], &B = ss.boxes[sb];
    if (!A.size() || !B.size()) return;
    // the cell size rounded up to a power of 2^(1/4), so that it (and the grid) stays
    // the same while the boxes barely change
    const double h = std::exp2(std::ceil(4 * std::log2(proximity::UniformGrid::suggested_cell_size(B, A))) / 4);
    proximity::UniformGrid &grid = ss.grids[sb];
    if (ss.changed[sb] || grid.requested_cell_size() != h) {
      grid.build(B, h);
      ss.changed[sb] = false;
    }
    const int ha = arity(sa), hb = arity(sb);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, A.size(), 64), [&](const tbb::blocked_range<std::size_t> &r) {
      std::vector<Hit> &mine = found.local();
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        std::array<std::int32_t, 4> v;
        for (int p = 0; p < ha; ++p) v[p] = element(sa, i, p);
        // a self edge-edge query takes each pair once (j > i)
        const std::uint32_t first = self && kind == ContactKind::EdgeEdge ? static_cast<std::uint32_t>(i + 1) : 0;
        grid.for_each_overlap(&A.lo[3 * i], &A.hi[3 * i], [&](std::uint32_t j) {
          for (int q = 0; q < hb; ++q) v[ha + q] = element(sb, j, q);
          if (self) {
            for (int p = 0; p < ha; ++p)
              for (int q = ha; q < 4; ++q)
                if (seam_rep_[v[p]] == seam_rep_[v[q]]) return;  // adjacent, or across a seam
          }
          const bool dof = has_dof(v);
          if (!contacts || !dof) {
            if (!moving(v)) return;
          }
          std::array<Vec3, 4> x;
          for (int c = 0; c < 4; ++c) x[c] = row(X.data(), v[c]);
          const double d2 = kind == ContactKind::FaceVertex ? point_triangle_squared_distance(x[0], x[1], x[2], x[3])
                                                            : edge_edge_squared_distance(x[0], x[1], x[2], x[3]);
          if (moving(v)) {
            std::array<Vec3, 4> dx;
            for (int c = 0; c < 4; ++c) dx[c] = row(P->data(), v[c]);
            const double t = additive_ccd(x, dx, kind, dmin, earliest.load(std::memory_order_relaxed), eta, 1000000, d2);
            double cur = earliest.load(std::memory_order_relaxed);
            while (t < cur && !earliest.compare_exchange_weak(cur, t, std::memory_order_relaxed)) {
            }
          }
          if (!contacts || !dof) return;
          // The contact set is every pair the step can bring within the active distance: a
          // test on the pair alone, so the set does not depend on the order the threads
          // met the pairs in (the time of impact above stops at the earliest found so far).
          // It holds every pair with an impact before t = 1, which ends within dmin.
          const double reach = active + motion_bound(v, P, kind);
          if (d2 > reach * reach) return;
          double eps_x = 0;
          if (kind == ContactKind::EdgeEdge) {
            const double la = sa == CE ? cloth_edge_rest_sq_[i] : obstacle_edge_rest_sq_[i];
            const double lb = sb == CE ? cloth_edge_rest_sq_[j] : obstacle_edge_rest_sq_[j];
            eps_x = 1e-3 * la * lb;
          }
          mine.push_back({v, kind, eps_x});
        }, first);
      }
    });
  };
  if (contacts) contacts->clear();
  if (m_) {
    run(CV, OF, ContactKind::FaceVertex, false);
    run(OV, CF, ContactKind::FaceVertex, false);
    run(CE, OE, ContactKind::EdgeEdge, false);
  }
  if (settings_.self_collision) {
    run(CV, CF, ContactKind::FaceVertex, true);
    run(CE, CE, ContactKind::EdgeEdge, true);
  }
  const double alpha = earliest.load();
  if (contacts) {  // a deterministic order, whatever the threads did
    std::size_t total = 0;
    for (auto &l : found) total += l.size();
    contacts->reserve(total);
    for (auto &l : found)
      for (const Hit &h : l) {
        ContactStencil c;
        c.kind = h.kind;
        c.v = h.v;
        c.eps_x = h.eps_x;
        contacts->push_back(c);
      }
    tbb::parallel_sort(contacts->begin(), contacts->end(), stencil_less);
    contacts->erase(std::unique(contacts->begin(), contacts->end(),
                                [](const ContactStencil &x, const ContactStencil &y) { return x.kind == y.kind && x.v == y.v; }),
                    contacts->end());
  }
  if (stats) {
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    (P ? stats->time_ccd : stats->time_broad_phase) += dt;
  }
  return alpha;
}

double ClothSolver::ccd_step_bound(const std::vector<double> &X, const std::vector<double> &P, StepStats *stats) {
  return sweep(X, &P, nullptr, stats);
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
  return ccd_step_bound(X_, P, nullptr);
}

}  // namespace dwnb::cloth
