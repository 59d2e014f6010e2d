"""The 3D views: WebGL buffers, the framing camera, the mesh and line data they take."""
from __future__ import annotations

import ipywidgets as widgets
import numpy as np
import pytest

from dwnb.pattern.marks import stitch_colour
from dwnb.widgets import GarmentView, LineData, MeshData, MeshView
from dwnb.widgets.colours import hex_to_rgb, panel_colour
from dwnb.widgets.mesh_data import vertex_normals
from dwnb.widgets.view_camera import frame_sphere, look_at_quaternion

from .helpers import rotate


def test_garment_view_buffers_have_webgl_shapes_and_dtypes(skirt_garment):
    view = GarmentView(skirt_garment)
    assert isinstance(view, widgets.VBox) and view.children[0] is view.renderer
    mesh, lines = view._content.children
    attrs = mesh.geometry.attributes
    n, m = skirt_garment.num_vertices, len(skirt_garment.faces)
    for key in ("position", "normal", "color"):
        assert attrs[key].array.shape == (n, 3) and attrs[key].array.dtype == np.float32, key
    assert attrs["index"].array.shape == (3 * m,) and attrs["index"].array.dtype == np.uint32
    np.testing.assert_allclose(attrs["position"].array, skirt_garment.vertices, atol=1e-6)
    np.testing.assert_array_equal(attrs["index"].array, skirt_garment.faces.ravel())
    # each vertex in its panel's tint
    for k in range(len(skirt_garment.panel_names)):
        np.testing.assert_allclose(attrs["color"].array[skirt_garment.vertex_panel == k],
                                   np.tile(hex_to_rgb(panel_colour(k)), (np.sum(skirt_garment.vertex_panel == k), 1)),
                                   atol=1e-6)
    # the stitch pairs as segments, two points each, in the stitch's colour
    s = len(skirt_garment.stitch_pairs)
    positions = lines.geometry.attributes["position"].array
    assert positions.shape == (2 * s, 3) and positions.dtype == np.float32
    np.testing.assert_allclose(positions[0::2], skirt_garment.vertices[skirt_garment.stitch_pairs[:, 0]], atol=1e-6)
    first = skirt_garment.stitch_of_pair[0]
    np.testing.assert_allclose(lines.geometry.attributes["color"].array[0], hex_to_rgb(stitch_colour(first)), atol=1e-6)


def test_garment_view_stitch_checkbox_hides_the_segments(skirt_garment):
    view = GarmentView(skirt_garment)
    lines = view._content.children[1]
    assert lines.visible
    view.show_lines.value = False
    assert not lines.visible
    view.update(skirt_garment)  # a redraw keeps the choice
    assert not view._content.children[1].visible


def test_the_camera_frames_the_garment_from_the_front_with_y_up(skirt_garment):
    view = GarmentView(skirt_garment, width=600, height=400)
    eye = np.array(view.camera.position)
    target = np.array(view.controls.target)
    q = np.array(view.camera.quaternion)
    forward = rotate(q, np.array([0.0, 0.0, -1.0]))
    np.testing.assert_allclose(forward, (target - eye) / np.linalg.norm(target - eye), atol=1e-9)
    assert rotate(q, np.array([0.0, 1.0, 0.0]))[1] > 0.9  # y up on screen
    assert eye[2] > target[2]  # in front: the body faces +z
    # every vertex inside the view frustum
    p = skirt_garment.vertices - eye
    cam = np.stack([p @ rotate(q, e) for e in np.eye(3)], axis=1)  # camera-frame coordinates
    depth = -cam[:, 2]
    assert np.all(depth > view.camera.near) and np.all(depth < view.camera.far)
    tan = np.tan(np.radians(view.camera.fov) / 2)
    assert np.all(np.abs(cam[:, 1]) < depth * tan)
    assert np.all(np.abs(cam[:, 0]) < depth * tan * view.camera.aspect)


@pytest.mark.parametrize("eye", [(0, 0, 3), (0, 0, -3), (2, 1, 0), (0.1, 5, 0.1), (-1, -2, -3)])
def test_look_at_quaternion_points_the_camera_at_the_target(eye):
    target = np.array([0.2, -0.1, 0.3])
    q = look_at_quaternion(eye, target)
    assert abs(np.linalg.norm(q) - 1) < 1e-12
    direction = (target - np.array(eye, dtype=float)) / np.linalg.norm(target - np.array(eye, dtype=float))
    np.testing.assert_allclose(rotate(q, np.array([0.0, 0.0, -1.0])), direction, atol=1e-9)


def test_frame_sphere_fits_the_narrower_field_of_view():
    _, tall = frame_sphere(np.zeros(3), 1.0, fov=40, aspect=2.0)
    _, narrow = frame_sphere(np.zeros(3), 1.0, fov=40, aspect=0.5)
    assert narrow > tall
    with pytest.raises(ValueError, match="radius > 0"):
        frame_sphere(np.zeros(3), 0.0, fov=40, aspect=1.0)


def test_mesh_view_takes_several_meshes_and_replaces_them():
    square = MeshData([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]], colour="#ff0000")
    tetra = MeshData(np.eye(3).tolist() + [[0, 0, 0]], [[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]])
    view = MeshView([square, tetra], LineData([[[0, 0, 0], [0, 0, 1]]]))
    assert len(view._content.children) == 3
    np.testing.assert_allclose(view._content.children[0].geometry.attributes["color"].array, [[1, 0, 0]] * 4)
    view.set_content([square])
    assert len(view._content.children) == 1 and view.show_lines.layout.display == "none"
    with pytest.raises(TypeError, match=r"meshes\[0\]: expected a MeshData, got ndarray"):
        view.set_content([np.zeros((3, 3))])


def test_vertex_normals_are_unit_and_face_the_winding_side():
    n = vertex_normals(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], float), np.array([[0, 1, 2]]))
    np.testing.assert_allclose(n, [[0, 0, 1]] * 3 + [[0, 1, 0]])  # the lone vertex gets y up


@pytest.mark.parametrize("kwargs, message", [
    (dict(vertices=np.zeros((4, 2)), faces=[[0, 1, 2]]), r"vertices: expected an \(n, 3\) float array.*got shape \(4, 2\)"),
    (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 3]]), r"faces: vertex ids must be in \[0, 3\), got \[0, 3\]"),
    (dict(vertices=np.zeros((3, 3)), faces=[[0.0, 1.0, 2.0]]), "faces: expected integer vertex ids, got dtype float64"),
    (dict(vertices=np.zeros((3, 3)), faces=[[0, 1]]), r"faces: expected an \(m, 3\) integer array.*got shape \(1, 2\)"),
    (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 2]], colours=np.ones((2, 3))), r"colours: expected \(3, 3\) RGB"),
    (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 2]], colours=np.full((3, 3), 2.0)), r"colours: .*in \[0, 1\]"),
    (dict(vertices=np.full((3, 3), np.nan), faces=[[0, 1, 2]]), "vertices: expected finite positions"),
    (dict(vertices=np.zeros((3, 3)), faces=[[0, 1, 2]], colour="red"), "colour: expected a hex colour"),
])
def test_mesh_data_says_what_shape_it_expected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        MeshData(**kwargs)


def test_line_data_says_what_shape_it_expected():
    with pytest.raises(ValueError, match=r"segments: expected an \(n, 2, 3\) array.*got shape \(4, 3\)"):
        LineData(np.zeros((4, 3)))


# --- textured meshes -------------------------------------------------------------------
_SQUARE = dict(vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], faces=[[0, 1, 2], [0, 2, 3]],
               uv=[[0, 0], [1, 0], [1, 1], [0, 1]])


def _image(h, w, channels=3):
    """An image whose every texel differs from its vertical mirror (a row ramp and a
    column ramp), so a missing or doubled row flip shows."""
    rows, cols = np.mgrid[0:h, 0:w]
    out = np.stack([rows * 255 // max(h - 1, 1), cols * 255 // max(w - 1, 1), (rows + cols) % 256]
                   + ([np.full((h, w), 200)] if channels == 4 else []), axis=-1)
    return out.astype(np.uint8)


def test_a_textured_mesh_gets_uv_and_a_data_texture_of_the_flipped_image():
    import pythreejs as three

    image = _image(8, 6)
    view = MeshView([MeshData(**_SQUARE, texture=image, colour="#ff0000")])
    mesh = view._content.children[0]
    uv = mesh.geometry.attributes["uv"].array
    assert uv.shape == (4, 2) and uv.dtype == np.float32
    np.testing.assert_array_equal(uv, _SQUARE["uv"])
    material = mesh.material
    assert isinstance(material, three.MeshLambertMaterial) and material.side == "DoubleSide"
    assert material.vertexColors == "NoColors" and material.color == "#ffffff"
    texture = material.map
    assert isinstance(texture, three.DataTexture)
    assert texture.format == "RGBAFormat" and texture.type == "UnsignedByteType" and not texture.flipY
    data = np.asarray(texture.data)
    assert data.shape == (8, 6, 4) and data.dtype == np.uint8
    np.testing.assert_array_equal(data[..., :3], image[::-1])  # a DataTexture's first row is v = 0
    assert np.all(data[..., 3] == 255)
    assert view.show_texture.value and view.show_texture.layout.display is None


def test_the_texture_checkbox_swaps_the_textured_and_the_flat_material():
    view = MeshView([MeshData(**_SQUARE, texture=_image(4, 4), colour="#ff0000"),
                     MeshData(np.eye(3), [[0, 1, 2]], colour="#00ff00")])
    textured, plain = view._content.children
    assert textured.material.map is not None and plain.material.map is None
    view.show_texture.value = False
    assert textured.material.map is None and textured.material.vertexColors == "VertexColors"
    np.testing.assert_allclose(textured.geometry.attributes["color"].array, [[1, 0, 0]] * 4)  # its flat colour
    view.show_texture.value = True
    assert textured.material.map is not None and textured.material.vertexColors == "NoColors"
    # a redraw keeps the choice
    view.show_texture.value = False
    view.set_content([MeshData(**_SQUARE, texture=_image(4, 4))])
    assert view._content.children[0].material.map is None
    # off by request, and hidden without a textured mesh
    off = MeshView([MeshData(**_SQUARE, texture=_image(4, 4))], texture=False)
    assert off._content.children[0].material.map is None and off.show_texture.layout.display is None
    assert MeshView([MeshData(**_SQUARE)]).show_texture.layout.display == "none"


def test_a_large_texture_is_downscaled_with_lanczos_and_rgba_kept():
    from PIL import Image

    from dwnb.widgets.mesh_view import MAX_TEXTURE

    image = _image(2 * MAX_TEXTURE, MAX_TEXTURE, channels=4)
    data = np.asarray(MeshView([MeshData(**_SQUARE, texture=image)])._content.children[0].material.map.data)
    assert data.shape == (MAX_TEXTURE, MAX_TEXTURE // 2, 4)
    expected = np.asarray(Image.fromarray(image).resize((MAX_TEXTURE // 2, MAX_TEXTURE), Image.Resampling.LANCZOS))
    np.testing.assert_array_equal(data, expected[::-1])
    assert np.all(data[..., 3] == 200)  # the image's own alpha


def test_replacing_a_textured_mesh_closes_its_texture_and_both_materials():
    view = MeshView([MeshData(**_SQUARE, texture=_image(4, 4))])
    textured_material = view._content.children[0].material
    texture = textured_material.map
    view.show_texture.value = False
    flat_material = view._content.children[0].material
    view.set_content([MeshData(**_SQUARE)])
    assert texture.comm is None and textured_material.comm is None and flat_material.comm is None
    assert view.show_texture.layout.display == "none"


@pytest.mark.parametrize("kwargs, message", [
    (dict(uv=np.zeros((3, 2))), r"uv: expected an \(4, 2\) float array of texture coordinates, one per vertex, "
                                r"got shape \(3, 2\)"),
    (dict(uv=np.zeros((4, 3))), r"uv: expected an \(4, 2\).*got shape \(4, 3\)"),
    (dict(uv=np.full((4, 2), np.inf)), "uv: expected finite texture coordinates"),
    (dict(uv=None, texture=np.zeros((4, 4, 3), np.uint8)), "texture: given without uv"),
    (dict(texture=np.zeros((4, 4), np.uint8)), r"texture: expected an \(h, w, 3\) RGB or \(h, w, 4\) RGBA image, "
                                               r"got shape \(4, 4\)"),
    (dict(texture=np.zeros((4, 4, 2), np.uint8)), r"texture: .*got shape \(4, 4, 2\)"),
    (dict(texture=np.zeros((0, 4, 3), np.uint8)), r"texture: .*got shape \(0, 4, 3\)"),
    (dict(texture=np.zeros((4, 4, 3))), "texture: expected uint8 texels, got dtype float64"),
])
def test_mesh_data_says_what_uv_and_texture_it_expected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        MeshData(**{**_SQUARE, **kwargs})
