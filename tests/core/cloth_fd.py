"""Finite-difference helpers shared by the cloth tests (central differences)."""
from __future__ import annotations

import numpy as np


def fd_gradient(f, x: np.ndarray, h: float) -> np.ndarray:
    """Central-difference gradient of scalar f at x (any shape), flattened."""
    x = np.asarray(x, dtype=np.float64)
    flat = x.ravel()
    g = np.zeros(flat.size)
    for i in range(flat.size):
        xp = flat.copy(); xp[i] += h
        xm = flat.copy(); xm[i] -= h
        g[i] = (f(xp.reshape(x.shape)) - f(xm.reshape(x.shape))) / (2 * h)
    return g


def fd_jacobian(grad, x: np.ndarray, h: float) -> np.ndarray:
    """Central-difference Jacobian of the vector function grad at x: the Hessian when grad is a gradient."""
    x = np.asarray(x, dtype=np.float64)
    flat = x.ravel()
    cols = []
    for i in range(flat.size):
        xp = flat.copy(); xp[i] += h
        xm = flat.copy(); xm[i] -= h
        cols.append((np.asarray(grad(xp.reshape(x.shape))) - np.asarray(grad(xm.reshape(x.shape)))) / (2 * h))
    return np.array(cols).T


def relative_error(a, b) -> float:
    a = np.asarray(a, dtype=np.float64).ravel()
    b = np.asarray(b, dtype=np.float64).ravel()
    scale = max(np.linalg.norm(a), np.linalg.norm(b))
    if scale == 0:
        return 0.0
    return float(np.linalg.norm(a - b) / scale)
