// The only translation unit that includes CGAL's 2D meshing (GPL): it is slow to
// compile, so everything CGAL stays here, behind dwnb::mesh::triangulate_panel.
#include "mesh/triangulate_panel.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_no_edge_refinement_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace dwnb::mesh {
namespace cgal {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Triangulation_vertex_base_with_info_2<int> leaves the int uninitialised; a struct
// with a default lets us tell inserted (interior) vertices from input ones.
struct VertexInfo {
  std::int64_t index = -1;
};

using Vb0 = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K, Vb0>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using Mesher = CGAL::Delaunay_mesher_no_edge_refinement_2<CDT, Criteria>;
using Point = CDT::Point;

void check_input(const double *boundary, std::size_t n, double max_edge, double min_angle_deg) {
  if (n < 3) {
    throw std::invalid_argument("boundary: needs at least 3 points, got " + std::to_string(n));
  }
  if (!(max_edge > 0.0) || !std::isfinite(max_edge)) {
    throw std::invalid_argument("max_edge: must be a positive finite length");
  }
  if (!(min_angle_deg > 0.0 && min_angle_deg <= 30.0)) {
    throw std::invalid_argument("min_angle_deg: must be in (0, 30] (Delaunay refinement may not terminate above)");
  }
  for (std::size_t i = 0; i < 2 * n; ++i) {
    if (!std::isfinite(boundary[i])) {
      throw std::invalid_argument("boundary: point " + std::to_string(i / 2) + " is not finite");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    if (boundary[2 * i] == boundary[2 * j] && boundary[2 * i + 1] == boundary[2 * j + 1]) {
      throw std::invalid_argument("boundary: points " + std::to_string(i) + " and " + std::to_string(j) +
                                  " coincide (zero-length segment)");
    }
  }
  CGAL::Polygon_2<K> polygon;
  for (std::size_t i = 0; i < n; ++i) polygon.push_back(Point(boundary[2 * i], boundary[2 * i + 1]));
  if (!polygon.is_simple()) {
    throw std::invalid_argument("boundary: the outline intersects itself");
  }
}

}  // namespace cgal

PanelMesh triangulate_panel(const double *boundary, std::size_t n, double max_edge, double min_angle_deg,
                            std::size_t max_vertices, const std::function<bool(std::size_t)> &progress) {
  using namespace cgal;
  check_input(boundary, n, max_edge, min_angle_deg);

  CDT cdt;
  std::vector<CDT::Vertex_handle> handles(n);
  for (std::size_t i = 0; i < n; ++i) {
    handles[i] = cdt.insert(Point(boundary[2 * i], boundary[2 * i + 1]));
    handles[i]->info().index = static_cast<std::int64_t>(i);
  }
  if (cdt.number_of_vertices() != n) {
    throw std::invalid_argument("boundary: repeated points (the outline touches itself)");
  }
  for (std::size_t i = 0; i < n; ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % n]);
  if (cdt.number_of_vertices() != n) {
    // An intersection between constraints creates a vertex: the outline is not simple.
    throw std::invalid_argument("boundary: the outline intersects itself");
  }

  const double s = std::sin(min_angle_deg * M_PI / 180.0);
  const Criteria criteria(s * s, max_edge);
  const double max_edge_sq = max_edge * max_edge;
  std::size_t steps = 0;
  for (int round = 0;; ++round) {
    Mesher mesher(cdt, criteria);
    // Delaunay_mesher_no_edge_refinement_2's constructor leaves its seeds' mark
    // uninitialised and init() reads it (UBSan: "load of value 56, which is not a valid
    // value for type 'bool'"); with no seeds the value is not used, but the read is
    // undefined: clear_seeds() sets it.
    mesher.clear_seeds();
    mesher.init(false);  // no seeds: the region enclosed by the constraints is the domain
    // step_by_step_refine_mesh() returns false at the first rejected refinement point;
    // that is not the end of the work: run until the queue of bad faces is empty.
    while (!mesher.is_refinement_done()) {
      mesher.try_one_step_refine_mesh();
      ++steps;
      if (cdt.number_of_vertices() > max_vertices) {
        throw std::runtime_error("triangulate_panel: more than " + std::to_string(max_vertices) +
                                 " vertices; max_edge is too small for this panel");
      }
      if (progress && (steps & 1023u) == 0 && !progress(cdt.number_of_vertices())) {
        throw std::runtime_error("triangulate_panel: cancelled");
      }
    }
    // The queue drops a face whose circumcentre it rejects, so a few faces can stay
    // longer than max_edge. Split their longest interior edge and refine again.
    std::vector<Point> splits;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      if (!f->is_in_domain()) continue;
      int longest = -1;
      double longest_sq = max_edge_sq;
      for (int k = 0; k < 3; ++k) {  // edge k is opposite vertex k
        const double d = CGAL::squared_distance(f->vertex((k + 1) % 3)->point(), f->vertex((k + 2) % 3)->point());
        if (d > longest_sq && !f->is_constrained(k)) {
          longest_sq = d;
          longest = k;
        }
      }
      if (longest >= 0) {
        splits.push_back(CGAL::midpoint(f->vertex((longest + 1) % 3)->point(), f->vertex((longest + 2) % 3)->point()));
      }
    }
    if (splits.empty()) break;
    if (round >= 16) {
      throw std::runtime_error("triangulate_panel: " + std::to_string(splits.size()) +
                               " triangles stay longer than max_edge after refinement");
    }
    for (const Point &p : splits) cdt.insert(p);
  }

  PanelMesh out;
  out.num_boundary = n;
  out.vertices.assign(boundary, boundary + 2 * n);
  std::int64_t next = static_cast<std::int64_t>(n);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    for (int k = 0; k < 3; ++k) {
      auto v = f->vertex(k);
      if (v->info().index < 0) {
        v->info().index = next++;
        out.vertices.push_back(v->point().x());
        out.vertices.push_back(v->point().y());
      }
      out.faces.push_back(v->info().index);
    }
  }
  // CGAL's faces are counter-clockwise in the plane whatever the input orientation.
  if (out.faces.empty()) throw std::invalid_argument("boundary: encloses no area");
  return out;
}

}  // namespace dwnb::mesh
