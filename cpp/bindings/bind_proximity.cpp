// Bindings for cpp/proximity. The Python wrapper (dwnb/proximity.py) converts and
// checks dtypes and shapes first; here arrays must already be C-contiguous float64
// (vertices, points) and int64 (faces), and the C++ core re-checks the values.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings/bindings.hpp"
#include "bindings/ndarray.hpp"
#include "proximity/proximity_scene.hpp"
#include "proximity/triangle_mesh.hpp"

namespace nb = nanobind;

namespace dwnb::bindings {

namespace {
using proximity::ProximityScene;

std::vector<proximity::TriangleMesh> to_meshes(const std::vector<Rows3> &vertices, const std::vector<Faces> &faces) {
  if (vertices.size() != faces.size()) {
    throw std::invalid_argument("meshes: got " + std::to_string(vertices.size()) + " vertex arrays but " +
                                std::to_string(faces.size()) + " face arrays");
  }
  std::vector<proximity::TriangleMesh> meshes;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    meshes.push_back(proximity::make_triangle_mesh(vertices[i].data(), vertices[i].shape(0), faces[i].data(),
                                                   faces[i].shape(0), "meshes[" + std::to_string(i) + "]"));
  }
  return meshes;
}

nb::tuple closest_tuple(proximity::ClosestPointResult &&r) {
  const std::size_t n = r.distances.size();
  return nb::make_tuple(to_numpy(std::move(r.distances), {n}), to_numpy(std::move(r.points), {n, 3}),
                        to_numpy(std::move(r.face_ids), {n}), to_numpy(std::move(r.barycentrics), {n, 3}),
                        to_numpy(std::move(r.mesh_ids), {n}));
}

std::size_t checked_mesh_id(std::int64_t i, const char *name) {
  if (i < 0) throw std::invalid_argument(std::string(name) + ": expected a mesh index >= 0, got " + std::to_string(i));
  return static_cast<std::size_t>(i);
}
}  // namespace

void define_proximity(nb::module_ &m) {
  nb::class_<ProximityScene>(m, "ProximityScene",
                             "Embree BVH over one or more triangle meshes; all answers in double precision.")
      .def(
          "__init__",
          [](ProximityScene *self, const std::vector<Rows3> &vertices, const std::vector<Faces> &faces) {
            nb::gil_scoped_release release;
            new (self) ProximityScene(to_meshes(vertices, faces));
          },
          nb::arg("vertices"), nb::arg("faces"),
          "vertices  list of #V_i by 3 float64 arrays; faces  list of #F_i by 3 int64 arrays")
      .def_prop_ro("num_meshes", &ProximityScene::num_meshes)
      .def(
          "vertices",
          [](const ProximityScene &s, std::int64_t i) {
            std::vector<double> v = s.mesh(checked_mesh_id(i, "mesh_id")).vertices;
            const std::size_t n = v.size() / 3;
            return to_numpy(std::move(v), {n, 3});
          },
          nb::arg("mesh_id"))
      .def(
          "faces",
          [](const ProximityScene &s, std::int64_t i) {
            std::vector<std::int64_t> f = s.mesh(checked_mesh_id(i, "mesh_id")).faces;
            const std::size_t n = f.size() / 3;
            return to_numpy(std::move(f), {n, 3});
          },
          nb::arg("mesh_id"))
      .def(
          "edges",
          [](ProximityScene &s, std::int64_t i) {
            std::vector<std::int64_t> e;
            {
              nb::gil_scoped_release release;
              e = s.edges(checked_mesh_id(i, "mesh_id"));
            }
            const std::size_t n = e.size() / 2;
            return to_numpy(std::move(e), {n, 2});
          },
          nb::arg("mesh_id"))
      .def(
          "set_vertices",
          [](ProximityScene &s, std::int64_t i, Rows3 v) {
            nb::gil_scoped_release release;
            s.set_vertices(checked_mesh_id(i, "mesh_id"), v.data(), v.shape(0));
          },
          nb::arg("mesh_id"), nb::arg("vertices").noconvert())
      .def(
          "closest_points",
          [](const ProximityScene &s, Rows3 p, double max_distance, std::int64_t only_mesh) {
            proximity::ClosestPointResult r;
            {
              nb::gil_scoped_release release;
              r = s.closest_points(p.data(), p.shape(0), max_distance, only_mesh);
            }
            return closest_tuple(std::move(r));
          },
          nb::arg("points").noconvert(), nb::arg("max_distance"), nb::arg("mesh_id"),
          "returns (distances, points, face_ids, barycentrics, mesh_ids)")
      .def(
          "within_radius",
          [](const ProximityScene &s, Rows3 p, double radius) {
            proximity::RadiusResult r;
            {
              nb::gil_scoped_release release;
              r = s.within_radius(p.data(), p.shape(0), radius);
            }
            const std::size_t n = r.distances.size();
            return nb::make_tuple(to_numpy(std::move(r.point_ids), {n}), to_numpy(std::move(r.mesh_ids), {n}),
                                  to_numpy(std::move(r.face_ids), {n}), to_numpy(std::move(r.distances), {n}));
          },
          nb::arg("points").noconvert(), nb::arg("radius"), "returns (point_ids, mesh_ids, face_ids, distances)")
      .def(
          "first_hits",
          [](const ProximityScene &s, Rows3 o, Rows3 d, double tmax) {
            if (o.shape(0) != d.shape(0)) {
              throw std::invalid_argument("directions: expected " + std::to_string(o.shape(0)) + " rows like origins, got " +
                                          std::to_string(d.shape(0)));
            }
            proximity::RayHitResult r;
            {
              nb::gil_scoped_release release;
              r = s.first_hits(o.data(), d.data(), o.shape(0), tmax);
            }
            const std::size_t n = r.distances.size();
            return nb::make_tuple(to_numpy(std::move(r.distances), {n}), to_numpy(std::move(r.face_ids), {n}),
                                  to_numpy(std::move(r.barycentrics), {n, 3}), to_numpy(std::move(r.mesh_ids), {n}));
          },
          nb::arg("origins").noconvert(), nb::arg("directions").noconvert(), nb::arg("tmax"),
          "returns (distances, face_ids, barycentrics, mesh_ids)")
      .def(
          "contains",
          [](const ProximityScene &s, Rows3 p, std::int64_t mesh_id) {
            std::vector<std::uint8_t> r;
            {
              nb::gil_scoped_release release;
              r = s.contains(p.data(), p.shape(0), checked_mesh_id(mesh_id, "mesh_id"));
            }
            const std::size_t n = r.size();
            return to_numpy(std::move(r), {n});
          },
          nb::arg("points").noconvert(), nb::arg("mesh_id"))
      .def(
          "signed_distances",
          [](const ProximityScene &s, Rows3 p, std::int64_t mesh_id) {
            std::vector<double> r;
            {
              nb::gil_scoped_release release;
              r = s.signed_distances(p.data(), p.shape(0), checked_mesh_id(mesh_id, "mesh_id"));
            }
            const std::size_t n = r.size();
            return to_numpy(std::move(r), {n});
          },
          nb::arg("points").noconvert(), nb::arg("mesh_id"))
      .def(
          "point_triangle_pairs",
          [](ProximityScene &s, std::int64_t a, std::int64_t b, double distance, int exclude_rings) {
            proximity::PointTrianglePairs r;
            {
              nb::gil_scoped_release release;
              r = s.point_triangle_pairs(checked_mesh_id(a, "mesh_a"), checked_mesh_id(b, "mesh_b"), distance, exclude_rings);
            }
            const std::size_t n = r.distances.size();
            return nb::make_tuple(to_numpy(std::move(r.vertex_ids), {n}), to_numpy(std::move(r.face_ids), {n}),
                                  to_numpy(std::move(r.distances), {n}));
          },
          nb::arg("mesh_a"), nb::arg("mesh_b"), nb::arg("distance"), nb::arg("exclude_rings"),
          "returns (vertex_ids, face_ids, distances)")
      .def(
          "edge_edge_pairs",
          [](ProximityScene &s, std::int64_t a, std::int64_t b, double distance, int exclude_rings) {
            proximity::EdgeEdgePairs r;
            {
              nb::gil_scoped_release release;
              r = s.edge_edge_pairs(checked_mesh_id(a, "mesh_a"), checked_mesh_id(b, "mesh_b"), distance, exclude_rings);
            }
            const std::size_t n = r.distances.size();
            return nb::make_tuple(to_numpy(std::move(r.edge_ids_a), {n}), to_numpy(std::move(r.edge_ids_b), {n}),
                                  to_numpy(std::move(r.distances), {n}));
          },
          nb::arg("mesh_a"), nb::arg("mesh_b"), nb::arg("distance"), nb::arg("exclude_rings"),
          "returns (edge_ids_a, edge_ids_b, distances)");
}

}  // namespace dwnb::bindings
