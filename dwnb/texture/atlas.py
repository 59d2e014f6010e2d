"""The texture atlas: a garment's panels laid out flat in their own 2D frame (cm),
as ``Garment.atlas_uv()`` places them, sampled at a resolution in texels per cm.

An :class:`Atlas` knows for every texel which panel and which triangle of the
garment mesh it lies in, with its barycentrics, so that a texel can be carried to
the draped garment (its 3D point and normal) and back. The triangles are
rasterised by the Embree renderer looking straight down at the flat atlas (a plane
facing a pinhole camera maps affinely, so the mapping is exact).

Texel (row r, column c) has its centre at atlas uv ((c + 0.5) / N, 1 - (r + 0.5) / N),
the convention of ``dwnb.core.render`` and glTF images (row 0 at the top, v = 1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dwnb.core.camera import Camera
from dwnb.core.render import RenderMesh, render
from dwnb.drape.glb import vertex_normals
from dwnb.mesh.garment import Garment, atlas_layout
from dwnb.pattern.panel_image import PanelImage

__all__ = ["Atlas", "make_atlas", "MAX_TEXELS", "dilate"]

MAX_TEXELS = 4096   # per side: a 2.4 m atlas at 17 texels per cm


@dataclass(frozen=True, eq=False)
class Atlas:
    """garment        the meshed pattern
    size           N: the atlas is N x N texels over ``side_cm`` cm
    side_cm        the atlas side in cm (``Garment.atlas_uv``'s layout)
    face           (N, N) int32 garment face per texel, -1 outside every panel
    barycentrics   (N, N, 3) float64 the texel centre w.r.t. that face's corners
    panel          (N, N) int16 panel index per texel (into ``garment.panel_names``), -1 outside
    """

    garment: Garment
    size: int
    side_cm: float
    face: np.ndarray
    barycentrics: np.ndarray
    panel: np.ndarray

    @property
    def texels_per_cm(self) -> float:
        return self.size / self.side_cm

    @property
    def inside(self) -> np.ndarray:
        """(N, N) bool texels inside a panel."""
        return self.face >= 0

    def texel_points(self, vertices: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
        """(k, 3) points of the texels in ``mask`` (default: every inside texel, row-major)
        on the mesh with these ``vertices`` (#V, 3) and the garment's faces."""
        sel = self.inside if mask is None else mask
        f = self.garment.faces[self.face[sel]]
        b = self.barycentrics[sel]
        V = np.asarray(vertices, dtype=np.float64)
        return np.einsum("kj,kjd->kd", b, V[f])

    def texel_normals(self, vertices: np.ndarray, mask: np.ndarray | None = None,
                      smooth: bool = False) -> np.ndarray:
        """(k, 3) unit normals (the panels' front side) under those texels: the face's, or
        with ``smooth`` the area-weighted vertex normals interpolated as the renderer does."""
        sel = self.inside if mask is None else mask
        V = np.asarray(vertices, dtype=np.float64)
        F = self.garment.faces
        n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
        if smooth:
            vn = vertex_normals(V, F)
            out = np.einsum("kj,kjd->kd", self.barycentrics[sel], vn[F[self.face[sel]]])
            return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-30)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
        return n[self.face[sel]]

    def panel_cm(self) -> tuple[np.ndarray, np.ndarray]:
        """(N, N) x and y in each texel's own panel frame (cm); NaN outside the panels."""
        offsets, _ = atlas_layout(self.garment)
        c = (np.arange(self.size) + 0.5) / self.texels_per_cm
        X, Y = np.meshgrid(c, self.side_cm - c)
        px = np.full(X.shape, np.nan)
        py = np.full(X.shape, np.nan)
        for k, off in enumerate(offsets):
            sel = self.panel == k
            px[sel] = X[sel] - off[0]
            py[sel] = Y[sel] - off[1]
        return px, py

    def panel_window(self, k: int) -> tuple[slice, slice]:
        """The rows and columns of the atlas that hold panel k (its texels' bounding box)."""
        rows, cols = np.nonzero(self.panel == k)
        if not len(rows):
            return slice(0, 0), slice(0, 0)
        return slice(int(rows.min()), int(rows.max()) + 1), slice(int(cols.min()), int(cols.max()) + 1)

    def panel_images(self, image: np.ndarray) -> dict[str, PanelImage]:
        """Each panel's part of an (N, N, 3) uint8 atlas ``image`` as a PanelImage in
        the panel's own frame (alpha 255 inside the panel)."""
        offsets, _ = atlas_layout(self.garment)
        out = {}
        tpc = self.texels_per_cm
        for k, name in enumerate(self.garment.panel_names):
            rs, cs = self.panel_window(k)
            if rs.stop == rs.start:
                continue
            rgb = image[rs, cs, :3]
            alpha = np.where(self.panel[rs, cs] == k, 255, 0).astype(np.uint8)
            # the window's bottom-left corner in atlas cm, then in the panel's frame
            x0 = cs.start / tpc - offsets[k][0]
            y0 = self.side_cm - rs.stop / tpc - offsets[k][1]
            out[name] = PanelImage(np.dstack([rgb, alpha]), np.array([x0, y0]), tpc)
        return out


def make_atlas(garment: Garment, texels_per_cm: float = 10.0) -> Atlas:
    """The atlas of ``garment`` at (at least) ``texels_per_cm``; the side is rounded up
    to whole texels, so ``Atlas.texels_per_cm`` may be a little above the request."""
    if not (isinstance(texels_per_cm, (int, float, np.floating, np.integer)) and math.isfinite(texels_per_cm)
            and texels_per_cm > 0):
        raise ValueError(f"texels_per_cm: expected a positive number, got {texels_per_cm!r}")
    _, side = atlas_layout(garment)
    n = int(math.ceil(side * float(texels_per_cm) - 1e-9))
    if n > MAX_TEXELS:
        raise ValueError(f"texels_per_cm: {texels_per_cm} gives a {n} x {n} atlas for this {side:.0f} cm layout; "
                         f"at most {MAX_TEXELS} texels a side (use {MAX_TEXELS / side:.1f} or fewer)")
    uv = garment.atlas_uv()
    flat = np.column_stack([uv, np.zeros(len(uv))])
    distance = 10.0
    K = np.array([[n * distance, 0, n / 2], [0, n * distance, n / 2], [0, 0, 1.0]])
    R = np.diag([1.0, -1.0, -1.0])       # camera x = +x, y (down) = -y, forward = -z
    camera = Camera(K, R, -R @ np.array([0.5, 0.5, distance]), n, n)
    res = render([RenderMesh(flat, garment.faces)], camera, shading="lambert")
    face = res.face_id.astype(np.int32)
    face[res.object_id < 0] = -1
    panel = np.where(face >= 0, garment.face_panel[np.maximum(face, 0)], -1).astype(np.int16)
    return Atlas(garment, n, float(side), face, res.barycentrics, panel)


def dilate(image: np.ndarray, known: np.ndarray, steps: int = 4) -> np.ndarray:
    """``image`` (N, N, C) with the unknown texels within ``steps`` texels of a known one
    set to the nearest known texel's value: a gutter so that bilinear sampling at a
    panel's edge does not blend in the empty atlas around it."""
    from scipy.ndimage import distance_transform_edt

    if not known.any():
        return image.copy()
    dist, (rows, cols) = distance_transform_edt(~known, return_indices=True)
    out = image.copy()
    ring = ~known & (dist <= steps)
    out[ring] = image[rows[ring], cols[ring]]
    return out
