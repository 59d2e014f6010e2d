"""Canonicalise offline: a pose-driven warp of the photo into the canonical view.

`OfflineCanonicaliser` needs no generative model: it estimates the pose with
mediapipe, builds the person's own skeleton re-posed into the canonical T-pose,
and moves each body part (torso, head, upper arms, forearms, hands, thighs,
shins, feet) by the affine map taking its source bone to its target bone,
blended across joints. It redraws no occluded or unseen surface: what the photo
does not show stays missing (or is filled from its surroundings), unlike a VLM.
"""
from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike

from dwnb.canonicalise.view import CANONICAL_BACKGROUND
from dwnb.canonicalise.warp import PART_NAMES, build_warp
from dwnb.body.estimate import PoseEstimate, estimate_pose
from dwnb.stages import CanonicalImage

__all__ = ["OfflineCanonicaliser"]


def _check_image(image) -> np.ndarray:
    from dwnb.image import MIN_SIDE

    if not isinstance(image, np.ndarray):
        raise ValueError(f"image: expected an (H, W, 3) uint8 numpy array, got {type(image).__name__} "
                         "(dwnb.image.load_image reads files)")
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image: expected an (H, W, 3) uint8 RGB array, got shape {image.shape}")
    if image.dtype != np.uint8:
        raise ValueError(f"image: expected dtype uint8, got {image.dtype} (dwnb.image.load_image converts)")
    if min(image.shape[:2]) < MIN_SIDE:
        raise ValueError(f"image: {image.shape[1]}x{image.shape[0]} px is too small "
                         f"(at least {MIN_SIDE} px on each side)")
    return np.ascontiguousarray(image)


class OfflineCanonicaliser:
    """Warps the person in a photo into the canonical view (canonical_camera's
    framing) by a per-part, pose-driven warp; no generative model, no network.

    size: the canonical image's side in pixels; min_visibility: landmarks below it
    count as unseen (their limb takes the default body's length and claims no
    pixels); blend: the width of the blend across joints, in part radii;
    background: RGB of the plain background."""

    name = "offline"

    def __init__(self, size: int = 512, min_visibility: float = 0.5, blend: float = 0.5,
                 background: ArrayLike = CANONICAL_BACKGROUND):
        if not isinstance(size, (int, np.integer)) or size < 64:
            raise ValueError(f"size: expected an image side of at least 64 pixels, got {size!r}")
        if not 0.0 <= min_visibility <= 1.0:
            raise ValueError(f"min_visibility: expected a value in [0, 1], got {min_visibility!r}")
        if not blend > 0:
            raise ValueError(f"blend: expected a positive width, got {blend!r}")
        bg = np.asarray(background)
        if bg.shape != (3,) or bg.min() < 0 or bg.max() > 255:
            raise ValueError(f"background: expected an RGB triple in 0..255, got {background!r}")
        self.size, self.min_visibility, self.blend = int(size), float(min_visibility), float(blend)
        self.background = tuple(int(c) for c in bg)

    def __repr__(self) -> str:
        return f"OfflineCanonicaliser(size={self.size}, min_visibility={self.min_visibility}, blend={self.blend})"

    def __call__(self, image: np.ndarray, pose: PoseEstimate | None = None) -> CanonicalImage:
        """The CanonicalImage of `image` (H, W, 3) uint8, with its CanonicalWarp and target
        landmarks. `pose`: the photo's PoseEstimate if already known (else estimated here;
        ValueError when the photo shows nobody). info holds the source landmarks, their
        visibility, the parts the warp trusted and timings in seconds."""
        import cv2

        rgb = _check_image(image)
        start = time.perf_counter()
        if pose is None:
            pose = estimate_pose(rgb)
        elif not isinstance(pose, PoseEstimate):
            raise ValueError(f"pose: expected a dwnb.stages.PoseEstimate, got {type(pose).__name__}")
        elif (pose.width, pose.height) != (rgb.shape[1], rgb.shape[0]):
            raise ValueError(f"pose: estimated on a {pose.width}x{pose.height} image, the image is "
                             f"{rgb.shape[1]}x{rgb.shape[0]}")
        t_pose = time.perf_counter()
        warp = build_warp(pose.landmarks, pose.visibility, rgb.shape[:2], self.size, self.min_visibility,
                          self.blend)
        t_warp = time.perf_counter()
        colour = cv2.remap(rgb, warp.map_x, warp.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        person = np.asarray(pose.mask, dtype=np.float32)
        alpha = cv2.remap(person, warp.map_x, warp.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                          borderValue=0)
        alpha = np.where(warp.valid, alpha, 0.0)
        if warp.occluded.any():
            colour = cv2.inpaint(colour, warp.occluded.astype(np.uint8), 5, cv2.INPAINT_TELEA)
            alpha = np.where(warp.occluded, 1.0, alpha)
        a = np.clip(alpha, 0, 1)[..., None]
        out = np.round(a * colour + (1 - a) * np.array(self.background, np.float32)).astype(np.uint8)
        t_end = time.perf_counter()
        info = {"source_landmarks": warp.source_landmarks, "visibility": warp.visibility, "trusted_parts": [n for n, t in zip(PART_NAMES, warp.trusted) if t],
                "size": self.size,
                "seconds": {"pose": round(t_pose - start, 4), "warp": round(t_warp - t_pose, 4),
                            "resample": round(t_end - t_warp, 4), "total": round(t_end - start, 4)}}
        return CanonicalImage(out, self.name, None, warp=warp, target_landmarks=warp.target_landmarks, info=info,
                              mask=alpha > 0.5)
