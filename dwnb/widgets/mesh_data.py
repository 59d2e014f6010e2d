"""Triangle meshes and line segments as the 3D views take them, checked once here.

Everything is in dwnb's 3D frame: metres, y up, the body facing +z.
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from dwnb.widgets.colours import hex_to_rgb

__all__ = ["MeshData", "LineData", "vertex_normals", "bounding_sphere"]


def _array(value, name: str, shape: str, dtype, width: int) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name}: expected an {shape} array, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=dtype)


def _colours(colours, colour: str, n: int, name: str) -> np.ndarray:
    """Per-item colours (n, 3) in [0, 1]: the given ones or ``colour`` everywhere."""
    if colours is None:
        return np.tile(hex_to_rgb(colour), (n, 1))
    c = _array(colours, name, f"({n}, 3) float array of RGB in [0, 1]", float, 3)
    if len(c) != n or not np.all((c >= 0) & (c <= 1)):
        raise ValueError(f"{name}: expected ({n}, 3) RGB values in [0, 1], got shape {c.shape} "
                         f"with range [{c.min() if c.size else 0:g}, {c.max() if c.size else 0:g}]")
    return c


def _uv(uv, n: int) -> np.ndarray:
    """Texture coordinates (n, 2) float, finite."""
    a = np.asarray(uv)
    if a.shape != (n, 2) or not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"uv: expected an ({n}, 2) float array of texture coordinates, one per vertex, "
                         f"got shape {a.shape} of dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError("uv: expected finite texture coordinates, got NaN or infinity")
    return a


def _texture(texture) -> np.ndarray:
    """An (h, w, 3) or (h, w, 4) uint8 image, not empty."""
    t = np.asarray(texture)
    if t.ndim != 3 or t.shape[2] not in (3, 4) or t.shape[0] == 0 or t.shape[1] == 0:
        raise ValueError(f"texture: expected an (h, w, 3) RGB or (h, w, 4) RGBA image, got shape {t.shape}")
    if t.dtype != np.uint8:
        raise ValueError(f"texture: expected uint8 texels, got dtype {t.dtype}")
    return np.ascontiguousarray(t)


@dataclass(frozen=True, eq=False)
class MeshData:
    """One triangle mesh to draw.

    vertices  #V by 3 positions in metres (float)
    faces     #F by 3 vertex ids (int, each in [0, #V))
    colours   #V by 3 RGB in [0, 1], or None to paint the whole mesh ``colour``
    colour    '#rrggbb', used when ``colours`` is None
    name      shown nowhere yet; kept for the object's name in the scene
    uv        #V by 2 texture coordinates (float; (0, 0) the texture's bottom-left), or None
    texture   (H, W, 3) RGB or (H, W, 4) RGBA uint8 sRGB image, row 0 at the top (v = 1,
              as glTF images), drawn through ``uv``; None: the mesh is drawn in its colours
    """

    vertices: np.ndarray
    faces: np.ndarray
    colours: np.ndarray | None = None
    colour: str = "#c7c7c7"
    name: str = ""
    uv: np.ndarray | None = None
    texture: np.ndarray | None = None

    def __post_init__(self):
        v = _array(self.vertices, "vertices", "(n, 3) float array of positions in metres", float, 3)
        raw = np.asarray(self.faces)
        if raw.size and not np.issubdtype(raw.dtype, np.integer):
            raise ValueError(f"faces: expected integer vertex ids, got dtype {raw.dtype}")
        f = _array(raw, "faces", "(m, 3) integer array of vertex ids", np.int64, 3) if raw.size \
            else np.zeros((0, 3), dtype=np.int64)
        if not np.all(np.isfinite(v)):
            raise ValueError("vertices: expected finite positions, got NaN or infinity")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise ValueError(f"faces: vertex ids must be in [0, {len(v)}), got [{f.min()}, {f.max()}]")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)
        object.__setattr__(self, "colours", _colours(self.colours, self.colour, len(v), "colours"))
        if self.uv is not None:
            object.__setattr__(self, "uv", _uv(self.uv, len(v)))
        if self.texture is not None:
            if self.uv is None:
                raise ValueError("texture: given without uv; a textured mesh needs (#V, 2) texture coordinates")
            object.__setattr__(self, "texture", _texture(self.texture))

    @property
    def textured(self) -> bool:
        """Whether the mesh has a texture to draw."""
        return self.texture is not None


@dataclass(frozen=True, eq=False)
class LineData:
    """Line segments to draw over meshes (seams, skeleton bones).

    segments  #S by 2 by 3 end points in metres
    colours   #S by 3 RGB in [0, 1], or None to draw all in ``colour``
    """

    segments: np.ndarray
    colours: np.ndarray | None = None
    colour: str = "#000000"

    def __post_init__(self):
        s = np.asarray(self.segments, dtype=float)
        if s.size == 0:
            s = np.zeros((0, 2, 3))
        if s.ndim != 3 or s.shape[1:] != (2, 3):
            raise ValueError(f"segments: expected an (n, 2, 3) array of end points in metres, got shape {s.shape}")
        object.__setattr__(self, "segments", np.ascontiguousarray(s))
        object.__setattr__(self, "colours", _colours(self.colours, self.colour, len(s), "colours"))


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """#V by 3 unit normals, area-weighted over the faces around each vertex;
    (0, 1, 0) where a vertex touches no face of non-zero area."""
    normals = np.zeros_like(vertices, dtype=float)
    if len(faces):
        t = vertices[faces]
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])  # (F, 3), length = 2 x area
        for i in range(3):
            np.add.at(normals, faces[:, i], n)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    out = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    out[length[:, 0] == 0] = (0.0, 1.0, 0.0)
    return out


def bounding_sphere(meshes: Iterable[MeshData], lines: LineData | None = None) -> tuple[np.ndarray, float]:
    """Centre (3,) and radius (m) of a sphere around the axis-aligned box of every
    vertex and segment end; a unit sphere at the origin when there is nothing."""
    points = [m.vertices for m in meshes if len(m.vertices)]
    if lines is not None and len(lines.segments):
        points.append(lines.segments.reshape(-1, 3))
    if not points:
        return np.zeros(3), 1.0
    p = np.concatenate(points)
    lo, hi = p.min(0), p.max(0)
    return (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
