"""The body as the drape's obstacle: its skin and one proximity scene over it.

A drape asks the skin for signed distances and closest points in every stage:
placing the garment (the shoulder rays), the pre-pass, the skin carry of every pose
step, the weld checks and the on-body report. ``BodyObstacle`` builds the Embree
scene over the skin once per body; when the body moves into another pose (the same
shape: the same faces) the scene is refitted to the new vertex positions
(``ProximityScene.set_vertices``), not built again. Queries are exact in double
whichever way the BVH was made (it only culls).
"""
from __future__ import annotations

import numpy as np

from dwnb.body import Body
from dwnb.core.proximity import ClosestPoints, ProximityScene

__all__ = ["BodyObstacle"]


class BodyObstacle:
    """The skin of ``body`` (``body.skin``) and a ProximityScene over it (mesh 0).

    body      the Body the skin currently belongs to (``move`` changes it)
    vertices  (#V, 3) the skin's current vertex positions
    faces     (#F, 3) the skin's faces (the same in every pose)
    scene     the ProximityScene, for the helpers that take one (placement, pre-pass)
    """

    def __init__(self, body: Body) -> None:
        V, F = body.skin
        self.body = body
        self.vertices = V
        self.faces = F
        self.scene = ProximityScene([(V, F)])

    def __repr__(self) -> str:
        return f"BodyObstacle({len(self.vertices)} vertices, {len(self.faces)} faces)"

    @property
    def skin(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices, faces), as ``Body.skin``."""
        return self.vertices, self.faces

    def move(self, body: Body, cloth: np.ndarray | None = None) -> np.ndarray | None:
        """Moves the skin to ``body``'s (the same shape in another pose: the same faces) and
        refits the scene. With ``cloth`` (#C, 3 positions), returns the cloth's skin carry
        for that move: the motion that goes with the skin moving from where it was to
        where it is now (``dwnb.core.cloth.skin_carry``, on this scene)."""
        V, F = body.skin
        if F.shape != self.faces.shape or not np.array_equal(F, self.faces):
            raise ValueError("BodyObstacle.move: the body's skin has other faces (another shape or model)")
        before = self.vertices
        cp = None if cloth is None else self.closest_points(cloth)
        if not np.array_equal(V, before):
            self.scene.set_vertices(0, V)
        self.body, self.vertices = body, V
        if cp is None:
            return None
        return self._carry(np.asarray(cloth, dtype=np.float64), cp, before)

    def _carry(self, x: np.ndarray, cp: ClosestPoints, before: np.ndarray, near: float = 0.01,
               far: float = 0.04) -> np.ndarray:
        """``dwnb.core.cloth.skin_carry(x, before, faces, self.vertices, near, far)``, with
        ``cp`` the closest points of ``x`` on the skin at ``before`` and the scene already
        at ``self.vertices``: each cloth vertex takes the motion of its closest skin point,
        in full within ``near`` (m), fading to none at ``far``, unless that would bring it
        closer to the moved skin than it is now (a pinch: the solver's contacts move it)."""
        corners = self.faces[cp.face_ids]
        motion = np.einsum("nk,nkj->nj", cp.barycentrics, (self.vertices - before)[corners])
        w = np.clip((far - cp.distances) / (far - near), 0.0, 1.0)
        motion *= w[:, None]
        after = self.closest_points(x + motion).distances
        motion[after < 0.9 * cp.distances] = 0.0
        return motion

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """(n,) signed distance (m) to the skin, negative inside (as ``Body.signed_distance``)."""
        return self.scene.signed_distance(points)

    def closest_points(self, points: np.ndarray) -> ClosestPoints:
        """The closest skin point to each of ``points`` (n, 3)."""
        return self.scene.closest_points(points)
