// Bindings for cpp/render. dwnb/render.py builds the arguments (one list entry per
// mesh; empty (0, k) arrays where a mesh has no colours, uv or texture) and turns
// the returned tuple into a RenderResult.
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
#include "render/renderer.hpp"

namespace nb = nanobind;

namespace dwnb::bindings {

namespace {
using Colors = nb::ndarray<const float, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Image = nb::ndarray<const float, nb::shape<-1, -1, 3>, nb::c_contig, nb::device::cpu>;
using Mat3 = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;
using Vec3a = nb::ndarray<const double, nb::shape<3>, nb::c_contig, nb::device::cpu>;

proximity::Vec3 vec(const Vec3a &a) { return {a(0), a(1), a(2)}; }
}  // namespace

void define_render(nb::module_ &m) {
  m.def(
      "render",
      [](const std::vector<Rows3> &vertices, const std::vector<Faces> &faces, const std::vector<Colors> &colors,
         const std::vector<Rows2> &uv, const std::vector<Image> &textures, const std::vector<Vec3a> &base_colors,
         Mat3 K, Mat3 R, Vec3a t, int width, int height, const std::string &shading, Rows3 light_directions,
         Rows3 light_colors, double ambient, double specular, double shininess, Vec3a background, int supersample) {
        const std::size_t n = vertices.size();
        if (faces.size() != n || colors.size() != n || uv.size() != n || textures.size() != n || base_colors.size() != n) {
          throw std::invalid_argument("meshes: per-mesh argument lists differ in length");
        }
        render::Camera cam;
        cam.fx = K(0, 0);
        cam.fy = K(1, 1);
        cam.cx = K(0, 2);
        cam.cy = K(1, 2);
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) cam.R[3 * i + j] = R(i, j);
          cam.t[i] = t(i);
        }
        cam.width = width;
        cam.height = height;
        render::RenderOptions opt;
        if (shading == "lambert") {
          opt.shading.model = render::ShadingModel::Lambert;
        } else if (shading == "phong") {
          opt.shading.model = render::ShadingModel::Phong;
        } else {
          throw std::invalid_argument("shading: expected 'lambert' or 'phong', got '" + shading + "'");
        }
        if (light_colors.shape(0) != light_directions.shape(0)) {
          throw std::invalid_argument("lights: directions and colours differ in number");
        }
        for (std::size_t i = 0; i < light_directions.shape(0); ++i) {
          opt.shading.lights.push_back({{light_directions(i, 0), light_directions(i, 1), light_directions(i, 2)},
                                        {light_colors(i, 0), light_colors(i, 1), light_colors(i, 2)}});
        }
        opt.shading.ambient = ambient;
        opt.shading.specular = specular;
        opt.shading.shininess = shininess;
        opt.background = vec(background);
        opt.supersample = supersample;

        std::vector<render::Appearance> looks(n);
        for (std::size_t i = 0; i < n; ++i) {
          looks[i].base_color = vec(base_colors[i]);
          looks[i].colors.assign(colors[i].data(), colors[i].data() + 3 * colors[i].shape(0));
          looks[i].uv.assign(uv[i].data(), uv[i].data() + 2 * uv[i].shape(0));
          if (textures[i].shape(0) > 0) {
            auto tex = std::make_shared<render::Texture>();
            tex->height = static_cast<int>(textures[i].shape(0));
            tex->width = static_cast<int>(textures[i].shape(1));
            tex->rgb.assign(textures[i].data(), textures[i].data() + textures[i].size());
            looks[i].texture = tex;
          }
        }
        render::RenderBuffers b;
        {
          nb::gil_scoped_release release;
          std::vector<proximity::TriangleMesh> meshes;
          for (std::size_t i = 0; i < n; ++i) {
            meshes.push_back(proximity::make_triangle_mesh(vertices[i].data(), vertices[i].shape(0), faces[i].data(),
                                                           faces[i].shape(0), "meshes[" + std::to_string(i) + "]"));
          }
          const proximity::ProximityScene scene(std::move(meshes));
          b = render::render(scene, looks, cam, opt);
        }
        const std::size_t H = b.height, W = b.width;
        return nb::make_tuple(to_numpy(std::move(b.rgb), {H, W, 3}), to_numpy(std::move(b.alpha), {H, W}),
                              to_numpy(std::move(b.object_id), {H, W}), to_numpy(std::move(b.depth), {H, W}),
                              to_numpy(std::move(b.normals), {H, W, 3}), to_numpy(std::move(b.face_id), {H, W}),
                              to_numpy(std::move(b.barycentrics), {H, W, 3}));
      },
      nb::arg("vertices"), nb::arg("faces"), nb::arg("colors"), nb::arg("uv"), nb::arg("textures"),
      nb::arg("base_colors"), nb::arg("K"), nb::arg("R"), nb::arg("t"), nb::arg("width"), nb::arg("height"),
      nb::arg("shading"), nb::arg("light_directions"), nb::arg("light_colors"), nb::arg("ambient"),
      nb::arg("specular"), nb::arg("shininess"), nb::arg("background"), nb::arg("supersample"),
      "Ray-cast render; returns (rgb, alpha, object_id, depth, normals, face_id, barycentrics). "
      "Use dwnb.render, which documents every argument.");
}

}  // namespace dwnb::bindings
