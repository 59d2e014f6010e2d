// CGAL is GPL: it stays in this one file, in its own namespace.
#include "cloth/intersections.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>

#include "proximity/element_bvh.hpp"
#include "proximity/embree_handles.hpp"
#include "proximity/triangle_mesh.hpp"

namespace dwnb::cloth {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

K::Triangle_3 triangle(const std::vector<double> &X, const std::int64_t *f) {
  auto p = [&](std::int64_t i) { return K::Point_3(X[3 * i], X[3 * i + 1], X[3 * i + 2]); };
  return K::Triangle_3(p(f[0]), p(f[1]), p(f[2]));
}

bool share_vertex(const std::int64_t *a, const std::int64_t *b, const std::vector<std::int32_t> *rep) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (rep ? (*rep)[a[i]] == (*rep)[b[j]] : a[i] == b[j]) return true;
  return false;
}
}  // namespace

IntersectingPair find_intersection(const std::vector<double> &X, const std::vector<std::int32_t> &cloth_faces,
                                   const std::vector<std::int32_t> &obstacle_faces, bool self,
                                   const std::vector<std::int32_t> *rep) {
  proximity::Device device;
  proximity::TriangleMesh mesh;
  mesh.vertices = X;
  proximity::ElementBVH cloth(device, mesh, {cloth_faces.begin(), cloth_faces.end()}, 3);
  cloth.update(0.0, 1);
  IntersectingPair found;
  std::vector<proximity::ElementPair> hits;
  if (self) {
    hits = proximity::collide(cloth, cloth, [&](std::uint32_t i, std::uint32_t j) {
      if (i >= j) return -1.0;
      const std::int64_t *a = cloth.element(i), *b = cloth.element(j);
      if (share_vertex(a, b, rep)) return -1.0;
      return CGAL::do_intersect(triangle(X, a), triangle(X, b)) ? 0.0 : -1.0;
    });
  }
  if (hits.empty() && !obstacle_faces.empty()) {
    proximity::ElementBVH obstacle(device, mesh, {obstacle_faces.begin(), obstacle_faces.end()}, 3);
    obstacle.update(0.0, 1);
    hits = proximity::collide(cloth, obstacle, [&](std::uint32_t i, std::uint32_t j) {
      return CGAL::do_intersect(triangle(X, cloth.element(i)), triangle(X, obstacle.element(j))) ? 0.0 : -1.0;
    });
    for (auto &h : hits) h.j += static_cast<std::uint32_t>(cloth.size());
  }
  if (!hits.empty()) {
    const auto first = *std::min_element(hits.begin(), hits.end());
    found.face_a = first.i;
    found.face_b = first.j;
  }
  return found;
}

}  // namespace dwnb::cloth
