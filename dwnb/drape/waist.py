"""The waist of lower garments: which triangles get their rest shape shrunk.

DressWild shrinks the rest shape of the triangles near the waist of lower
garments so that friction holds skirts and trousers up while the body moves.
dwnb selects, per lower garment, the triangles with a vertex less than
``band`` metres (default 4 cm) below the lowest point of its waist line, the
highest open boundary loop of the sewn garment (seams welded, so they are not
boundaries); their rest shape is scaled by ``factor`` about each triangle's
centroid (default 0.92, so the waist grips 8% tighter). Heights are taken on
the garment as placed around the T-posed body, before it moves.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dwnb.mesh.topology import component_labels, face_edges, weld_map
from dwnb.pattern.kinds import LOWER

if TYPE_CHECKING:
    from dwnb.drape.run import DrapeRun

__all__ = ["waist_triangles", "shrink_rest_shape", "shrink_waists", "boundary_loops", "largest_stretch"]


def boundary_loops(faces: np.ndarray) -> list[np.ndarray]:
    """Vertex ids of each boundary loop (edges used by one face), unordered within a loop."""
    key = np.sort(face_edges(faces), axis=1)
    uniq, counts = np.unique(key, axis=0, return_counts=True)
    boundary = uniq[counts == 1]
    if len(boundary) == 0:
        return []
    labels = component_labels(int(boundary.max()) + 1, boundary)
    used = np.unique(boundary)
    return [used[labels[used] == k] for k in np.unique(labels[used])]


def waist_triangles(vertices: np.ndarray, faces: np.ndarray, band: float = 0.04,
                    welded_faces: np.ndarray | None = None) -> np.ndarray:
    """Face ids with a vertex less than ``band`` m below the waist line.

    vertices        #V by 3 placed positions (m), y up
    faces           #F by 3
    welded_faces    #F by 3 faces with sewn vertices merged (so seams are not
                    boundaries); defaults to ``faces``
    """
    topology = faces if welded_faces is None else welded_faces
    loops = boundary_loops(topology)
    if not loops:
        return np.zeros(0, dtype=np.int64)
    waist = max(loops, key=lambda l: float(vertices[l, 1].mean()))
    top = float(vertices[waist, 1].min())
    near = vertices[:, 1] >= top - band
    hit = near[faces].any(axis=1)
    return np.nonzero(hit)[0]


def largest_stretch(vertices: np.ndarray, faces: np.ndarray, rest_positions: np.ndarray) -> np.ndarray:
    """(#F,) largest principal stretch of each triangle (1 = rest length)."""
    x = vertices[faces]                                   # (F, 3, 3)
    ds = np.stack([x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]], axis=2)  # (F, 3, 2)
    r = np.asarray(rest_positions, dtype=float)
    dm = np.stack([r[:, 1] - r[:, 0], r[:, 2] - r[:, 0]], axis=2)  # (F, 2, 2)
    f = ds @ np.linalg.inv(dm)                            # (F, 3, 2) deformation gradients
    return np.linalg.svd(f, compute_uv=False)[:, 0]


def shrink_rest_shape(rest_positions: np.ndarray, face_ids: np.ndarray, factor: float = 0.92,
                      vertices: np.ndarray | None = None, faces: np.ndarray | None = None,
                      strain_limit: float | None = None) -> np.ndarray:
    """A copy of ``rest_positions`` with the given triangles scaled by ``factor`` about
    their centroids. With ``vertices``, ``faces`` and ``strain_limit``, a triangle is
    shrunk less where the full factor would put its current shape beyond 99% of the
    strain limit (the solver cannot start from there)."""
    if not 0 < factor <= 1:
        raise ValueError(f"factor: must be in (0, 1], got {factor}")
    out = np.array(rest_positions, dtype=float, copy=True)
    face_ids = np.asarray(face_ids, dtype=np.int64)
    scale = np.full(len(face_ids), float(factor))
    if vertices is not None and faces is not None and strain_limit is not None and strain_limit > 1:
        stretch = largest_stretch(vertices, faces[face_ids], out[face_ids])
        scale = np.minimum(1.0, np.maximum(scale, stretch / (0.99 * strain_limit)))
    tri = out[face_ids]
    centre = tri.mean(axis=1, keepdims=True)
    out[face_ids] = centre + (tri - centre) * scale[:, None, None]
    return out


def shrink_waists(run: DrapeRun) -> None:
    """The drape's waist phase: every lower garment of the run's outfit gets its waist
    triangles (``waist_triangles``, on its sewn positions, seams welded) shrunk to
    ``config.waist_factor`` in the outfit's rest shape, within the strain limit."""
    config, outfit = run.config, run.outfit
    if not config.waist_factor < 1:
        return
    for i, (g, kind) in enumerate(zip(outfit.garments, outfit.kinds)):
        if kind != LOWER:
            continue
        x = run.x[outfit.vertex_slice(i)]
        welded = weld_map(g.num_vertices, g.stitch_pairs)[g.faces]
        ids = waist_triangles(x, g.faces, band=config.waist_band, welded_faces=welded)
        fs = outfit.face_slice(i)
        outfit.rest[fs] = shrink_rest_shape(outfit.rest[fs], ids, config.waist_factor, x, g.faces,
                                            config.material.strain_limit)
        run.notes.append(f"{g.pattern.name}: {len(ids)} waist triangles shrunk to {config.waist_factor:g}")
