"""From a sewing pattern to a simulation-ready garment mesh.

``mesh_pattern`` samples every edge by arc length (both sides of a stitch get the
same number of samples, taken from the longer side), triangulates each panel
with CGAL's constrained Delaunay refinement without touching those samples, and
assembles one :class:`Garment` in dwnb's 3D frame (metres, y up, facing +z).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from dwnb import _core
from dwnb.pattern import Pattern, PatternError
from dwnb.mesh.sampling import edge_fractions
from dwnb.units import CM

__all__ = ["Garment", "MeshQuality", "atlas_layout", "mesh_pattern", "triangle_angles", "MAX_MESH_VERTICES",
           "mesh_size_estimate"]

# The most vertices one garment mesh may have (about 300 MB for CGAL while it
# meshes; a shirt at the default 1 cm has 17,000). Checked before meshing from the
# panels' areas and outlines (mesh_size_estimate), then enforced while meshing.
MAX_MESH_VERTICES = 1_000_000
# An equilateral triangle of side h has area sqrt(3)/4 h^2 and a large triangulation
# has about half as many vertices as triangles: a panel of area A meshed with edges
# at most h has at least A / (sqrt(3)/2 h^2) vertices (the measured ones have ~2.3x).
_VERTICES_PER_AREA = 2.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class MeshQuality:
    """Triangle quality of a garment mesh.

    min_angle           smallest interior angle of any triangle (degrees)
    min_angle_regular   smallest angle over triangles that touch no sharp corner
    sharp_corners       vertex ids of input corners sharper than the requested angle
    max_edge            longest edge (cm, in the rest shape)
    """

    min_angle: float
    min_angle_regular: float
    sharp_corners: np.ndarray
    max_edge: float


@dataclass(frozen=True, eq=False)
class Garment:
    """A meshed pattern.

    vertices        #V by 3 positions in metres (each panel placed by its rotation and translation)
    faces           #F by 3 vertex ids; each panel's faces are wound so that their normal
                    is the panel's front (the side its outline runs counter-clockwise around)
    uv              #V by 2 panel-frame coordinates in cm (the pattern's own 2D coordinates)
    face_panel      #F panel index per face (into ``panel_names``)
    vertex_panel    #V panel index per vertex
    stitch_pairs    #S by 2 vertex ids sewn together (first column on the stitch's edge a)
    stitch_of_pair  #S stitch index (into ``pattern.stitches``) per pair
    edge_vertices   (panel name, edge id) -> vertex ids along that edge, start to end
    rest_positions  #F by 3 by 2 rest shape of each triangle in metres (for the simulator)
    """

    pattern: Pattern
    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray
    face_panel: np.ndarray
    vertex_panel: np.ndarray
    stitch_pairs: np.ndarray
    stitch_of_pair: np.ndarray
    edge_vertices: dict = field(repr=False)
    max_edge: float = 1.0
    min_angle: float = 20.0

    @property
    def panel_names(self) -> list[str]:
        return self.pattern.panel_order

    @property
    def rest_positions(self) -> np.ndarray:
        return self.uv[self.faces] * CM

    @property
    def num_vertices(self) -> int:
        return len(self.vertices)

    def boundary_vertices(self) -> np.ndarray:
        """Vertex ids on panel outlines (the edge samples)."""
        return np.unique(np.concatenate(list(self.edge_vertices.values())))

    def area(self) -> float:
        """Rest (2D) area in cm^2."""
        t = self.uv[self.faces]
        return float(0.5 * np.abs((t[:, 1, 0] - t[:, 0, 0]) * (t[:, 2, 1] - t[:, 0, 1])
                                  - (t[:, 1, 1] - t[:, 0, 1]) * (t[:, 2, 0] - t[:, 0, 0])).sum())

    def quality(self) -> MeshQuality:
        angles = triangle_angles(self.uv, self.faces)
        sharp = _sharp_corners(self, self.min_angle)
        touches = np.isin(self.faces, sharp).any(1)
        regular = angles[~touches]
        t = self.uv[self.faces]
        lengths = np.linalg.norm(t - np.roll(t, 1, axis=1), axis=2)
        return MeshQuality(float(angles.min()), float(regular.min()) if len(regular) else float("nan"),
                           sharp, float(lengths.max()))

    def to_trimesh(self):
        """A trimesh.Trimesh with the texture-atlas UVs (see ``atlas_uv``)."""
        import trimesh

        visual = trimesh.visual.TextureVisuals(uv=self.atlas_uv())
        return trimesh.Trimesh(self.vertices, self.faces, visual=visual, process=False)

    def atlas_uv(self, gap: float = 2.0) -> np.ndarray:
        """#V by 2 texture coordinates in [0, 1]: panels laid out true to scale, side by
        side in rows (``gap`` cm apart), one common scale so texel density is uniform."""
        offsets, size = atlas_layout(self, gap)
        out = self.uv.copy()
        for k, off in enumerate(offsets):
            sel = self.vertex_panel == k
            out[sel] += off
        return out / size

    def export(self, path: str | Path) -> Path:
        """Write OBJ, GLB or PLY (by extension) with UVs, through trimesh."""
        path = Path(path)
        ext = path.suffix.lower()
        if ext not in (".obj", ".glb", ".ply"):
            raise ValueError(f"path: unsupported mesh format {ext!r} (use .obj, .glb or .ply)")
        mesh = self.to_trimesh()
        if ext == ".ply":
            data = mesh.export(file_type="ply")
        elif ext == ".glb":
            data = mesh.export(file_type="glb")
        else:
            data = mesh.export(file_type="obj", include_texture=True, write_texture=False, digits=9)
            # trimesh names a material library it has not written: drop that line
            data = "\n".join(l for l in data.splitlines() if not l.startswith(("mtllib", "usemtl"))) + "\n"
        mode = "wb" if isinstance(data, bytes) else "w"
        with open(path, mode) as fh:
            fh.write(data)
        return path

    def stitches_json(self) -> dict:
        """The stitch vertex pairs as index lists, grouped by stitch."""
        out = []
        for k, s in enumerate(self.pattern.stitches):
            sel = self.stitch_of_pair == k
            out.append({"a": {"panel": s.a.panel, "edge": s.a.edge}, "b": {"panel": s.b.panel, "edge": s.b.edge},
                        "right_wrong": s.right_wrong,
                        "a_vertices": self.stitch_pairs[sel, 0].tolist(),
                        "b_vertices": self.stitch_pairs[sel, 1].tolist()})
        return {"num_vertices": self.num_vertices, "stitches": out}


def triangle_angles(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Smallest interior angle (degrees) of each triangle; points are 2D or 3D."""
    t = points[faces]
    out = np.full(len(faces), 180.0)
    for i in range(3):
        u = t[:, (i + 1) % 3] - t[:, i]
        v = t[:, (i + 2) % 3] - t[:, i]
        c = (u * v).sum(1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        out = np.minimum(out, np.degrees(np.arccos(np.clip(c, -1, 1))))
    return out


def mesh_pattern(pattern: Pattern, max_edge: float = 1.0, min_angle: float = 20.0,
                 progress: Callable[[int, int, str], object] | None = None) -> Garment:
    """Mesh every panel of a (valid) pattern into one Garment.

    Boundary samples follow ``dwnb.sampling.edge_fractions`` (spacing at most
    max_edge / 2, graded near short edges, identical on both sides of a stitch).

    max_edge   longest triangle edge in cm (default 1 cm: a shirt gets ~10-15k vertices)
    min_angle  smallest triangle angle in degrees (at most 30; sharper input corners excepted)
    progress   called as progress(done_panels, total_panels, panel_name); return False to cancel
    """
    if not (isinstance(max_edge, (int, float)) and math.isfinite(max_edge) and max_edge > 0):
        raise ValueError(f"max_edge: must be a positive length in cm, got {max_edge!r}")
    if not (isinstance(min_angle, (int, float)) and 0 < min_angle <= 30):
        raise ValueError(f"min_angle: must be in (0, 30] degrees, got {min_angle!r}")
    pattern.validate()
    at_least = mesh_size_estimate(pattern, max_edge)
    if at_least > MAX_MESH_VERTICES:
        raise PatternError(f"meshing at max_edge {max_edge:g} cm would make at least {at_least:,} vertices, the "
                           f"limit is {MAX_MESH_VERTICES:,} (dwnb.mesh.garment.MAX_MESH_VERTICES): use a larger max_edge")
    fractions = edge_fractions(pattern, max_edge)

    vertices, faces, uv, face_panel, vertex_panel = [], [], [], [], []
    edge_vertices: dict[tuple[str, int], np.ndarray] = {}
    offset = 0
    names = pattern.panel_order
    for k, name in enumerate(names):
        panel = pattern.panels[name]
        if progress is not None and progress(k, len(names), name) is False:
            raise RuntimeError("mesh_pattern: cancelled")
        parts: list[np.ndarray] = []
        starts: list[int] = []
        for i in range(len(panel.edges)):
            starts.append(sum(len(p) for p in parts))
            parts.append(panel.sample_edge_at(i, fractions[(name, i)])[:-1])
        boundary = np.ascontiguousarray(np.concatenate(parts))
        nb = len(boundary)
        budget = MAX_MESH_VERTICES - offset
        try:
            v2, f = _core.triangulate_panel(boundary, float(max_edge), float(min_angle), max_vertices=max(budget, nb))
        except ValueError as exc:
            raise PatternError(f"cannot be meshed: {exc}", name) from None
        except RuntimeError as exc:  # the vertex cap, or refinement that does not settle
            if "vertices" in str(exc) and "more than" in str(exc):
                raise PatternError(f"meshing at max_edge {max_edge:g} cm makes more than {MAX_MESH_VERTICES:,} "
                                   f"vertices in all, the limit (dwnb.mesh.garment.MAX_MESH_VERTICES): use a larger "
                                   f"max_edge", name) from None
            raise PatternError(f"cannot be meshed: {exc}", name) from None
        if len(v2) + offset > MAX_MESH_VERTICES:
            raise PatternError(f"meshing at max_edge {max_edge:g} cm makes more than {MAX_MESH_VERTICES:,} vertices "
                               f"in all, the limit (dwnb.mesh.garment.MAX_MESH_VERTICES): use a larger max_edge", name)
        if panel.signed_area() < 0:
            f = f[:, ::-1]  # clockwise outline: its front is the 2D back side
        for i, s in enumerate(starts):
            n = len(fractions[(name, i)]) - 1
            edge_vertices[(name, i)] = offset + (s + np.arange(n + 1)) % nb
        vertices.append(panel.to_3d(v2) * CM)
        faces.append(f + offset)
        uv.append(v2)
        face_panel.append(np.full(len(f), k))
        vertex_panel.append(np.full(len(v2), k))
        offset += len(v2)
    if progress is not None:
        progress(len(names), len(names), "")

    pairs, owner = [], []
    for k, stitch in enumerate(pattern.stitches):
        va = edge_vertices[(stitch.a.panel, stitch.a.edge)]
        vb = edge_vertices[(stitch.b.panel, stitch.b.edge)]
        # Default: the edges run opposite ways along the seam (a's start meets b's end).
        pairs.append(np.stack([va, vb if stitch.right_wrong else vb[::-1]], axis=1))
        owner.append(np.full(len(va), k))
    stitch_pairs = np.concatenate(pairs) if pairs else np.zeros((0, 2), dtype=np.int64)
    stitch_of_pair = np.concatenate(owner) if owner else np.zeros(0, dtype=np.int64)
    # Two edges of one panel sewn together from the corner they share (a crotch or inseam
    # point, a dart's tip) pair that corner with itself: it is sewn already, not a pair.
    apart = stitch_pairs[:, 0] != stitch_pairs[:, 1]
    stitch_pairs, stitch_of_pair = stitch_pairs[apart], stitch_of_pair[apart]

    return Garment(pattern, np.concatenate(vertices), np.concatenate(faces).astype(np.int64), np.concatenate(uv),
                   np.concatenate(face_panel), np.concatenate(vertex_panel), stitch_pairs.astype(np.int64),
                   stitch_of_pair, edge_vertices, float(max_edge), float(min_angle))


def mesh_size_estimate(pattern: Pattern, max_edge: float) -> int:
    """A lower bound on the vertices of ``pattern`` meshed at ``max_edge`` cm: the
    interior that triangles of side at most max_edge need to cover the panels' area,
    plus the outline samples (spacing at most max_edge / 2). Cheap: the outlines are
    sampled at 1 cm whatever max_edge is."""
    total = 0.0
    for panel in pattern.panels.values():
        outline = float(np.sum(panel.edge_lengths()))
        total += _VERTICES_PER_AREA * panel.area(spacing=1.0) / max_edge**2 + 2.0 * outline / max_edge
    return int(min(total, 2.0**62))


def _sharp_corners(garment: Garment, angle: float) -> np.ndarray:
    """Corner vertices whose interior angle in the outline is below ``angle``."""
    out = []
    for (name, i), ids in garment.edge_vertices.items():
        panel = garment.pattern.panels[name]
        prev = garment.edge_vertices[(name, (i - 1) % len(panel.edges))]
        c = garment.uv[ids[0]]
        u = garment.uv[ids[1]] - c
        v = garment.uv[prev[-2]] - c
        cosang = float(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)))
        interior = math.degrees(math.acos(max(-1.0, min(1.0, cosang))))
        # a reflex corner is never sharp; the acute test is enough
        if interior < angle:
            out.append(ids[0])
    return np.array(sorted(set(out)), dtype=np.int64)


def atlas_layout(garment: Garment, gap: float = 2.0) -> tuple[list[np.ndarray], float]:
    """Shelf packing of the panels' bounding boxes into a square atlas: per panel the
    (2,) cm offset from its own frame to the atlas, and the atlas side in cm."""
    boxes = []
    for k in range(len(garment.panel_names)):
        p = garment.uv[garment.vertex_panel == k]
        boxes.append((p.min(0), p.max(0) - p.min(0)))
    total = sum(float(s[0] * s[1]) for _, s in boxes)
    width = max(max(float(s[0]) for _, s in boxes), math.sqrt(total) * 1.3)
    offsets, x, y, row = [], gap, gap, 0.0
    for lo, size in boxes:
        if x + size[0] + gap > width + 2 * gap and x > gap:
            x, y, row = gap, y + row + gap, 0.0
        offsets.append(np.array([x, y]) - lo)
        x += size[0] + gap
        row = max(row, float(size[1]))
    extent = max(width + 2 * gap, y + row + gap)
    return offsets, extent
