"""Removing the photo's shading, as far as the renderer's own shading model allows.

dwnb's renderer colours a surface ``albedo * (ambient + sum_l c_l max(0, n . l))``
(``cpp/render/shading.cpp``). A photo's lights are unknown, so the stage fits that
model's linear part to the photo: the luminance of the seen texels against their
normals, ``Y = a + b . n`` (a robust least-squares fit over thousands of texels, so
that a print's own light and dark parts average out). The fit gives the shading's
shape; its level (which a single photo cannot tell apart from the fabric's
lightness) is the renderer's: the fitted shading has, over the seen texels, the
median that dwnb's default lights (``dwnb.core.render.default_lights``) give
them. The colours are then divided by it, and clamped.

Where the photo gives too few texels for a fit, or the fit is not a plausible
light (negative ambient, shading under a tenth of its peak), the default lights'
shading itself is used.
"""
from __future__ import annotations

import numpy as np

from dwnb.core.camera import Camera
from dwnb.core.render import default_lights

__all__ = ["SHADING_MODES", "estimate_shading", "renderer_irradiance", "DEFAULT_AMBIENT"]

SHADING_MODES = ("fit", "renderer", "none")
DEFAULT_AMBIENT = 0.25      # dwnb.core.render.render's default
_MIN_FIT_TEXELS = 200
_LUMA = np.array([0.2126, 0.7152, 0.0722])


def renderer_irradiance(normals: np.ndarray, camera: Camera, ambient: float = DEFAULT_AMBIENT) -> np.ndarray:
    """(k,) the irradiance dwnb's renderer gives normals (k, 3) under its default lights."""
    e = np.full(len(normals), float(ambient))
    for light in default_lights(camera):
        d = np.asarray(light.direction, dtype=np.float64)
        e += np.clip(normals @ d, 0, None) * float(np.mean(light.color))
    return e


def _robust_fit(A: np.ndarray, y: np.ndarray, iterations: int = 4) -> np.ndarray:
    """Least squares with Huber weights (scale from the median absolute residual)."""
    w = np.ones(len(y))
    x = np.zeros(A.shape[1])
    for _ in range(iterations):
        sw = np.sqrt(w)
        x = np.linalg.lstsq(A * sw[:, None], y * sw, rcond=None)[0]
        r = y - A @ x
        s = 1.4826 * np.median(np.abs(r)) + 1e-9
        t = np.abs(r) / (1.345 * s)
        w = np.where(t <= 1, 1.0, 1.0 / np.maximum(t, 1e-12))
    return x


def estimate_shading(colours: np.ndarray, normals: np.ndarray, camera: Camera, mode: str = "fit") -> np.ndarray:
    """(k,) the shading to divide the photo's colours (k, 3) in [0, 1] by, for
    surface points with unit ``normals`` (k, 3) turned towards the camera."""
    if mode not in SHADING_MODES:
        raise ValueError(f"mode: expected one of {', '.join(SHADING_MODES)}, got {mode!r}")
    k = len(colours)
    if mode == "none" or k == 0:
        return np.ones(k)
    prior = renderer_irradiance(normals, camera)
    if mode == "renderer" or k < _MIN_FIT_TEXELS:
        return np.maximum(prior, 0.05)
    y = np.asarray(colours, dtype=np.float64) @ _LUMA
    A = np.column_stack([np.ones(k), normals])
    fit = _robust_fit(A, y)
    a, b = float(fit[0]), fit[1:]
    peak = a + np.linalg.norm(b)
    s = a + normals @ b
    if a <= 0 or peak <= 0 or np.median(s) < 0.1 * peak:
        return np.maximum(prior, 0.05)
    s = np.maximum(s, 0.1 * peak)
    return s * (np.median(prior) / np.median(s))
