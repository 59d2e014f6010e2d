"""The position-based pre-pass: push a placed garment out of the body.

As in DressWild (after Dress-1-to-3), a garment placed around a T-posed body
usually cuts into it somewhere. Before the barrier solver can start (it needs an
intersection-free state), position-based dynamics moves every vertex that is
inside the body, or closer than ``clearance`` to it, onto the body's surface
offset by ``clearance``, while stiff distance constraints on the mesh edges
(stretch) and across neighbouring triangles (bending) carry the rest of the
cloth along, so the garment keeps its shape instead of crumpling.

One iteration: collision projection (hard), then ``constraint_passes`` Jacobi
sweeps over the stretch and bending constraints with stiffness ``stretch`` and
``bending`` in [0, 1], then collision projection again. It stops when every
vertex is clear of the body and the worst edge strain has stopped improving. The body's signed
distance and closest points come from the Embree proximity scene (exact, double).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dwnb.core.proximity import ProximityScene, as_mesh
from dwnb.mesh.topology import face_edges

__all__ = ["PrepassReport", "push_out_of_body", "free_faces", "separate_panels", "mesh_edges", "bending_pairs"]


@dataclass(frozen=True)
class PrepassReport:
    """iterations        PBD iterations run
    moved_vertices      vertices that were inside or too close to the body at the start
    min_distance        smallest signed distance to the body at the end (m)
    max_stretch         largest |edge length / rest length - 1| at the end
    """

    iterations: int
    moved_vertices: int
    min_distance: float
    max_stretch: float


def mesh_edges(faces: np.ndarray) -> np.ndarray:
    """#E by 2 unique undirected edges of a triangle mesh."""
    return np.unique(np.sort(face_edges(faces), axis=1), axis=0)


def bending_pairs(faces: np.ndarray) -> np.ndarray:
    """#B by 2 pairs of vertices opposite each interior edge (the two triangles'
    third vertices): a distance constraint between them resists folding."""
    e = face_edges(faces)
    opposite = np.concatenate([faces[:, 2], faces[:, 0], faces[:, 1]])
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, opposite = key[order], opposite[order]
    same = (key[1:] == key[:-1]).all(1)
    idx = np.nonzero(same)[0]
    return np.stack([opposite[idx], opposite[idx + 1]], axis=1)


def _project_distance(x: np.ndarray, pairs: np.ndarray, rest: np.ndarray, stiffness: float,
                      movable: np.ndarray) -> np.ndarray:
    """One Jacobi sweep of distance constraints (averaged per vertex)."""
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    length = np.linalg.norm(d, axis=1)
    ok = length > 1e-12
    corr = np.zeros_like(d)
    corr[ok] = ((length[ok] - rest[ok]) / length[ok])[:, None] * d[ok] * (0.5 * stiffness)
    w0 = movable[pairs[:, 0]].astype(float)
    w1 = movable[pairs[:, 1]].astype(float)
    total = w0 + w1
    share0 = np.divide(2 * w0, total, out=np.zeros_like(total), where=total > 0)
    share1 = np.divide(2 * w1, total, out=np.zeros_like(total), where=total > 0)
    delta = np.zeros_like(x)
    count = np.zeros(len(x))
    np.add.at(delta, pairs[:, 0], corr * share0[:, None])
    np.add.at(delta, pairs[:, 1], -corr * share1[:, None])
    np.add.at(count, pairs[:, 0], 1)
    np.add.at(count, pairs[:, 1], 1)
    return x + delta / np.maximum(count, 1)[:, None]


def push_out_of_body(garment_vertices: np.ndarray, garment_faces: np.ndarray, body_vertices: np.ndarray,
                     body_faces: np.ndarray, clearance: float = 0.003,
                     stretch: float = 1.0, bending: float = 0.5, iterations: int = 300, constraint_passes: int = 4,
                     tolerance: float = 2e-4, fixed: np.ndarray | None = None, max_strain: float = 0.5,
                     scene: ProximityScene | None = None) -> tuple[np.ndarray, PrepassReport]:
    """Move the garment out of the (closed) body until every vertex is at least
    ``clearance`` metres outside it, keeping edge lengths and folds stiff.

    garment_vertices  #V by 3 (m)      garment_faces  #F by 3
    body_vertices     #B by 3 (m)      body_faces     #G by 3, a closed surface
    fixed             optional #V bool mask of vertices that must not move
    scene             optional ProximityScene over the body (its mesh 0: body_vertices,
                      body_faces), used instead of building one (a BodyObstacle's)

    Returns the new #V by 3 positions and a PrepassReport. Raises ValueError for
    bad input and RuntimeError when the garment cannot be freed: fixed vertices
    inside the body, the body still not clear after ``iterations``, or freeing it
    would strain some edge by more than ``max_strain`` (the placement is too deep
    in the body: pushing it out would tear the garment apart).
    """
    x, faces = as_mesh(garment_vertices, garment_faces, "garment_")
    bv, bf = as_mesh(body_vertices, body_faces, "body_")
    if not (clearance >= 0 and np.isfinite(clearance)):
        raise ValueError(f"clearance: must be a non-negative distance in metres, got {clearance}")
    for name, v in (("stretch", stretch), ("bending", bending)):
        if not 0 <= v <= 1:
            raise ValueError(f"{name}: stiffness must be in [0, 1], got {v}")
    movable = np.ones(len(x), bool) if fixed is None else ~np.asarray(fixed, bool).reshape(len(x))
    body = _Body(bv, bf, scene)
    edges = mesh_edges(faces)
    bends = bending_pairs(faces)
    rest_e = np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1)
    rest_b = np.linalg.norm(x[bends[:, 1]] - x[bends[:, 0]], axis=1)
    face_clearance = 0.5 * clearance  # points inside faces need only be clear of the skin

    sd0 = body.scene.signed_distance(x)
    if (~movable & (sd0 < 0)).any():
        raise RuntimeError(f"push_out_of_body: {int((~movable & (sd0 < 0)).sum())} fixed vertices are inside "
                           "the body; they cannot be pushed out")
    moved = int(((sd0 < clearance) & movable).sum())
    face_clear = len(faces) == 0 or body.scene.signed_distance(_face_samples(x, faces)).min() >= face_clearance
    if moved == 0 and face_clear:
        return x, PrepassReport(0, 0, float(sd0.min()), 0.0)

    previous = np.inf
    sd = sd0
    it = 0
    for it in range(1, iterations + 1):
        x, _ = body.collide(x, clearance, movable)
        for _ in range(constraint_passes):
            x = _project_distance(x, edges, rest_e, stretch, movable)
            if bending > 0 and len(bends):
                x = _project_distance(x, bends, rest_b, bending, movable)
        x, _ = body.collide(x, clearance, movable)
        x, sd_faces = body.collide_faces(x, faces, face_clearance, movable)
        sd = body.scene.signed_distance(x)
        if len(sd_faces):  # face points are pushed to half the clearance and need a tenth of it
            sd = np.minimum(sd, sd_faces.min() + clearance - 0.1 * clearance)
        current = _worst_stretch(x, edges, rest_e)
        # done when the body is clear and the cloth has stopped relaxing
        if sd.min() >= clearance - tolerance and previous - current < 1e-4:
            break
        previous = current
    else:
        if sd.min() < clearance - tolerance and _worst_stretch(x, edges, rest_e) <= max_strain:
            raise RuntimeError(f"push_out_of_body: the garment is still {clearance - float(sd.min()):.4f} m too "
                               f"deep in the body after {iterations} iterations (placement too far inside to free)")
    strain = _worst_stretch(x, edges, rest_e)
    if strain > max_strain:
        raise RuntimeError(f"push_out_of_body: freeing the garment from the body strains it by {100 * strain:.0f}% "
                           f"(more than {100 * max_strain:.0f}%): its placement is too deep in the body")
    return x, PrepassReport(it, moved, float(sd.min()), strain)


def _worst_stretch(p: np.ndarray, edges: np.ndarray, rest_e: np.ndarray) -> float:
    """The largest |edge length / rest length - 1|."""
    length = np.linalg.norm(p[edges[:, 1]] - p[edges[:, 0]], axis=1)
    return float(np.max(np.abs(length / np.maximum(rest_e, 1e-12) - 1))) if len(edges) else 0.0


# Points inside each face (centroid, edge midpoints): a coarse face whose corners are
# all clear can still cut through a convex part of the body (a 6 cm chord over the
# shoulder dips ~5 mm into it); such a face's corners are pushed out together.
_FACE_WEIGHTS = np.array([[1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]])


def _face_samples(p: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return np.einsum("sk,fkd->fsd", _FACE_WEIGHTS, p[faces]).reshape(-1, 3)


class _Body:
    """The body's checked mesh and its proximity scene: the pre-pass's collision projections."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, scene: ProximityScene | None = None):
        self.vertices, self.faces = vertices, faces
        if scene is None:
            scene = ProximityScene([(vertices, faces)])
        elif scene.vertices(0).shape != vertices.shape:
            raise ValueError(f"scene: its mesh 0 has {len(scene.vertices(0))} vertices, the body {len(vertices)}")
        self.scene = scene

    def collide(self, p: np.ndarray, clearance: float, movable: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every movable vertex closer than ``clearance`` to the body (or inside it) moved
        onto the surface offset by ``clearance``; and the signed distances before."""
        sd = self.scene.signed_distance(p)
        bad = (sd < clearance) & movable
        if bad.any():
            cp = self.scene.closest_points(p[bad])
            away = p[bad] - cp.points
            norm = np.linalg.norm(away, axis=1, keepdims=True)
            direction = np.where(norm > 1e-12, away / np.maximum(norm, 1e-300), 0.0)
            direction *= np.sign(sd[bad])[:, None]  # inside: the way out is towards the surface
            # on the surface exactly: the face normal
            flat = norm[:, 0] <= 1e-12
            if flat.any():
                tri = self.vertices[self.faces[cp.face_ids[flat]]]
                n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
                direction[flat] = n / np.linalg.norm(n, axis=1, keepdims=True)
            p = p.copy()
            p[bad] = cp.points + direction * clearance
        return p, sd

    def collide_faces(self, p: np.ndarray, faces: np.ndarray, face_clearance: float,
                      movable: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The corners of every face with a sample point (``_FACE_WEIGHTS``) closer than
        ``face_clearance`` pushed out by what that sample needs (each corner the largest
        push asked of it); and the samples' signed distances before."""
        samples = _face_samples(p, faces)
        sd = self.scene.signed_distance(samples)
        bad = sd < face_clearance
        if not bad.any():
            return p, sd
        cp = self.scene.closest_points(samples[bad])
        away = (samples[bad] - cp.points) * np.sign(sd[bad])[:, None]
        norm = np.linalg.norm(away, axis=1, keepdims=True)
        direction = away / np.maximum(norm, 1e-12)
        push = (face_clearance - sd[bad])[:, None] * direction
        owner = faces[np.flatnonzero(bad) // len(_FACE_WEIGHTS)].ravel()           # each sample's 3 corners
        push = np.repeat(push, 3, axis=0)
        # each corner takes the largest push asked of it
        size = np.linalg.norm(push, axis=1)
        order = np.lexsort((-size, owner))
        first = np.ones(len(order), bool)
        first[1:] = owner[order][1:] != owner[order][:-1]
        pick = order[first]
        p = p.copy()
        ok = movable[owner[pick]]
        p[owner[pick][ok]] += push[pick][ok]
        return p, sd


def free_faces(x: np.ndarray, faces: np.ndarray, body_vertices: np.ndarray, body_faces: np.ndarray,
               clearance: float = 0.004, rounds: int = 60, scene: ProximityScene | None = None) -> np.ndarray:
    """After push_out_of_body: faces that still cross the body (a nose or a knuckle
    poking through between a coarse face's corners) have their corners pushed
    ``clearance`` further out along the way out of the body, and the pre-pass runs
    again, until the exact test finds no crossing. Returns the positions; raises
    RuntimeError when ``rounds`` are not enough. ``scene``: as in push_out_of_body."""
    from dwnb.core.cloth import first_intersection

    x = np.array(x, dtype=np.float64)
    if scene is None:
        scene = ProximityScene([(np.asarray(body_vertices), np.asarray(body_faces))])
    for _ in range(rounds):
        a, b = first_intersection(x, faces, [(body_vertices, body_faces)], self_intersections=False)
        if b < 0:
            return x
        corners = np.asarray(faces)[a]
        cp = scene.closest_points(x[corners])
        sd = scene.signed_distance(x[corners])
        away = (x[corners] - cp.points) * np.sign(sd)[:, None]
        away /= np.maximum(np.linalg.norm(away, axis=1, keepdims=True), 1e-12)
        x[corners] += clearance * away
        x, _ = push_out_of_body(x, faces, body_vertices, body_faces, clearance=clearance, scene=scene)
    raise RuntimeError(f"free_faces: cloth faces still cross the body after {rounds} rounds")


def separate_panels(x: np.ndarray, faces: np.ndarray, face_panel: np.ndarray, gap: float = 0.008,
                    rounds: int = 20) -> np.ndarray:
    """Panels placed crossing each other (an open jacket's two fronts overlapping at
    the centre front) are moved apart: of each crossing pair found by the exact test,
    the panel further from the vertical axis through the garment moves ``gap`` further
    out (away from that axis), until no panel crosses another. Returns the positions."""
    from dwnb.core.cloth import first_intersection

    x = np.array(x, dtype=np.float64)
    face_panel = np.asarray(face_panel)
    axis = x.mean(axis=0)
    for _ in range(rounds):
        a, b = first_intersection(x, faces, None, self_intersections=True)
        if b < 0:
            return x
        pa, pb = int(face_panel[a]), int(face_panel[b])
        if pa == pb:
            return x  # a panel crossing itself: not a placement matter, the caller reports it
        verts = [np.unique(np.asarray(faces)[face_panel == p]) for p in (pa, pb)]
        centres = [x[v].mean(axis=0) for v in verts]
        radial = [np.hypot(*(c - axis)[[0, 2]]) for c in centres]
        k = int(np.argmax(radial))
        d = (centres[k] - axis) * np.array([1.0, 0.0, 1.0])
        d /= max(np.linalg.norm(d), 1e-12)
        x[verts[k]] += gap * d
    return x


def clear_panels(x: np.ndarray, faces: np.ndarray, face_panel: np.ndarray, scene: ProximityScene,
                 clearance: float = 0.004, depth: float = -np.inf, step: float = 0.005,
                 max_shift: float = 0.3) -> tuple[np.ndarray, list[tuple[int, float]]]:
    """Panels placed partly inside the body (a predicted pattern's skirt through the
    feet, a front panel behind the chest) by more than ``depth`` (m; the default: any
    vertex closer than ``clearance``) each moved rigidly along their plane's normal,
    away from the garment's vertical axis, in ``step``s until all their vertices are
    ``clearance`` outside the body, at most ``max_shift``: the pre-pass then has only
    contact to resolve, not a panel to drag through the body. Returns the positions and
    (panel, shift in m) for each panel moved; a panel that ``max_shift`` does not clear
    is left where it was."""
    x = np.array(x, dtype=np.float64)
    face_panel = np.asarray(face_panel)
    moved: list[tuple[int, float]] = []
    if len(faces) == 0 or len(face_panel) != len(faces):  # not a mesh: the pre-pass says what is wrong
        return x, moved
    axis = x.mean(axis=0)
    for k in np.unique(face_panel):
        v = np.unique(np.asarray(faces)[face_panel == k])
        sd = scene.signed_distance(x[v]).min()
        if sd >= clearance or sd >= -depth:
            continue
        centre = x[v].mean(axis=0)
        # the plane's normal (the smallest principal direction), turned away from the axis
        n = np.linalg.svd(x[v] - centre, full_matrices=False)[2][-1]
        radial = (centre - axis) * np.array([1.0, 0.0, 1.0])
        if n @ radial < 0:
            n = -n
        for t in np.arange(step, max_shift + 0.5 * step, step):
            if scene.signed_distance(x[v] + t * n).min() >= clearance:
                x[v] += t * n
                moved.append((int(k), float(t)))
                break
    return x, moved

