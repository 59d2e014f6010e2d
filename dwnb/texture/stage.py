"""The texture stage: the photo's fabric on a draped garment's pattern.

``PhotoTexturer()(image, camera, drape, index, mask)`` makes garment ``index`` of
``drape`` a :class:`dwnb.stages.GarmentTexture`: its atlas (``make_atlas``), the
photo baked into it (``bake``: visible, in the mask, de-shaded), the rest filled
(``fill``: matching panel, print, plain fabric, seams), a gutter of a few texels
around each panel so that bilinear sampling at an outline does not blend in the
empty atlas, and one PanelImage per panel for the printed pattern.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from dwnb.core.camera import Camera
from dwnb.image import erode_mask
from dwnb.stages import DrapeResult, GarmentTexture
from dwnb.texture.atlas import dilate, make_atlas
from dwnb.texture.bake import bake
from dwnb.texture.fill import PLAIN_DETAIL, fill
from dwnb.texture.shading import SHADING_MODES

__all__ = ["PhotoTexturer", "DEFAULT_TEXELS_PER_CM"]

DEFAULT_TEXELS_PER_CM = 5.0   # 2 mm texels: as accurate as 10 per cm from photos (benchmarks/texture_speed.py), a third of the time
_GUTTER = 4


@dataclass(frozen=True)
class PhotoTexturer:
    """The offline texture stage (docs/texture.md).

    texels_per_cm  the atlas' resolution (5: 2 mm texels)
    shading        how the photo's shading is removed: "fit", "renderer" or "none"
    seed           for the plain-fabric grain's patch choice
    plain_detail   share of a plain fabric's fine detail kept on the seen texels (0: smoothed)
    """

    texels_per_cm: float = DEFAULT_TEXELS_PER_CM
    shading: str = "fit"
    seed: int = 0
    plain_detail: float = PLAIN_DETAIL

    def __post_init__(self) -> None:
        if self.shading not in SHADING_MODES:
            raise ValueError(f"shading: expected one of {', '.join(SHADING_MODES)}, got {self.shading!r}")
        tpc = self.texels_per_cm
        if isinstance(tpc, bool) or not isinstance(tpc, (int, float)) or not 0 < tpc <= 40:
            raise ValueError(f"texels_per_cm: expected a number in (0, 40], got {tpc!r}")
        if not 0 <= self.plain_detail <= 1:
            raise ValueError(f"plain_detail: expected a share in [0, 1], got {self.plain_detail!r}")

    def __call__(self, image: np.ndarray, camera: Camera, drape: DrapeResult, index: int, mask: np.ndarray,
                 occluders: Sequence[tuple[np.ndarray, np.ndarray]] = ()) -> GarmentTexture:
        t0 = time.perf_counter()
        if not 0 <= index < len(drape.garments):
            raise ValueError(f"index: the drape has {len(drape.garments)} garment(s), got {index}")
        garment = drape.garments[index]
        atlas = make_atlas(garment, self.texels_per_cm)
        t1 = time.perf_counter()
        others = [(drape.body.vertices, drape.body.faces)]
        for j, g in enumerate(drape.garments):
            if j != index:
                others.append((drape.garment_vertices(j), g.faces))
        others += list(occluders)
        seen = bake(atlas, image, camera, drape.garment_vertices(index), mask, others, self.shading)
        t2 = time.perf_counter()
        filled = fill(atlas, seen.colour, seen.seen, self.seed, fallback=_mask_pixels(image, mask),
                      plain_detail=self.plain_detail)
        t3 = time.perf_counter()
        rgb = np.round(dilate(filled.image, atlas.inside, _GUTTER) * 255).astype(np.uint8)
        panels = atlas.panel_images(rgb)
        panel_seen = {}
        for k, name in enumerate(garment.panel_names):
            if name in panels:
                rs, cs = atlas.panel_window(k)
                panel_seen[name] = filled.seen[rs, cs] & (atlas.panel[rs, cs] == k)
        stats = {**seen.stats, **filled.stats, "atlas_texels": atlas.size,
                 "seconds": {"atlas": round(t1 - t0, 3), "bake": round(t2 - t1, 3), "fill": round(t3 - t2, 3),
                             "total": round(time.perf_counter() - t0, 3)}}
        return GarmentTexture(rgb, filled.seen, atlas.texels_per_cm, f"photo bake ({self.shading} shading)",
                              atlas.side_cm, atlas.inside, panels, panel_seen, filled.methods, stats)


def _mask_pixels(image: np.ndarray, mask: np.ndarray, limit: int = 20000) -> np.ndarray:
    """(k, 3) colours in [0, 1] of the photo inside the mask eroded by a pixel (at most ``limit``)."""
    m = erode_mask(np.asarray(mask, bool))
    px = np.asarray(image)[m]
    if len(px) > limit:
        px = px[np.linspace(0, len(px) - 1, limit).astype(int)]
    return px.astype(np.float64) / 255.0
