"""Looks of rendered dataset images (dwnb.dataset.looks, .shells, .backgrounds, .photo):
fabrics, backgrounds, hair and shoes, screen-space shading and camera finishing.
Small textures and images throughout; every draw is deterministic for a seed."""
from __future__ import annotations

import json

import numpy as np
import pytest

from dwnb.core.camera import Camera
from dwnb.core.render import Light, render
from dwnb.dataset.looks import (
    FABRIC_KINDS,
    HAIR_STYLES,
    SHOE_STYLES,
    fabric,
    hair_mesh,
    shoe_mesh,
)
from dwnb.dataset.photo import (
    BACKGROUND_KINDS,
    ambient_occlusion,
    background,
    bump_shade,
    finish,
    linear_to_srgb,
    save_jpeg,
    srgb_to_linear,
)


@pytest.fixture(scope="module")
def garment():
    from dwnb.mesh.garment import mesh_pattern
    from dwnb.pattern.templates import load_template

    return mesh_pattern(load_template("tee"), max_edge=6)


@pytest.fixture(scope="module")
def body():
    from dwnb.body import make_body, named_pose

    return make_body(None, named_pose("a_pose"))


def _closed(faces: np.ndarray) -> bool:
    """A closed, consistently oriented surface: every edge is crossed as often one way as
    the other (twice at the rare vertex where a patch's boundary touches itself)."""
    from collections import Counter

    e = Counter(map(tuple, np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]).tolist()))
    return all(e[(b, a)] == count for (a, b), count in e.items())


def _outside(body, V) -> bool:
    """The shell's outer half (offset_shell puts it first) all outside the skin; its
    closing inner copy, just above the skin, mostly (between toes it may dip into the next)."""
    sd = body.signed_distance(V)
    return bool((sd[: len(V) // 2] > 0).all() and (sd > 0).mean() > 0.97)


# --------------------------------------------------------------------------- fabrics
@pytest.mark.parametrize("kind", list(FABRIC_KINDS))
def test_every_fabric_kind_is_made_and_deterministic(garment, kind):
    f = fabric(np.random.default_rng(3), garment, kind, resolution=48)
    assert f.kind == kind and f.description["kind"] == kind
    assert f.albedo.shape == (48, 48, 3) and f.albedo.dtype == np.uint8
    if f.height is not None:
        assert f.height.shape == (48, 48) and f.height.dtype == np.float32
        assert 0 <= f.height.min() <= f.height.max() <= 1
    json.dumps(f.description)
    g = fabric(np.random.default_rng(3), garment, kind, resolution=48)
    assert np.array_equal(f.albedo, g.albedo)
    assert (f.height is None) == (g.height is None) and (f.height is None or np.array_equal(f.height, g.height))
    # the atlas side is the one garment.atlas_uv() divides by: it holds the largest panel in cm
    assert np.ptp(garment.uv, axis=0).max() < f.atlas_cm
    assert np.isclose(f.texel_cm, f.atlas_cm / 48)


def test_kinds_differ_and_relief_is_where_cloth_has_it(garment):
    made = {k: fabric(np.random.default_rng(5), garment, k, resolution=256) for k in FABRIC_KINDS}
    albedos = [m.albedo.astype(int) for m in made.values()]
    for i in range(len(albedos)):
        for j in range(i):
            assert np.abs(albedos[i] - albedos[j]).mean() > 2, (list(made)[i], list(made)[j])
    # a print is flat; knit and the weaves have relief; patterns vary over the cloth
    assert {k for k, m in made.items() if m.height is not None} == {"knit", "denim", "plaid"}
    # knit stitches (3-6 mm) are relief a 5 mm texel cannot hold: it keeps their mean rather
    # than aliasing; 1.7 mm texels show them
    assert made["knit"].height.std() < 1e-3
    assert fabric(np.random.default_rng(5), garment, "knit", resolution=768).height.std() > 0.02
    for k in ("stripes", "checks", "dots", "florals", "plaid"):
        assert made[k].albedo.std(axis=(0, 1)).max() > 5, k


def test_random_fabric_mix(garment):
    assert abs(sum(FABRIC_KINDS.values()) - 1) < 1e-9
    assert max(FABRIC_KINDS, key=FABRIC_KINDS.get) == "solid" and FABRIC_KINDS["solid"] < 0.35
    rng = np.random.default_rng(0)
    kinds = [fabric(rng, garment, resolution=8).kind for _ in range(60)]
    assert len(set(kinds)) >= 6 and kinds.count("solid") < 30


def test_fabric_bad_input(garment):
    with pytest.raises(ValueError, match="kind"):
        fabric(np.random.default_rng(0), garment, "velvet")
    with pytest.raises(ValueError, match="resolution"):
        fabric(np.random.default_rng(0), garment, "solid", resolution=4)


# --------------------------------------------------------------------------- backgrounds
@pytest.mark.parametrize("kind", list(BACKGROUND_KINDS))
def test_background_kinds(kind):
    img, desc = background(np.random.default_rng(1), 48, 32, kind)
    assert img.shape == (32, 48, 3) and np.issubdtype(img.dtype, np.floating)
    assert 0 <= img.min() and img.max() <= 1 and img.std() > 0.005
    assert desc["kind"] == kind
    json.dumps(desc)
    again, _ = background(np.random.default_rng(1), 48, 32, kind)
    assert np.array_equal(img, again)


def test_backgrounds_differ_and_bad_input():
    imgs = [background(np.random.default_rng(2), 32, 32, k)[0] for k in BACKGROUND_KINDS]
    for i in range(len(imgs)):
        for j in range(i):
            assert np.abs(imgs[i] - imgs[j]).mean() > 0.01
    assert background(np.random.default_rng(2), 16, 16)[1]["kind"] in BACKGROUND_KINDS
    with pytest.raises(ValueError, match="kind"):
        background(np.random.default_rng(0), 16, 16, "beach")
    with pytest.raises(ValueError, match="width"):
        background(np.random.default_rng(0), 0, 16)


# --------------------------------------------------------------------------- hair and shoes
def _head_frame(body):
    ears = 0.5 * (body.keypoint("left_ear") + body.keypoint("right_ear"))
    eyes = 0.5 * (body.keypoint("left_eye") + body.keypoint("right_eye"))
    forward = body.keypoint("nose") - ears
    forward /= np.linalg.norm(forward)
    return ears, eyes, forward


@pytest.mark.parametrize("style", ["short", "bob", "long"])
def test_hair_is_a_closed_shell_outside_the_body_off_the_face(body, style):
    V, F, desc = hair_mesh(np.random.default_rng(4), body, style)
    assert desc["style"] == style and len(desc["rgb"]) == 3
    json.dumps(desc)
    assert V.shape[1] == 3 and F.shape[1] == 3 and len(F) > 100
    assert F.min() >= 0 and F.max() < len(V)
    assert _closed(F)
    assert _outside(body, V)
    ears, eyes, forward = _head_frame(body)
    ahead = (V - ears) @ forward
    across = np.abs(V[:, 0] - ears[0])
    # over the face (in front of the ears, between the temples) hair is only above the eyes
    face = (ahead > 0.04) & (across < 0.055)
    assert face.any() and (V[face, 1] > eyes[1] + 0.02).all()
    if style == "short":
        assert (V[:, 1] > body.joint("neck")[1]).all()          # a cap: nothing below the nape
    if style == "long":
        assert V[:, 1].min() < body.joint("left_shoulder")[1] - 0.05   # past the shoulders
        assert (V[V[:, 1] < body.joint("neck")[1], 2] < body.joint("neck")[2]).all()   # down the back
    V2, F2, _ = hair_mesh(np.random.default_rng(4), body, style)
    assert np.array_equal(V, V2) and np.array_equal(F, F2)


def test_bald_and_random_styles(body):
    V, F, desc = hair_mesh(np.random.default_rng(0), body, "none")
    assert V.shape == (0, 3) and F.shape == (0, 3) and desc["style"] == "none"
    assert abs(sum(HAIR_STYLES.values()) - 1) < 1e-9 and abs(sum(SHOE_STYLES.values()) - 1) < 1e-9
    assert hair_mesh(np.random.default_rng(0), body)[2]["style"] in HAIR_STYLES
    with pytest.raises(ValueError, match="style"):
        hair_mesh(np.random.default_rng(0), body, "mohawk")
    with pytest.raises(ValueError, match="style"):
        shoe_mesh(np.random.default_rng(0), body, "skates")


@pytest.mark.parametrize("style", ["sneaker", "flat", "boot"])
def test_shoes_are_closed_shells_round_both_feet(body, style):
    V, F, desc = shoe_mesh(np.random.default_rng(6), body, style)
    assert desc["style"] == style
    json.dumps(desc)
    assert F.min() >= 0 and F.max() < len(V) and _closed(F)
    assert (body.signed_distance(V) > 0).all()
    assert V[:, 1].max() < body.joint("left_knee")[1]
    for side in ("left", "right"):
        toe = body.keypoint(f"{side}_big_toe")
        assert np.linalg.norm(V - toe, axis=1).min() < 0.03, side
    assert shoe_mesh(np.random.default_rng(6), body, "barefoot")[0].shape == (0, 3)


# --------------------------------------------------------------------------- finishing
def _scene(h=48, w=64):
    yy, xx = np.mgrid[0:h, 0:w]
    alpha = (np.hypot(xx - w / 2, yy - h / 2) < h / 3).astype(np.float32)
    rgb = np.stack([xx / w, yy / h, 0.5 * np.ones((h, w))], -1)
    bg = np.full((h, w, 3), 0.3)
    return rgb, alpha, bg


_PLAIN = {"exposure": 0.0, "white_balance": (1, 1, 1), "blur_sigma": 0.0, "vignette": 0.0, "noise_sigma": 0.0,
          "shot_noise": 0.0}


def test_finish_gives_a_jpeg_photo():
    rgb, alpha, bg = _scene()
    out, desc = finish(rgb, alpha, bg, np.random.default_rng(0))
    assert out.shape == (48, 64, 3) and out.dtype == np.uint8
    assert 40 <= desc["quality"] <= 95
    json.dumps(desc)
    composite = np.round((alpha[..., None] * rgb + (1 - alpha[..., None]) * bg) * 255)
    assert np.abs(out - composite).mean() > 0.5
    again, _ = finish(rgb, alpha, bg, np.random.default_rng(0))
    assert np.array_equal(out, again)
    # with every other effect off, what is left is the JPEG's error: small, present, worse at low quality
    errors = []
    for q in (95, 40):
        plain, d = finish(rgb, alpha, bg, np.random.default_rng(0), quality=q, **_PLAIN)
        assert d["quality"] == q
        errors.append(np.abs(plain - composite).mean())
    assert 0 < errors[0] < errors[1] and errors[0] < 2


def test_finish_noise_grows_with_sigma_and_over_is_taken_out():
    h, w = 64, 64
    bg = np.full((h, w, 3), 0.5)
    spread = []
    for sigma in (0.002, 0.01, 0.03):
        out, d = finish(np.zeros((h, w, 3)), np.zeros((h, w)), bg, np.random.default_rng(1), quality=95,
                        **{**_PLAIN, "noise_sigma": sigma})
        assert d["noise_sigma"] == sigma
        spread.append(out.astype(float).std())
    assert spread[0] < spread[1] < spread[2]
    # a render premultiplied over grey (as RenderResult.rgb is) goes over the background
    # instead; a background of twice the size is averaged down
    rendered = np.full((h, w, 3), 0.25 * 0.9 + 0.75 * 0.5)
    out, _ = finish(rendered, np.full((h, w), 0.25), np.full((2 * h, 2 * w, 3), 0.2), np.random.default_rng(1),
                    over=(0.5, 0.5, 0.5), quality=95, **_PLAIN)
    assert np.abs(out.astype(float) - 255 * (0.25 * 0.9 + 0.75 * 0.2)).max() <= 2


def test_finish_and_save_jpeg_bad_input(tmp_path):
    rgb, alpha, bg = _scene()
    with pytest.raises(ValueError, match="background"):
        finish(rgb, alpha, bg[:40], np.random.default_rng(0))
    with pytest.raises(ValueError, match="rgb"):
        finish(rgb[..., :2], alpha, bg, np.random.default_rng(0))
    with pytest.raises(ValueError, match="quality"):
        finish(rgb, alpha, bg, np.random.default_rng(0), quality=120)
    out, _ = finish(rgb, alpha, bg, np.random.default_rng(0))
    from PIL import Image

    path = save_jpeg(tmp_path / "photo.jpg", out, 80)
    assert np.asarray(Image.open(path)).shape == out.shape
    with pytest.raises(ValueError, match="image"):
        save_jpeg(tmp_path / "bad.jpg", out.astype(float))
    assert np.allclose(linear_to_srgb(srgb_to_linear(np.linspace(0, 1, 11))), np.linspace(0, 1, 11))


# --------------------------------------------------------------------------- shading
def _quad(corners):
    return np.asarray(corners, dtype=np.float64), np.array([[0, 1, 2], [0, 2, 3]])


def test_ambient_occlusion_is_one_on_planes_and_darker_in_a_corner():
    cam = Camera.look_at((0.3, 0.2, 2.0), (0, 0, 0), fov_y_deg=40, width=64, height=64)
    for tilt in (0.0, 50.0):
        c, s = np.cos(np.radians(tilt)), np.sin(np.radians(tilt))
        V, F = _quad([[-2, -2 * c, -2 * s], [2, -2 * c, -2 * s], [2, 2 * c, 2 * s], [-2, 2 * c, 2 * s]])
        res = render([(V, F)], cam)
        ao = ambient_occlusion(res.depth, res.normals, cam, radius_m=0.2, samples=8, rng=np.random.default_rng(0))
        assert ao.shape == (64, 64) and ao.dtype == np.float32
        assert ao[res.mask].min() > 0.999, tilt
    # a wall (z = 0) standing on a floor (y = 0), seen from above and in front: the crease darkens
    wall = _quad([[-2, 0, 0], [2, 0, 0], [2, 2, 0], [-2, 2, 0]])
    floor = _quad([[-2, 0, 2], [2, 0, 2], [2, 0, 0], [-2, 0, 0]])
    cam = Camera.look_at((0, 1.5, 1.5), (0, 0, 0), fov_y_deg=40, width=64, height=64)
    res = render([wall, floor], cam)
    ao = ambient_occlusion(res.depth, res.normals, cam, radius_m=0.15, samples=16, rng=np.random.default_rng(0))
    origins, dirs = cam.pixel_rays(np.stack(np.meshgrid(np.arange(64) + 0.5, np.arange(64) + 0.5), -1).reshape(-1, 2))
    points = origins + dirs * (res.depth.reshape(-1) / (dirs @ cam.R[2]))[:, None]
    to_crease = np.hypot(points[:, 1], points[:, 2]).reshape(64, 64)
    assert ao[to_crease < 0.05].mean() < 0.8
    assert ao[(to_crease > 0.4) & res.mask].min() > 0.999
    assert (ao[~res.mask] == 1).all()
    with pytest.raises(ValueError, match="normals"):
        ambient_occlusion(res.depth, res.normals[:, :, :2], cam)


def test_bump_shade_follows_the_height_map():
    V, F = _quad([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    cam = Camera.look_at((0, 0, 3), (0, 0, 0), fov_y_deg=40, width=64, height=64)
    lights = [Light((0.7, 0.0, 0.7))]
    res = render([(np.array([[5, 5, -5.0], [6, 5, -5], [5, 6, -5]]), np.array([[0, 1, 2]])), (V, F)], cam)
    on = res.object_id == 1
    flat = bump_shade(res, 1, V, F, uv, np.full((64, 64), 0.3), lights, depth_m=0.02)
    assert flat.shape == (64, 64) and np.allclose(flat, 1)
    x = (np.arange(64) + 0.5) / 64
    stripes = np.tile(0.5 + 0.5 * np.sin(2 * np.pi * 4 * x), (64, 1))       # varying along u
    shade = bump_shade(res, 1, V, F, uv, stripes, lights, depth_m=0.02)
    assert shade[on].std() > 0.01 and (shade[~on] == 1).all()
    # facing the light more where the height falls towards +u (the light's side)
    slope = np.cos(2 * np.pi * 4 * x)
    columns = np.nonzero(on.any(0))[0]
    u = (columns + 0.5 - 32) / on.any(0).sum() + 0.5
    assert np.corrcoef(shade[32, columns], -np.interp(u, x, slope))[0, 1] > 0.8
    with pytest.raises(ValueError, match="uv"):
        bump_shade(res, 1, V, F, uv[:3], stripes, lights)
