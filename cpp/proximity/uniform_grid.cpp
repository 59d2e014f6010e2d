#include "proximity/uniform_grid.hpp"

#include <limits>
#include <stdexcept>

namespace dwnb::proximity {

double UniformGrid::suggested_cell_size(const BoxSet &stored, const BoxSet &queries) {
  auto mean_side = [](const BoxSet &b) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
      const double s = std::max({b.hi[3 * i] - b.lo[3 * i], b.hi[3 * i + 1] - b.lo[3 * i + 1], b.hi[3 * i + 2] - b.lo[3 * i + 2]});
      if (std::isfinite(s)) {
        sum += s;
        ++n;
      }
    }
    return n ? sum / static_cast<double>(n) : 0.0;
  };
  const double h = std::max(mean_side(stored), mean_side(queries));
  return h > 0 ? h : 1.0;
}

void UniformGrid::build(const BoxSet &boxes, double cell_size) {
  if (!(cell_size > 0) || !std::isfinite(cell_size)) throw std::invalid_argument("UniformGrid: cell_size must be > 0");
  boxes_ = &boxes;
  requested_h_ = cell_size;
  const std::size_t n = boxes.size();
  constexpr double inf = std::numeric_limits<double>::infinity();
  double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], boxes.lo[3 * i + k]);
      hi[k] = std::max(hi[k], boxes.hi[3 * i + k]);
    }
  binned_.clear();
  large_.clear();
  if (!n || !(hi[0] >= lo[0])) {
    dims_[0] = dims_[1] = dims_[2] = 1;
    start_.assign(2, 0);
    entries_.clear();
    return;
  }
  double h = cell_size;
  double cells = 1;
  for (int k = 0; k < 3; ++k) cells *= std::floor((hi[k] - lo[k]) / h) + 1;
  if (cells > static_cast<double>(kMaxGridCells)) h *= std::cbrt(cells / static_cast<double>(kMaxGridCells)) * 1.01;
  inv_h_ = 1.0 / h;
  for (int k = 0; k < 3; ++k) {
    origin_[k] = lo[k];
    top_[k] = hi[k];
    dims_[k] = static_cast<std::int64_t>(std::floor((hi[k] - lo[k]) * inv_h_)) + 1;
  }
  const std::size_t ncells = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  start_.assign(ncells + 1, 0);
  // Counting sort: count the entries of each cell, prefix sums, then fill.
  auto for_cells = [&](std::size_t i, auto &&f) {
    std::int64_t c0[3], c1[3];
    for (int k = 0; k < 3; ++k) {
      c0[k] = axis_cell(&boxes.lo[3 * i], k);
      c1[k] = axis_cell(&boxes.hi[3 * i], k);
    }
    for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
      for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
        for (std::int64_t x = c0[0]; x <= c1[0]; ++x) f(cell_index(x, y, z));
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    double span = 1;
    for (int k = 0; k < 3; ++k) span *= static_cast<double>(axis_cell(&boxes.hi[3 * i], k) - axis_cell(&boxes.lo[3 * i], k) + 1);
    if (span > static_cast<double>(kMaxCells)) {
      large_.push_back(i);
      continue;
    }
    binned_.push_back(i);
    for_cells(i, [&](std::size_t c) { ++start_[c + 1]; });
  }
  for (std::size_t c = 0; c < ncells; ++c) start_[c + 1] += start_[c];
  entries_.resize(start_[ncells]);
  std::vector<std::uint32_t> cursor(start_.begin(), start_.end() - 1);
  for (std::uint32_t i : binned_) for_cells(i, [&](std::size_t c) { entries_[cursor[c]++] = i; });
}

}  // namespace dwnb::proximity
