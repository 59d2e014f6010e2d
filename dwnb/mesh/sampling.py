"""Boundary sampling of a pattern for meshing.

Every edge is sampled by arc length. Spacing is at most ``max_edge / 2``; near a
corner where a short edge meets a long one the spacing shrinks to the short
edge's and grows back geometrically (by ``growth`` per unit length), so the
triangles there keep their angles. Both edges of a stitch get the same samples
in arc-length fraction (a gather spreads them evenly), taken from the longer
side, so their vertices pair one to one.
"""
from __future__ import annotations

import math

import numpy as np

from dwnb.pattern import Pattern

__all__ = ["edge_fractions"]

GROWTH = 0.25  # spacing may grow by a quarter of the distance travelled
_GRID = 4097


def _graded(h0: float, h1: float, hmax: float) -> np.ndarray:
    """Fractions 0 = x_0 < ... < x_N = 1 spaced by h(x) = min(hmax, h0 + g x, h1 + g (1 - x))
    (all in units of the edge length), N the fewest that honour it."""
    if h0 >= hmax and h1 >= hmax:
        n = max(1, math.ceil(1.0 / hmax - 1e-9))
        return np.linspace(0.0, 1.0, n + 1)
    x = np.linspace(0.0, 1.0, _GRID)
    h = np.minimum(hmax, np.minimum(h0 + GROWTH * x, h1 + GROWTH * (1 - x)))
    density = 1.0 / h
    cum = np.concatenate([[0.0], np.cumsum((density[1:] + density[:-1]) / 2 * np.diff(x))])
    n = max(1, math.ceil(cum[-1] - 1e-9))
    return np.interp(np.linspace(0.0, cum[-1], n + 1), cum, x)


def edge_fractions(pattern: Pattern, max_edge: float) -> dict[tuple[str, int], np.ndarray]:
    """Arc-length fractions of the samples of every (panel, edge), ends included."""
    spacing = max_edge / 2
    lengths = {(n, i): p.edge_length(i) for n, p in pattern.panels.items() for i in range(len(p.edges))}

    # The spacing wanted at each corner: that of the shorter uniform sampling of the
    # two edges meeting there. Corners are (panel, vertex id).
    def uniform(key):
        return lengths[key] / max(1, math.ceil(lengths[key] / spacing - 1e-9))

    corner: dict[tuple[str, int], float] = {}
    for name, panel in pattern.panels.items():
        for i, e in enumerate(panel.edges):
            h = min(spacing, uniform((name, i)))
            for v in (e.start, e.end):
                corner[(name, v)] = min(corner.get((name, v), spacing), h)

    # Sewn corners are one point of the garment: share the smallest spacing.
    def ends(ref, reverse):
        e = pattern.panels[ref.panel].edges[ref.edge]
        pair = [(ref.panel, e.start), (ref.panel, e.end)]
        return pair[::-1] if reverse else pair

    # Every corner takes the smallest spacing over the corners sewn to it, directly or
    # through a chain of stitches (union-find: linear in the stitches, not quadratic).
    parent: dict[tuple[str, int], tuple[str, int]] = {}

    def root(c):
        parent.setdefault(c, c)
        while parent[c] != c:
            parent[c] = parent[parent[c]]
            c = parent[c]
        return c

    for s in pattern.stitches:
        for ca, cb in zip(ends(s.a, False), ends(s.b, not s.right_wrong)):
            ra, rb = root(ca), root(cb)
            if ra != rb:
                parent[ra] = rb
    smallest: dict[tuple[str, int], float] = {}
    for c in parent:
        r = root(c)
        smallest[r] = min(smallest.get(r, spacing), corner[c])
    for c in parent:
        corner[c] = smallest[root(c)]

    out: dict[tuple[str, int], np.ndarray] = {}
    for s in pattern.stitches:
        ka, kb = (s.a.panel, s.a.edge), (s.b.panel, s.b.edge)
        la, lb = lengths[ka], lengths[kb]
        ea, eb = ends(s.a, False), ends(s.b, not s.right_wrong)
        ref = max(la, lb)
        h0 = min(corner[ea[0]] / la, corner[eb[0]] / lb)
        h1 = min(corner[ea[1]] / la, corner[eb[1]] / lb)
        xa = _graded(h0, h1, spacing / ref)
        out[ka] = xa
        out[kb] = xa if s.right_wrong else (1.0 - xa[::-1])
    for name, panel in pattern.panels.items():
        for i, e in enumerate(panel.edges):
            if (name, i) in out:
                continue
            length = lengths[(name, i)]
            out[(name, i)] = _graded(corner[(name, e.start)] / length, corner[(name, e.end)] / length,
                                     spacing / length)
    return out
