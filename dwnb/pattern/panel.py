"""Panels and their edges: outline sampling, lengths, area, orientation, 3D placement."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from dwnb.pattern.curves import CircleArc, Curve, Straight

__all__ = ["Edge", "Panel", "euler_xyz_to_matrix"]


@dataclass(frozen=True)
class Edge:
    """A directed panel edge from vertex ``start`` to vertex ``end`` (indices into
    the panel's vertices) with its ``curve`` in the edge's own frame."""

    start: int
    end: int
    curve: Curve = field(default_factory=Straight)
    label: str | None = None
    extra: dict = field(default_factory=dict, compare=False)


def euler_xyz_to_matrix(degrees: ArrayLike) -> np.ndarray:
    """XYZ Euler angles in degrees (Maya's order: x first) to R = Rz @ Ry @ Rx."""
    x, y, z = np.radians(np.asarray(degrees, dtype=float))
    cx, sx, cy, sy, cz, sz = math.cos(x), math.sin(x), math.cos(y), math.sin(y), math.cos(z), math.sin(z)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


@dataclass(eq=False)
class Panel:
    """One piece of fabric: a closed outline of edges in its own 2D frame (cm).

    vertices     #V by 2 corner positions (cm)
    edges        the outline, in order; edge i ends where edge i+1 starts
    rotation     XYZ Euler angles in degrees placing the panel in 3D
    translation  (3,) cm; a 2D point p lands at R @ [p_x, p_y, 0] + translation
    """

    name: str
    vertices: np.ndarray
    edges: list[Edge]
    rotation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    label: str | None = None
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        self.vertices = np.asarray(self.vertices, dtype=float).reshape(-1, 2)
        self.rotation = np.asarray(self.rotation, dtype=float).reshape(3)
        self.translation = np.asarray(self.translation, dtype=float).reshape(3)
        self.edges = list(self.edges)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Panel):
            return NotImplemented
        return (
            self.name == other.name
            and self.label == other.label
            and self.edges == other.edges
            and np.array_equal(self.vertices, other.vertices)
            and np.array_equal(self.rotation, other.rotation)
            and np.array_equal(self.translation, other.translation)
        )

    def copy(self) -> "Panel":
        return replace(self, vertices=self.vertices.copy(), edges=list(self.edges),
                       rotation=self.rotation.copy(), translation=self.translation.copy(),
                       extra=dict(self.extra))

    # -- one edge -------------------------------------------------------------
    def endpoints(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        e = self.edges[i]
        return self.vertices[e.start], self.vertices[e.end]

    def edge_length(self, i: int) -> float:
        """Arc length of edge i (cm)."""
        p0, p1 = self.endpoints(i)
        return self.edges[i].curve.length(p0, p1)

    def edge_lengths(self) -> np.ndarray:
        return np.array([self.edge_length(i) for i in range(len(self.edges))])

    def sample_edge(self, i: int, segments: int) -> np.ndarray:
        """``segments + 1`` points (cm) evenly spaced by arc length along edge i,
        start and end included, exactly the edge's endpoints at both ends."""
        if segments < 1:
            raise ValueError(f"segments: must be at least 1, got {segments}")
        p0, p1 = self.endpoints(i)
        curve = self.edges[i].curve
        t = curve.t_at_lengths(p0, p1, np.linspace(0.0, 1.0, segments + 1))
        pts = curve.point(p0, p1, t)
        pts[0], pts[-1] = p0, p1
        return pts

    def sample_edge_at(self, i: int, fractions: ArrayLike) -> np.ndarray:
        """Points (cm) on edge i at the given fractions of its arc length (0 = start,
        1 = end; both exact endpoints when present)."""
        fractions = np.asarray(fractions, dtype=float)
        p0, p1 = self.endpoints(i)
        curve = self.edges[i].curve
        pts = curve.point(p0, p1, curve.t_at_lengths(p0, p1, fractions))
        pts[fractions == 0] = p0
        pts[fractions == 1] = p1
        return pts

    def edge_control_points(self, i: int) -> np.ndarray:
        """Absolute control polygon of edge i (start, controls..., end), cm."""
        p0, p1 = self.endpoints(i)
        return self.edges[i].curve.control_points(p0, p1)

    # -- the outline ----------------------------------------------------------
    def outline(self, spacing: float = 1.0, segments: list[int] | None = None) -> np.ndarray:
        """Closed outline as one (n, 2) polyline without the repeated first point.
        Each edge gets ``segments[i]`` segments, or enough for ``spacing`` cm."""
        if segments is None:
            segments = [max(1, math.ceil(self.edge_length(i) / spacing)) for i in range(len(self.edges))]
        parts = [self.sample_edge(i, n)[:-1] for i, n in enumerate(segments)]
        return np.concatenate(parts) if parts else np.zeros((0, 2))

    def signed_area(self, spacing: float = 0.05) -> float:
        """Area (cm^2) enclosed by the outline; positive when it runs counter-clockwise."""
        p = self.outline(spacing)
        if len(p) < 3:
            return 0.0
        q = np.roll(p, -1, axis=0)
        return float(0.5 * np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))

    def area(self, spacing: float = 0.05) -> float:
        return abs(self.signed_area(spacing))

    @property
    def is_counter_clockwise(self) -> bool:
        """True when the outline runs counter-clockwise, i.e. the panel's front (its
        normal, +z of its frame before placement) faces the viewer of the 2D layout."""
        return self.signed_area(spacing=0.5) > 0

    def bounds(self, spacing: float = 0.01) -> np.ndarray:
        """(2, 2) [[xmin, ymin], [xmax, ymax]] of the outline (cm)."""
        p = self.outline(spacing)
        return np.stack([p.min(0), p.max(0)])

    # -- 3D -------------------------------------------------------------------
    @property
    def rotation_matrix(self) -> np.ndarray:
        return euler_xyz_to_matrix(self.rotation)

    def to_3d(self, points: np.ndarray) -> np.ndarray:
        """Panel-frame points (n, 2) in cm to their 3D placement (n, 3) in cm."""
        points = np.asarray(points, dtype=float)
        p3 = np.concatenate([points, np.zeros((len(points), 1))], axis=1)
        return p3 @ self.rotation_matrix.T + self.translation

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the panel's front in 3D (the side its outline runs
        counter-clockwise around)."""
        n = self.rotation_matrix[:, 2]
        return n if self.is_counter_clockwise else -n


def _circle(edge: Edge) -> bool:
    return isinstance(edge.curve, CircleArc)
