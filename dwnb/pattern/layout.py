"""A flat, true-to-scale layout of a pattern's panels, and seam-allowance outlines.

Every exporter (SVG, PNG, DXF, PDF) draws the same :class:`Layout`: the panels
side by side in rows on one sheet, each in its own frame moved by a translation
only (never rotated or mirrored, so the export shows the pattern's own
coordinates), ``gap`` cm apart so that no two panels (with their seam allowance)
overlap. The sheet is in cm with y up, its lower-left corner at (0, 0); the first
row of panels is at the top.

The seam allowance is the panel's outline offset outward by a distance (cm):
each segment moves along its outward normal, corners are mitred, a miter longer
than ``miter_limit`` times the distance is clipped (so the allowance is never
narrower than asked), and the loops that offsetting creates at concave corners
and narrow gaps are cut away.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dwnb.pattern.flatten import flatten_outline, panel_bounds
from dwnb.pattern.panel import Panel
from dwnb.pattern.pattern import Pattern

__all__ = ["Layout", "PlacedPanel", "layout_pattern", "offset_polygon", "seam_allowance_outline",
           "check_seam_allowance"]

# The outline that the seam allowance offsets is flattened to within this many
# cm of the true curves: 1% of the narrowest allowance anyone sews (2 mm).
_ALLOWANCE_TOLERANCE = 0.002


def check_seam_allowance(seam_allowance: object) -> float | None:
    """``seam_allowance`` as a positive float (cm), or None for none; raise ValueError otherwise."""
    if seam_allowance is None:
        return None
    if isinstance(seam_allowance, bool) or not isinstance(seam_allowance, (int, float, np.floating, np.integer)):
        raise ValueError(f"seam_allowance: must be a number of cm or None, got {seam_allowance!r}")
    value = float(seam_allowance)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"seam_allowance: must be a positive number of cm, got {seam_allowance!r}")
    return value


# --------------------------------------------------------------------------- offsetting
def _signed_area(p: np.ndarray) -> float:
    q = np.roll(p, -1, axis=0)
    return float(0.5 * np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def _crossings(p: np.ndarray) -> list[tuple[int, int, np.ndarray]]:
    """Proper crossings (i, j, point), i < j, between non-adjacent segments
    p[i]-p[i+1] and p[j]-p[j+1] of the closed polyline p (n, 2)."""
    n = len(p)
    a, b = p, np.roll(p, -1, axis=0)
    d = b - a
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    found = []
    chunk = 256
    for s in range(0, n, chunk):
        i = np.arange(s, min(s + chunk, n))
        # bounding-box overlap first: cheap, and rules out nearly every pair
        near = ((lo[i, None, 0] <= hi[None, :, 0]) & (lo[None, :, 0] <= hi[i, None, 0])
                & (lo[i, None, 1] <= hi[None, :, 1]) & (lo[None, :, 1] <= hi[i, None, 1]))
        jj = np.arange(n)[None, :]
        near &= (jj > i[:, None] + 1) & ~((i[:, None] == 0) & (jj == n - 1))
        ii, jj = np.nonzero(near)
        if len(ii) == 0:
            continue
        ii = i[ii]
        di, dj = d[ii], d[jj]
        den = di[:, 0] * dj[:, 1] - di[:, 1] * dj[:, 0]
        w = a[jj] - a[ii]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * dj[:, 1] - w[:, 1] * dj[:, 0]) / den
            u = (w[:, 0] * di[:, 1] - w[:, 1] * di[:, 0]) / den
        ok = (den != 0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
        for k in np.nonzero(ok)[0]:
            found.append((int(ii[k]), int(jj[k]), a[ii[k]] + t[k] * di[k]))
    return found


def _remove_loops(p: np.ndarray) -> np.ndarray:
    """Cut the self-intersection loops out of the closed polyline p (n, 2): at each
    crossing keep the longer of the two parts, which for an outward offset is the
    outer boundary."""
    for _ in range(len(p)):
        found = _crossings(p)
        if not found:
            return p
        n = len(p)
        # The smallest loops first, as many as do not overlap, in one pass.
        found.sort(key=lambda c: min(c[1] - c[0], n - (c[1] - c[0])))
        i, j, x = found[0]
        if j - i > n - (j - i):  # the loop wraps round the start: keep p[i+1..j]
            p = np.vstack([[x], p[i + 1:j + 1]])
            continue
        keep = np.ones(n, dtype=bool)
        insert = {}
        taken = np.zeros(n, dtype=bool)
        for i, j, x in found:
            if j - i > n - (j - i) or taken[i:j + 1].any():
                continue
            taken[i:j + 1] = True
            keep[i + 1:j + 1] = False
            insert[i] = x
        rows = []
        for k in range(n):
            if keep[k]:
                rows.append(p[k])
            if k in insert:
                rows.append(insert[k])
        p = np.array(rows)
    raise RuntimeError("offset outline: loop removal did not converge")


def offset_polygon(points: np.ndarray, distance: float, miter_limit: float = 4.0) -> np.ndarray:
    """The closed polygon ``points`` (n, 2), either orientation, offset outward by
    ``distance`` (> 0, same units), as a closed (m, 2) polygon (no repeated first
    point) in the same orientation.

    Corners are mitred; where the miter point would lie more than
    ``miter_limit * distance`` from its corner the miter is clipped there, so
    every point of the result is at least ``distance`` from the polygon.
    """
    distance = float(distance)
    if not distance > 0:
        raise ValueError(f"distance: must be positive, got {distance}")
    if not miter_limit >= 1:
        raise ValueError(f"miter_limit: must be at least 1, got {miter_limit}")
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points: expected shape (n, 2), got {p.shape}")
    keep = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1) > 1e-9 * max(1.0, np.abs(p).max())
    p = p[keep]
    # Collinear points (the samples along a straight edge) would offset to points
    # that double back past a concave corner's miter without crossing anything.
    for _ in range(len(p)):
        e0 = p - np.roll(p, 1, axis=0)
        e1 = np.roll(p, -1, axis=0) - p
        cross = e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]
        inline = (np.abs(cross) <= 1e-12 * np.linalg.norm(e0, axis=1) * np.linalg.norm(e1, axis=1)) \
            & ((e0 * e1).sum(1) > 0)
        if not inline.any() or len(p) - inline.sum() < 3:
            break
        p = p[~inline]
    if len(p) < 3:
        raise ValueError(f"points: need at least 3 distinct points, got {len(p)}")
    area = _signed_area(p)
    if area == 0:
        raise ValueError("points: the polygon encloses no area")
    side = 1.0 if area > 0 else -1.0  # outward is to the right of a counter-clockwise outline
    u = np.roll(p, -1, axis=0) - p
    u /= np.linalg.norm(u, axis=1)[:, None]  # u[i]: direction of segment i -> i+1
    normal = side * np.stack([u[:, 1], -u[:, 0]], axis=1)
    limit = miter_limit * distance
    out = []
    for i in range(len(p)):
        v, u0, u1, n0, n1 = p[i], u[i - 1], u[i], normal[i - 1], normal[i]
        c = float(n0 @ n1)
        miter_len = distance / math.sqrt((1 + c) / 2) if c > -1 + 1e-12 else math.inf
        if miter_len <= limit:
            out.append(v + distance * (n0 + n1) / (1 + c))
            continue
        convex = side * (u0[0] * u1[1] - u0[1] * u1[0]) > 0 or c <= -1 + 1e-12
        if not convex:  # the two offset segments cross; _remove_loops keeps the crossing point
            out += [v + distance * n0, v + distance * n1]
            continue
        b = n0 + n1
        b = u0 if np.linalg.norm(b) < 1e-12 else b / np.linalg.norm(b)
        # clip line: points q with (q - v) . b = limit, on each of the two offset lines
        t0 = (limit - distance * float(n0 @ b)) / float(u0 @ b)
        t1 = (limit - distance * float(n1 @ b)) / float(-(u1 @ b))
        out += [v + distance * n0 + t0 * u0, v + distance * n1 - t1 * u1]
    return _remove_loops(np.array(out))


def seam_allowance_outline(panel: Panel, seam_allowance: float, miter_limit: float = 4.0,
                           tolerance: float = _ALLOWANCE_TOLERANCE) -> np.ndarray:
    """The panel's cutting line: its outline offset outward by ``seam_allowance`` cm,
    as a closed (m, 2) polygon in the panel's frame (cm), offset from the outline
    flattened to within ``tolerance`` cm."""
    distance = check_seam_allowance(seam_allowance)
    if distance is None:
        raise ValueError("seam_allowance: must be a positive number of cm, got None")
    try:
        return offset_polygon(flatten_outline(panel, tolerance), distance, miter_limit)
    except ValueError as exc:
        raise ValueError(f"panel {panel.name!r}: cannot offset the outline ({exc})") from None


# --------------------------------------------------------------------------- the layout
@dataclass(frozen=True, eq=False)
class PlacedPanel:
    """One panel on the sheet: sheet point = panel point + ``offset``.

    offset     (2,) cm translation from the panel's frame to the sheet
    bounds     (2, 2) cm [[xmin, ymin], [xmax, ymax]] of the outline on the sheet (exact)
    allowance  (m, 2) cm closed seam-allowance polygon on the sheet, or None
    extent     (2, 2) cm bounds of everything drawn for the panel (outline and allowance)
    """

    name: str
    panel: Panel
    offset: np.ndarray
    bounds: np.ndarray
    allowance: np.ndarray | None
    extent: np.ndarray

    def to_sheet(self, points: ArrayLike) -> np.ndarray:
        """Panel-frame points (..., 2) cm to sheet coordinates (..., 2) cm."""
        return np.asarray(points, dtype=float) + self.offset


@dataclass(frozen=True, eq=False)
class Layout:
    """The panels on one sheet of ``size`` (2,) = (width, height) cm, y up.

    panels          panel name -> PlacedPanel, in the pattern's panel order
    seam_allowance  cm, or None when no allowance is drawn
    """

    pattern: Pattern
    panels: dict[str, PlacedPanel]
    size: np.ndarray
    gap: float
    margin: float
    seam_allowance: float | None

    @property
    def width(self) -> float:
        return float(self.size[0])

    @property
    def height(self) -> float:
        return float(self.size[1])


def layout_pattern(pattern: Pattern, seam_allowance: float | None = None, gap: float = 4.0,
                   margin: float = 2.0, row_width: float | None = None, miter_limit: float = 4.0) -> Layout:
    """Place the panels of ``pattern`` in rows, in panel order, left to right and
    top to bottom, ``gap`` cm apart and ``margin`` cm from the sheet's border.

    A row is filled up to ``row_width`` cm (default: about 1.5 times the side of
    a square holding all the panels, at least the widest panel), so the sheet
    comes out roughly landscape. With ``seam_allowance`` (cm) the allowance
    polygons are computed and the gaps are measured between them.
    """
    seam_allowance = check_seam_allowance(seam_allowance)
    for what, value in (("gap", gap), ("margin", margin)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f"{what}: must be a non-negative number of cm, got {value!r}")
    if not pattern.panels:
        raise ValueError(f"pattern {pattern.name!r}: has no panels to lay out")
    own = {}  # name -> (bounds, allowance, extent), all in the panel's frame
    for name, panel in pattern.panels.items():
        bounds = panel_bounds(panel)
        allowance = None
        extent = bounds
        if seam_allowance is not None:
            allowance = seam_allowance_outline(panel, seam_allowance, miter_limit)
            extent = np.stack([np.minimum(bounds[0], allowance.min(0)), np.maximum(bounds[1], allowance.max(0))])
        own[name] = (bounds, allowance, extent)
    sizes = {name: e[1] - e[0] for name, (_, _, e) in own.items()}
    widest = max(s[0] for s in sizes.values())
    if row_width is None:
        row_width = max(widest, 1.5 * math.sqrt(sum(float(s[0] * s[1]) for s in sizes.values())))
    elif not row_width >= widest:
        raise ValueError(f"row_width: {row_width!r} cm is narrower than the widest panel ({widest:.1f} cm)")

    rows: list[list[str]] = [[]]
    x = 0.0
    for name, s in sizes.items():
        if rows[-1] and x + s[0] > row_width + 1e-9:
            rows.append([])
            x = 0.0
        rows[-1].append(name)
        x += s[0] + gap
    row_heights = [max(sizes[n][1] for n in row) for row in rows]
    height = 2 * margin + sum(row_heights) + gap * (len(rows) - 1)
    width = 2 * margin + max(sum(sizes[n][0] for n in row) + gap * (len(row) - 1) for row in rows)

    placed = {}
    top = height - margin
    for row, row_h in zip(rows, row_heights):
        x = margin
        for name in row:
            bounds, allowance, extent = own[name]
            offset = np.array([x - extent[0, 0], top - extent[1, 1]])  # panels hang from the row's top
            placed[name] = PlacedPanel(
                name=name, panel=pattern.panels[name], offset=offset, bounds=bounds + offset,
                allowance=None if allowance is None else allowance + offset, extent=extent + offset)
            x += sizes[name][0] + gap
        top -= row_h + gap
    return Layout(pattern=pattern, panels=placed, size=np.array([width, height]), gap=float(gap),
                  margin=float(margin), seam_allowance=seam_allowance)
