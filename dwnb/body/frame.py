"""The one conversion between a body model's frame and dwnb's.

dwnb: metres, y up, the body facing +z, its left hand on +x (docs/camera.md).
anny: metres, z up, the body facing -y, its left hand on +x. The rotation
ANNY_TO_DWNB maps anny coordinates to dwnb's: (x, y, z) -> (x, z, -y), a
rotation of -90 degrees about x. Rotations conjugate: R_dwnb = C R_anny C^T.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["ANNY_TO_DWNB", "anny_to_dwnb_points", "dwnb_to_anny_rotations"]

ANNY_TO_DWNB = np.array([[1.0, 0.0, 0.0],
                         [0.0, 0.0, 1.0],
                         [0.0, -1.0, 0.0]])
ANNY_TO_DWNB.setflags(write=False)


def anny_to_dwnb_points(points: ArrayLike) -> np.ndarray:
    """(..., 3) anny coordinates -> (..., 3) dwnb coordinates (metres)."""
    return np.asarray(points, dtype=np.float64) @ ANNY_TO_DWNB.T


def dwnb_to_anny_rotations(rotations: ArrayLike) -> np.ndarray:
    """(..., 3, 3) rotations in dwnb axes -> the same rotations in anny axes, C^T R C."""
    R = np.asarray(rotations, dtype=np.float64)
    return ANNY_TO_DWNB.T @ R @ ANNY_TO_DWNB
