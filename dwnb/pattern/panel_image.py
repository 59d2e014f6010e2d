"""A panel's fabric image, in the panel's own frame (cm), and what the printed
exports do with it before drawing.

The texture stage bakes a photo's fabric into one :class:`PanelImage` per panel:
an RGBA raster laid over the panel's 2D frame at a fixed resolution, its alpha
0 outside the panel. The exports that print at 1:1 (PDF, SVG) draw it under the
outline at its true place, clipped to the outline or the seam-allowance
polygon; :meth:`PanelImage.extended_to` grows it over the allowance first and
:meth:`PanelImage.cropped_to` cuts out the texels one page shows, both on the
image's own texel grid (never resampled).
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["PanelImage", "check_textures"]


@dataclass(frozen=True, eq=False)
class PanelImage:
    """A panel's fabric image in the panel's own frame (cm, y up).

    image          (H, W, 4) uint8 RGBA; row 0 at the top (largest y); alpha 0 outside the panel
    origin         (2,) cm: the panel-frame point of the image's bottom-left corner
    texels_per_cm  texels per cm along both axes (texel (row r, col c) covers
                   x in origin_x + [c, c+1]/tpc, y in origin_y + H/tpc - [r+1, r]/tpc)
    """

    image: np.ndarray
    origin: np.ndarray
    texels_per_cm: float

    def __post_init__(self) -> None:
        image = self.image
        if not isinstance(image, np.ndarray):
            raise ValueError(f"image: expected a (H, W, 4) uint8 numpy array, got {type(image).__name__}")
        if image.ndim != 3 or image.shape[2] != 4 or image.shape[0] < 1 or image.shape[1] < 1:
            raise ValueError(f"image: expected shape (H, W, 4) RGBA with H, W >= 1, got {image.shape}")
        if image.dtype != np.uint8:
            raise ValueError(f"image: expected dtype uint8, got {image.dtype}")
        origin = np.asarray(self.origin, dtype=float)
        if origin.shape != (2,):
            raise ValueError(f"origin: expected shape (2,) cm, got {origin.shape}")
        if not np.isfinite(origin).all():
            raise ValueError(f"origin: must be finite, got {origin.tolist()}")
        tpc = self.texels_per_cm
        if isinstance(tpc, bool) or not isinstance(tpc, (int, float, np.integer, np.floating)):
            raise ValueError(f"texels_per_cm: must be a number, got {tpc!r}")
        if not (math.isfinite(tpc) and tpc > 0):
            raise ValueError(f"texels_per_cm: must be a positive finite number, got {tpc!r}")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "texels_per_cm", float(tpc))

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) in texels."""
        return int(self.image.shape[0]), int(self.image.shape[1])

    @property
    def size(self) -> np.ndarray:
        """(2,) (width, height) cm."""
        h, w = self.shape
        return np.array([w, h], dtype=float) / self.texels_per_cm

    @property
    def bounds(self) -> np.ndarray:
        """(2, 2) cm [[xmin, ymin], [xmax, ymax]] of the image in the panel frame."""
        return np.stack([self.origin, self.origin + self.size])

    def extended_to(self, bounds: ArrayLike) -> PanelImage:
        """This image grown by whole texels until it covers ``bounds`` (2, 2) cm
        (panel frame), every transparent texel (alpha 0: outside the panel, and
        any hole) given the colour of the nearest texel with alpha > 0, so that a
        seam allowance around the panel is filled with its fabric. The texel grid
        (and so every existing texel's place) is unchanged. An image with no
        opaque texel is returned as it is."""
        b = np.asarray(bounds, dtype=float)
        tpc = self.texels_per_cm
        lo, hi = self.bounds
        # whole texels on each side; the tolerance keeps a bound on a texel edge from adding one
        left, bottom = (max(0, math.ceil((lo[k] - b[0, k]) * tpc - 1e-6)) for k in (0, 1))
        right, top = (max(0, math.ceil((b[1, k] - hi[k]) * tpc - 1e-6)) for k in (0, 1))
        image = np.pad(self.image, ((top, bottom), (left, right), (0, 0)))
        opaque = image[..., 3] > 0
        if opaque.any() and not opaque.all():
            from scipy.ndimage import distance_transform_edt

            nearest = distance_transform_edt(~opaque, return_distances=False, return_indices=True)
            image = image[nearest[0], nearest[1]]
        origin = self.origin - np.array([left, bottom]) / tpc
        return PanelImage(image=image, origin=origin, texels_per_cm=tpc)

    def cropped_to(self, bounds: ArrayLike) -> PanelImage | None:
        """The texels of this image that meet ``bounds`` (2, 2) cm (panel frame),
        cut on the texel grid (so their place is unchanged), or None when none do."""
        b = np.asarray(bounds, dtype=float)
        tpc = self.texels_per_cm
        h, w = self.shape
        x0, y_top = self.origin[0], self.origin[1] + h / tpc
        c0 = max(0, math.floor((b[0, 0] - x0) * tpc))
        c1 = min(w, math.ceil((b[1, 0] - x0) * tpc))
        r0 = max(0, math.floor((y_top - b[1, 1]) * tpc))
        r1 = min(h, math.ceil((y_top - b[0, 1]) * tpc))
        if c0 >= c1 or r0 >= r1:
            return None
        origin = np.array([x0 + c0 / tpc, y_top - r1 / tpc])
        return PanelImage(image=self.image[r0:r1, c0:c1], origin=origin, texels_per_cm=tpc)


def check_textures(textures: object, panel_names: Iterable[str]) -> dict[str, PanelImage]:
    """``textures`` (panel name -> :class:`PanelImage`, or None) as a dict, checked
    against the pattern's ``panel_names``; raise ValueError naming the fault (not
    a mapping, a name that is no panel, a value that is no PanelImage)."""
    if textures is None:
        return {}
    if not isinstance(textures, Mapping):
        raise ValueError(f"textures: expected a mapping of panel name to PanelImage, got {type(textures).__name__}")
    names = list(panel_names)
    out = {}
    for name, value in textures.items():
        if name not in names:
            raise ValueError(f"textures: {name!r} is not a panel of the pattern (panels: {', '.join(names)})")
        if not isinstance(value, PanelImage):
            raise ValueError(f"textures[{name!r}]: expected a PanelImage, got {type(value).__name__}")
        out[name] = value
    return out
