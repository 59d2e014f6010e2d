// A uniform grid over axis-aligned boxes: the broad phase of the cloth solver's
// contact and CCD sweeps (cpp/cloth/solver_ccd.cpp).
//
// Boxes are binned into the cubic cells of side h (about the mean box size) they
// overlap, a dense array of cells over their bounding box, filled by a counting sort.
// A query box visits its cells and reports each stored box that overlaps it once: in
// the cell that holds the lower corner of the two boxes' intersection. Boxes spanning
// more than kMaxCells cells (a large obstacle triangle, a long motion) are kept aside
// and tested against every query instead, so a few large boxes do not fill the grid.
// Rebuilding is linear in the number of (cell, box) entries, cheaper for cloth, whose
// boxes change every Newton iteration, than refitting a BVH. Exact in double.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace dwnb::proximity {

struct BoxSet {
  std::vector<double> lo, hi;  // #N by 3 lower and upper corners
  std::size_t size() const { return lo.size() / 3; }
  void resize(std::size_t n) {
    lo.resize(3 * n);
    hi.resize(3 * n);
  }
};

inline bool boxes_overlap(const double *alo, const double *ahi, const double *blo, const double *bhi) {
  return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] && alo[2] <= bhi[2] &&
         blo[2] <= ahi[2];
}

class UniformGrid {
 public:
  static constexpr std::int64_t kMaxCells = 64;          // per box; more: kept aside
  static constexpr std::int64_t kMaxGridCells = 1 << 22;  // the grid's cells; more: larger cells

  // Bins `boxes` (kept by reference: it must outlive the queries) into cells of side
  // about cell_size (> 0; larger when the grid would exceed kMaxGridCells).
  void build(const BoxSet &boxes, double cell_size);
  // The cell size asked for by the last build (its key for reuse), 0 before any.
  double requested_cell_size() const { return requested_h_; }
  // A cell size for querying `queries` against `stored`: the larger of the two sets'
  // mean largest box side.
  static double suggested_cell_size(const BoxSet &stored, const BoxSet &queries);

  // Calls visit(j) once for every stored box j >= first overlapping [lo, hi]
  // (first > 0: a self query that wants each pair once).
  template <class Visit>
  void for_each_overlap(const double *lo, const double *hi, Visit &&visit, std::uint32_t first = 0) const;

 private:
  std::int64_t axis_cell(const double *p, int k) const {
    const double v = std::floor((p[k] - origin_[k]) * inv_h_);
    return static_cast<std::int64_t>(std::clamp(v, 0.0, static_cast<double>(dims_[k] - 1)));
  }
  bool outside(const double *lo, const double *hi) const {
    for (int k = 0; k < 3; ++k)
      if (hi[k] < origin_[k] || lo[k] > top_[k]) return true;
    return false;
  }
  std::size_t cell_index(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x);
  }

  const BoxSet *boxes_ = nullptr;
  double origin_[3] = {0, 0, 0}, top_[3] = {0, 0, 0}, inv_h_ = 1, requested_h_ = 0;
  std::int64_t dims_[3] = {0, 0, 0};
  std::vector<std::uint32_t> start_;    // #cells + 1 offsets into entries_
  std::vector<std::uint32_t> entries_;  // box ids, grouped by cell
  std::vector<std::uint32_t> binned_, large_;  // boxes in the grid / spanning more than kMaxCells cells
};

template <class Visit>
void UniformGrid::for_each_overlap(const double *lo, const double *hi, Visit &&visit, std::uint32_t first) const {
  const BoxSet &b = *boxes_;
  // every id list is ascending: start each at `first`
  for (auto it = std::lower_bound(large_.begin(), large_.end(), first); it != large_.end(); ++it)
    if (boxes_overlap(lo, hi, &b.lo[3 * *it], &b.hi[3 * *it])) visit(*it);
  if (binned_.empty() || outside(lo, hi)) return;
  std::int64_t c0[3], c1[3];
  double span = 1;
  for (int k = 0; k < 3; ++k) {
    c0[k] = axis_cell(lo, k);
    c1[k] = axis_cell(hi, k);
    span *= static_cast<double>(c1[k] - c0[k] + 1);
  }
  if (span > static_cast<double>(kMaxCells)) {  // a large query box: each binned box once instead
    for (auto it = std::lower_bound(binned_.begin(), binned_.end(), first); it != binned_.end(); ++it)
      if (boxes_overlap(lo, hi, &b.lo[3 * *it], &b.hi[3 * *it])) visit(*it);
    return;
  }
  for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
    for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
      for (std::int64_t x = c0[0]; x <= c1[0]; ++x) {
        const std::size_t c = cell_index(x, y, z);
        const std::uint32_t *end = entries_.data() + start_[c + 1];
        for (const std::uint32_t *e = first ? std::lower_bound(entries_.data() + start_[c], end, first)
                                            : entries_.data() + start_[c];
             e < end; ++e) {
          const std::uint32_t j = *e;
          const double *blo = &b.lo[3 * j], *bhi = &b.hi[3 * j];
          if (!boxes_overlap(lo, hi, blo, bhi)) continue;
          // report the pair only from the cell of the intersection's lower corner
          const double corner[3] = {std::max(lo[0], blo[0]), std::max(lo[1], blo[1]), std::max(lo[2], blo[2])};
          if (axis_cell(corner, 0) == x && axis_cell(corner, 1) == y && axis_cell(corner, 2) == z) visit(j);
        }
      }
}

}  // namespace dwnb::proximity
