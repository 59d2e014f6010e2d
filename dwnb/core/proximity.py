"""Proximity queries on triangle meshes: closest points, radius queries, rays,
inside/outside, signed distance and the point-triangle / edge-edge pair broad
phase of the contact solver.

Embree's float32 BVH only culls; every distance, barycentric and ray parameter is
computed in double from our own copy of the geometry. Meshes are in metres.

    V  #V by 3 float vertex positions
    F  #F by 3 integer vertex indices (int32 or int64)
    P  #P by 3 float query points
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from dwnb import _core
from dwnb.core.arrays import MeshLike, as_mesh, as_points, mesh_arrays

__all__ = [
    "ClosestPoints",
    "RadiusHits",
    "RayHits",
    "PointTrianglePairs",
    "EdgeEdgePairs",
    "ProximityScene",
    "closest_points",
    "signed_distance",
    "contains",
]

@dataclass(frozen=True, eq=False)
class ClosestPoints:
    """The closest surface point to each query point. Rows that found nothing
    (only with a finite `max_distance`) have distance inf, face and mesh id -1."""

    distances: np.ndarray     # (n,) float64, metres
    points: np.ndarray        # (n, 3) float64 closest points
    face_ids: np.ndarray      # (n,) int64 face of the closest point
    barycentrics: np.ndarray  # (n, 3) float64 w.r.t. the face's corners in F order
    mesh_ids: np.ndarray      # (n,) int64 which mesh of the scene


@dataclass(frozen=True, eq=False)
class RadiusHits:
    """Every (point, face) pair within a radius, sorted by point, mesh, face."""

    point_ids: np.ndarray  # (k,) int64
    mesh_ids: np.ndarray   # (k,) int64
    face_ids: np.ndarray   # (k,) int64
    distances: np.ndarray  # (k,) float64, metres


@dataclass(frozen=True, eq=False)
class RayHits:
    """First hit of each ray; misses have hit False, distance inf, ids -1, barycentrics NaN."""

    hit: np.ndarray           # (n,) bool
    distances: np.ndarray     # (n,) float64, along the unit direction, metres
    face_ids: np.ndarray      # (n,) int64
    barycentrics: np.ndarray  # (n, 3) float64
    mesh_ids: np.ndarray      # (n,) int64
    points: np.ndarray        # (n, 3) float64 hit points (NaN on a miss)


@dataclass(frozen=True, eq=False)
class PointTrianglePairs:
    """Vertices of mesh_a within a distance of faces of mesh_b, sorted by vertex then face."""

    vertex_ids: np.ndarray  # (k,) int64 into mesh_a's vertices
    face_ids: np.ndarray    # (k,) int64 into mesh_b's faces
    distances: np.ndarray   # (k,) float64, metres


@dataclass(frozen=True, eq=False)
class EdgeEdgePairs:
    """Edges of mesh_a within a distance of edges of mesh_b. Edge ids index
    `ProximityScene.edges(mesh)`; `edges_a`/`edges_b` give their vertex pairs. For a
    self query each unordered pair appears once, with edge_ids_a < edge_ids_b."""

    edge_ids_a: np.ndarray  # (k,) int64
    edge_ids_b: np.ndarray  # (k,) int64
    edges_a: np.ndarray     # (k, 2) int64 vertex indices of mesh_a
    edges_b: np.ndarray     # (k, 2) int64 vertex indices of mesh_b
    distances: np.ndarray   # (k,) float64, metres


class ProximityScene:
    """An Embree scene over one or more triangle meshes, built once and reused.

    meshes: a sequence of (vertices, faces) pairs or trimesh.Trimesh objects; mesh i
    keeps index i in every result (mesh_ids). `set_vertices` moves a mesh and refits
    the BVHs instead of rebuilding them. Queries release the GIL and run on all cores.
    """

    def __init__(self, meshes: Sequence[MeshLike]):
        if isinstance(meshes, tuple) and len(meshes) == 2 and hasattr(meshes[0], "shape"):
            meshes = [meshes]  # a single (vertices, faces) pair
        meshes = list(meshes)
        if not meshes:
            raise ValueError("meshes: expected at least one mesh, got none")
        self._init_checked([mesh_arrays(m, f"meshes[{i}].") for i, m in enumerate(meshes)])

    @classmethod
    def _from_checked(cls, arrays: list[tuple[np.ndarray, np.ndarray]]) -> "ProximityScene":
        """From (V, F) pairs that `as_mesh` already returned: skips checking twice."""
        scene = cls.__new__(cls)
        scene._init_checked(arrays)
        return scene

    def _init_checked(self, arrays) -> None:
        self._scene = _core.ProximityScene([v for v, _ in arrays], [f for _, f in arrays])
        self._num_vertices = [len(v) for v, _ in arrays]
        self._edges: dict[int, np.ndarray] = {}

    @property
    def num_meshes(self) -> int:
        return len(self._num_vertices)

    def _mesh_id(self, mesh_id, name: str = "mesh_id") -> int:
        if not isinstance(mesh_id, (int, np.integer)) or not 0 <= int(mesh_id) < self.num_meshes:
            raise ValueError(f"{name}: expected a mesh index in [0, {self.num_meshes}), got {mesh_id!r}")
        return int(mesh_id)

    def vertices(self, mesh_id: int = 0) -> np.ndarray:
        """(#V, 3) float64 current vertex positions of a mesh (a copy)."""
        return self._scene.vertices(self._mesh_id(mesh_id))

    def faces(self, mesh_id: int = 0) -> np.ndarray:
        """(#F, 3) int64 faces of a mesh (a copy)."""
        return self._scene.faces(self._mesh_id(mesh_id))

    def edges(self, mesh_id: int = 0) -> np.ndarray:
        """(#E, 2) int64 unique undirected edges (i < j, sorted): the numbering of EdgeEdgePairs."""
        m = self._mesh_id(mesh_id)
        if m not in self._edges:
            self._edges[m] = self._scene.edges(m)
        return self._edges[m]

    def set_vertices(self, mesh_id: int, vertices: ArrayLike) -> None:
        """Moves mesh `mesh_id` to `vertices` (#V, 3), same count and faces; refits the BVHs."""
        m = self._mesh_id(mesh_id)
        V = as_points(vertices, "vertices")
        if len(V) != self._num_vertices[m]:
            raise ValueError(f"vertices: expected shape ({self._num_vertices[m]}, 3) for mesh {m}, got {V.shape}")
        self._scene.set_vertices(m, V)

    def closest_points(self, points: ArrayLike, max_distance: float = np.inf,
                       mesh_id: int | None = None) -> ClosestPoints:
        """Closest point on the scene (or on mesh `mesh_id` only) to each of `points` (n, 3)."""
        P = as_points(points, "points")
        if not max_distance >= 0:
            raise ValueError(f"max_distance: expected a number >= 0, got {max_distance!r}")
        only = -1 if mesh_id is None else self._mesh_id(mesh_id)
        return ClosestPoints(*self._scene.closest_points(P, float(max_distance), only))

    def within_radius(self, points: ArrayLike, radius: float) -> RadiusHits:
        """Every face within `radius` (metres) of each of `points` (n, 3)."""
        P = as_points(points, "points")
        if not (np.isfinite(radius) and radius >= 0):
            raise ValueError(f"radius: expected a finite number >= 0, got {radius!r}")
        return RadiusHits(*self._scene.within_radius(P, float(radius)))

    def ray_cast(self, origins: ArrayLike, directions: ArrayLike, tmax: float = np.inf) -> RayHits:
        """First hit along each ray origins[i] + s directions[i] / |directions[i]|, 0 <= s <= tmax."""
        O = as_points(origins, "origins")
        D = as_points(directions, "directions")
        if D.shape != O.shape:
            raise ValueError(f"directions: expected shape {O.shape} like origins, got {D.shape}")
        lengths = np.linalg.norm(D, axis=1)
        if (lengths == 0).any():
            raise ValueError(f"directions: row {int(np.argmax(lengths == 0))} has zero length")
        if not tmax >= 0:
            raise ValueError(f"tmax: expected a number >= 0, got {tmax!r}")
        distances, face_ids, bary, mesh_ids = self._scene.first_hits(O, D, float(tmax))
        hit = mesh_ids >= 0
        points = O + distances[:, None] * (D / lengths[:, None])
        points[~hit] = np.nan
        return RayHits(hit, distances, face_ids, bary, mesh_ids, points)

    def contains(self, points: ArrayLike, mesh_id: int = 0) -> np.ndarray:
        """(n,) bool: whether each point is inside closed mesh `mesh_id`.

        A ray-cast winding number: each face a ray crosses counts +1 leaving and -1
        entering; non-zero is inside. Three rays vote, so a ray that grazes an edge
        cannot flip the answer, and parts of a body that overlap stay inside."""
        return self._scene.contains(as_points(points, "points"), self._mesh_id(mesh_id)).astype(bool)

    def signed_distance(self, points: ArrayLike, mesh_id: int = 0) -> np.ndarray:
        """(n,) float64 distance to closed mesh `mesh_id`, negative inside (metres)."""
        return self._scene.signed_distances(as_points(points, "points"), self._mesh_id(mesh_id))

    def point_triangle_pairs(self, distance: float, mesh_a: int = 0, mesh_b: int | None = None,
                             exclude_rings: int = 0) -> PointTrianglePairs:
        """Vertices of mesh_a within `distance` of faces of mesh_b (default: mesh_a itself).

        In a self query (mesh_a == mesh_b) a vertex and a face at most `exclude_rings`
        edges apart on the mesh are left out; 0 drops only the faces around the vertex."""
        a = self._mesh_id(mesh_a, "mesh_a")
        b = a if mesh_b is None else self._mesh_id(mesh_b, "mesh_b")
        d, k = _check_pair_args(distance, exclude_rings)
        return PointTrianglePairs(*self._scene.point_triangle_pairs(a, b, d, k))

    def edge_edge_pairs(self, distance: float, mesh_a: int = 0, mesh_b: int | None = None,
                        exclude_rings: int = 0) -> EdgeEdgePairs:
        """Edges of mesh_a within `distance` of edges of mesh_b (default: mesh_a itself),
        with the same neighbour exclusion as point_triangle_pairs for a self query."""
        a = self._mesh_id(mesh_a, "mesh_a")
        b = a if mesh_b is None else self._mesh_id(mesh_b, "mesh_b")
        d, k = _check_pair_args(distance, exclude_rings)
        ia, ib, dist = self._scene.edge_edge_pairs(a, b, d, k)
        return EdgeEdgePairs(ia, ib, self.edges(a)[ia], self.edges(b)[ib], dist)


def _check_pair_args(distance, exclude_rings) -> tuple[float, int]:
    if not (np.isfinite(distance) and distance >= 0):
        raise ValueError(f"distance: expected a finite number >= 0, got {distance!r}")
    if not isinstance(exclude_rings, (int, np.integer)) or exclude_rings < 0:
        raise ValueError(f"exclude_rings: expected an integer >= 0, got {exclude_rings!r}")
    return float(distance), int(exclude_rings)


def closest_points(vertices: ArrayLike, faces: ArrayLike, points: ArrayLike) -> ClosestPoints:
    """Closest point on mesh (vertices (#V, 3), faces (#F, 3)) to each of `points` (n, 3).

    Builds a one-off ProximityScene; reuse a ProximityScene for repeated queries."""
    V, F = as_mesh(vertices, faces)
    P = as_points(points, "points")
    return ProximityScene._from_checked([(V, F)]).closest_points(P)


def signed_distance(vertices: ArrayLike, faces: ArrayLike, points: ArrayLike) -> np.ndarray:
    """(n,) float64 distance from each of `points` to a closed mesh, negative inside."""
    V, F = as_mesh(vertices, faces)
    return ProximityScene._from_checked([(V, F)]).signed_distance(as_points(points, "points"))


def contains(vertices: ArrayLike, faces: ArrayLike, points: ArrayLike) -> np.ndarray:
    """(n,) bool: whether each of `points` is inside a closed mesh (see ProximityScene.contains)."""
    V, F = as_mesh(vertices, faces)
    return ProximityScene._from_checked([(V, F)]).contains(as_points(points, "points"))
