"""Segment: garment masks of a photo, offline, without a trained model.

The person mask comes from mediapipe (the pose estimate's segmentation),
refined with OpenCV's GrabCut seeded from it. Skin is removed with a colour
model (a Gaussian in Lab space) fitted to the pixels at the face and hand
landmarks; the head (face and hair) is removed as a disc around the face
landmarks and the feet below the ankles. What is left is the garment; it is
split into an upper and a lower garment at the hips when the two parts differ in
colour (a top and trousers), and kept as one garment otherwise (a dress). A
trained garment segmenter will replace this stage; the ``Segmentation`` type
stays.
"""
from __future__ import annotations

import numpy as np

from dwnb.stages import PoseEstimate, Segmentation

__all__ = ["Segmentation", "segment", "mask_iou"]

_FACE = (0, 1, 2, 3, 4, 5, 6, 9, 10)   # nose, eyes, mouth landmarks
_HANDS = (15, 16, 17, 18, 19, 20, 21, 22)
_LOWER_SPLIT_COLOUR = 18.0             # Lab distance above which top and bottom count as two garments


def mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean masks (1 when both are empty)."""
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 1.0


def _disc(shape, centre, radius) -> np.ndarray:
    h, w = shape
    yy, xx = np.ogrid[:h, :w]
    return (xx - centre[0]) ** 2 + (yy - centre[1]) ** 2 <= radius**2


def _grabcut(image: np.ndarray, prob: np.ndarray, iterations: int = 3) -> np.ndarray:
    import cv2

    mask = np.full(prob.shape, cv2.GC_PR_BGD, np.uint8)
    mask[prob > 0.5] = cv2.GC_PR_FGD
    sure_fg = cv2.erode((prob > 0.9).astype(np.uint8), np.ones((7, 7), np.uint8))
    mask[sure_fg > 0] = cv2.GC_FGD
    near = cv2.dilate((prob > 0.1).astype(np.uint8), np.ones((25, 25), np.uint8))
    mask[near == 0] = cv2.GC_BGD
    if not (mask == cv2.GC_FGD).any() or not (mask == cv2.GC_BGD).any():
        return prob > 0.5
    bgd, fgd = np.zeros((1, 65), np.float64), np.zeros((1, 65), np.float64)
    # the rect is unused when initialising from the mask; (0, 0, 0, 0) is what None became (an empty cv::Rect)
    cv2.grabCut(image[:, :, ::-1].copy(), mask, (0, 0, 0, 0), bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)
    return (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)


def _lab(image: np.ndarray) -> np.ndarray:
    import cv2

    lab = cv2.cvtColor(image, cv2.COLOR_RGB2LAB).astype(np.float64)
    lab[..., 0] *= 100.0 / 255.0
    lab[..., 1:] -= 128.0
    return lab


def segment(image: np.ndarray, pose: PoseEstimate) -> Segmentation:
    """Garment masks of ``image`` (H, W, 3) uint8 given its PoseEstimate ``pose``."""
    h, w = image.shape[:2]
    if pose.mask.shape != (h, w):
        raise ValueError(f"pose: its mask is {pose.mask.shape}, the image is {(h, w)}")
    person = _grabcut(image, pose.mask)
    lm, vis = pose.landmarks, pose.visibility
    lab = _lab(image)
    scale = float(np.linalg.norm(lm[11] - lm[12])) or 0.1 * h  # shoulder width in pixels

    # skin colour from the face and the hands
    seeds = np.zeros((h, w), bool)
    for i in _FACE + _HANDS:
        if vis[i] > 0.3:
            seeds |= _disc((h, w), lm[i], max(2.0, 0.04 * scale))
    seeds &= person
    samples = lab[seeds]
    skin = np.zeros((h, w), bool)
    if len(samples) >= 20:
        mean = samples.mean(0)
        cov = np.cov(samples.T) + np.eye(3) * 4.0
        d = lab[person] - mean
        m2 = np.einsum("ij,jk,ik->i", d, np.linalg.inv(cov), d)
        skin[person] = m2 < 9.0  # ~3 standard deviations
    # the head: a disc around the face landmarks reaching the ears and the hair
    face = lm[list(_FACE)]
    head_c = face.mean(0) - [0, 0.1 * scale]
    head = _disc((h, w), head_c, 0.55 * scale)
    # below the ankles: shoes and feet
    ankle_y = float(min(lm[27, 1], lm[28, 1]))
    feet = np.zeros((h, w), bool)
    feet[int(max(0, ankle_y)):, :] = True
    garment = person & ~skin & ~head & ~feet
    import cv2

    garment = cv2.morphologyEx(garment.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)) > 0

    hip_y = float(0.5 * (lm[23, 1] + lm[24, 1]))
    rows = np.arange(h)[:, None]
    above = garment & (rows < hip_y - 0.05 * scale)
    below = garment & (rows > hip_y + 0.05 * scale)
    split = False
    if above.sum() > 50 and below.sum() > 50:
        split = bool(np.linalg.norm(np.median(lab[above], 0) - np.median(lab[below], 0)) > _LOWER_SPLIT_COLOUR)
    if split:
        upper = garment & (rows <= hip_y)
        lower = garment & (rows > hip_y)
    else:
        upper, lower = garment.copy(), np.zeros_like(garment)
    return Segmentation(person, garment, upper, lower, split,
                        info={"skin_samples": int(len(samples)), "hip_row": hip_y})
