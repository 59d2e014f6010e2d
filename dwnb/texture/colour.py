"""Colour science for the texture stage: sRGB <-> CIELAB (D65) and the CIEDE2000
colour difference, the measure of the texture's accuracy (docs/texture.md).

A CIEDE2000 difference of about 1 is the smallest a trained eye sees side by side;
2-5 reads as the same fabric in a different light; above 10 as another colour.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from dwnb.image import linear_to_srgb, srgb_to_linear

__all__ = ["srgb_to_linear", "linear_to_srgb", "srgb_to_lab", "delta_e_2000"]

# D65 white, XYZ with Y = 1
_WHITE = np.array([0.95047, 1.0, 1.08883])
_RGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                        [0.2126729, 0.7151522, 0.0721750],
                        [0.0193339, 0.1191920, 0.9503041]])


def _unit_rgb(rgb: ArrayLike) -> np.ndarray:
    a = np.asarray(rgb)
    if a.shape[-1:] != (3,):
        raise ValueError(f"rgb: expected (..., 3) colours, got shape {a.shape}")
    if a.dtype == np.uint8:
        return a.astype(np.float64) / 255.0
    a = a.astype(np.float64)
    if not np.isfinite(a).all():
        raise ValueError("rgb: colours must be finite")
    return np.clip(a, 0.0, 1.0)


def srgb_to_lab(rgb: ArrayLike) -> np.ndarray:
    """(..., 3) CIELAB (L in [0, 100]) of sRGB colours: uint8, or floats in [0, 1]."""
    xyz = srgb_to_linear(_unit_rgb(rgb)) @ _RGB_TO_XYZ.T / _WHITE
    eps, kappa = 216 / 24389, 24389 / 27
    f = np.where(xyz > eps, np.cbrt(xyz), (kappa * xyz + 16) / 116)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], axis=-1)


def delta_e_2000(lab1: ArrayLike, lab2: ArrayLike) -> np.ndarray:
    """(...,) CIEDE2000 differences between CIELAB colours (..., 3), broadcast
    (Sharma, Wu and Dalal 2005, with kL = kC = kH = 1)."""
    a = np.asarray(lab1, dtype=np.float64)
    b = np.asarray(lab2, dtype=np.float64)
    L1, a1, b1 = a[..., 0], a[..., 1], a[..., 2]
    L2, a2, b2 = b[..., 0], b[..., 1], b[..., 2]
    C1, C2 = np.hypot(a1, b1), np.hypot(a2, b2)
    Cm7 = ((C1 + C2) / 2) ** 7
    G = 0.5 * (1 - np.sqrt(Cm7 / (Cm7 + 25.0 ** 7)))
    a1p, a2p = (1 + G) * a1, (1 + G) * a2
    C1p, C2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360
    zero = (C1p * C2p) == 0
    dL = L2 - L1
    dC = C2p - C1p
    dh = h2p - h1p
    dh = np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh))
    dh = np.where(zero, 0.0, dh)
    dH = 2 * np.sqrt(C1p * C2p) * np.sin(np.radians(dh) / 2)
    Lm = (L1 + L2) / 2
    Cm = (C1p + C2p) / 2
    hsum = h1p + h2p
    hm = np.where(np.abs(h1p - h2p) > 180, np.where(hsum < 360, (hsum + 360) / 2, (hsum - 360) / 2), hsum / 2)
    hm = np.where(zero, hsum, hm)
    T = (1 - 0.17 * np.cos(np.radians(hm - 30)) + 0.24 * np.cos(np.radians(2 * hm))
         + 0.32 * np.cos(np.radians(3 * hm + 6)) - 0.20 * np.cos(np.radians(4 * hm - 63)))
    dtheta = 30 * np.exp(-(((hm - 275) / 25) ** 2))
    Cm7p = Cm ** 7
    RC = 2 * np.sqrt(Cm7p / (Cm7p + 25.0 ** 7))
    SL = 1 + 0.015 * (Lm - 50) ** 2 / np.sqrt(20 + (Lm - 50) ** 2)
    SC = 1 + 0.045 * Cm
    SH = 1 + 0.015 * Cm * T
    RT = -np.sin(np.radians(2 * dtheta)) * RC
    tL, tC, tH = dL / SL, dC / SC, dH / SH
    return np.sqrt(tL ** 2 + tC ** 2 + tH ** 2 + RT * tC * tH)
