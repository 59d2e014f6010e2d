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
from dwnb.core.proximity import ProximityScene
from dwnb.core.render import default_lights
from dwnb.drape.glb import vertex_normals

__all__ = ["SHADING_MODES", "estimate_shading", "renderer_irradiance", "vertex_occlusion", "DEFAULT_AMBIENT"]

SHADING_MODES = ("fit", "renderer", "none")
DEFAULT_AMBIENT = 0.25      # dwnb.core.render.render's default
_MIN_FIT_TEXELS = 200
AO_RADIUS_M = 0.05   # as far as folds and the body shade a garment
AO_RAYS = 24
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


def vertex_occlusion(vertices: np.ndarray, faces: np.ndarray, scene: ProximityScene, radius: float = AO_RADIUS_M,
                     rays: int = AO_RAYS) -> tuple[np.ndarray, np.ndarray]:
    """(#V,) ambient occlusion in [0, 1] (1: open) on each side of a cloth mesh's vertices
    (along its vertex normals, then against them): ``rays`` cosine-distributed directions
    cast through ``scene`` (a ProximityScene of everything around), each hit within
    ``radius`` occluding by how near it is."""
    V = np.asarray(vertices, dtype=np.float64)
    vn = vertex_normals(V, faces)
    # a fixed set of cosine-weighted directions about +z (a Fibonacci spiral on the disc)
    k = np.arange(rays) + 0.5
    r, phi = np.sqrt(k / rays), k * np.pi * (3 - np.sqrt(5))
    local = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(1 - r * r, 0))])
    out = []
    for side in (1.0, -1.0):
        n = side * vn
        # an orthonormal frame per vertex: t, b, n
        helper = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
        t = np.cross(helper, n)
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-30)
        b = np.cross(n, t)
        dirs = (local[None, :, 0:1] * t[:, None] + local[None, :, 1:2] * b[:, None] + local[None, :, 2:3] * n[:, None])
        origins = np.repeat(V + 1.5e-3 * n, rays, axis=0)
        hits = scene.ray_cast(origins, dirs.reshape(-1, 3), tmax=radius)
        near = np.where(hits.hit, 1.0 - hits.distances / radius, 0.0).reshape(len(V), rays)
        out.append(1.0 - near.mean(1))
    return out[0], out[1]


def estimate_shading(colours: np.ndarray, normals: np.ndarray, camera: Camera, mode: str = "fit",
                     occlusion: np.ndarray | None = None) -> np.ndarray:
    """(k,) the shading to divide the photo's colours (k, 3) in [0, 1] by, for
    surface points with unit ``normals`` (k, 3) turned towards the camera and, where
    given, their ambient ``occlusion`` (k,) in [0, 1] (1: open). The fit decides how
    much the occlusion darkens the photo (a factor 1 - s (1 - occlusion), s in [0, 1])."""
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
    ao = np.ones(k) if occlusion is None else np.clip(np.asarray(occlusion, dtype=np.float64), 0.05, 1)
    trials = []
    for strength in (0.0, 0.25, 0.5, 0.75, 1.0) if occlusion is not None else (0.0,):
        dark = 1 - strength * (1 - ao)
        fit = _robust_fit(A, y / dark)
        trials.append((float(np.median(np.abs(y - dark * (A @ fit)))), strength, fit, dark))
    _, _, fit, dark = min(trials, key=lambda t: (t[0], t[1]))
    a, b = float(fit[0]), fit[1:]
    peak = a + np.linalg.norm(b)
    s = a + normals @ b
    if a <= 0 or peak <= 0 or np.median(s) < 0.1 * peak:
        return np.maximum(prior, 0.05)
    s = np.maximum(s, 0.1 * peak)
    return s * (np.median(prior) / np.median(s)) * dark
