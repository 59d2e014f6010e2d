#include "cloth/ccd.hpp"

#include <algorithm>
#include <cmath>

#include "cloth/distance.hpp"
#include "cloth/distance_type.hpp"

namespace dwnb::cloth {

namespace {
double squared_distance(const std::array<Vec3, 4> &x, ContactKind kind) {
  if (kind == ContactKind::FaceVertex) return point_triangle_squared_distance(x[0], x[1], x[2], x[3]);
  return edge_edge_squared_distance(x[0], x[1], x[2], x[3]);
}
}  // namespace

double additive_ccd(const std::array<Vec3, 4> &x0, const std::array<Vec3, 4> &dx0, ContactKind kind, double dmin,
                    double tmax, double eta, int max_iterations, double initial_squared_distance) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double dmin2 = dmin * dmin;
  double d2 = initial_squared_distance >= 0 ? initial_squared_distance : squared_distance(x0, kind);
  double gap_sq = d2 - dmin2;  // (d - dmin)(d + dmin)
  // Within the thickness (touching included, also at dmin = 0) or not a number: no
  // motion is safe, whatever the motion (none included).
  if (!(gap_sq > 0)) return 0;
  // Only relative motion matters: remove the mean displacement.
  const Vec3 mean = 0.25 * (dx0[0] + dx0[1] + dx0[2] + dx0[3]);
  std::array<Vec3, 4> x = x0, dx;
  for (int i = 0; i < 4; ++i) dx[i] = dx0[i] - mean;
  double lp;
  if (kind == ContactKind::FaceVertex) {
    lp = dx[0].norm() + std::max({dx[1].norm(), dx[2].norm(), dx[3].norm()});
  } else {
    lp = std::max(dx[0].norm(), dx[1].norm()) + std::max(dx[2].norm(), dx[3].norm());
  }
  if (!std::isfinite(lp)) return 0;  // a motion that is not a number is never safe
  if (!(lp > 0)) return inf;
  double d = std::sqrt(d2);
  const double target = (1 - eta) * gap_sq / (d + dmin);
  // The first step cannot close the gap: a pair whose first step already passes tmax
  // is safe on [0, tmax] without evaluating another distance (most broad-phase pairs).
  if (eta * gap_sq / ((d + dmin) * lp) > tmax) return inf;
  double t = 0;
  for (int it = 0; it < max_iterations; ++it) {
    const double step = eta * gap_sq / ((d + dmin) * lp);
    for (int i = 0; i < 4; ++i) x[i] += step * dx[i];
    d2 = squared_distance(x, kind);
    gap_sq = d2 - dmin2;
    // The additive bound keeps the gap open in exact arithmetic; where round-off (or a
    // degenerate stencil at dmin = 0, where the gap itself goes to 0) closes it, the time
    // reached before this step is the safe answer, never a NaN.
    if (!(gap_sq > 0)) return t;
    d = std::sqrt(d2);
    if (t > 0 && gap_sq / (d + dmin) < target) return t;
    t += step;
    if (t > tmax) return inf;
  }
  return t;
}

}  // namespace dwnb::cloth
