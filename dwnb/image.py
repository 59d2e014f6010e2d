"""Reading the user's photo: a path, a PIL image or an array, to one RGB uint8 array."""
from __future__ import annotations

import io
import struct
import warnings
from pathlib import Path

import numpy as np
from PIL import Image, ImageOps, UnidentifiedImageError

__all__ = ["load_image", "to_png_bytes", "from_image_bytes", "srgb_to_linear", "linear_to_srgb", "erode_mask",
           "MIN_SIDE", "MAX_SIDE", "MAX_IMAGE_BYTES", "MAX_IMAGE_PIXELS"]

MIN_SIDE = 64     # px: smaller images carry too little of a person to read a garment from
MAX_SIDE = 2048   # px: larger images are downscaled (keeps every stage's cost bounded)
# The largest photo decoded, checked before decoding (the file's size, then the pixel
# count its header gives): 64 MiB and 80 megapixels (a 10,000 x 8,000 photo, 240 MB
# once decoded to RGB). Pillow's own decompression-bomb warning starts at 89.5 MP.
MAX_IMAGE_BYTES = 64 * 1024 * 1024
MAX_IMAGE_PIXELS = 80_000_000
# What Pillow raises on a damaged or hostile file besides OSError (a truncated PNG
# chunk is a SyntaxError, a short header an EOFError or struct.error, an unknown mode
# conversion a ValueError).
_DECODE_ERRORS = (UnidentifiedImageError, OSError, SyntaxError, EOFError, ValueError, IndexError, TypeError,
                  KeyError, ZeroDivisionError, struct.error)


def _check_pixels(width: int, height: int, what: str) -> None:
    if width * height > MAX_IMAGE_PIXELS:
        raise ValueError(f"{what}: {width}x{height} px is {width * height / 1e6:.1f} megapixels, the limit is "
                         f"{MAX_IMAGE_PIXELS / 1e6:g} (dwnb.image.MAX_IMAGE_PIXELS): downscale it first")


def _to_8bit(img: Image.Image) -> Image.Image:
    """16- and 32-bit integer and float greyscale scaled to 8 bits (Pillow's own
    conversion clips them at 255, turning a 16-bit photo white)."""
    a = np.asarray(img)
    if img.mode == "F":
        a = np.nan_to_num(a.astype(np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        a = a * 255.0 if a.size and a.max() <= 1.0 else a
    else:
        a = a.astype(np.float64)
        top = float(a.max()) if a.size else 0.0
        a = a / 257.0 if img.mode.startswith("I;16") or 255 < top <= 65535 else \
            (a * (255.0 / top) if top > 65535 else a)
    return Image.fromarray(np.clip(np.round(a), 0, 255).astype(np.uint8), "L")


def _from_pil(img: Image.Image, what: str) -> np.ndarray:
    """(H, W, 3) uint8 of a PIL image: its first frame, turned upright by its EXIF
    orientation, 16-bit and CMYK converted, transparency over white."""
    _check_pixels(img.width, img.height, what)
    mode = img.mode
    try:
        if mode in ("I", "F") or mode.startswith("I;16"):
            img = _to_8bit(img)
        if mode == "La":  # premultiplied grey: Pillow converts it only to LA
            img = img.convert("LA")
        if img.mode in ("RGBA", "LA", "PA", "RGBa") or (img.mode == "P" and "transparency" in img.info):
            rgba = img.convert("RGBA")
            background = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
            img = Image.alpha_composite(background, rgba)  # transparent parts become white
        return np.asarray(img.convert("RGB"), dtype=np.uint8)
    except ValueError as exc:  # a mode Pillow cannot convert to RGB
        raise ValueError(f"{what}: cannot read a {mode} image as RGB ({exc})") from None


def _decode(source: Path | io.BytesIO, what: str) -> np.ndarray:
    """Open, check the size, decode the first frame and turn it upright."""
    with warnings.catch_warnings():
        # the limit below is lower than Pillow's warning threshold: it would only repeat it
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            with Image.open(source) as img:
                _check_pixels(img.width, img.height, what)
                img.load()
                upright = ImageOps.exif_transpose(img)
                return _from_pil(upright if upright is not None else img, what)
        except Image.DecompressionBombError:
            raise ValueError(f"{what}: the image is a decompression bomb (over {MAX_IMAGE_PIXELS / 1e6:g} "
                             f"megapixels, the limit: dwnb.image.MAX_IMAGE_PIXELS)") from None


def load_image(image: str | Path | Image.Image | np.ndarray, max_side: int = MAX_SIDE) -> np.ndarray:
    """(H, W, 3) uint8 RGB from a file path, a PIL image or an array.

    Grey and RGBA images are converted (transparency over white); float arrays
    must be in [0, 1]; images larger than ``max_side`` are downscaled keeping
    their aspect. Raises ValueError for unreadable files, empty or tiny images
    (under MIN_SIDE px on a side, before or after that downscaling: a strip over
    max_side / MIN_SIDE times longer than it is wide) and arrays of the wrong
    shape or range.
    """
    if isinstance(image, (str, Path)):
        path = Path(image)
        if not path.is_file():
            raise ValueError(f"image: no such file {path}")
        n_bytes = path.stat().st_size
        if n_bytes > MAX_IMAGE_BYTES:
            raise ValueError(f"image: {path} is {n_bytes / 2**20:.1f} MiB, the limit is {MAX_IMAGE_BYTES / 2**20:g} MiB "
                             f"(dwnb.image.MAX_IMAGE_BYTES)")
        try:
            arr = _decode(path, f"image: {path}")
        except ValueError as exc:
            if str(exc).startswith(f"image: {path}: "):
                raise  # a limit, already worded
            raise ValueError(f"image: {path} is not a readable image (ValueError: {exc})") from None
        except _DECODE_ERRORS as exc:
            raise ValueError(f"image: {path} is not a readable image ({exc.__class__.__name__}: {exc})") from None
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
            if arr.size and (not np.isfinite(arr).all() or arr.min() < 0 or arr.max() > 1):
                raise ValueError("image: float images must hold finite values in [0, 1]")
            arr = np.round(arr * 255).astype(np.uint8)
    else:
        raise ValueError(f"image: expected a path, a PIL image or a numpy array, got {type(image).__name__}")
    h, w = arr.shape[:2]
    _check_pixels(w, h, "image")
    if min(h, w) < MIN_SIDE:
        raise ValueError(f"image: {w}x{h} px is too small (at least {MIN_SIDE} px on each side)")
    if max(h, w) > max_side:
        scale = max_side / max(h, w)
        size = (max(1, round(w * scale)), max(1, round(h * scale)))
        if min(size) < MIN_SIDE:
            raise ValueError(f"image: {w}x{h} px is too elongated: downscaled to {max_side} px on its long side "
                             f"it would be {size[0]}x{size[1]}, under {MIN_SIDE} px on its short side")
        arr = np.asarray(Image.fromarray(arr).resize(size, Image.Resampling.LANCZOS))
    return np.ascontiguousarray(arr)


def to_png_bytes(image: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG")
    return buf.getvalue()


def from_image_bytes(data: bytes, what: str) -> np.ndarray:
    """Decode PNG/JPEG/WebP bytes from a service; ValueError naming ``what`` if they are not an image."""
    if len(data) > MAX_IMAGE_BYTES:
        raise ValueError(f"{what}: {len(data) / 2**20:.1f} MiB of image data, the limit is "
                         f"{MAX_IMAGE_BYTES / 2**20:g} MiB (dwnb.image.MAX_IMAGE_BYTES)")
    try:
        return _decode(io.BytesIO(data), what)
    except ValueError as exc:
        if str(exc).startswith(f"{what}: "):
            raise
        raise ValueError(f"{what}: the returned data is not an image") from None
    except _DECODE_ERRORS:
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
