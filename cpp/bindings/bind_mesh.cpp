// Bindings for cpp/mesh: shape and dtype checks at the boundary, GIL released while meshing.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/tuple.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "bindings/bindings.hpp"
#include "bindings/ndarray.hpp"
#include "mesh/triangulate_panel.hpp"

namespace nb = nanobind;

namespace dwnb::bindings {

void define_mesh(nb::module_ &m) {
  m.def(
      "triangulate_panel",
      [](Rows2 boundary, double max_edge, double min_angle_deg, std::size_t max_vertices,
         nb::object progress) {
        std::function<bool(std::size_t)> cb;
        if (!progress.is_none()) {
          cb = [progress](std::size_t nv) {
            nb::gil_scoped_acquire acquire;
            nb::object r = progress(nv);
            return r.is_none() || nb::cast<bool>(r);
          };
        }
        mesh::PanelMesh result;
        {
          nb::gil_scoped_release release;
          result = mesh::triangulate_panel(boundary.data(), boundary.shape(0), max_edge, min_angle_deg,
                                           max_vertices, cb);
        }
        const std::size_t nv = result.vertices.size() / 2, nf = result.faces.size() / 3;
        return nb::make_tuple(to_numpy<double, nb::shape<-1, 2>>(std::move(result.vertices), {nv, 2}),
                              to_numpy<std::int64_t, nb::shape<-1, 3>>(std::move(result.faces), {nf, 3}));
      },
      nb::arg("boundary").noconvert(), nb::arg("max_edge"), nb::arg("min_angle_deg") = 20.0,
      nb::arg("max_vertices") = 5000000, nb::arg("progress") = nb::none(),
      "Constrained Delaunay triangulation of one panel outline, refined without splitting its boundary.\n\n"
      "boundary  #B by 2 float64 C-contiguous outline points (not closed)\n"
      "returns (V #V by 2 float64, F #F by 3 int64); V[:#B] == boundary.\n"
      "Raises ValueError on bad input, RuntimeError when the vertex cap is hit or progress returns False.");
}

}  // namespace dwnb::bindings
