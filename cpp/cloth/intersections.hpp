// Exact triangle-triangle intersection tests (CGAL's exact predicates): the check
// that a state is intersection-free before any CCD runs from it, and the oracle of
// the tests.
#pragma once
#include <cstdint>
#include <vector>

namespace dwnb::cloth {

struct IntersectingPair {
  std::int64_t face_a = -1, face_b = -1;  // face_b < 0: no intersection; obstacle faces are offset by #cloth faces
};

// X  #V by 3 combined vertices; cloth_faces, obstacle_faces  #F by 3 indices into X.
// Cloth against itself (pairs sharing a vertex are skipped; with `rep`, pairs
// sharing a representative vertex rep[i], as across a seam to be sewn) and against
// the obstacles; obstacles against each other are not tested.
IntersectingPair find_intersection(const std::vector<double> &X, const std::vector<std::int32_t> &cloth_faces,
                                   const std::vector<std::int32_t> &obstacle_faces, bool self,
                                   const std::vector<std::int32_t> *rep = nullptr);

}  // namespace dwnb::cloth
