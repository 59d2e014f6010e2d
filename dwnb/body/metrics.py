"""Joint errors for pose fitting: root-aligned and Procrustes-aligned mean distances."""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["COCO17", "root_aligned_error", "procrustes_error", "procrustes_align"]

# The 17 named COCO joints.
COCO17 = ("nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder", "left_elbow",
          "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee",
          "left_ankle", "right_ankle")


def _root(P: np.ndarray, names) -> np.ndarray:
    names = list(names)
    return 0.5 * (P[names.index("left_hip")] + P[names.index("right_hip")])


def root_aligned_error(pred: ArrayLike, truth: ArrayLike, names: Sequence[str] = COCO17) -> float:
    """Mean distance (metres) between (n, 3) joints after moving both roots (mid-hips) to the origin."""
    P, T = np.asarray(pred, dtype=np.float64), np.asarray(truth, dtype=np.float64)
    return float(np.linalg.norm((P - _root(P, names)) - (T - _root(T, names)), axis=1).mean())


def procrustes_align(pred: ArrayLike, truth: ArrayLike) -> np.ndarray:
    """(n, 3) `pred` moved by the similarity transform (rotation, uniform scale, translation)
    that best fits it to `truth` in the least-squares sense."""
    P, T = np.asarray(pred, dtype=np.float64), np.asarray(truth, dtype=np.float64)
    mp, mt = P.mean(0), T.mean(0)
    A, B = P - mp, T - mt
    U, S, Vt = np.linalg.svd(A.T @ B)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = (U @ D @ Vt).T
    scale = float((S * np.diag(D)).sum() / (A ** 2).sum())
    return scale * A @ R.T + mt


def procrustes_error(pred: ArrayLike, truth: ArrayLike) -> float:
    """Mean distance (metres) after Procrustes alignment (procrustes_align)."""
    T = np.asarray(truth, dtype=np.float64)
    return float(np.linalg.norm(procrustes_align(pred, T) - T, axis=1).mean())
