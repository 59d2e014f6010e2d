"""A NumPy image (photo, mask, pose overlay) as an ipywidgets Image."""
from __future__ import annotations

import io

import ipywidgets as widgets
import numpy as np
from numpy.typing import ArrayLike

__all__ = ["ImageView", "image_to_png", "downscale"]


def image_to_png(image: ArrayLike) -> bytes:
    """PNG bytes of an image array.

    image  H by W (grey or mask), H by W by 1, H by W by 3 (RGB) or H by W by 4 (RGBA);
           uint8 in [0, 255], bool (a mask: white where True), or float in [0, 1]
    """
    from PIL import Image

    a = np.asarray(image)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    if not (a.ndim == 2 or (a.ndim == 3 and a.shape[2] in (3, 4))) or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"image: expected an (h, w), (h, w, 1), (h, w, 3) or (h, w, 4) array, got shape {a.shape}")
    if a.dtype == bool:
        a = a.astype(np.uint8) * 255
    elif np.issubdtype(a.dtype, np.floating):
        if not np.all(np.isfinite(a)) or a.min() < 0 or a.max() > 1:
            raise ValueError(f"image: float values must be finite and in [0, 1], got range "
                             f"[{np.nanmin(a):g}, {np.nanmax(a):g}]")
        a = np.round(a * 255).astype(np.uint8)
    elif a.dtype != np.uint8:
        raise ValueError(f"image: expected uint8, bool or float in [0, 1], got dtype {a.dtype}")
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(a)).save(buffer, format="png")
    return buffer.getvalue()


def downscale(image: np.ndarray, max_side: int) -> np.ndarray:
    """``image`` (H, W) or (H, W, C) uint8 shrunk (PIL, Lanczos) so that neither side
    exceeds ``max_side``, the aspect kept; the image itself when it already fits."""
    from PIL import Image

    h, w = image.shape[:2]
    if max(h, w) <= max_side:
        return image
    scale = max_side / max(h, w)
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    return np.asarray(Image.fromarray(np.ascontiguousarray(image)).resize(size, Image.Resampling.LANCZOS))


class ImageView(widgets.VBox):
    """An image with an optional caption; ``update(image)`` replaces it.

    width  display width in pixels (None: the image's own size, at most the widget's width)
    """

    def __init__(self, image: ArrayLike, caption: str = "", width: int | None = None):
        self.image = widgets.Image(format="png", layout=widgets.Layout(
            width=f"{int(width)}px" if width else None, max_width="100%", height="auto"))
        self.caption = widgets.HTML(caption)
        super().__init__([self.image, self.caption])
        self.add_class("dwnb-image-view")
        self.update(image)

    def update(self, image: ArrayLike) -> None:
        self.image.value = image_to_png(image)
        self.shape = np.asarray(image).shape
