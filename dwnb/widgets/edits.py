"""Direct edits of one panel, as the editor records them: the editor's model.

A PanelEdit holds what the user changed on a panel (an edge's bulge, the
panel's width and height, vertices moved), always relative to the panel as
the design parameters made it, so a parameter can change afterwards and the
edits still apply. Applying one returns a new Panel; nothing here draws.

Curvature is stored relative to each edge, so a Bezier edge follows its
endpoints; a circle edge keeps its shape by scaling its radius with its chord.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from dwnb.pattern import CircleArc, CubicBezier, Panel, PatternError, QuadraticBezier, Straight

__all__ = ["PanelEdit", "set_bulge", "scale_panel", "move_vertex", "edge_bulge"]


def edge_bulge(panel: Panel, i: int) -> float | None:
    """How far edge i bows out, as its control point's offset across the edge
    over the edge's length (0 for a straight edge); None for cubic or circle edges,
    which this editor leaves as they are."""
    curve = panel.edges[i].curve
    if isinstance(curve, Straight):
        return 0.0
    if isinstance(curve, QuadraticBezier):
        return float(curve.control[1])
    return None


def set_bulge(panel: Panel, i: int, bulge: float) -> Panel:
    """A copy of ``panel`` whose edge i is a quadratic Bezier with relative control
    point (x, bulge) (x kept, 0.5 for a straight edge), or straight when bulge is 0."""
    if not 0 <= i < len(panel.edges):
        raise PatternError(f"no edge {i} (the panel has {len(panel.edges)})", panel.name)
    edge = panel.edges[i]
    curve = edge.curve
    if isinstance(curve, (CubicBezier, CircleArc)):
        raise PatternError(f"the bulge of a {curve.kind} edge cannot be set (only straight and quadratic edges)",
                           panel.name, i)
    x = float(curve.control[0]) if isinstance(curve, QuadraticBezier) else 0.5
    new_curve = Straight() if bulge == 0 and not isinstance(curve, QuadraticBezier) else QuadraticBezier((x, float(bulge)))
    out = panel.copy()
    out.edges[i] = replace(edge, curve=new_curve)
    return out


def _keep_circles(panel: Panel, before: np.ndarray) -> Panel:
    """Scale each circle edge's radius with its chord, so its arc keeps its shape."""
    for i, edge in enumerate(panel.edges):
        if isinstance(edge.curve, CircleArc):
            old = float(np.linalg.norm(before[edge.end] - before[edge.start]))
            new = float(np.linalg.norm(panel.vertices[edge.end] - panel.vertices[edge.start]))
            if old > 0:
                panel.edges[i] = replace(edge, curve=replace(edge.curve, radius=edge.curve.radius * new / old))
    return panel


def scale_panel(panel: Panel, width: float = 1.0, height: float = 1.0) -> Panel:
    """A copy of ``panel`` stretched by ``width`` along x and ``height`` along y of
    its own frame, about the centre of its corners' bounding box."""
    if not (width > 0 and height > 0):
        raise ValueError(f"width, height: scale factors must be positive, got {width}, {height}")
    out = panel.copy()
    v = out.vertices
    centre = (v.min(0) + v.max(0)) / 2
    out.vertices = centre + (v - centre) * np.array([width, height])
    return _keep_circles(out, panel.vertices)


def move_vertex(panel: Panel, vertex: int, offset: ArrayLike) -> Panel:
    """A copy of ``panel`` with corner ``vertex`` moved by ``offset`` (dx, dy) cm."""
    if not 0 <= vertex < len(panel.vertices):
        raise PatternError(f"no vertex {vertex} (the panel has {len(panel.vertices)})", panel.name)
    d = np.asarray(offset, dtype=float)
    if d.shape != (2,):
        raise ValueError(f"offset: expected (dx, dy) in cm, got shape {d.shape}")
    out = panel.copy()
    out.vertices[vertex] += d
    return _keep_circles(out, panel.vertices)


@dataclass
class PanelEdit:
    """What the user changed on one panel.

    width, height  scale factors along the panel's x and y (1: unchanged)
    moves          vertex id -> (dx, dy) cm
    bulges         edge id -> relative bulge (see ``edge_bulge``)
    """

    width: float = 1.0
    height: float = 1.0
    moves: dict[int, tuple[float, float]] = field(default_factory=dict)
    bulges: dict[int, float] = field(default_factory=dict)

    @property
    def is_identity(self) -> bool:
        return (self.width == 1.0 and self.height == 1.0 and not any(any(m) for m in self.moves.values())
                and not self.bulges)

    def apply(self, panel: Panel) -> Panel:
        """``panel`` with the bulges set, then scaled, then its vertices moved."""
        out = panel
        for i, bulge in sorted(self.bulges.items()):
            out = set_bulge(out, i, bulge)
        if (self.width, self.height) != (1.0, 1.0):
            out = scale_panel(out, self.width, self.height)
        for vertex, offset in sorted(self.moves.items()):
            if any(offset):
                out = move_vertex(out, vertex, offset)
        return out if out is not panel else panel.copy()
