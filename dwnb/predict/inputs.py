"""The fusion transformer's inputs, built the same way from a photo at run time and from
a dataset view at training time.

- ``garment_image(image, mask)``: the segmented garment: pixels off the garment set to
  mid-grey, the garment's box (plus a margin) letterboxed to the backbone's input, and
  its mask in the same frame; ``mask_coverage`` gives the share of each backbone cell
  the garment covers (the token that says which garment to predict).
- ``pose_tokens(pose, body)``: three tokens of ``POSE_FEATURES`` numbers: the 33 image
  landmarks normalised to the person's box with their visibility, the fitted body's 22
  joint rotations, its shape.
- ``pose_from_body(body, camera, labels)``: a PoseEstimate made from a dataset view's
  ground truth (the body's keypoints and joints seen by its camera, the person's pixels
  from the label map), so that training views go through the run-time code (the
  canonicaliser, ``pose_tokens``) without running mediapipe on each of them; ``noise``
  jitters the landmarks as an estimate would.
"""
from __future__ import annotations

import numpy as np

from dwnb.body import Body, Shape
from dwnb.body.estimate import COCO_FROM_MEDIAPIPE, LANDMARK_NAMES, PoseEstimate
from dwnb.core.camera import Camera

__all__ = ["garment_image", "canonical_garment_image", "mask_coverage", "pose_tokens", "pose_from_body", "POSE_FEATURES", "POSE_TOKENS"]

POSE_FEATURES = 99   # 33 landmarks x (u, v, visibility)
POSE_TOKENS = 3
MIN_CANONICAL_PIXELS = 20  # a warped garment mask with fewer pixels gives an empty canonical stream
_GRID = 7            # the backbone's 7 x 7 cells


def garment_image(image: np.ndarray, mask: np.ndarray, size: int = 224, margin: float = 0.1,
                  fill: int = 128, shift: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """((size, size, 3) uint8, (size, size) bool): ``image`` (H, W, 3) uint8 with the
    pixels off ``mask`` (H, W) bool set to ``fill``, cropped to the mask's box grown by
    ``margin`` of its larger side, letterboxed (aspect kept) on ``fill``; and the mask in
    that frame. ``shift`` (x, y) in [-1, 1] moves the margin from one side to the other
    (training crops). Raises ValueError for an empty mask or mismatched shapes."""
    from dwnb.backbone import letterbox

    img = np.asarray(image)
    m = np.asarray(mask, bool)
    if img.ndim != 3 or img.shape[2] != 3 or m.shape != img.shape[:2]:
        raise ValueError(f"image (H, W, 3) and mask (H, W): got {img.shape} and {m.shape}")
    if not m.any():
        raise ValueError("mask: the garment covers no pixel")
    ys, xs = np.nonzero(m)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    pad = margin * max(y1 - y0, x1 - x0)
    sx, sy = (float(np.clip(v, -1.0, 1.0)) for v in shift)
    y0, x0 = max(0, y0 - int(round(pad * (1 + sy)))), max(0, x0 - int(round(pad * (1 + sx))))
    y1, x1 = min(img.shape[0], y1 + int(round(pad * (1 - sy)))), min(img.shape[1], x1 + int(round(pad * (1 - sx))))
    seg = np.where(m[..., None], img, np.uint8(fill))[y0:y1, x0:x1]
    mm = m[y0:y1, x0:x1]
    # the mask through the same letterbox (as a grey image, then thresholded)
    out_m = letterbox(np.repeat(mm[..., None].astype(np.uint8) * 255, 3, axis=2), size, fill=0)[..., 0] > 127
    return letterbox(seg, size, fill), out_m


def canonical_garment_image(canonical: np.ndarray, mask: np.ndarray, size: int = 224,
                            min_pixels: int = MIN_CANONICAL_PIXELS) -> tuple[np.ndarray, np.ndarray]:
    """``garment_image`` of the canonical image, or an empty stream (a grey image and no
    mask) where the warp kept fewer than ``min_pixels`` of the garment (it lies where the
    warp has no part): the same rule at training and at run time."""
    m = np.asarray(mask, bool)
    if m.sum() >= min_pixels:
        return garment_image(np.asarray(canonical), m, size=size)
    return np.full((size, size, 3), 128, np.uint8), np.zeros((size, size), bool)


def mask_coverage(mask: np.ndarray, grid: int = _GRID) -> np.ndarray:
    """(grid * grid,) float32: the share of each cell (row-major, as the backbone's
    tokens) of a square ``mask`` that is True."""
    m = np.asarray(mask, np.float32)
    n = m.shape[0]
    edges = np.linspace(0, n, grid + 1).round().astype(int)
    return np.array([m[edges[i]:edges[i + 1], edges[j]:edges[j + 1]].mean() for i in range(grid)
                     for j in range(grid)], np.float32)


def pose_tokens(pose: PoseEstimate, body: Body | None, rotvecs: np.ndarray | None = None) -> np.ndarray:
    """(POSE_TOKENS, POSE_FEATURES) float32: [landmarks in the person's box (u, v in
    [-1, 1] about its centre, by its larger side) and visibility; the body's joint
    rotations (22 x 3 axis-angle, radians; ``rotvecs`` instead where given, as for a
    flipped photo), zero-padded; its shape (the model's parameters), zero-padded].
    ``body`` None (no fit): zeros for the last two."""
    lm = np.asarray(pose.landmarks, np.float64)
    vis = np.asarray(pose.visibility, np.float64)
    seen = vis > 0.5
    pts = lm[seen] if seen.sum() >= 2 else lm
    lo, hi = pts.min(0), pts.max(0)
    centre, side = 0.5 * (lo + hi), max(float((hi - lo).max()), 1.0)
    uv = (lm - centre) / (0.5 * side)
    out = np.zeros((POSE_TOKENS, POSE_FEATURES), np.float32)
    out[0] = np.c_[uv, vis].ravel()
    if body is not None:
        r = np.asarray(body.pose.rotvecs if rotvecs is None else rotvecs, np.float32).ravel()
        # anny's phenotypes (an SMPL-X body's betas are not comparable: left at zero)
        s = np.asarray(body.shape.as_array(), np.float32).ravel() if isinstance(body.shape, Shape) else np.zeros(0)
        out[1, :len(r)] = r
        out[2, :len(s)] = s
    return out


def pose_from_body(body: Body, camera: Camera, labels: np.ndarray | None = None, noise: float = 0.0,
                   rng: np.random.Generator | None = None) -> PoseEstimate:
    """A PoseEstimate of ``body`` as ``camera`` sees it: the landmarks mediapipe names
    from the body's keypoints (the rest from their nearest named neighbours: eye corners
    from the eyes, mouth from the nose and chin line, hand points from the wrists),
    visibility 1 in frame and 0 outside, world landmarks from the same 3D points about
    the hips' centre; mask: ``labels`` (H, W) > 0 (the person) or empty. ``noise``: the
    landmarks' pixel jitter as a fraction of the person's height in the image."""
    kp = {n: body.keypoint(n) for n in body.keypoint_names}
    P = np.zeros((len(LANDMARK_NAMES), 3))
    for name, idx in COCO_FROM_MEDIAPIPE.items():
        P[idx] = kp[name]
    near = {"left_eye_inner": "left_eye", "left_eye_outer": "left_eye", "right_eye_inner": "right_eye",
            "right_eye_outer": "right_eye", "left_pinky": "left_wrist", "right_pinky": "right_wrist",
            "left_index": "left_wrist", "right_index": "right_wrist", "left_thumb": "left_wrist",
            "right_thumb": "right_wrist"}
    for name, src in near.items():
        P[LANDMARK_NAMES.index(name)] = kp[src]
    nose, lear, rear = kp["nose"], kp["left_ear"], kp["right_ear"]
    down = nose - 0.5 * (lear + rear)
    for side, ear in (("mouth_left", lear), ("mouth_right", rear)):
        P[LANDMARK_NAMES.index(side)] = nose + 0.35 * down + 0.15 * (ear - nose)
    uv, depth = camera.project(P)
    inside = (depth > 0) & np.isfinite(uv).all(1) & (uv[:, 0] >= 0) & (uv[:, 0] < camera.width) & \
        (uv[:, 1] >= 0) & (uv[:, 1] < camera.height)
    uv = np.where(np.isfinite(uv), uv, 0.0)
    if noise > 0:
        rng = rng or np.random.default_rng(0)
        seen = uv[inside]
        height = float(np.ptp(seen[:, 1])) if len(seen) >= 2 else float(camera.height)
        uv = uv + rng.normal(0, noise * height, uv.shape)
    hips = 0.5 * (P[23] + P[24])
    world = (P - hips) @ camera.R.T  # mediapipe's world axes are the camera's: x right, y down, z away
    mask = (np.asarray(labels) > 0).astype(np.float32) if labels is not None else \
        np.zeros((camera.height, camera.width), np.float32)
    return PoseEstimate(landmarks=uv, visibility=inside.astype(np.float64), world_landmarks=world, mask=mask,
                        width=camera.width, height=camera.height, crop=(0, 0, camera.width, camera.height))
