// Which pair of features realises the distance between a point and a triangle, or
// between two edges. The names and their order are ipctk's, so that stencils can be
// compared one to one with it (vocabulary in docs/cloth.md).
#pragma once
#include "cloth/cloth_math.hpp"

namespace dwnb::cloth {

// P_T0..P_T2: a corner; P_E0 (t0 t1), P_E1 (t1 t2), P_E2 (t2 t0): an edge; P_T: the interior.
enum class PointTriangleType { P_T0, P_T1, P_T2, P_E0, P_E1, P_E2, P_T };

// EA0_EB0 ...: two end points; EA_EB0 ...: edge a and an end point of b; EA_EB: the interiors.
enum class EdgeEdgeType { EA0_EB0, EA0_EB1, EA1_EB0, EA1_EB1, EA_EB0, EA_EB1, EA0_EB, EA1_EB, EA_EB };

// The feature pair of the exact closest points (ties go to the first candidate tried).
PointTriangleType point_triangle_type(const Vec3 &p, const Vec3 &t0, const Vec3 &t1, const Vec3 &t2);
EdgeEdgeType edge_edge_type(const Vec3 &ea0, const Vec3 &ea1, const Vec3 &eb0, const Vec3 &eb1);

// The squared distances those types give, without derivatives or the type itself:
// the fast path of CCD, the broad phase's filters and inactive-stencil tests (equal to
// point_triangle_distance / edge_edge_distance of the classified type up to round-off).
double point_triangle_squared_distance(const Vec3 &p, const Vec3 &t0, const Vec3 &t1, const Vec3 &t2);
double edge_edge_squared_distance(const Vec3 &ea0, const Vec3 &ea1, const Vec3 &eb0, const Vec3 &eb1);

// Parameter in [0, 1] of the closest point to p on segment [e0, e1] (0 for a zero-length segment).
double segment_parameter(const Vec3 &p, const Vec3 &e0, const Vec3 &e1);

}  // namespace dwnb::cloth
