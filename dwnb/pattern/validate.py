"""Validation: everything that makes a pattern unusable, each problem located by
panel and edge. Stitched edges of different lengths are not a problem (gathers
are intentional); ``Pattern.seams()`` reports the ratios."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier
from dwnb.pattern.errors import PatternError
from dwnb.pattern.limits import MAX_COORDINATE_CM, MAX_EDGES_PER_PANEL, MAX_OUTLINE_CM, MAX_PANELS
from dwnb.pattern.panel import Panel

if TYPE_CHECKING:
    from dwnb.pattern.pattern import Pattern

__all__ = ["find_problems", "outline_self_intersections"]

_ZERO_LENGTH = 1e-9  # cm
# The most outline samples the crossing test takes before it samples more coarsely
# (an outline over 20 m at the default 0.5 cm; the shipped ones are at most 4.3 m).
_MAX_CROSSING_SAMPLES = 4000


def _finite(values) -> bool:
    return bool(np.all(np.isfinite(np.asarray(values, dtype=float))))


def _curve_values(curve) -> list[float]:
    if isinstance(curve, QuadraticBezier):
        return list(curve.control)
    if isinstance(curve, CubicBezier):
        return list(curve.control1) + list(curve.control2)
    if isinstance(curve, CircleArc):
        return [curve.radius]
    return []


def _panel_problems(panel: Panel) -> list[PatternError]:
    out: list[PatternError] = []
    name = panel.name
    for i, v in enumerate(panel.vertices):
        if not _finite(v):
            out.append(PatternError(f"vertex {i} is not finite: {v.tolist()}", name))
    if not _finite(panel.rotation):
        out.append(PatternError(f"rotation is not finite: {panel.rotation.tolist()}", name))
    if not _finite(panel.translation):
        out.append(PatternError(f"translation is not finite: {panel.translation.tolist()}", name))
    too_large = _size_problems(panel)
    if too_large:
        return out + too_large
    n = len(panel.edges)
    if n < 2:
        out.append(PatternError(f"an outline needs at least 2 edges, got {n}", name))
        return out
    nv = len(panel.vertices)
    for i, e in enumerate(panel.edges):
        if not (0 <= e.start < nv and 0 <= e.end < nv):
            out.append(PatternError(f"endpoints {e.start, e.end} are not vertex ids (panel has {nv})", name, i))
            return out
        if not _finite(_curve_values(e.curve)):
            out.append(PatternError(f"curvature is not finite: {e.curve}", name, i))
    if out:
        return out
    for i, e in enumerate(panel.edges):
        nxt = panel.edges[(i + 1) % n]
        if e.end != nxt.start:
            out.append(PatternError(
                f"open loop: edge {i} ends at vertex {e.end} but edge {(i + 1) % n} starts at vertex {nxt.start}",
                name, i))
    for i, e in enumerate(panel.edges):
        p0, p1 = panel.endpoints(i)
        chord = float(np.linalg.norm(p1 - p0))
        if chord < _ZERO_LENGTH:
            out.append(PatternError(f"zero-length edge (vertices {e.start} and {e.end} coincide)", name, i))
        elif isinstance(e.curve, CircleArc):
            if not e.curve.radius > 0:
                out.append(PatternError(f"circle radius must be positive, got {e.curve.radius}", name, i))
            elif e.curve.radius < chord / 2 * (1 - 1e-6):
                out.append(PatternError(
                    f"circle radius {e.curve.radius:.4g} cm is less than half the chord ({chord / 2:.4g} cm)",
                    name, i))
    if out:
        return out
    with np.errstate(over="ignore", invalid="ignore"):
        outline = float(np.sum(panel.edge_lengths()))
    if not outline <= MAX_OUTLINE_CM:
        out.append(PatternError(f"the outline is {outline:.6g} cm long, the limit is {MAX_OUTLINE_CM:g} cm", name))
        return out
    crossings = outline_self_intersections(panel)
    if crossings:
        i, j = crossings[0]
        what = f"edge {i} crosses itself" if i == j else f"edge {i} crosses edge {j}"
        out.append(PatternError(f"self-intersecting outline ({what})", name, i))
    elif abs(panel.signed_area(spacing=0.5)) < 1e-9:
        out.append(PatternError("the outline encloses no area", name))
    return out


def _size_problems(panel: Panel) -> list[PatternError]:
    """The panel's coordinates, translation, circle radii and edge count over the limits
    (dwnb.pattern.limits), checked before anything is sampled."""
    out: list[PatternError] = []
    name = panel.name
    if len(panel.edges) > MAX_EDGES_PER_PANEL:
        out.append(PatternError(f"{len(panel.edges)} edges, the limit is {MAX_EDGES_PER_PANEL}", name))
    if len(panel.vertices):
        far = np.abs(panel.vertices).max(axis=1)
        for i in np.nonzero(np.isfinite(far) & (far > MAX_COORDINATE_CM))[0][:3]:
            out.append(PatternError(f"vertex {int(i)} is {far[i]:.6g} cm from the panel's origin, the limit is "
                                    f"{MAX_COORDINATE_CM:g} cm", name))
    if np.isfinite(panel.translation).all() and np.abs(panel.translation).max() > MAX_COORDINATE_CM:
        out.append(PatternError(f"translation {panel.translation.tolist()} is over the limit of "
                                f"{MAX_COORDINATE_CM:g} cm", name))
    for i, e in enumerate(panel.edges):
        if isinstance(e.curve, CircleArc) and math.isfinite(e.curve.radius) and abs(e.curve.radius) > MAX_COORDINATE_CM:
            out.append(PatternError(f"circle radius {e.curve.radius:.6g} cm is over the limit of "
                                    f"{MAX_COORDINATE_CM:g} cm", name, i))
    return out


def outline_self_intersections(panel: Panel, spacing: float = 0.5) -> list[tuple[int, int]]:
    """Pairs (i, j), i <= j, of edges whose sampled outline segments cross. The outline
    is sampled every ``spacing`` cm, coarser on an outline so long that this would take
    more than _MAX_CROSSING_SAMPLES points (the test is quadratic in them: a 100 m
    outline at 0.5 cm took seconds, 128 such panels minutes)."""
    lengths = [panel.edge_length(i) for i in range(len(panel.edges))]
    spacing = max(spacing, float(sum(lengths)) / _MAX_CROSSING_SAMPLES)
    pts, owner = [], []
    for i in range(len(panel.edges)):
        length = lengths[i]
        curved = type(panel.edges[i].curve).__name__ != "Straight"
        n = max(16 if curved else 1, math.ceil(length / spacing))
        n = min(n, 2000)
        s = panel.sample_edge(i, n)[:-1]
        pts.append(s)
        owner.append(np.full(len(s), i))
    a = np.concatenate(pts)
    seg_owner = np.concatenate(owner)
    b = np.roll(a, -1, axis=0)
    m = len(a)
    found: set[tuple[int, int]] = set()
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    for start in range(0, m, 256):
        sl = slice(start, min(start + 256, m))
        # bounding-box prefilter
        overlap = ((lo[sl, None, 0] <= hi[None, :, 0]) & (lo[None, :, 0] <= hi[sl, None, 0])
                   & (lo[sl, None, 1] <= hi[None, :, 1]) & (lo[None, :, 1] <= hi[sl, None, 1]))
        idx_i = np.arange(sl.start, sl.stop)[:, None]
        idx_j = np.arange(m)[None, :]
        gap = np.abs(idx_i - idx_j)
        overlap &= (idx_j > idx_i) & (gap != 1) & (gap != m - 1)
        ii, jj = np.nonzero(overlap)
        if len(ii) == 0:
            continue
        ii += sl.start
        p, r = a[ii], b[ii] - a[ii]
        q, s = a[jj], b[jj] - a[jj]

        def cross(u, v):
            return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

        d1 = cross(r, q - p)
        d2 = cross(r, q + s - p)
        d3 = cross(s, p - q)
        d4 = cross(s, p + r - q)
        hit = (d1 * d2 < 0) & (d3 * d4 < 0)
        for x, y in zip(ii[hit], jj[hit]):
            e1, e2 = int(seg_owner[x]), int(seg_owner[y])
            found.add((min(e1, e2), max(e1, e2)))
    return sorted(found)


def find_problems(pattern: Pattern) -> list[PatternError]:
    out: list[PatternError] = []
    if len(pattern.panels) > MAX_PANELS:
        out.append(PatternError(f"{len(pattern.panels)} panels, the limit is {MAX_PANELS}"))
    for panel in pattern.panels.values():
        out.extend(_panel_problems(panel))
    used: dict[tuple[str, int], int] = {}
    for k, s in enumerate(pattern.stitches):
        for ref in s.refs:
            if ref.panel not in pattern.panels:
                out.append(PatternError(f"stitch {k} names panel {ref.panel!r}, which does not exist",
                                        ref.panel, ref.edge))
                continue
            n = len(pattern.panels[ref.panel].edges)
            if not 0 <= ref.edge < n:
                out.append(PatternError(f"stitch {k} names edge {ref.edge}, which does not exist "
                                        f"(the panel has edges 0..{n - 1})", ref.panel, ref.edge))
                continue
            key = (ref.panel, ref.edge)
            if key in used and used[key] != k:
                out.append(PatternError(f"edge is in two stitches ({used[key]} and {k})", ref.panel, ref.edge))
            elif key in used:
                out.append(PatternError(f"stitch {k} sews the edge to itself", ref.panel, ref.edge))
            else:
                used[key] = k
    return out
