"""The renderer against analytic images: a sphere's silhouette and depth, object ids
where meshes overlap, the camera convention through face ids and barycentrics, and
texture lookups through uv."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dwnb import Camera, Light, RenderMesh, RenderResult, render

NO_LIGHT = [Light((0, 0, 1), (0, 0, 0))]  # with ambient=1 the pixel colour is the albedo itself


@pytest.fixture(scope="module")
def sphere():
    return trimesh.creation.icosphere(5, radius=0.5)  # 20,480 faces; facets sag by < 1.42e-4 m


def sphere_view(width=160, height=160):
    return Camera.look_at(eye=(0, 0, 3), target=(0, 0, 0), fov_y_deg=30, width=width, height=height)


def ray_sphere(origins, dirs, r):
    """Ray parameter of the first hit on the sphere of radius r at the origin (inf on a miss)."""
    b = (origins * dirs).sum(1)
    disc = b * b - ((origins * origins).sum(1) - r * r)
    with np.errstate(invalid="ignore"):
        return np.where(disc >= 0, -b - np.sqrt(disc), np.inf)


def pixel_centres(cam):
    rows, cols = np.mgrid[0:cam.height, 0:cam.width]
    return np.column_stack([cols.ravel() + 0.5, rows.ravel() + 0.5])


def test_sphere_silhouette_area_and_depth(sphere):
    cam = sphere_view()
    res = render([sphere], cam, supersample=4)
    assert isinstance(res, RenderResult)
    assert res.rgb.shape == (160, 160, 3) and res.rgb.dtype == np.uint8
    D, r, f = 3.0, 0.5, cam.K[0, 0]
    rho = f * r / np.sqrt(D * D - r * r)  # image radius of the silhouette circle, pixels
    assert res.alpha.sum() == pytest.approx(np.pi * rho ** 2, rel=3e-3)
    # Pixel centres clearly inside the circle see the sphere, clearly outside do not.
    uv = pixel_centres(cam)
    radial = np.linalg.norm(uv - cam.K[:2, 2], axis=1).reshape(160, 160)
    assert res.mask[radial < rho - 0.5].all() and not res.mask[radial > rho + 0.5].any()
    assert (res.alpha[radial < rho - 1] == 1).all() and (res.alpha[radial > rho + 1] == 0).all()
    edge = (res.alpha > 0) & (res.alpha < 1)
    assert edge.sum() > 2 * np.pi * rho * 0.8  # anti-aliased rim
    # Depth against the analytic sphere, within the facets' sag (1.42e-4 m radially,
    # longer along a ray that meets the surface obliquely).
    origins, dirs = cam.pixel_rays(uv)
    t = ray_sphere(origins, dirs, r)
    hit = origins + t[:, None] * dirs
    cos_incidence = -(dirs * hit).sum(1) / r
    analytic = (t * (dirs @ cam.R[2])).reshape(160, 160)
    inner = radial < 0.95 * rho
    tolerance = (1.5e-4 / cos_incidence).reshape(160, 160)
    assert (np.abs(res.depth[inner] - analytic[inner]) <= tolerance[inner]).all()
    assert np.isinf(res.depth[~res.mask]).all()
    # Normals: the sphere's radial direction at the hit point, facing the camera.
    hit = hit.reshape(160, 160, 3)
    radial_n = hit[inner] / np.linalg.norm(hit[inner], axis=1, keepdims=True)
    assert (np.einsum("nk,nk->n", res.normals[inner], radial_n) > 0.9999).all()


def test_depth_and_barycentrics_are_exact_on_the_hit_face(sphere):
    cam = sphere_view(64, 64)
    res = render([sphere], cam)
    m = res.mask
    X = np.einsum("nk,nkj->nj", res.barycentrics[m], sphere.vertices[sphere.faces[res.face_id[m]]])
    _, depth = cam.project(X)
    np.testing.assert_allclose(res.depth[m], depth, atol=1e-10)
    # The point lies on the ray through the pixel centre.
    uv, _ = cam.project(X)
    np.testing.assert_allclose(uv, pixel_centres(cam)[m.ravel()], atol=1e-8)


def test_object_ids_where_meshes_overlap(sphere):
    plane = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float), np.array([[0, 1, 2], [0, 2, 3]]))
    cam = Camera.look_at(eye=(0, 0, 3), target=(0, 0, 0), fov_y_deg=50, width=96, height=96)
    res = render([plane, sphere], cam)
    origins, dirs = cam.pixel_rays(pixel_centres(cam))
    # Expected: the sphere where its ray hits it, else the plane z = 0 inside its square.
    ts = ray_sphere(origins, dirs, 0.5)
    tp = -origins[:, 2] / dirs[:, 2]
    xy = origins[:, :2] + tp[:, None] * dirs[:, :2]
    on_plane = (np.abs(xy) < 1).all(1)
    want = np.where(np.isfinite(ts), 1, np.where(on_plane, 0, -1)).reshape(96, 96)
    # Leave out pixels within a pixel of a boundary (the sphere is polygonal there).
    miss_margin = np.sqrt(np.maximum(0, (np.cross(origins, dirs) ** 2).sum(1))) - 0.5
    clear = ((np.abs(miss_margin) > 0.01) & (np.abs(np.abs(xy).max(1) - 1) > 0.03)).reshape(96, 96)
    assert clear.sum() > 0.9 * clear.size
    np.testing.assert_array_equal(res.object_id[clear], want[clear])
    assert {0, 1, -1} <= set(np.unique(res.object_id).tolist())
    # The sphere's front is nearer than the plane behind it.
    assert res.depth[res.object_id == 1].max() <= 3.0 + 1e-9


def test_a_known_point_lands_on_its_pixel_with_its_face_and_barycentrics():
    rng = np.random.default_rng(3)
    mesh = trimesh.creation.icosphere(2, radius=0.4)
    V = mesh.vertices + [0.1, 0.9, -0.2]
    F = np.asarray(mesh.faces)
    base = Camera.look_at(eye=(0.8, 1.4, 2.0), target=(0.1, 0.9, -0.2), fov_y_deg=35, width=120, height=90)
    normals = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    towards = ((base.centre - V[F].mean(1)) * normals).sum(1) > 0.2 * np.linalg.norm(normals, axis=1)
    for face in rng.choice(np.nonzero(towards)[0], size=5, replace=False):  # faces of a convex mesh seen head-on
        bary = rng.dirichlet([4, 4, 4])
        X = bary @ V[F[face]]
        (u, v), depth = (a[0] for a in base.project([X]))
        col, row = int(np.floor(u)), int(np.floor(v))
        # Shift the principal point so that X projects exactly onto the centre of pixel (row, col).
        K = base.K.copy()
        K[0, 2] += col + 0.5 - u
        K[1, 2] += row + 0.5 - v
        cam = Camera(K, base.R, base.t, base.width, base.height)
        np.testing.assert_allclose(cam.project([X])[0], [[col + 0.5, row + 0.5]], atol=1e-9)
        res = render([(V, F)], cam)
        assert res.object_id[row, col] == 0
        assert res.face_id[row, col] == face
        np.testing.assert_allclose(res.barycentrics[row, col], bary, atol=1e-9)
        assert res.depth[row, col] == pytest.approx(depth, abs=1e-9)


def textured_quad(texture):
    V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    return RenderMesh(V, np.array([[0, 1, 2], [0, 2, 3]]), uv=(V[:, :2] + 1) / 2, texture=texture)


def quad_camera(pixels):
    # The quad fills the image exactly: half-width 1 m seen from 2 m.
    return Camera.look_at(eye=(0, 0, 2), target=(0, 0, 0), fov_y_deg=np.degrees(2 * np.arctan(0.5)),
                          width=pixels, height=pixels)


def test_textured_quad_samples_the_right_texels():
    texture = np.random.default_rng(4).integers(0, 256, (4, 4, 3), dtype=np.uint8)
    # Pixel centres fall on texel centres: with uv (0, 0) at the bottom-left, the image is the texture.
    res = render([textured_quad(texture)], quad_camera(4), lights=NO_LIGHT, ambient=1.0)
    np.testing.assert_array_equal(res.rgb, texture)
    assert res.mask.all()


def bilinear_oracle(texture, u, v):
    H, W = texture.shape[:2]
    x, y = u * W - 0.5, (1 - v) * H - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    ax, ay = x - x0, y - y0
    c = lambda i, n: np.clip(i, 0, n - 1)  # noqa: E731
    t = texture.astype(np.float64)
    top = (1 - ax)[:, None] * t[c(y0, H), c(x0, W)] + ax[:, None] * t[c(y0, H), c(x0 + 1, W)]
    bottom = (1 - ax)[:, None] * t[c(y0 + 1, H), c(x0, W)] + ax[:, None] * t[c(y0 + 1, H), c(x0 + 1, W)]
    return (1 - ay)[:, None] * top + ay[:, None] * bottom


def test_textured_quad_is_bilinear_between_texels():
    texture = np.random.default_rng(5).random((5, 3, 3)).astype(np.float32)  # not square, float
    cam = quad_camera(24)
    res = render([textured_quad(texture)], cam, lights=NO_LIGHT, ambient=1.0)
    origins, dirs = cam.pixel_rays(pixel_centres(cam))
    xy = origins[:, :2] - (origins[:, 2] / dirs[:, 2])[:, None] * dirs[:, :2]
    want = bilinear_oracle(texture, (xy[:, 0] + 1) / 2, (xy[:, 1] + 1) / 2).reshape(24, 24, 3)
    np.testing.assert_allclose(res.rgb / 255.0, want, atol=0.5 / 255 + 1e-6)


def test_vertex_colours_are_interpolated():
    V = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    colors = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    cam = Camera.look_at(eye=(0, 0, 3), target=(0, 0, 0), width=40, height=40)
    res = render([RenderMesh(V, np.array([[0, 1, 2]]), colors=colors)], cam, lights=NO_LIGHT, ambient=1.0)
    m = res.mask
    np.testing.assert_allclose(res.rgb[m] / 255.0, res.barycentrics[m] @ colors, atol=0.5 / 255 + 1e-6)
    assert (res.rgb[~m] == 255).all()  # white background


def test_shading_models_and_lights(sphere):
    cam = sphere_view(64, 64)
    key = Light((0.3, 0.5, 1.0), (0.6, 0.6, 0.6))
    lambert = render([sphere], cam, lights=[key])
    phong = render([sphere], cam, shading="phong", lights=[key])
    m = lambert.mask
    assert phong.rgb[m].max() > lambert.rgb[m].max()  # the white highlight
    np.testing.assert_array_equal(phong.object_id, lambert.object_id)
    # Lambert: brightest where the normal faces the light.
    lum = lambert.rgb.astype(float).sum(2)
    facing = lambert.normals @ (np.array(key.direction) / np.linalg.norm(key.direction))
    assert facing[m][np.argmax(lum[m])] > 0.99
    three = render([sphere], cam, lights=[key, Light((-1, 0, 0.2), (0.3, 0.3, 0.3)), Light((0, -1, 0.2), (0.2, 0, 0))])
    assert (three.rgb.astype(int) >= lambert.rgb.astype(int))[m].all()
    bigger = render([sphere], cam, 128, 96)
    assert bigger.rgb.shape == (96, 128, 3) and bigger.camera.width == 128


def test_save_writes_png_with_alpha(tmp_path, sphere):
    from PIL import Image

    res = render([sphere], sphere_view(32, 32))
    res.save(tmp_path / "s.png")
    img = np.asarray(Image.open(tmp_path / "s.png"))
    assert img.shape == (32, 32, 4)
    np.testing.assert_array_equal(img[:, :, :3], res.rgb)


def test_bad_render_input_raises_value_error():
    V = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    F = np.array([[0, 1, 2]])
    cam = Camera.look_at(eye=(0, 0, 3), target=(0, 0, 0), width=8, height=8)
    cases = [
        (dict(meshes=[(V[:, :2], F)]), r"meshes\[0\]\.vertices: expected a \(n, 3\) array, got shape \(3, 2\)"),
        (dict(meshes=[(V, F), (V, F + 1)]), r"meshes\[1\]\.faces: face 0 .* out of range"),
        (dict(meshes=[(np.where(V == 1, np.nan, V), F)]), r"meshes\[0\]\.vertices: vertex 1 is not finite"),
        (dict(meshes=[(V, np.array([[0, 1, 1]]))]), r"meshes\[0\]\.faces: face 0 .* zero area"),
        (dict(meshes=[]), "meshes: expected at least one mesh"),
        (dict(meshes=[RenderMesh(V, F, texture=np.zeros((2, 2, 3)))]), r"meshes\[0\]\.uv: a texture needs"),
        (dict(meshes=[RenderMesh(V, F, colors=np.ones((2, 3)))]), r"meshes\[0\]\.colors: expected shape \(3, 3\)"),
        (dict(meshes=[RenderMesh(V, F, uv=np.zeros((3, 2)), texture=np.full((2, 2, 3), 2.0))]),
         r"meshes\[0\]\.texture: float values must lie in \[0, 1\]"),
        (dict(lights=[]), "lights: expected 1 to 3 lights, got 0"),
        (dict(lights=[Light((0, 0, 1))] * 4), "lights: expected 1 to 3 lights, got 4"),
        (dict(lights=[Light((0, 0, 0))]), "lights: a direction has zero length"),
        (dict(supersample=0), "supersample: expected an integer from 1 to 16"),
        (dict(shading="toon"), "shading: expected 'lambert' or 'phong'"),
        (dict(camera="front"), "camera: expected a dwnb.Camera"),
        (dict(width=-4), "width: expected a positive number of pixels"),
    ]
    for override, match in cases:
        args = dict(meshes=[(V, F)], camera=cam)
        args.update(override)
        with pytest.raises(ValueError, match=match):
            render(**args)
