"""Pose landmarks where mediapipe's person detector sees nobody.

mediapipe's legacy pose pipeline finds a person with a face-based detector, then runs
its landmark model on a square region around them. A photo cropped at the chin, a
back view or a face turned away has no face for the detector, so ``estimate_pose``
used to refuse it even though the landmark model itself copes with all three.

``landmarks_in_box(rgb, box)`` runs the same bundled landmark model
(``pose_landmark_full.tflite`` inside the mediapipe wheel) through OpenCV's TFLite
reader on regions around a person box (from the selfie segmentation's mask), upright,
at several scales and with room above for a head out of frame. Each region is refined
twice from the model's own two alignment points (the hip centre and the body's extent,
landmarks 33 and 34), as mediapipe's tracking does, and the region whose person
presence is highest wins. It returns what mediapipe returns: 33 landmarks in pixels
with their visibility, 33 world landmarks in metres, a person mask, and the presence.

On the bundled demo render the landmarks agree with mediapipe's own to about 1 px
(docs/body.md has the real-photo figures).
"""
from __future__ import annotations

import os
import threading
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["RoiLandmarks", "landmarks_in_box", "landmark_model_path"]

_INPUT = 256
_lock = threading.Lock()


def landmark_model_path() -> str:
    """The full pose-landmark model inside the installed mediapipe wheel."""
    import mediapipe

    path = os.path.join(os.path.dirname(mediapipe.__file__), "modules", "pose_landmark", "pose_landmark_full.tflite")
    if not os.path.isfile(path):
        raise RuntimeError(f"{path}: mediapipe's bundled pose-landmark model is missing (mediapipe 0.10.14 ships it)")
    return path


@lru_cache(maxsize=1)
def _net():
    import cv2

    return cv2.dnn.readNetFromTFLite(landmark_model_path())


@dataclass(frozen=True)
class RoiLandmarks:
    """The landmark model's answer on one region: pixels (33, 2), visibility (33,),
    world (33, 3) metres, mask (H, W) float32 person probability, presence in [0, 1],
    region (centre x, centre y, side) in pixels."""

    pixels: np.ndarray
    visibility: np.ndarray
    world: np.ndarray
    mask: np.ndarray
    presence: float
    region: tuple


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(x, -60, 60)))


def _run(rgb: np.ndarray, cx: float, cy: float, side: float, want_mask: bool):
    """The model on the upright square of ``side`` pixels centred at (cx, cy)."""
    import cv2

    s = _INPUT / side
    M = np.array([[s, 0, _INPUT / 2 - s * cx], [0, s, _INPUT / 2 - s * cy]])
    crop = cv2.warpAffine(rgb, M, (_INPUT, _INPUT), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                          borderValue=(0, 0, 0))
    net = _net()
    net.setInput((crop.astype(np.float32) / 255.0).transpose(2, 0, 1)[None].copy())
    outs = net.forward(net.getUnconnectedOutLayersNames())
    by_size = {o.size: o for o in outs}
    lm = by_size[39 * 5].reshape(39, 5)
    presence = float(np.clip(by_size[1].ravel()[0], 0.0, 1.0))  # already a probability
    world = by_size[39 * 3].reshape(39, 3)[:33]
    pixels = (lm[:, :2] - [_INPUT / 2 - s * cx, _INPUT / 2 - s * cy]) / s
    mask = None
    if want_mask:
        seg = _sigmoid(by_size[_INPUT * _INPUT].reshape(_INPUT, _INPUT)).astype(np.float32)
        H, W = rgb.shape[:2]
        mask = cv2.warpAffine(seg, M, (W, H), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return pixels, _sigmoid(lm[:, 3]), world, presence, mask


def landmarks_in_box(rgb: np.ndarray, box: tuple, refinements: int = 2) -> RoiLandmarks:
    """The pose of the person in ``box`` (x0, y0, x1, y1, pixels) of ``rgb`` ((H, W, 3)
    uint8): the best of several regions around it, each refined ``refinements`` times
    (module doc)."""
    rgb = np.ascontiguousarray(rgb)
    if rgb.dtype != np.uint8:
        rgb = (np.clip(rgb, 0, 1) * 255).astype(np.uint8)
    x0, y0, x1, y1 = (float(v) for v in box)
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"box: expected x0 < x1 and y0 < y1, got {box}")
    w, h = x1 - x0, y1 - y0
    side0 = max(w, h)
    # as framed; larger; and shifted down so that a head cut off at the top has room
    starts = [((x0 + x1) / 2, (y0 + y1) / 2, 1.25 * side0), ((x0 + x1) / 2, (y0 + y1) / 2, 1.6 * side0),
              ((x0 + x1) / 2, y0 + 0.35 * 1.6 * side0, 1.6 * side0 * 1.2)]
    best = None
    with _lock:
        for cx, cy, side in starts:
            for _ in range(refinements + 1):
                pixels, vis, world, presence, _ = _run(rgb, cx, cy, side, False)
                if best is None or presence > best[3]:
                    best = (pixels, vis, world, presence, (cx, cy, side))
                c, e = pixels[33], pixels[34]
                nside = 2.5 * float(np.linalg.norm(e - c))
                if not (np.isfinite(nside) and 0.2 * side0 < nside < 6 * side0):
                    break
                cx, cy, side = float(c[0]), float(c[1]), nside
        assert best is not None
        cx, cy, side = best[4]
        pixels, vis, world, presence, mask = _run(rgb, cx, cy, side, True)
    return RoiLandmarks(pixels[:33].copy(), vis[:33].copy(), world.copy(), mask, presence, (cx, cy, side))
