// Classification by exact minimisation: the interior solution when it lies inside
// the domain, otherwise the best of the boundary sub-problems (the problems are
// convex, so the minimum over the boundary is the constrained minimum).
#include "cloth/distance_type.hpp"

#include <algorithm>
#include <limits>

namespace dwnb::cloth {

double segment_parameter(const Vec3 &p, const Vec3 &e0, const Vec3 &e1) {
  const Vec3 e = e1 - e0;
  const double ee = e.squaredNorm();
  if (!(ee > 0)) return 0.0;
  return std::clamp((p - e0).dot(e) / ee, 0.0, 1.0);
}

namespace {
// The interior solutions are trusted only where the problem is well conditioned: the
// angle between the triangle's edges at t0, or between the two edges, has a squared sine
// above kSliver (an angle above 1e-6 rad). Below it the round-off in the barycentric
// (or line) parameters is about eps / sin^2 of the result, enough to pick an interior point
// that is not the closest or to divide by a normal that is mostly round-off; the boundary
// then gives the distance, off by at most the sliver's width (under 1e-6 of its edges'
// length; meshes made by dwnb have angles of at least 20 degrees).
constexpr double kSliver = 1e-12;

// Squared distance from p to segment [e0, e1] and which part realises it:
// 0 the start, 1 the end, 2 the interior.
double point_segment(const Vec3 &p, const Vec3 &e0, const Vec3 &e1, int &part) {
  const double t = segment_parameter(p, e0, e1);
  part = t <= 0 ? 0 : (t >= 1 ? 1 : 2);
  return (p - (e0 + t * (e1 - e0))).squaredNorm();
}
}  // namespace

PointTriangleType point_triangle_type(const Vec3 &p, const Vec3 &t0, const Vec3 &t1, const Vec3 &t2) {
  const Vec3 u = t1 - t0, v = t2 - t0, w = p - t0;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), wu = w.dot(u), wv = w.dot(v);
  const double det = uu * vv - uv * uv;
  if (det > kSliver * uu * vv && det > 0) {
    const double b = (vv * wu - uv * wv) / det, c = (uu * wv - uv * wu) / det;
    if (b >= 0 && c >= 0 && b + c <= 1) return PointTriangleType::P_T;
  }
  const Vec3 *corner[3] = {&t0, &t1, &t2};
  double best = std::numeric_limits<double>::infinity();
  PointTriangleType type = PointTriangleType::P_T0;
  for (int e = 0; e < 3; ++e) {
    int part;
    const double d2 = point_segment(p, *corner[e], *corner[(e + 1) % 3], part);
    if (d2 < best) {
      best = d2;
      if (part == 2) type = static_cast<PointTriangleType>(3 + e);
      else type = static_cast<PointTriangleType>(part == 0 ? e : (e + 1) % 3);
    }
  }
  return type;
}

EdgeEdgeType edge_edge_type(const Vec3 &ea0, const Vec3 &ea1, const Vec3 &eb0, const Vec3 &eb1) {
  const Vec3 a = ea1 - ea0, b = eb1 - eb0, w = ea0 - eb0;
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), aw = a.dot(w), bw = b.dot(w);
  const double det = aa * bb - ab * ab;
  // Near-parallel lines have an ill-conditioned interior solution; their minimum is
  // then within round-off of the boundary's, which the loop below finds.
  if (det > kSliver * aa * bb && det > 0) {
    const double s = (ab * bw - bb * aw) / det, t = (aa * bw - ab * aw) / det;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) return EdgeEdgeType::EA_EB;
  }
  double best = std::numeric_limits<double>::infinity();
  EdgeEdgeType type = EdgeEdgeType::EA0_EB0;
  int part;
  auto consider = [&](double d2, EdgeEdgeType t) {
    if (d2 < best) {
      best = d2;
      type = t;
    }
  };
  double d2 = point_segment(ea0, eb0, eb1, part);
  consider(d2, part == 0 ? EdgeEdgeType::EA0_EB0 : part == 1 ? EdgeEdgeType::EA0_EB1 : EdgeEdgeType::EA0_EB);
  d2 = point_segment(ea1, eb0, eb1, part);
  consider(d2, part == 0 ? EdgeEdgeType::EA1_EB0 : part == 1 ? EdgeEdgeType::EA1_EB1 : EdgeEdgeType::EA1_EB);
  d2 = point_segment(eb0, ea0, ea1, part);
  consider(d2, part == 0 ? EdgeEdgeType::EA0_EB0 : part == 1 ? EdgeEdgeType::EA1_EB0 : EdgeEdgeType::EA_EB0);
  d2 = point_segment(eb1, ea0, ea1, part);
  consider(d2, part == 0 ? EdgeEdgeType::EA0_EB1 : part == 1 ? EdgeEdgeType::EA1_EB1 : EdgeEdgeType::EA_EB1);
  return type;
}

double point_triangle_squared_distance(const Vec3 &p, const Vec3 &t0, const Vec3 &t1, const Vec3 &t2) {
  const Vec3 u = t1 - t0, v = t2 - t0, w = p - t0;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), wu = w.dot(u), wv = w.dot(v);
  const double det = uu * vv - uv * uv;
  if (det > kSliver * uu * vv && det > 0) {
    const double b = (vv * wu - uv * wv) / det, c = (uu * wv - uv * wu) / det;
    if (b >= 0 && c >= 0 && b + c <= 1) return (w - b * u - c * v).squaredNorm();
  }
  int part;
  return std::min({point_segment(p, t0, t1, part), point_segment(p, t1, t2, part), point_segment(p, t2, t0, part)});
}

double edge_edge_squared_distance(const Vec3 &ea0, const Vec3 &ea1, const Vec3 &eb0, const Vec3 &eb1) {
  const Vec3 a = ea1 - ea0, b = eb1 - eb0, w = ea0 - eb0;
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), aw = a.dot(w), bw = b.dot(w);
  const double det = aa * bb - ab * ab;
  if (det > kSliver * aa * bb && det > 0) {
    const double s = (ab * bw - bb * aw) / det, t = (aa * bw - ab * aw) / det;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) return (w + s * a - t * b).squaredNorm();
  }
  int part;
  return std::min({point_segment(ea0, eb0, eb1, part), point_segment(ea1, eb0, eb1, part),
                   point_segment(eb0, ea0, ea1, part), point_segment(eb1, ea0, ea1, part)});
}

}  // namespace dwnb::cloth
