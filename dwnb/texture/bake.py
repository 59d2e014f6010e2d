"""Baking a photo into a garment's atlas: which texels the photo sees, and their colour.

A texel is seen when its point on the draped garment (in the photo's pose) projects
into the image, inside this garment's mask (eroded by a pixel so that the
garment's outline does not bleed the background in), faces the camera at more than
a grazing angle, and the ray from the camera to it meets nothing on the way (the
body, this garment's other layers or another garment: Embree ray casts,
``dwnb.core.proximity``). Its colour is the photo's, read at the texel's footprint
(a pyramid level as wide as the texel seen from the camera), divided by the
estimated shading (``dwnb.texture.shading``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from dwnb.core.camera import Camera
from dwnb.core.proximity import ProximityScene
from dwnb.image import erode_mask
from dwnb.texture.atlas import Atlas
from dwnb.texture.shading import SHADING_MODES, estimate_shading, vertex_occlusion

__all__ = ["Observation", "bake", "GRAZING_COS"]

GRAZING_COS = 0.2        # texels seen at more than ~78 degrees from the normal are left to the fill
_OCCLUSION_MARGIN = 1.5e-3   # m: a hit this close before the texel is the texel's own surface
_PYRAMID_LEVELS = 5


@dataclass(frozen=True, eq=False)
class Observation:
    """What one photo tells about a garment's atlas.

    colour    (N, N, 3) float64 sRGB in [0, 1], de-shaded; 0 where not seen
    seen      (N, N) bool texels the photo shows
    shading   (N, N) float64 the shading divided out (0 where not seen)
    cosine    (N, N) float64 |cos| of the viewing angle (0 where not seen)
    stats     counts: inside, in_view, facing, unoccluded, in_mask (= seen)
    """

    colour: np.ndarray
    seen: np.ndarray
    shading: np.ndarray
    cosine: np.ndarray
    stats: dict


def _pyramid(image: np.ndarray) -> list[np.ndarray]:
    """Level 0 the image (float), each next one 2x2-averaged."""
    levels = [image.astype(np.float64) / (255.0 if image.dtype == np.uint8 else 1.0)]
    for _ in range(_PYRAMID_LEVELS - 1):
        a = levels[-1]
        h, w = (a.shape[0] // 2) * 2, (a.shape[1] // 2) * 2
        if h < 2 or w < 2:
            break
        a = a[:h, :w]
        levels.append(0.25 * (a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]))
    return levels


def _bilinear(image: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Samples (k, C) of ``image`` at pixel coordinates (u right, v down; centres at + 0.5)."""
    h, w = image.shape[:2]
    x = np.clip(u - 0.5, 0, w - 1)
    y = np.clip(v - 0.5, 0, h - 1)
    x0 = np.minimum(np.floor(x).astype(np.int64), w - 2 if w > 1 else 0)
    y0 = np.minimum(np.floor(y).astype(np.int64), h - 2 if h > 1 else 0)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    return ((1 - fx) * (1 - fy) * image[y0, x0] + fx * (1 - fy) * image[y0, x1]
            + (1 - fx) * fy * image[y1, x0] + fx * fy * image[y1, x1])


def _sample(levels: list[np.ndarray], u: np.ndarray, v: np.ndarray, footprint: np.ndarray) -> np.ndarray:
    """The photo at (u, v) averaged over ``footprint`` pixels (the nearest pyramid level)."""
    level = np.clip(np.round(np.log2(np.maximum(footprint, 1.0))), 0, len(levels) - 1).astype(int)
    out = np.empty((len(u), levels[0].shape[2]))
    for k in np.unique(level):
        sel = level == k
        s = 2.0 ** k
        out[sel] = _bilinear(levels[k], u[sel] / s, v[sel] / s)
    return out


def bake(atlas: Atlas, image: np.ndarray, camera: Camera, vertices: np.ndarray, mask: np.ndarray,
         occluders: Sequence[tuple[np.ndarray, np.ndarray]] = (), shading: str = "fit") -> Observation:
    """Bake ``image`` (H, W, 3) uint8, seen through ``camera``, into ``atlas``.

    vertices   (#V, 3) the garment draped in the photo's pose (the atlas garment's faces)
    mask       (H, W) bool this garment in the photo
    occluders  (vertices, faces) of everything else in the scene (the body, other garments)
    shading    "fit" (irradiance fitted to the photo), "renderer" (dwnb's default lights),
               or "none" (the photo's colours as they are)
    """
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"image: expected an (H, W, 3) photo, got shape {img.shape}")
    h, w = img.shape[:2]
    m = np.asarray(mask, dtype=bool)
    if m.shape != (h, w):
        raise ValueError(f"mask: expected shape {(h, w)} like the image, got {m.shape}")
    if shading not in SHADING_MODES:
        raise ValueError(f"shading: expected one of {', '.join(SHADING_MODES)}, got {shading!r}")
    V = np.asarray(vertices, dtype=np.float64)
    if V.shape != (atlas.garment.num_vertices, 3) or not np.isfinite(V).all():
        raise ValueError(f"vertices: expected ({atlas.garment.num_vertices}, 3) finite positions, got {V.shape}")
    if (camera.width, camera.height) != (w, h):
        camera = camera.resized(w, h)

    inside = atlas.inside
    P = atlas.texel_points(V)
    n = atlas.texel_normals(V)
    uv, depth = camera.project(P)
    stats = {"inside": int(inside.sum())}
    ok = (depth > 0) & np.isfinite(uv).all(1)
    ok &= (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    stats["in_view"] = int(ok.sum())
    to_eye = camera.centre - P
    dist = np.linalg.norm(to_eye, axis=1)
    cos = np.abs(np.einsum("kd,kd->k", n, to_eye) / np.maximum(dist, 1e-12))
    ok &= cos > GRAZING_COS
    stats["facing"] = int(ok.sum())
    idx = np.nonzero(ok)[0]
    meshes = [(V, atlas.garment.faces)] + [(np.asarray(a, np.float64), np.asarray(b)) for a, b in occluders]
    scene = ProximityScene(meshes)
    if len(idx):
        origins = np.broadcast_to(camera.centre, (len(idx), 3))
        hits = scene.ray_cast(origins, P[idx] - camera.centre, tmax=np.inf)
        # the first hit is the texel itself (within the margin) or something in front of it
        clear = ~hits.hit | (hits.distances >= dist[idx] - _OCCLUSION_MARGIN)
        ok[idx[~clear]] = False
    stats["unoccluded"] = int(ok.sum())
    px = np.clip(uv[:, 0], 0, w - 1).astype(np.int64)
    py = np.clip(uv[:, 1], 0, h - 1).astype(np.int64)
    ok &= erode_mask(m)[py, px]
    stats["in_mask"] = int(ok.sum())

    N = atlas.size
    colour = np.zeros((N, N, 3))
    shade = np.zeros((N, N))
    cosine = np.zeros((N, N))
    seen = np.zeros((N, N), bool)
    if ok.any():
        sel = np.nonzero(ok)[0]
        # a texel's side in pixels as the camera sees it (foreshortened along the view)
        footprint = (0.01 / atlas.texels_per_cm) * camera.K[0, 0] / depth[sel] / np.sqrt(np.maximum(cos[sel], 0.2))
        raw = _sample(_pyramid(img), uv[sel, 0], uv[sel, 1], footprint)
        rows, cols = np.nonzero(inside)
        kept = np.zeros_like(inside)
        kept[rows[sel], cols[sel]] = True   # row-major like ``sel``
        side = np.einsum("kd,kd->k", n[sel], to_eye[sel]) >= 0
        # the normals the renderer shades with: smooth, turned to the side seen, the face's
        # own where the smooth one turns away from the eye (near silhouettes)
        smooth = atlas.texel_normals(V, kept, smooth=True) * np.where(side, 1.0, -1.0)[:, None]
        geometric = n[sel] * np.where(side, 1.0, -1.0)[:, None]
        facing = np.where((np.einsum("kd,kd->k", smooth, to_eye[sel]) > 0)[:, None], smooth, geometric)
        occlusion = None
        if shading == "fit":
            ao_front, ao_back = vertex_occlusion(V, atlas.garment.faces, scene)
            corners = atlas.garment.faces[atlas.face[kept]]
            w = atlas.barycentrics[kept]
            occlusion = np.where(side, np.einsum("kj,kj->k", w, ao_front[corners]),
                                 np.einsum("kj,kj->k", w, ao_back[corners]))
        e = estimate_shading(raw, facing, camera, shading, occlusion)
        colour[rows[sel], cols[sel]] = np.clip(raw / e[:, None], 0, 1)
        shade[rows[sel], cols[sel]] = e
        cosine[rows[sel], cols[sel]] = cos[sel]
        seen[rows[sel], cols[sel]] = True
    return Observation(colour, seen, shade, cosine, stats)
