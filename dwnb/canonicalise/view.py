"""The canonical view (docs/canonical.md): the project's one definition of "the person
front-facing in a T-pose". `canonical_camera(body)` frames the T-posed body from the
front with a long lens, its height spanning CANONICAL_HEIGHT_FRACTION of a square
image. The dataset generator renders its canonical views through it and the offline
canonicaliser warps photos onto it, so both land on the same layout."""
from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from dwnb.core.camera import Camera

if TYPE_CHECKING:
    from dwnb.body.body import Body

__all__ = ["CANONICAL_FOV_DEG", "CANONICAL_HEIGHT_FRACTION", "CANONICAL_BACKGROUND", "canonical_camera",
           "canonical_landmarks", "canonical_t_body"]

CANONICAL_FOV_DEG = 12.0            # a long lens: near-orthographic, so the layout hardly depends on depth
CANONICAL_HEIGHT_FRACTION = 0.85    # of the image side: room for the arms' span (about the height) and a margin
CANONICAL_BACKGROUND = (235, 235, 235)  # light grey, the plain background the VLM prompt asks for too



# --- the canonical view ----------------------------------------------------------
def _is_t_pose(body) -> bool:
    return bool(np.abs(body.pose.rotvecs).max() < 1e-9)


def canonical_t_body(body: Body | None = None) -> Body:
    """The T-posed version of `body` (a dwnb Body of any pose; None: the default
    anny body). A Body already in the T-pose is returned as is; another anny body
    is re-posed with the default model, keeping its shape."""
    if body is None:
        return _default_t_body()
    if _is_t_pose(body):
        return body
    if not str(body.model).startswith("anny"):
        raise ValueError(f"body: re-posing a {body.model!r} body into the T-pose is not supported; "
                         "pass it already in the T-pose")
    from dwnb.body import Shape, default_model

    assert isinstance(body.shape, Shape)  # an anny body carries anny's Shape
    return default_model().body(body.shape, "t_pose")


@lru_cache(maxsize=1)
def _default_t_body() -> Body:
    from dwnb.body import default_model

    return default_model().body(None, "t_pose")


def canonical_camera(body: Body | None = None, size: int = 512) -> Camera:
    """THE canonical view of `body` (a dwnb Body, any pose; None: the default anny
    body), a size x size image.

    The camera looks along -z at the body's front (from +z, y up, so the body's
    left is on the image's right) with a vertical field of view of
    CANONICAL_FOV_DEG (12 degrees: about 9.5 m away for a 1.70 m person, nearly
    orthographic). Its optical axis passes through the centre of the bounding box
    of the body's vertices **in the T-pose**, and its distance makes that box's
    height span CANONICAL_HEIGHT_FRACTION (0.85) of the image at the depth of the
    box's centre. It depends on nothing but that box, so a body always gets the
    same view whatever its pose."""
    if not isinstance(size, (int, np.integer)) or size < 16:
        raise ValueError(f"size: expected an image side of at least 16 pixels, got {size!r}")
    V = canonical_t_body(body).vertices
    lo, hi = V.min(0), V.max(0)
    centre = 0.5 * (lo + hi)
    height = float(hi[1] - lo[1])
    # fy * height / distance = fraction * size with fy = (size / 2) / tan(fov / 2)
    distance = height / (2 * CANONICAL_HEIGHT_FRACTION * np.tan(np.radians(CANONICAL_FOV_DEG) / 2))
    return Camera.look_at(centre + [0.0, 0.0, distance], centre, (0.0, 1.0, 0.0), CANONICAL_FOV_DEG, int(size),
                          int(size))


def _hand_points(body, side: str) -> np.ndarray:
    """(3, 3) world points of mediapipe's pinky, index and thumb landmarks of one
    T-posed hand: knuckles on the hand's axis beyond the wrist (the palm faces
    down in anny's T-pose, so in a front view they line up along the arm)."""
    wrist, elbow = body.joint(f"{side}_wrist"), body.joint(f"{side}_elbow")
    axis = (wrist - elbow) / np.linalg.norm(wrist - elbow)
    rel = body.vertices - wrist
    along = rel @ axis
    radial = np.linalg.norm(rel - along[:, None] * axis, axis=1)
    hand = (along > 0) & (radial < 0.08)
    length = float(along[hand].max()) if hand.any() else 0.18
    down = np.array([0.0, -1.0, 0.0])
    pinky = wrist + _HAND["pinky"][0] * length * axis + _HAND["pinky"][1] * length * down
    index = wrist + _HAND["index"][0] * length * axis + _HAND["index"][1] * length * down
    thumb = wrist + _HAND["thumb"][0] * length * axis + _HAND["thumb"][1] * length * down
    return np.array([pinky, index, thumb])


# (along the hand from the wrist, downwards), in hand lengths; checked against mediapipe on renders
_HAND = {"pinky": (0.45, 0.0), "index": (0.50, 0.0), "thumb": (0.30, 0.08)}


def _landmark_points(body) -> np.ndarray:
    """(33, 3) world positions of mediapipe's landmarks on a T-posed body."""
    k = {n: body.keypoint(n) for n in body.keypoint_names}
    P = np.zeros((33, 3))
    from dwnb.body.estimate import COCO_FROM_MEDIAPIPE

    for name, i in COCO_FROM_MEDIAPIPE.items():
        P[i] = k[name]
    for side, inner, outer, centre in (("left", 1, 3, 2), ("right", 4, 6, 5)):
        eye = body.part(f"eye_{side}")[0]
        half = 0.5 * (eye[:, 0].max() - eye[:, 0].min())
        sign = 1.0 if side == "left" else -1.0  # the body's left is +x
        P[inner] = P[centre] - [sign * 0.7 * half, 0, 0]
        P[outer] = P[centre] + [sign * 0.7 * half, 0, 0]
    mouth = body.part("mouth")[0]
    front = mouth[mouth[:, 2] > np.percentile(mouth[:, 2], 60)]
    y = front[:, 1].mean()
    z = front[:, 2].max()
    P[9] = [front[:, 0].max(), y, z]
    P[10] = [front[:, 0].min(), y, z]
    for side, first in (("left", 17), ("right", 18)):
        pinky, index, thumb = _hand_points(body, side)
        P[first], P[first + 2], P[first + 4] = pinky, index, thumb
    return P


def canonical_landmarks(body: Body | None = None, size: int = 512) -> np.ndarray:
    """(33, 2) pixels (u, v): where mediapipe's 33 landmarks (dwnb.pose.LANDMARK_NAMES)
    of `body` in the T-pose (None: the default anny body) fall in its canonical view,
    canonical_camera(body, size). Landmarks anny has (its COCO keypoints) are
    projected directly; eye corners and mouth corners come from anny's eye and mouth
    meshes, the hand landmarks from the hand's length beyond the wrist."""
    t_body = canonical_t_body(body)
    uv, _ = canonical_camera(t_body, size).project(_landmark_points(t_body))
    return uv


