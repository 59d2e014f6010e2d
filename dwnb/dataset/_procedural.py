"""Small procedural-texture kernels shared by the looks (fabrics, hair) and the photo
finishing (backgrounds): integer hashing, value noise, box-filtered stripes, colours.

Everything is a pure function of its arguments: the randomness of a texture lives
in a seed drawn once from the caller's Generator, and the hash turns (seed, lattice
cell) into the same number wherever and in whatever order it is evaluated, so a
texture can be baked in chunks or sampled at any points.
"""
from __future__ import annotations

import colorsys

import numpy as np

__all__ = ["hash01", "value_noise", "fbm", "band", "detail", "hsv", "smoothstep"]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


def _mix(z: np.ndarray) -> np.ndarray:
    # splitmix64's finaliser: every input bit reaches every output bit
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


def hash01(seed: int, *ints: np.ndarray) -> np.ndarray:
    """Uniform numbers in [0, 1), one per element of the broadcast integer arrays
    ``ints``, fixed by ``seed``: the same (seed, ints) always give the same number."""
    with np.errstate(over="ignore"):
        h = _mix(np.full(np.broadcast(*ints).shape if ints else (), np.uint64(seed % 2**64), np.uint64) * _GOLDEN
                 + np.uint64(1))
        for a in ints:
            h = _mix(h ^ (np.asarray(a).astype(np.int64).view(np.uint64) * _GOLDEN))
    return (h >> np.uint64(11)).astype(np.float64) * (1.0 / 2**53)


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((np.asarray(x, dtype=np.float64) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def value_noise(x: np.ndarray, y: np.ndarray, seed: int) -> np.ndarray:
    """Smooth noise in [0, 1] with one random value per unit lattice cell, at points
    (x, y) in lattice units (same shapes)."""
    xi, yi = np.floor(x), np.floor(y)
    fx, fy = x - xi, y - yi
    fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
    xi, yi = xi.astype(np.int64), yi.astype(np.int64)
    c00, c10 = hash01(seed, xi, yi), hash01(seed, xi + 1, yi)
    c01, c11 = hash01(seed, xi, yi + 1), hash01(seed, xi + 1, yi + 1)
    return (c00 * (1 - fx) + c10 * fx) * (1 - fy) + (c01 * (1 - fx) + c11 * fx) * fy


def fbm(x: np.ndarray, y: np.ndarray, seed: int, octaves: int = 3, footprint: float = 0.0) -> np.ndarray:
    """Fractal value noise in [0, 1] (octaves of halving cell size and weight) at (x, y)
    in units of the coarsest cell; octaves finer than two samples (``footprint``, in
    the same units) fade to their mean, so a baked texture does not alias."""
    total, weight, norm = np.zeros(np.shape(x)), 1.0, 0.0
    for k in range(octaves):
        scale = 2.0 ** k
        w = weight * detail(1.0 / scale, footprint)
        total = total + w * value_noise(x * scale, y * scale, seed + 7919 * k) + (weight - w) * 0.5
        norm += weight
        weight *= 0.5
    return total / norm


def detail(period: float, footprint: float) -> float:
    """How much of a structure of ``period`` survives sampling every ``footprint``
    (same units): 1 when a period spans 4 samples or more, 0 at 2 or fewer (past
    Nyquist the structure would alias, so it is replaced by its mean)."""
    if footprint <= 0:
        return 1.0
    return float(np.clip((period / footprint - 2.0) / 2.0, 0.0, 1.0))


def band(s: np.ndarray, period: float, duty: float, footprint: float) -> np.ndarray:
    """Box-filtered square wave: the fraction of [s - footprint/2, s + footprint/2]
    lying in the first ``duty`` of a period (the 'on' part of a stripe); footprint a
    number or an array like s. Exact for any
    period, so fine stripes turn into their mean instead of aliasing."""
    on = duty * period

    def integral(x):   # length of 'on' in [0, x]
        k = np.floor(x / period)
        return k * on + np.minimum(x - k * period, on)

    fp = np.maximum(footprint, 1e-6 * period)   # a scalar or one per sample
    return (integral(s + fp / 2) - integral(s - fp / 2)) / fp


def hsv(h: float, s: float, v: float) -> np.ndarray:
    """(3,) RGB in [0, 1] of a hue, saturation and value in [0, 1]."""
    return np.array(colorsys.hsv_to_rgb(h % 1.0, float(np.clip(s, 0, 1)), float(np.clip(v, 0, 1))))
