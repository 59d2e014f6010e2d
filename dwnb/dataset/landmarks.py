"""Where a body's parts are in a photo: landmarks, COCO-17 keypoints in pixels, and
which parts a camera has in frame.

The landmarks are the points that photographers crop at (top of the head, eyes,
mouth, chin, shoulders, waist, hips, knees, soles); dwnb.dataset.framing places
its cameras by them. Points are world coordinates in metres (y up, the body facing
+z); pixels are (u, v) from the image's top-left corner, as in dwnb.core.camera.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dwnb.core.camera import Camera

if TYPE_CHECKING:
    from dwnb.body.body import Body

__all__ = ["COCO17", "PARTS", "landmarks", "part_points", "in_image", "in_frame", "keypoints_2d"]

# The 17 keypoints of COCO person annotations, in COCO's order; the body's
# keypoints carry these names (and six more on the feet).
COCO17 = ("nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder",
          "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee",
          "right_knee", "left_ankle", "right_ankle")

# The parts in_frame reports, top to bottom.
PARTS = ("head_top", "eyes", "mouth", "chin", "shoulders", "elbows", "wrists", "hips", "knees", "ankles", "feet")

_PAIRED = {"eyes": "eye", "shoulders": "shoulder", "elbows": "elbow", "wrists": "wrist", "hips": "hip",
           "knees": "knee", "ankles": "ankle"}
_FEET = ("left_big_toe", "right_big_toe", "left_heel", "right_heel")

# The chin: the lowest point of the face's midline that is still within this much of
# the lips' forward reach (below it the profile turns back under the jaw).
_CHIN_REACH = 0.03       # m
_MIDLINE_HALF_WIDTH = 0.012  # m
_HEAD_RADIUS = 0.25      # m about the head joint


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _head_top(body: Body) -> np.ndarray:
    """The highest skin vertex of the head: within _HEAD_RADIUS of joint "head" and
    nearer to it than to the arms' joints (a raised hand is not the head)."""
    V = body.skin[0]
    others = np.stack([body.joint(n) for n in ("neck", "left_wrist", "right_wrist", "left_elbow", "right_elbow")])
    d_head = np.linalg.norm(V - body.joint("head"), axis=1)
    d_other = np.linalg.norm(V[:, None, :] - others[None], axis=2).min(axis=1)
    head = V[(d_head < _HEAD_RADIUS) & (d_head < d_other)]
    return head[np.argmax(head[:, 1])]


def _mouth_and_chin(body: Body) -> tuple[np.ndarray, np.ndarray]:
    """The lips' front (the mean of the mouth part's foremost vertices) and the chin
    (see _CHIN_REACH), found in the head's own frame so a turned or tilted head works."""
    eyes = 0.5 * (body.keypoint("left_eye") + body.keypoint("right_eye"))
    head = body.joint("head")
    lateral = _unit(body.keypoint("left_eye") - body.keypoint("right_eye"))
    forward = body.keypoint("nose") - head
    forward = _unit(forward - (forward @ lateral) * lateral)
    down = np.cross(lateral, forward)
    M = body.part("mouth")[0]
    reach = (M - head) @ forward
    mouth = M[reach > reach.max() - 0.015].mean(axis=0)
    V = body.skin[0]
    rel = V - mouth
    below = rel @ down
    strip = ((np.abs((V - eyes) @ lateral) < _MIDLINE_HALF_WIDTH) & (below > 0) & (below < 0.1)
             & ((V - head) @ forward > reach.max() - _CHIN_REACH))
    if not strip.any():  # an odd head: the chin as far below the lips as they are below the eyes, about half
        return mouth, mouth + 0.55 * (mouth - eyes)
    return mouth, V[strip][np.argmax(below[strip])]


def landmarks(body: Body) -> dict[str, np.ndarray]:
    """The crop landmarks of `body`, each a (3,) point in metres: head_top, eyes,
    nose, mouth, chin, shoulders, chest, waist, hips, knees, ankles, soles (paired
    points give their midpoint; chest and waist are the joints spine3 and spine2;
    soles is the lowest skin vertex's height below the ankles' midpoint)."""
    mouth, chin = _mouth_and_chin(body)
    V = body.skin[0]

    def mid(stem: str) -> np.ndarray:
        return 0.5 * (body.keypoint(f"left_{stem}") + body.keypoint(f"right_{stem}"))

    return {"head_top": _head_top(body), "eyes": mid("eye"), "nose": body.keypoint("nose"), "mouth": mouth,
            "chin": chin, "shoulders": mid("shoulder"), "chest": body.joint("spine3"), "waist": body.joint("spine2"),
            "hips": mid("hip"), "knees": mid("knee"), "ankles": mid("ankle"),
            "soles": np.array([mid("ankle")[0], V[:, 1].min(), mid("ankle")[2]])}


def part_points(body: Body, marks: dict | None = None) -> dict[str, np.ndarray]:
    """For each of PARTS, the (n, 3) points that must all be in frame for the part to
    be: head_top, mouth and chin from `landmarks` (computed when `marks` is None),
    the pairs from the keypoints, feet from the big toes and heels."""
    marks = landmarks(body) if marks is None else marks
    out = {name: marks[name][None] for name in ("head_top", "mouth", "chin")}
    for part, stem in _PAIRED.items():
        out[part] = np.stack([body.keypoint(f"left_{stem}"), body.keypoint(f"right_{stem}")])
    out["feet"] = np.stack([body.keypoint(n) for n in _FEET])
    return {name: out[name] for name in PARTS}


def in_image(camera: Camera, points: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(uv (n, 2), depth (n,), inside (n,) bool): in front of the camera and within the image."""
    uv, z = camera.project(points)
    with np.errstate(invalid="ignore"):
        ok = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < camera.width) & (uv[:, 1] >= 0) & (uv[:, 1] < camera.height)
    return uv, z, ok


def in_frame(body: Body, camera: Camera, marks: dict | None = None) -> dict[str, bool]:
    """{part: whether all its points (part_points) project inside the image, in front
    of the camera} for each of PARTS. Framing only: a part behind the body is in
    frame. marks: landmarks(body), when the caller has them."""
    return {name: bool(in_image(camera, P)[2].all()) for name, P in part_points(body, marks).items()}


def keypoints_2d(body: Body, camera: Camera, depth: ArrayLike | None = None, tolerance: float = 0.04) -> np.ndarray:
    """(17, 3) COCO keypoints (COCO17 order) of `body` seen by `camera`: u, v in pixels
    and the visibility flag, 2 visible, 1 in frame but occluded, 0 out of frame or
    behind the camera (then u = v = 0, as COCO writes unlabelled points).

    depth: the (H, W) z_cam buffer of the rendered scene (RenderResult.depth, inf where
    nothing), or None to call every point in frame visible. A keypoint is occluded when
    the surface seen at its pixel is nearer than the keypoint by more than `tolerance`
    metres plus how deep the keypoint lies inside the skin (a hip keypoint sits some
    8 cm inside the body and is still visible on it)."""
    P = np.stack([body.keypoint(n) for n in COCO17])
    uv, z, ok = in_image(camera, P)
    vis = np.where(ok, 2, 0)
    if depth is not None:
        D = np.asarray(depth, dtype=np.float64)
        if D.shape != (camera.height, camera.width):
            raise ValueError(f"depth: expected shape ({camera.height}, {camera.width}) (the camera's image), "
                             f"got {D.shape}")
        if not (tolerance >= 0):
            raise ValueError(f"tolerance: expected metres >= 0, got {tolerance!r}")
        idx = np.flatnonzero(ok)
        cols = np.floor(uv[idx, 0]).astype(np.int64)
        rows = np.floor(uv[idx, 1]).astype(np.int64)
        inside_skin = np.maximum(0.0, -body.signed_distance(P[idx]))
        hidden = D[rows, cols] < z[idx] - tolerance - inside_skin
        vis[idx[hidden]] = 1
    out = np.zeros((len(COCO17), 3))
    out[ok, :2] = uv[ok]
    out[:, 2] = vis
    return out
