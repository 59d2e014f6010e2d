"""What the drawn exports write on a pattern besides its outlines: where labels go,
which edges are sewn together, and in which colour.

Stitch k (0-based, in the pattern's stitch order) is labelled with a letter
(A, B, ..., Z, AA, AB, ...) so that it cannot be mistaken for an edge id (a
number); both of its edges are drawn in ``stitch_colour(k)``, a fixed palette
that cycles over the stitches. Text sizes and offsets are in cm on the sheet, so
the labels print at a readable size whatever the scale of the export.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dwnb.pattern.panel import Panel
from dwnb.pattern.pattern import Pattern
from dwnb.pattern.stitch import EdgeRef

__all__ = ["PALETTE", "EdgeAnchor", "edge_anchor", "edge_anchors", "fit_label", "panel_centre", "stitch_colour", "stitch_label",
           "stitches_by_edge", "OUTLINE_COLOUR", "ALLOWANCE_COLOUR", "EDGE_ID_COLOUR",
           "NAME_HEIGHT", "EDGE_ID_HEIGHT", "STITCH_LABEL_HEIGHT", "EDGE_ID_INSET", "EDGE_ID_SHIFT", "STITCH_LABEL_INSET",
           "NOTCH_LENGTH", "LINE_WIDTH", "STITCH_LINE_WIDTH"]

# Ten colours that stay apart from each other and from black on white paper
# (Tableau 10 without its grey, plus a dark teal).
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
           "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#005f5f")
OUTLINE_COLOUR = "#000000"
ALLOWANCE_COLOUR = "#555555"
EDGE_ID_COLOUR = "#777777"

# Sizes on the sheet (cm). A panel name 1.5 cm tall reads from a metre away on a
# cutting table; the edge ids and stitch letters sit inside the edge they name.
NAME_HEIGHT = 1.5
EDGE_ID_HEIGHT = 0.7
STITCH_LABEL_HEIGHT = 1.0
EDGE_ID_INSET = 0.9
EDGE_ID_SHIFT = 1.0  # along the edge, clear of the notch tick and the stitch letter
STITCH_LABEL_INSET = 2.0
NOTCH_LENGTH = 0.8
LINE_WIDTH = 0.05
STITCH_LINE_WIDTH = 0.15


def stitch_label(k: int) -> str:
    """Letter name of stitch k (0 -> 'A', 25 -> 'Z', 26 -> 'AA', ...)."""
    if k < 0:
        raise ValueError(f"k: stitch index must be non-negative, got {k}")
    out = ""
    k += 1
    while k:
        k, r = divmod(k - 1, 26)
        out = chr(ord("A") + r) + out
    return out


def stitch_colour(k: int) -> str:
    """Hex colour '#rrggbb' of stitch k."""
    return PALETTE[k % len(PALETTE)]


def stitches_by_edge(pattern: Pattern) -> dict[EdgeRef, list[int]]:
    """Edge -> indices of the stitches that sew it (usually one)."""
    out: dict[EdgeRef, list[int]] = {}
    for k, s in enumerate(pattern.stitches):
        for ref in s.refs:
            out.setdefault(ref, []).append(k)
    return out


@dataclass(frozen=True)
class EdgeAnchor:
    """Where an edge's marks go, in the panel's frame (cm).

    midpoint  (2,) the point halfway along the edge's arc length
    tangent   (2,) unit direction of the edge there
    inward    (2,) unit normal pointing into the panel
    """

    midpoint: np.ndarray
    tangent: np.ndarray
    inward: np.ndarray

    def inset(self, distance: float) -> np.ndarray:
        """(2,) the point ``distance`` cm inside the panel from the midpoint."""
        return self.midpoint + distance * self.inward

    def edge_id_position(self) -> np.ndarray:
        """(2,) where the edge's id goes: inside, a little along from the midpoint."""
        return self.inset(EDGE_ID_INSET) + EDGE_ID_SHIFT * self.tangent


def edge_anchor(panel: Panel, i: int, counter_clockwise: bool | None = None) -> EdgeAnchor:
    """The midpoint, tangent and inward normal of edge i of ``panel``; pass the
    panel's orientation when it is known (it costs an outline to find)."""
    if counter_clockwise is None:
        counter_clockwise = panel.is_counter_clockwise
    pts = panel.sample_edge(i, 16)
    mid = pts[8]
    t = pts[9] - pts[7]
    t = t / np.linalg.norm(t)
    left = np.array([-t[1], t[0]])
    return EdgeAnchor(midpoint=mid, tangent=t, inward=left if counter_clockwise else -left)


def edge_anchors(panel: Panel) -> list[EdgeAnchor]:
    """:func:`edge_anchor` of every edge of ``panel``, in edge order."""
    ccw = panel.is_counter_clockwise
    return [edge_anchor(panel, i, ccw) for i in range(len(panel.edges))]


# Box of a line of text, in multiples of its height: generous for Helvetica-like
# fonts (ezdxf boxes a capital up to 0.95 heights wide, a line 1.29 tall).
_TEXT_WIDTH = 1.0
_TEXT_TALL = 1.4


def fit_label(point: ArrayLike, text: str, height: float, bounds: np.ndarray) -> tuple[np.ndarray, float]:
    """Move the label ``text`` centred at ``point`` (2,) and ``height`` cm tall so
    that its box stays within ``bounds`` (2, 2) (the panel's), shrinking it when
    the panel is smaller than the label. Returns the new centre and height."""
    bounds = np.asarray(bounds, dtype=float)
    size = bounds[1] - bounds[0]
    box = np.array([_TEXT_WIDTH * max(len(text), 1), _TEXT_TALL])
    height = float(min(height, *(0.9 * size / box)))
    half = box * height / 2
    lo, hi = bounds[0] + half, bounds[1] - half
    return np.clip(np.asarray(point, dtype=float), lo, np.maximum(lo, hi)), height


def panel_centre(panel: Panel) -> np.ndarray:
    """(2,) the area centroid of the panel's outline (cm), where its name goes."""
    p = panel.outline(1.0)
    q = np.roll(p, -1, axis=0)
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    area = cross.sum() / 2
    if abs(area) < 1e-12:
        return p.mean(0)
    return ((p + q) * cross[:, None]).sum(0) / (6 * area)
