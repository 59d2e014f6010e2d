"""Reading the user's photo: a path, a PIL image or an array, to one RGB uint8 array."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

__all__ = ["load_image", "to_png_bytes", "from_image_bytes", "srgb_to_linear", "linear_to_srgb", "erode_mask",
           "MIN_SIDE", "MAX_SIDE"]

MIN_SIDE = 64     # px: smaller images carry too little of a person to read a garment from
MAX_SIDE = 2048   # px: larger images are downscaled (keeps every stage's cost bounded)


def _from_pil(img: Image.Image, what: str) -> np.ndarray:
    if img.mode in ("RGBA", "LA") or (img.mode == "P" and "transparency" in img.info):
        rgba = img.convert("RGBA")
        background = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
        img = Image.alpha_composite(background, rgba)  # transparent parts become white
    return np.asarray(img.convert("RGB"), dtype=np.uint8)


def load_image(image: str | Path | Image.Image | np.ndarray, max_side: int = MAX_SIDE) -> np.ndarray:
    """(H, W, 3) uint8 RGB from a file path, a PIL image or an array.

    Grey and RGBA images are converted (transparency over white); float arrays
    must be in [0, 1]; images larger than ``max_side`` are downscaled keeping
    their aspect. Raises ValueError for unreadable files, empty or tiny images
    (under MIN_SIDE px on a side) and arrays of the wrong shape or range.
    """
    if isinstance(image, (str, Path)):
        path = Path(image)
        if not path.is_file():
            raise ValueError(f"image: no such file {path}")
        try:
            with Image.open(path) as img:
                img.load()
                arr = _from_pil(img, str(path))
        except (UnidentifiedImageError, OSError) as exc:
            raise ValueError(f"image: {path} is not a readable image ({exc.__class__.__name__})") from None
    elif isinstance(image, Image.Image):
        arr = _from_pil(image, "image")
    elif isinstance(image, np.ndarray):
        arr = image
        if arr.ndim == 2:
            arr = np.repeat(arr[:, :, None], 3, axis=2)
        elif arr.ndim == 3 and arr.shape[2] == 4:
            alpha = arr[:, :, 3:4].astype(float) / (255.0 if arr.dtype == np.uint8 else 1.0)
            rgb = arr[:, :, :3].astype(float)
            white = 255.0 if arr.dtype == np.uint8 else 1.0
            arr = (rgb * alpha + white * (1 - alpha)).astype(arr.dtype)
        if arr.ndim != 3 or arr.shape[2] != 3:
            raise ValueError(f"image: expected (H, W), (H, W, 3) or (H, W, 4), got shape {image.shape}")
        if arr.dtype != np.uint8:
            if not np.issubdtype(arr.dtype, np.floating):
                raise ValueError(f"image: expected uint8 or float in [0, 1], got {arr.dtype}")
            if not np.isfinite(arr).all() or arr.min() < 0 or arr.max() > 1:
                raise ValueError("image: float images must hold finite values in [0, 1]")
            arr = np.round(arr * 255).astype(np.uint8)
    else:
        raise ValueError(f"image: expected a path, a PIL image or a numpy array, got {type(image).__name__}")
    h, w = arr.shape[:2]
    if min(h, w) < MIN_SIDE:
        raise ValueError(f"image: {w}x{h} px is too small (at least {MIN_SIDE} px on each side)")
    if max(h, w) > max_side:
        scale = max_side / max(h, w)
        size = (max(1, round(w * scale)), max(1, round(h * scale)))
        arr = np.asarray(Image.fromarray(arr).resize(size, Image.Resampling.LANCZOS))
    return np.ascontiguousarray(arr)


def to_png_bytes(image: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG")
    return buf.getvalue()


def from_image_bytes(data: bytes, what: str) -> np.ndarray:
    """Decode PNG/JPEG/WebP bytes from a service; ValueError naming ``what`` if they are not an image."""
    try:
        with Image.open(io.BytesIO(data)) as img:
            img.load()
            return _from_pil(img, what)
    except (UnidentifiedImageError, OSError):
        raise ValueError(f"{what}: the returned data is not an image") from None


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """sRGB values in [0, 1] (clipped) to linear light (the IEC 61966-2-1 curve)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """Linear light in [0, 1] (clipped) to sRGB values in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def erode_mask(mask: np.ndarray) -> np.ndarray:
    """``mask`` (H, W) bool less its boundary pixels (those with a 4-neighbour outside it)."""
    m = mask.copy()
    m[1:] &= mask[:-1]
    m[:-1] &= mask[1:]
    m[:, 1:] &= mask[:, :-1]
    m[:, :-1] &= mask[:, 1:]
    return m
