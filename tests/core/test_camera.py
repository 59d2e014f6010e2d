"""The camera convention (docs/camera.md): pixels from the top-left, v down,
x_cam = R x_world + t with camera x right, y down, z forward, depth = z_cam."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb import Camera


def front_camera(width=640, height=480):
    # In front of a body at the origin (bodies face +z), eye level 1 m.
    return Camera.look_at(eye=(0, 1, 3), target=(0, 1, 0), fov_y_deg=40, width=width, height=height)


def test_look_at_axes_and_principal_point():
    cam = front_camera()
    np.testing.assert_allclose(cam.R, [[1, 0, 0], [0, -1, 0], [0, 0, -1]], atol=1e-15)
    np.testing.assert_allclose(cam.centre, [0, 1, 3])
    (u, v), depth = (x[0] for x in cam.project([[0, 1, 0]]))
    assert (u, v) == (320, 240) and depth == pytest.approx(3)
    f = 240 / np.tan(np.radians(20))
    np.testing.assert_allclose(cam.K, [[f, 0, 320], [0, f, 240], [0, 0, 1]])


def test_image_directions_follow_the_convention():
    cam = front_camera()
    uv, _ = cam.project([[0, 1, 0], [0.1, 1, 0], [0, 1.1, 0]])
    assert uv[1, 0] > uv[0, 0] and uv[1, 1] == pytest.approx(uv[0, 1])  # world +x (the body's left): image right
    assert uv[2, 1] < uv[0, 1] and uv[2, 0] == pytest.approx(uv[0, 0])  # world up: image up (smaller v)


def test_depth_is_z_cam_not_ray_length():
    cam = front_camera()
    _, depth = cam.project([[0.5, 1.3, -1.0]])
    assert depth[0] == pytest.approx(4.0)  # 3 m to the target plane plus 1 m behind it
    X = cam.to_camera([[0.5, 1.3, -1.0]])
    np.testing.assert_allclose(X, [[0.5, -0.3, 4.0]])


def test_project_and_pixel_rays_agree():
    cam = Camera.look_at(eye=(1.2, 0.4, 2.0), target=(0.1, 0.9, -0.2), fov_y_deg=55, width=300, height=200)
    rng = np.random.default_rng(0)
    P = rng.uniform(-1, 1, (50, 3))
    uv, depth = cam.project(P)
    origins, dirs = cam.pixel_rays(uv)
    # Walking along each ray to the point's depth lands on the point.
    s = depth / (dirs @ cam.R[2])
    np.testing.assert_allclose(origins + s[:, None] * dirs, P, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1)


def test_points_behind_the_camera_have_no_pixel():
    uv, depth = front_camera().project([[0, 1, 5]])
    assert depth[0] < 0 and np.isnan(uv).all()


def test_framing_sees_every_vertex():
    rng = np.random.default_rng(1)
    V = rng.normal(size=(500, 3)) * [0.3, 0.8, 0.2] + [0, 1, 0]
    for az, el in ((0, 0), (90, 0), (200, 30), (45, -60), (0, 90)):
        cam = Camera.framing(V, azimuth_deg=az, elevation_deg=el, width=320, height=240)
        uv, depth = cam.project(V)
        assert (depth > 0).all()
        assert (uv >= 0).all() and (uv[:, 0] <= 320).all() and (uv[:, 1] <= 240).all()
    offset = Camera.framing(V, azimuth_deg=90).centre - 0.5 * (V.min(0) + V.max(0))
    assert offset[0] > 1 and abs(offset[1]) < 1e-9 and abs(offset[2]) < 1e-9  # azimuth 90: from +x


def test_resized_keeps_the_view():
    cam = front_camera(640, 480)
    small = cam.resized(320, 240)
    P = [[0.2, 1.3, 0.1], [-0.3, 0.5, -0.2]]
    np.testing.assert_allclose(small.project(P)[0], cam.project(P)[0] / 2)


@pytest.mark.parametrize("kwargs, match", [
    (dict(K=np.eye(2)), r"K: expected shape \(3, 3\)"),
    (dict(K=[[-1, 0, 0], [0, 1, 0], [0, 0, 1]]), "K: expected"),
    (dict(R=np.diag([1, 1, -1.0])), "R: expected a rotation"),
    (dict(t=[0, 0]), r"t: expected shape \(3,\)"),
    (dict(width=0), "width: expected a positive"),
    (dict(height=2.5), "height: expected a positive"),
])
def test_bad_camera_raises(kwargs, match):
    args = dict(K=np.eye(3), R=np.eye(3), t=np.zeros(3), width=10, height=10)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Camera(**args)


def test_look_at_rejects_degenerate_views():
    with pytest.raises(ValueError, match="target: must differ from eye"):
        Camera.look_at((0, 0, 1), (0, 0, 1))
    with pytest.raises(ValueError, match="up: must not be parallel"):
        Camera.look_at((0, 2, 0), (0, 0, 0), up=(0, 1, 0))
    with pytest.raises(ValueError, match="fov_y_deg"):
        Camera.look_at((0, 0, 1), (0, 0, 0), fov_y_deg=180)
