"""Synthetic photos of a posed body, for testing and benchmarking the pose fitting.

`synthetic_photo(body, camera)` renders the body with the Embree renderer:
skin-toned vertex colours, dark hair, a top, shorts and shoes (pose detectors
are trained on dressed people), over a plausible background: a wall with a
soft vertical gradient, a floor, and mild noise.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dwnb.body.body import Body

if TYPE_CHECKING:
    from dwnb.core.camera import Camera

__all__ = ["body_colors", "synthetic_photo", "background"]

_SKIN = np.array([0.86, 0.68, 0.56])
_HAIR = np.array([0.18, 0.12, 0.08])
_TOP = np.array([0.20, 0.36, 0.62])
_SHORTS = np.array([0.25, 0.25, 0.28])
_SHOES = np.array([0.12, 0.10, 0.10])


def body_colors(body: Body) -> np.ndarray:
    """(#V, 3) RGB in [0, 1]: skin, hair on the back and top of the head, a short-
    sleeved top, shorts and shoes, chosen from where each vertex sits relative to
    the body's joints (so they follow the pose)."""
    V = body.vertices
    j = {n: body.joint(n) for n in ("pelvis", "neck", "head", "left_shoulder", "right_shoulder", "left_elbow",
                                     "right_elbow", "left_knee", "right_knee", "left_ankle", "right_ankle", "left_hip",
                                     "right_hip")}
    colors = np.tile(_SKIN, (len(V), 1))

    def near_segment(a, b, radius, frac=1.0):
        ab = b - a
        t = np.clip((V - a) @ ab / max(ab @ ab, 1e-12), 0, frac)
        return np.linalg.norm(V - (a + t[:, None] * ab), axis=1) < radius

    torso = near_segment(j["pelvis"], j["neck"], 0.24)
    upper_arms = near_segment(j["left_shoulder"], j["left_elbow"], 0.075, 0.45) | \
        near_segment(j["right_shoulder"], j["right_elbow"], 0.075, 0.45)
    top = (torso | upper_arms) & (V[:, 1] > j["pelvis"][1] - 0.02) & (V[:, 1] < j["neck"][1] + 0.01)
    thighs = near_segment(j["left_hip"], j["left_knee"], 0.11, 0.55) | near_segment(j["right_hip"], j["right_knee"],
                                                                                       0.11, 0.55)
    shorts = (thighs | near_segment(j["pelvis"], j["pelvis"] + [0, 0.01, 0], 0.2)) & ~top & \
        (V[:, 1] < j["pelvis"][1] + 0.08)
    shoes = near_segment(j["left_ankle"], j["left_ankle"] + [0, -0.1, 0.2], 0.1) | \
        near_segment(j["right_ankle"], j["right_ankle"] + [0, -0.1, 0.2], 0.1)
    head = j["head"]
    face_dir = np.array([0.0, 0.0, 1.0])
    rel = V - head
    hair = (np.linalg.norm(rel, axis=1) < 0.16) & ((rel[:, 1] > 0.07) | ((rel @ face_dir) < -0.02)) & \
        (rel[:, 1] > -0.04)
    colors[top] = _TOP
    colors[shorts] = _SHORTS
    colors[shoes] = _SHOES
    colors[hair] = _HAIR
    # eyes and mouth: dark
    for part in ("eye_left", "eye_right", "mouth"):
        F = body.faces[body.face_parts == body.part_names.index(part)]
        colors[np.unique(F)] = [0.1, 0.08, 0.08] if part != "mouth" else [0.55, 0.25, 0.25]
    return colors


def background(width: int, height: int, horizon: float = 0.62, seed: int = 0) -> np.ndarray:
    """(H, W, 3) float in [0, 1]: a warm wall with a vertical gradient above a darker floor, mild noise."""
    rng = np.random.default_rng(seed)
    y = (np.arange(height) + 0.5)[:, None] / height
    wall = np.array([0.80, 0.78, 0.72]) - 0.12 * y[..., None]
    floor = np.array([0.50, 0.43, 0.36]) - 0.08 * (y[..., None] - horizon)
    img = np.where(y[..., None] < horizon, wall, floor) * np.ones((1, width, 1))
    img += rng.normal(0, 0.01, img.shape)
    return np.clip(img, 0, 1)


def synthetic_photo(body: Body, camera: Camera, supersample: int = 2, seed: int = 0) -> np.ndarray:
    """(H, W, 3) uint8: `body` rendered through `camera` (a dwnb.Camera) over background()."""
    from dwnb.core.render import RenderMesh, render

    result = render([RenderMesh(body.vertices, body.faces, colors=body_colors(body))], camera, shading="phong",
                    specular=0.08, supersample=supersample)
    bg = background(camera.width, camera.height, seed=seed)
    a = result.alpha[..., None].astype(np.float64)
    fg = result.rgb.astype(np.float64) / 255.0
    # render() composited over white: undo that to put the body over our background.
    fg = np.where(a > 0, (fg - (1 - a)) / np.maximum(a, 1e-6), 0.0)
    out = np.clip(a * fg + (1 - a) * bg, 0, 1)
    return np.round(out * 255).astype(np.uint8)
