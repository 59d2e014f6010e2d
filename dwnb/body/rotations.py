"""Small rotation helpers in NumPy (axis-angle, matrices, quaternions, slerp).

Rotation vectors ("rotvecs") are axis * angle in radians; quaternions are
(w, x, y, z) with w >= 0.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["rotvec_to_matrix", "matrix_to_rotvec", "matrix_to_quat", "quat_to_matrix", "slerp_rotvecs", "axis_rotation"]


def rotvec_to_matrix(rotvecs: ArrayLike) -> np.ndarray:
    """(..., 3) rotation vectors -> (..., 3, 3) matrices (Rodrigues)."""
    r = np.asarray(rotvecs, dtype=np.float64)
    theta = np.linalg.norm(r, axis=-1)[..., None, None]
    k = np.where(theta[..., 0] > 1e-12, r / np.maximum(theta[..., 0], 1e-300), 0.0)
    Kx = np.zeros(r.shape[:-1] + (3, 3))
    Kx[..., 0, 1], Kx[..., 0, 2] = -k[..., 2], k[..., 1]
    Kx[..., 1, 0], Kx[..., 1, 2] = k[..., 2], -k[..., 0]
    Kx[..., 2, 0], Kx[..., 2, 1] = -k[..., 1], k[..., 0]
    eye = np.broadcast_to(np.eye(3), Kx.shape)
    return eye + np.sin(theta) * Kx + (1 - np.cos(theta)) * (Kx @ Kx)


def matrix_to_quat(R: ArrayLike) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (w, x, y, z), w >= 0."""
    R = np.asarray(R, dtype=np.float64)
    m = R.reshape(-1, 3, 3)
    q = np.empty((len(m), 4))
    tr = np.trace(m, axis1=1, axis2=2)
    # Shepperd's method: divide by the largest of the four candidates for stability.
    cand = np.stack([tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    best = np.argmax(cand, axis=1)
    for i, (M, b) in enumerate(zip(m, best)):
        if b == 0:
            s = 2 * np.sqrt(max(1 + M[0, 0] + M[1, 1] + M[2, 2], 1e-300))
            q[i] = [s / 4, (M[2, 1] - M[1, 2]) / s, (M[0, 2] - M[2, 0]) / s, (M[1, 0] - M[0, 1]) / s]
        else:
            j = b - 1
            k, l = (j + 1) % 3, (j + 2) % 3
            s = 2 * np.sqrt(max(1 + M[j, j] - M[k, k] - M[l, l], 1e-300))
            v = np.zeros(3)
            v[j] = s / 4
            v[k] = (M[k, j] + M[j, k]) / s
            v[l] = (M[l, j] + M[j, l]) / s
            q[i] = [(M[l, k] - M[k, l]) / s, *v]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    return q.reshape(R.shape[:-2] + (4,))


def quat_to_matrix(q: ArrayLike) -> np.ndarray:
    """(..., 4) quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices."""
    a = np.asarray(q, dtype=np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(a, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def matrix_to_rotvec(R: ArrayLike) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 3) rotation vectors with angle in [0, pi]."""
    q = matrix_to_quat(R)
    w = np.clip(q[..., 0], -1.0, 1.0)
    s = np.linalg.norm(q[..., 1:], axis=-1)
    angle = 2 * np.arctan2(s, w)
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)  # small angles: rotvec ~ 2 * xyz
    return q[..., 1:] * scale[..., None]


def slerp_rotvecs(a: ArrayLike, b: ArrayLike, t: float) -> np.ndarray:
    """Spherical linear interpolation between rotations `a` and `b` ((..., 3) rotvecs)
    at fraction t in [0, 1], along the shorter arc; returns (..., 3) rotvecs."""
    qa, qb = matrix_to_quat(rotvec_to_matrix(a)), matrix_to_quat(rotvec_to_matrix(b))
    dot = np.sum(qa * qb, axis=-1, keepdims=True)
    qb = np.where(dot < 0, -qb, qb)
    dot = np.abs(dot)
    omega = np.arccos(np.clip(dot, -1.0, 1.0))
    so = np.sin(omega)
    near = so < 1e-9
    wa = np.where(near, 1 - t, np.sin((1 - t) * omega) / np.where(near, 1.0, so))
    wb = np.where(near, t, np.sin(t * omega) / np.where(near, 1.0, so))
    q = wa * qa + wb * qb
    return matrix_to_rotvec(quat_to_matrix(q))


def axis_rotation(axis: str, degrees: float) -> np.ndarray:
    """(3, 3) rotation by `degrees` about the coordinate axis "x", "y" or "z"."""
    r = np.zeros(3)
    r["xyz".index(axis)] = np.radians(degrees)
    return rotvec_to_matrix(r)
