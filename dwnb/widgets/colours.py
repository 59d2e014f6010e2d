"""Colours shared by the 2D and 3D views, so a panel and a seam look the same in both.

Stitches keep the colours the pattern exports draw them in
(:func:`dwnb.pattern.marks.stitch_colour`); panels get light tints that stay
behind those strong stitch colours: the SVG fills each outline with its tint and
the 3D view paints each panel's triangles with it.
"""
from __future__ import annotations

import numpy as np

from dwnb.pattern.marks import stitch_colour

__all__ = ["PANEL_PALETTE", "panel_colour", "stitch_colour", "hex_to_rgb"]

# Tableau 20's light half, reordered so neighbouring panels (front, back, sleeves)
# differ in hue; light enough that black outlines and stitch colours stay readable.
PANEL_PALETTE = ("#aec7e8", "#ffbb78", "#98df8a", "#c5b0d5", "#ff9896",
                 "#9edae5", "#dbdb8d", "#f7b6d2", "#c49c94", "#c7c7c7")


def panel_colour(k: int) -> str:
    """Hex colour '#rrggbb' of the k-th panel (in the pattern's panel order)."""
    if k < 0:
        raise ValueError(f"k: panel index must be non-negative, got {k}")
    return PANEL_PALETTE[k % len(PANEL_PALETTE)]


def hex_to_rgb(colour: str) -> np.ndarray:
    """'#rrggbb' to a (3,) float array in [0, 1]."""
    text = colour.lstrip("#") if isinstance(colour, str) else ""
    if len(text) != 6 or any(c not in "0123456789abcdefABCDEF" for c in text):
        raise ValueError(f"colour: expected a hex colour like '#1f77b4', got {colour!r}")
    return np.array([int(text[i:i + 2], 16) for i in (0, 2, 4)], dtype=float) / 255.0
