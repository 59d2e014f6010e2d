"""Edges as polylines within a tolerance, and the exact bounding box of a panel.

The exporters that cannot draw a curve natively (DXF for Beziers, PNG for
everything) flatten it here. Beziers are subdivided adaptively (de Casteljau)
until every control point of a piece lies within ``tolerance`` of the piece's
chord; the convex-hull property of Beziers then guarantees that the whole piece
of curve is within ``tolerance`` of that chord. Circle arcs are split into
equal angles whose sagitta is at most ``tolerance``.

All lengths are in the pattern's units (cm).
"""
from __future__ import annotations

import math

import numpy as np

from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight
from dwnb.pattern.panel import Panel

__all__ = ["split_bezier", "split_at_extrema", "flatten_bezier", "flatten_arc", "flatten_edge", "flatten_outline", "arc_quadrant_angles", "edge_bounds", "panel_bounds"]

# Depth cap of the subdivision: 2**30 pieces is far past any tolerance the
# exporters ask for, so reaching it means a degenerate curve, not a fine one.
_MAX_DEPTH = 30


def _distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each of the (k, 2) points to the segment a-b."""
    ab = b - a
    ll = float(ab @ ab)
    if ll == 0.0:
        return np.linalg.norm(points - a, axis=1)
    t = np.clip((points - a) @ ab / ll, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def split_bezier(nodes: np.ndarray, t: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """de Casteljau split of a Bezier control polygon (d+1, 2) at parameter t into
    the control polygons of its two halves."""
    nodes = np.asarray(nodes, dtype=float)
    left, right = [nodes[0]], [nodes[-1]]
    level = nodes
    while len(level) > 1:
        level = (1 - t) * level[:-1] + t * level[1:]
        left.append(level[0])
        right.append(level[-1])
    return np.array(left), np.array(right[::-1])


def split_at_extrema(nodes: np.ndarray) -> list[np.ndarray]:
    """A quadratic or cubic Bezier (d+1, 2) cut where x or y is extreme, as a list
    of control polygons in order; each piece is monotonic in x and in y, so the
    box of its two end points is its bounding box."""
    ts = np.unique(_bezier_extrema_t(np.asarray(nodes, dtype=float)))
    pieces, rest, done = [], np.asarray(nodes, dtype=float), 0.0
    for t in ts:
        local = (t - done) / (1 - done)
        if not 1e-9 < local < 1 - 1e-9:
            continue
        left, rest = split_bezier(rest, local)
        pieces.append(left)
        done = t
    return pieces + [rest]


def flatten_bezier(nodes: np.ndarray, tolerance: float) -> np.ndarray:
    """A Bezier of any degree, control polygon ``nodes`` (d+1, 2), as a polyline
    (k, 2) from its first to its last node whose distance to the curve is at most
    ``tolerance`` everywhere."""
    if tolerance <= 0:
        raise ValueError(f"tolerance: must be positive, got {tolerance}")
    nodes = np.asarray(nodes, dtype=float)
    out = [nodes[0]]
    stack = [(nodes, 0)]
    while stack:  # depth first, right half pushed first so pieces come out in order
        piece, depth = stack.pop()
        inner = piece[1:-1]
        flat = len(inner) == 0 or _distance_to_segment(inner, piece[0], piece[-1]).max() <= tolerance
        if flat or depth >= _MAX_DEPTH:
            out.append(piece[-1])
            continue
        left, right = split_bezier(piece)
        stack.append((right, depth + 1))
        stack.append((left, depth + 1))
    return np.array(out)


def flatten_arc(centre: np.ndarray, radius: float, start: float, sweep: float, tolerance: float) -> np.ndarray:
    """Circle arc (centre (2,), radius, start angle and signed sweep in radians) as
    (k, 2) points on the arc, equal angles apart, with chord sagitta <= tolerance."""
    if tolerance <= 0:
        raise ValueError(f"tolerance: must be positive, got {tolerance}")
    if tolerance >= radius:
        steps = max(1, math.ceil(abs(sweep) / math.pi))
    else:
        # sagitta of a chord spanning angle a is r (1 - cos(a / 2))
        max_angle = 2.0 * math.acos(1.0 - tolerance / radius)
        steps = max(1, math.ceil(abs(sweep) / max_angle))
    a = start + np.linspace(0.0, sweep, steps + 1)
    return centre + radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def flatten_edge(panel: Panel, i: int, tolerance: float = 0.01) -> np.ndarray:
    """Edge i of ``panel`` as a (k, 2) polyline (cm) within ``tolerance`` cm of the
    true curve; the first and last points are exactly the edge's endpoints."""
    p0, p1 = panel.endpoints(i)
    curve = panel.edges[i].curve
    if isinstance(curve, Straight):
        pts = np.stack([p0, p1])
    elif isinstance(curve, (QuadraticBezier, CubicBezier)):
        # cut at the extreme points first, so the polyline has the curve's exact box
        pieces = split_at_extrema(panel.edge_control_points(i))
        pts = np.vstack([pieces[0][:1]] + [flatten_bezier(c, tolerance)[1:] for c in pieces])
    elif isinstance(curve, CircleArc):
        pts = flatten_arc(*curve.geometry(p0, p1), tolerance)
    else:
        raise TypeError(f"panel {panel.name!r}, edge {i}: unknown curve type {type(curve).__name__}")
    pts = np.array(pts, dtype=float)
    pts[0], pts[-1] = p0, p1
    return pts


def flatten_outline(panel: Panel, tolerance: float = 0.01) -> np.ndarray:
    """The closed outline (n, 2) as a polyline within ``tolerance`` cm, without the
    repeated first point (like :meth:`Panel.outline`)."""
    parts = [flatten_edge(panel, i, tolerance)[:-1] for i in range(len(panel.edges))]
    return np.concatenate(parts) if parts else np.zeros((0, 2))


def _bezier_extrema_t(nodes: np.ndarray) -> np.ndarray:
    """Parameters in (0, 1) where a quadratic or cubic Bezier's x or y is extreme."""
    d = len(nodes) - 1
    diffs = d * np.diff(nodes, axis=0)  # control polygon of the derivative, degree d-1
    ts = []
    for axis in range(2):
        c = diffs[:, axis]
        if d == 2:  # derivative (1-t) c0 + t c1
            den = c[0] - c[1]
            if den != 0:
                ts.append(c[0] / den)
        else:  # (1-t)^2 c0 + 2t(1-t) c1 + t^2 c2 = A t^2 + B t + C
            a, b, cc = c[0] - 2 * c[1] + c[2], 2 * (c[1] - c[0]), c[0]
            if abs(a) < 1e-14 * max(abs(b), abs(cc), 1e-300):
                if b != 0:
                    ts.append(-cc / b)
            else:
                disc = b * b - 4 * a * cc
                if disc >= 0:
                    r = math.sqrt(disc)
                    ts += [(-b + r) / (2 * a), (-b - r) / (2 * a)]
    return np.array([t for t in ts if 0.0 < t < 1.0])


def arc_quadrant_angles(start: float, sweep: float) -> np.ndarray:
    """The multiples of 90 degrees strictly inside the arc from ``start`` over the
    signed ``sweep`` (radians), in the arc's direction: where x or y is extreme."""
    lo, hi = min(start, start + sweep), max(start, start + sweep)
    k = np.arange(math.floor(lo / (math.pi / 2)), math.ceil(hi / (math.pi / 2)) + 1)
    a = k * (math.pi / 2)
    a = a[(a > lo + 1e-12) & (a < hi - 1e-12)]
    return a if sweep > 0 else a[::-1]


def edge_bounds(panel: Panel, i: int) -> np.ndarray:
    """Exact (2, 2) [[xmin, ymin], [xmax, ymax]] of edge i's curve (cm)."""
    p0, p1 = panel.endpoints(i)
    curve = panel.edges[i].curve
    pts = [p0, p1]
    if isinstance(curve, (QuadraticBezier, CubicBezier)):
        ts = _bezier_extrema_t(panel.edge_control_points(i))
        if len(ts):
            pts += list(curve.point(p0, p1, ts))
    elif isinstance(curve, CircleArc):
        centre, r, a0, sweep = curve.geometry(p0, p1)
        a = arc_quadrant_angles(a0, sweep)
        pts += list(centre + r * np.stack([np.cos(a), np.sin(a)], axis=1))
    stacked = np.array(pts)
    return np.stack([stacked.min(0), stacked.max(0)])


def panel_bounds(panel: Panel) -> np.ndarray:
    """Exact (2, 2) [[xmin, ymin], [xmax, ymax]] of the panel's outline (cm)."""
    b = np.array([edge_bounds(panel, i) for i in range(len(panel.edges))])
    return np.stack([b[:, 0].min(0), b[:, 1].max(0)])
