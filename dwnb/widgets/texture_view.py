"""The view of a GarmentTexture: the atlas (the fabric in the pattern's own UV, the
panels laid out flat as ``Garment.atlas_uv()`` places them) and, on a toggle, which
of its texels the photo saw and which the texture stage filled in."""
from __future__ import annotations

import html

import ipywidgets as widgets
import numpy as np

from dwnb.stages import GarmentTexture
from dwnb.widgets.image_view import ImageView, downscale
from dwnb.widgets.mesh_view import MAX_TEXTURE
from dwnb.widgets.show import show

__all__ = ["TextureView", "coverage_overlay"]

_FILLED = np.array((0.95, 0.25, 0.7))   # magenta: a colour no fabric fill is likely to have
_OUTSIDE = 0.92                          # light grey, the page around the panels


def coverage_overlay(texture: GarmentTexture) -> np.ndarray:
    """(N, N, 3) uint8 the atlas with its filled texels (inside a panel, not seen in the
    photo) tinted magenta and the texels outside every panel light grey."""
    image = np.asarray(texture.image, np.float64) / 255
    seen = np.asarray(texture.coverage, bool)
    inside = np.asarray(texture.inside, bool) if texture.inside is not None else np.ones(seen.shape, bool)
    filled = inside & ~seen
    out = np.where(inside[..., None], image, _OUTSIDE)
    out[filled] = 0.45 * out[filled] + 0.55 * _FILLED
    return np.clip(np.round(out * 255), 0, 255).astype(np.uint8)


class TextureView(widgets.VBox):
    """A GarmentTexture's atlas (at most MAX_TEXTURE pixels a side) with a caption, and a
    checkbox ``show_filled`` that marks the texels the photo did not show."""

    def __init__(self, texture: GarmentTexture, width: int = 360):
        if not isinstance(texture, GarmentTexture):
            raise TypeError(f"texture: expected a GarmentTexture, got {type(texture).__name__}")
        image = np.asarray(texture.image)
        if image.ndim != 3 or image.shape[:2] != np.shape(texture.coverage):
            raise ValueError(f"texture: image {image.shape} and coverage {np.shape(texture.coverage)} "
                             "are not the same size")
        self.texture = texture
        self._atlas = downscale(image, MAX_TEXTURE)
        self._marked: np.ndarray | None = None   # made on first use
        n = image.shape[0]
        caption = (f"texture atlas ({html.escape(texture.method)}): {n} x {image.shape[1]} texels, "
                   f"{texture.texels_per_cm:.1f} per cm; {texture.seen_share:.0%} of the garment seen in "
                   "the photo, the rest filled")
        self.image = ImageView(self._atlas, caption=caption, width=width)
        self.show_filled = widgets.Checkbox(value=False, description="mark the filled texels", indent=False,
                                            layout=widgets.Layout(width="auto"))
        self.show_filled.observe(lambda change: self._redraw(), names="value")
        super().__init__([self.image, self.show_filled])
        self.add_class("dwnb-texture-view")

    def _redraw(self) -> None:
        if not self.show_filled.value:
            self.image.update(self._atlas)
            return
        if self._marked is None:
            self._marked = downscale(coverage_overlay(self.texture), MAX_TEXTURE)
        self.image.update(self._marked)


@show.register(GarmentTexture)
def _show_texture(texture: GarmentTexture, **options) -> TextureView:
    return TextureView(texture, **options)
