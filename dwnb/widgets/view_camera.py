"""Where the 3D views put their camera: in front of the scene (+z, where the body
faces), a little above and to its right, far enough that the bounding sphere
fits the field of view. Pure NumPy, so the framing is tested without a browser.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["VIEW_DIRECTION", "look_at_quaternion", "frame_sphere"]

#: From the scene's centre towards the camera: in front (+z), 15 deg above, 20 deg to the right.
VIEW_DIRECTION = np.array([math.sin(math.radians(20)) * math.cos(math.radians(15)),
                           math.sin(math.radians(15)),
                           math.cos(math.radians(20)) * math.cos(math.radians(15))])
UP = np.array([0.0, 1.0, 0.0])


def look_at_quaternion(eye: ArrayLike, target: ArrayLike, up: ArrayLike = UP) -> np.ndarray:
    """(4,) quaternion (x, y, z, w) turning a camera at ``eye`` (which looks down its
    own -z, with +y up, as three.js cameras do) towards ``target``."""
    eye, target, up = (np.asarray(a, dtype=float) for a in (eye, target, up))
    z = eye - target
    if np.linalg.norm(z) == 0:
        raise ValueError("eye: must differ from target")
    z /= np.linalg.norm(z)
    x = np.cross(up, z)
    if np.linalg.norm(x) < 1e-9:  # looking along up: any perpendicular will do
        x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.stack([x, y, z], axis=1)  # columns: the camera's axes in the world
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    if w > 1e-6:
        q = np.array([(m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w), (m[1, 0] - m[0, 1]) / (4 * w), w])
    else:  # a half turn: take the largest diagonal term
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(max(0.0, 1.0 + m[i, i] - m[j, j] - m[k, k])) * 2
        q = np.zeros(4)
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    return q / np.linalg.norm(q)


def frame_sphere(centre: ArrayLike, radius: float, fov: float, aspect: float,
                 direction: ArrayLike = VIEW_DIRECTION, margin: float = 1.1) -> tuple[np.ndarray, float]:
    """Camera position (3,) and distance (m) at which a sphere fits a perspective view
    of vertical field of view ``fov`` (degrees) and ``aspect`` (width / height)."""
    if radius <= 0 or not 0 < fov < 180 or aspect <= 0:
        raise ValueError(f"frame_sphere: expected radius > 0, 0 < fov < 180, aspect > 0; "
                         f"got {radius}, {fov}, {aspect}")
    half = math.radians(fov) / 2
    half = min(half, math.atan(math.tan(half) * aspect))  # the narrower of the two fields
    distance = margin * radius / math.sin(half)
    d = np.asarray(direction, dtype=float)
    return np.asarray(centre, dtype=float) + distance * d / np.linalg.norm(d), distance
