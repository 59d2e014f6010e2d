// One contact stencil (a vertex against a face, or an edge against an edge) and the
// thickness-offset barrier on its distance, mollified for edge-edge pairs.
//
// The contact potential is the sum over every stencil within dmin + dhat; a stencil
// whose closest features are an edge or a vertex keeps its four points and uses that
// degenerate distance, which is ipctk's set of collisions with their multiplicities.
#pragma once
#include <array>
#include <cstdint>

#include "cloth/barrier.hpp"
#include "cloth/cloth_math.hpp"
#include "cloth/distance.hpp"

namespace dwnb::cloth {

enum class ContactKind : std::uint8_t { FaceVertex, EdgeEdge };

struct ContactStencil {
  ContactKind kind = ContactKind::FaceVertex;
  // Indices into the combined vertex array (cloth, then obstacles):
  // FaceVertex (p, t0, t1, t2), EdgeEdge (ea0, ea1, eb0, eb1).
  std::array<std::int32_t, 4> v{};
  double eps_x = 0;  // EdgeEdge: mollifier threshold (0 turns the mollifier off)
};

// The stencil's squared distance at X (#V by 3 row-major, combined vertices).
StencilDistance stencil_distance(const ContactStencil &c, const double *X, Order order);
// The same squared distance alone (no derivatives, no 12 by 12 temporaries): for filters.
double stencil_squared_distance(const ContactStencil &c, const double *X);

struct ContactValue {
  double value = 0;  // b, without the barrier stiffness
  Vec<12> gradient = Vec<12>::Zero();
  Mat<12> hessian = Mat<12>::Zero();
  double distance = 0;      // unsigned distance at X
  double mollifier = 1;
  StencilDistance geometry;  // weights of the closest points, for friction
};

// The PSD projection of a stencil Hessian restricted to its free vertices (free[a]:
// vertex a has DOFs), zero elsewhere: the block the Newton system sees, projected
// on its own (3 by 3 for a cloth vertex against an obstacle face, 6 by 6 for a cloth
// edge against an obstacle edge) instead of the whole 12 by 12.
Mat<12> project_psd_free(const Mat<12> &hessian, const std::array<bool, 4> &free);

// m * b(d^2 - dmin^2, 2 dmin dhat + dhat^2) and its derivatives (unprojected).
ContactValue contact_potential(const ContactStencil &c, const double *X, const BarrierParams &params, Order order);

}  // namespace dwnb::cloth
