"""Image fuzz cases, made with Pillow in memory: odd but valid images (1x1, 16-bit,
CMYK, greyscale with alpha, palette with transparency, EXIF-rotated, animated, large)
and bad ones (truncated PNG and JPEG, flipped bytes, garbage, headers that claim
billions of pixels, a real decompression bomb).

``image_case(rng)`` gives an :class:`ImageCase`: the bytes (or, for ``source ==
"object"``, a PIL image or numpy array handed to ``load_image`` directly) and what a
correct reading must show (``expect``: the upright size, a colour, or that it must
fail). Shared by tests/fuzz/test_image_fuzz.py and benchmarks/fuzz.py.
"""
from __future__ import annotations

import io
import random
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np
from PIL import Image

__all__ = ["ImageCase", "image_case", "encode", "png_with_header_size", "bomb_png", "IMAGE_KINDS"]


@dataclass
class ImageCase:
    """kind       the generator that made it
    data       encoded bytes, or a PIL image / array when ``source`` is "object"
    source     "bytes" (from_image_bytes and load_image on a file) or "object" (load_image)
    expect     "ok" (must decode), "error" (must raise ValueError) or "any"; an image
               under dwnb.image.MIN_SIDE px must still fail in load_image
    size       (width, height) once upright, when known
    colour     the RGB every pixel should have (about), when known"""

    kind: str
    data: object
    source: str = "bytes"
    expect: str = "any"
    size: tuple[int, int] | None = None
    colour: tuple[int, int, int] | None = None
    notes: dict = field(default_factory=dict)


_FORMATS = {  # mode -> formats Pillow writes it in
    "RGB": ["PNG", "JPEG", "WEBP", "TIFF", "BMP", "GIF"],
    "L": ["PNG", "JPEG", "TIFF", "BMP", "GIF"],
    "LA": ["PNG", "TIFF"],
    "RGBA": ["PNG", "WEBP", "TIFF"],
    "P": ["PNG", "GIF", "BMP", "TIFF"],
    "1": ["PNG", "BMP", "TIFF"],
    "I;16": ["PNG", "TIFF"],
    "I": ["TIFF"],
    "F": ["TIFF"],
    "CMYK": ["JPEG", "TIFF"],
}


def encode(img: Image.Image, fmt: str, **kwargs) -> bytes:
    buf = io.BytesIO()
    img.save(buf, format=fmt, **kwargs)
    return buf.getvalue()


def _solid(mode: str, size: tuple[int, int], rng: random.Random) -> tuple[Image.Image, tuple[int, int, int] | None]:
    """An image of one colour in ``mode`` and the RGB it should read as (None: not checked)."""
    rgb = tuple(rng.choice([0, 40, 128, 200, 255]) for _ in range(3))
    grey = rng.choice([0, 60, 128, 255])
    if mode == "RGB":
        return Image.new("RGB", size, rgb), rgb
    if mode == "L":
        return Image.new("L", size, grey), (grey,) * 3
    if mode == "LA":
        alpha = rng.choice([0, 255])
        return Image.new("LA", size, (grey, alpha)), (grey,) * 3 if alpha == 255 else (255, 255, 255)
    if mode == "RGBA":
        alpha = rng.choice([0, 255])
        return Image.new("RGBA", size, rgb + (alpha,)), rgb if alpha == 255 else (255, 255, 255)
    if mode == "P":
        return Image.new("RGB", size, rgb).quantize(4), None
    if mode == "1":
        bit = rng.randint(0, 1)
        return Image.new("1", size, bit), (255 * bit,) * 3
    if mode == "I;16":
        value = rng.choice([0, 1000, 32896, 65535])
        return Image.fromarray(np.full(size[::-1], value, dtype=np.uint16)), (round(value / 257),) * 3
    if mode == "I":
        value = rng.choice([0, 200, 255])
        return Image.new("I", size, value), (value,) * 3
    if mode == "F":
        value = rng.choice([0.0, 0.5, 1.0])
        return Image.new("F", size, value), (round(value * 255),) * 3
    cmyk = tuple(rng.choice([0, 255]) for _ in range(4))
    return Image.new("CMYK", size, cmyk), None


def _valid(rng: random.Random) -> ImageCase:
    mode = rng.choice(list(_FORMATS))
    fmt = rng.choice(_FORMATS[mode])
    side = rng.choice([1, 2, 63, 64, 65, 100, 300, 2049, 3000])
    other = rng.choice([64, 100, side])
    size = (side, other) if rng.random() < 0.5 else (other, side)
    img, colour = _solid(mode, size, rng)
    data = encode(img, fmt)
    lossy = fmt in ("JPEG", "WEBP", "GIF")
    return ImageCase("valid", data, expect="ok", size=size,
                     colour=None if lossy and mode not in ("RGB", "L") else colour,
                     notes={"mode": mode, "format": fmt, "lossy": lossy})


def _exif_rotated(rng: random.Random) -> ImageCase:
    orientation = rng.randint(1, 8)
    w, h = rng.choice([(120, 80), (64, 200), (300, 65)])
    img = Image.new("RGB", (w, h), (200, 30, 30))
    exif = Image.Exif()
    exif[0x0112] = orientation
    fmt = rng.choice(["JPEG", "PNG", "WEBP"])
    data = encode(img, fmt, exif=exif.tobytes())
    upright = (h, w) if orientation >= 5 else (w, h)
    return ImageCase("exif", data, expect="ok", size=upright, notes={"orientation": orientation, "format": fmt})


def _animated(rng: random.Random) -> ImageCase:
    colours = [(255, 0, 0), (0, 0, 255), (0, 255, 0)]
    frames = [Image.new("RGB", (96, 80), c) for c in colours[:rng.randint(2, 3)]]
    fmt = rng.choice(["GIF", "PNG", "WEBP"])
    data = encode(frames[0], fmt, save_all=True, append_images=frames[1:], duration=100, loop=0)
    return ImageCase("animated", data, expect="ok", size=(96, 80), colour=colours[0], notes={"format": fmt})


def png_with_header_size(width: int, height: int) -> bytes:
    """A PNG whose IHDR claims ``width`` x ``height`` (valid CRCs) over a tiny IDAT."""
    def chunk(tag: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00" * 64))
            + chunk(b"IEND", b""))


def bomb_png(width: int = 9000, height: int = 9000) -> bytes:
    """A real decompression bomb: a greyscale PNG of zeros (81 MP by default, about
    80 kB compressed), over dwnb.image.MAX_IMAGE_PIXELS."""
    row = b"\x00" * (width + 1)
    compressor = zlib.compressobj(9)
    body = b"".join(compressor.compress(row) for _ in range(height)) + compressor.flush()

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", body) + chunk(b"IEND", b""))


def _huge_header(rng: random.Random) -> ImageCase:
    """Headers that claim a huge picture: PNG, JPEG (SOF patched), GIF, BMP."""
    fmt = rng.choice(["PNG", "JPEG", "GIF", "BMP"])
    w, h = rng.choice([(100_000, 100_000), (65_535, 65_535), (10_000, 8_001), (2**31 - 1, 1), (9_000, 9_000)])
    if fmt == "PNG":
        return ImageCase("huge_header", png_with_header_size(w, h), expect="error", notes={"format": fmt})
    w, h = min(w, 65_535), min(h, 65_535)
    if w * h <= 80_000_000:
        w, h = 65_535, 65_535
    data = bytearray(encode(Image.new("RGB", (64, 64), (10, 20, 30)), fmt))
    if fmt == "JPEG":
        at = data.find(b"\xff\xc0")
        data[at + 5:at + 9] = struct.pack(">HH", h, w)
    elif fmt == "GIF":
        data[6:10] = struct.pack("<HH", w, h)
    else:
        data[18:26] = struct.pack("<ii", w, h)
    return ImageCase("huge_header", bytes(data), expect="error", notes={"format": fmt, "claims": (w, h)})


def _damaged(rng: random.Random) -> ImageCase:
    """A valid file cut short or with bytes changed (may still decode: then its size must be right)."""
    base = _valid(rng) if rng.random() < 0.5 else _exif_rotated(rng)
    data = bytearray(base.data)  # type: ignore[arg-type]
    how = rng.choice(["truncate", "truncate", "flip", "zero_run"])
    if how == "truncate":
        data = data[:rng.randrange(len(data))]
    elif how == "flip":
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
    else:
        at = rng.randrange(len(data))
        data[at:at + rng.randint(1, 64)] = b"\x00" * 8
    return ImageCase("damaged", bytes(data), expect="any", size=None if how != "truncate" else None,
                     notes={"how": how, **base.notes})


def _garbage(rng: random.Random) -> ImageCase:
    n = rng.choice([0, 1, 8, 100, 5000])
    noise = bytes(rng.getrandbits(8) for _ in range(n))
    prefix = rng.choice([b"", b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"GIF89a", b"RIFF\x00\x00\x00\x00WEBP", b"BM",
                         b"II*\x00", b"<svg"])
    return ImageCase("garbage", prefix + noise, expect="error", notes={"prefix": prefix[:4].hex()})


def _odd_object(rng: random.Random) -> ImageCase:
    """A PIL image in an odd mode or a numpy array of odd dtype, shape or range."""
    if rng.random() < 0.5:
        mode = rng.choice(["1", "L", "P", "RGB", "RGBA", "CMYK", "YCbCr", "LAB", "HSV", "I", "F", "LA", "PA", "RGBX",
                           "RGBa", "La", "I;16", "I;16B", "I;16L"])
        size = rng.choice([(1, 1), (64, 64), (80, 120), (0, 0)])
        try:
            img = Image.new(mode, size)
        except ValueError:
            img = Image.new("RGB", size)
        return ImageCase("odd_object", img, source="object", expect="any", notes={"mode": mode})
    shape = rng.choice([(64, 64), (64, 64, 1), (64, 64, 2), (64, 64, 3), (64, 64, 4), (64, 64, 5), (0, 0, 3),
                        (3, 64, 64), (64,), (), (70, 70, 3, 1)])
    dtype = rng.choice([np.uint8, np.uint16, np.int8, np.float32, np.float64, np.bool_, np.complex64, object])
    arr = np.zeros(shape, dtype=dtype)
    fill = rng.choice([0, 1, 0.5, 2.0, -1.0, np.nan, np.inf, 255])
    try:
        arr[...] = fill
    except (ValueError, TypeError, OverflowError):
        pass
    return ImageCase("odd_object", arr, source="object", expect="any",
                     notes={"shape": shape, "dtype": np.dtype(dtype).name, "fill": repr(fill)})


def _bomb(rng: random.Random) -> ImageCase:
    return ImageCase("bomb", bomb_png(), expect="error")


def _large_ok(rng: random.Random) -> ImageCase:
    """A large (up to 40 MP) but allowed picture, well compressed: it must decode and be downscaled."""
    w, h = rng.choice([(4000, 3000), (8000, 5000), (2048, 2048)])
    img = Image.new("L", (w, h), 128)
    return ImageCase("large", encode(img, "PNG", compress_level=1), expect="ok", size=(w, h), colour=(128,) * 3)


IMAGE_KINDS = {"valid": (_valid, 4.0), "exif": (_exif_rotated, 1.0), "animated": (_animated, 1.0),
               "huge_header": (_huge_header, 1.0), "damaged": (_damaged, 3.0), "garbage": (_garbage, 1.0),
               "odd_object": (_odd_object, 1.5), "bomb": (_bomb, 0.02), "large": (_large_ok, 0.02)}


def image_case(rng: random.Random, kinds: list[str] | None = None) -> ImageCase:
    """One random image case (``kinds``: only those generators)."""
    names = kinds or list(IMAGE_KINDS)
    make = rng.choices([IMAGE_KINDS[k][0] for k in names], [IMAGE_KINDS[k][1] for k in names])[0]
    return make(rng)
