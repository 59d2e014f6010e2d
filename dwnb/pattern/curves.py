"""Edge geometry: straight lines, quadratic and cubic Beziers and circular arcs.

An edge stores its shape in its own start-to-end frame (GarmentCode's "relative"
convention), so the curvature does not change when the panel moves: a relative
point (x, y) is ``start + x * e + y * perp(e)`` with ``e = end - start`` and
``perp(e) = (-e_y, e_x)`` (to the left of the edge). A circle edge is
``(radius, large_arc, right)``: ``right`` puts the arc to the right of the
start-to-end direction (it runs counter-clockwise about its centre), as in
GarmentCode, where the flag is SVG's sweep flag in y-up coordinates.

All lengths are in the pattern's units (cm). The functions here take absolute
endpoints ``p0``, ``p1`` as (2,) float arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

# Gauss-Legendre nodes for arc length; 16 nodes on each of 16 sub-intervals
# integrate |B'(t)| of the pattern's Beziers to ~1e-12 relative.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_SUBDIV = 16
# Table size for inverting arc length on Beziers (t refined by Newton afterwards).
_TABLE = 257


def rel_to_abs(p0: np.ndarray, p1: np.ndarray, rel: ArrayLike) -> np.ndarray:
    """Relative control point(s) (..., 2) to absolute coordinates."""
    rel = np.asarray(rel, dtype=float)
    e = p1 - p0
    perp = np.array([-e[1], e[0]])
    return p0 + rel[..., :1] * e + rel[..., 1:2] * perp


def abs_to_rel(p0: np.ndarray, p1: np.ndarray, point: ArrayLike) -> np.ndarray:
    """Absolute point(s) (..., 2) to the edge's relative frame (inverse of rel_to_abs)."""
    point = np.asarray(point, dtype=float)
    e = p1 - p0
    perp = np.array([-e[1], e[0]])
    d = point - p0
    ee = float(e @ e)
    return np.stack([d @ e / ee, d @ perp / ee], axis=-1)


@dataclass(frozen=True)
class Straight:
    """A straight edge."""

    kind = "straight"

    def control_points(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        return np.stack([p0, p1])

    def point(self, p0: np.ndarray, p1: np.ndarray, t: ArrayLike) -> np.ndarray:
        t = np.asarray(t, dtype=float)[..., None]
        return (1 - t) * p0 + t * p1

    def derivative(self, p0: np.ndarray, p1: np.ndarray, t: ArrayLike) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.broadcast_to(p1 - p0, t.shape + (2,)).copy()

    def length(self, p0: np.ndarray, p1: np.ndarray) -> float:
        return float(np.linalg.norm(p1 - p0))

    def t_at_lengths(self, p0: np.ndarray, p1: np.ndarray, fractions: ArrayLike) -> np.ndarray:
        return np.asarray(fractions, dtype=float)


class _Bezier:
    """Shared arc-length machinery of the two Bezier kinds."""

    def _rel(self) -> np.ndarray:
        """The relative control points (k, 2); each kind defines its own."""
        raise NotImplementedError

    def _nodes(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        return np.vstack([p0, rel_to_abs(p0, p1, self._rel()), p1])

    def control_points(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        return self._nodes(p0, p1)

    def point(self, p0: np.ndarray, p1: np.ndarray, t: ArrayLike) -> np.ndarray:
        nodes = self._nodes(p0, p1)
        t = np.asarray(t, dtype=float)[..., None]
        n = len(nodes) - 1
        out = np.zeros(t.shape[:-1] + (2,))
        for i, c in enumerate(nodes):
            out = out + math.comb(n, i) * (1 - t) ** (n - i) * t**i * c
        return out

    def derivative(self, p0: np.ndarray, p1: np.ndarray, t: ArrayLike) -> np.ndarray:
        nodes = self._nodes(p0, p1)
        d = len(nodes) - 1
        diffs = d * np.diff(nodes, axis=0)
        t = np.asarray(t, dtype=float)[..., None]
        n = len(diffs) - 1
        out = np.zeros(t.shape[:-1] + (2,))
        for i, c in enumerate(diffs):
            out = out + math.comb(n, i) * (1 - t) ** (n - i) * t**i * c
        return out

    def _lengths_to(self, p0: np.ndarray, p1: np.ndarray, ts: np.ndarray) -> np.ndarray:
        """Arc length from t=0 to each of the sorted ts (Gauss-Legendre per interval)."""
        ts = np.asarray(ts, dtype=float)
        out = np.zeros(len(ts))
        edges = np.linspace(0.0, 1.0, _SUBDIV + 1)
        grid = np.unique(np.concatenate([edges, ts]))
        a, b = grid[:-1], grid[1:]
        x = (a[:, None] + b[:, None]) / 2 + (b - a)[:, None] / 2 * _GL_X[None, :]
        speed = np.linalg.norm(self.derivative(p0, p1, x), axis=-1)
        seg = (speed * _GL_W[None, :]).sum(1) * (b - a) / 2
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        out[:] = cum[np.searchsorted(grid, ts)]
        return out

    def length(self, p0: np.ndarray, p1: np.ndarray) -> float:
        return float(self._lengths_to(p0, p1, np.array([1.0]))[0])

    def t_at_lengths(self, p0: np.ndarray, p1: np.ndarray, fractions: ArrayLike) -> np.ndarray:
        """Curve parameters at the given fractions of the arc length (accurate to ~1e-12)."""
        fractions = np.asarray(fractions, dtype=float)
        table_t = np.linspace(0.0, 1.0, _TABLE)
        table_s = self._lengths_to(p0, p1, table_t)
        total = table_s[-1]
        target = fractions * total
        t = np.interp(target, table_s, table_t)
        for _ in range(4):  # Newton on s(t) - target
            order = np.argsort(t)
            s = np.empty_like(t)
            s[order] = self._lengths_to(p0, p1, t[order])
            speed = np.linalg.norm(self.derivative(p0, p1, t), axis=-1)
            t = np.clip(t - (s - target) / np.maximum(speed, 1e-300), 0.0, 1.0)
        t[fractions <= 0] = 0.0
        t[fractions >= 1] = 1.0
        return t


@dataclass(frozen=True)
class QuadraticBezier(_Bezier):
    """A quadratic Bezier; ``control`` is relative to the edge (see module doc)."""

    control: tuple[float, float]
    kind = "quadratic"

    def _rel(self) -> np.ndarray:
        return np.array([self.control], dtype=float)


@dataclass(frozen=True)
class CubicBezier(_Bezier):
    """A cubic Bezier; both controls are relative to the edge."""

    control1: tuple[float, float]
    control2: tuple[float, float]
    kind = "cubic"

    def _rel(self) -> np.ndarray:
        return np.array([self.control1, self.control2], dtype=float)


@dataclass(frozen=True)
class CircleArc:
    """A circular arc of ``radius`` from start to end (GarmentCode's circle edge).

    ``large_arc`` picks the arc of more than 180 degrees; ``right`` puts the arc to
    the right of the start-to-end direction. A radius below half the chord is
    raised to it, as SVG does; validation reports it.
    """

    radius: float
    large_arc: bool
    right: bool
    kind = "circle"

    def geometry(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, float, float, float]:
        """Centre, radius, start angle and signed sweep (radians, > 0 counter-clockwise)."""
        e = p1 - p0
        chord = float(np.linalg.norm(e))
        r = max(float(self.radius), chord / 2)
        h = math.sqrt(max(r * r - chord * chord / 4, 0.0))
        left = np.array([-e[1], e[0]]) / chord
        # The centre is on the left for a small arc bulging right (and mirrored).
        side = 1.0 if (self.right != self.large_arc) else -1.0
        centre = (p0 + p1) / 2 + side * h * left
        a0 = math.atan2(p0[1] - centre[1], p0[0] - centre[0])
        a1 = math.atan2(p1[1] - centre[1], p1[0] - centre[0])
        if self.right:  # counter-clockwise
            sweep = (a1 - a0) % (2 * math.pi)
        else:
            sweep = -((a0 - a1) % (2 * math.pi))
        return centre, r, a0, sweep

    def control_points(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        return np.stack([p0, self.point(p0, p1, 0.5), p1])

    def point(self, p0: np.ndarray, p1: np.ndarray, t: ArrayLike) -> np.ndarray:
        centre, r, a0, sweep = self.geometry(p0, p1)
        a = a0 + np.asarray(t, dtype=float) * sweep
        out = centre + r * np.stack([np.cos(a), np.sin(a)], axis=-1)
        # Endpoints exactly as given (no round-off from the trigonometry).
        t = np.asarray(t)
        out = np.where((t == 0)[..., None], p0, out)
        return np.where((t == 1)[..., None], p1, out)

    def derivative(self, p0: np.ndarray, p1: np.ndarray, t: ArrayLike) -> np.ndarray:
        centre, r, a0, sweep = self.geometry(p0, p1)
        a = a0 + np.asarray(t, dtype=float) * sweep
        return r * sweep * np.stack([-np.sin(a), np.cos(a)], axis=-1)

    def length(self, p0: np.ndarray, p1: np.ndarray) -> float:
        _, r, _, sweep = self.geometry(p0, p1)
        return abs(r * sweep)

    def t_at_lengths(self, p0: np.ndarray, p1: np.ndarray, fractions: ArrayLike) -> np.ndarray:
        return np.asarray(fractions, dtype=float)


Curve = Straight | QuadraticBezier | CubicBezier | CircleArc
