"""Property-based fuzzing of image reading (issue 20): ``load_image`` (a file, a PIL
image, an array) and ``from_image_bytes`` either give a correct (H, W, 3) uint8
picture (upright, its first frame, 16-bit scaled, CMYK and alpha converted) or a
ValueError that says what it was reading, for odd and broken images made with Pillow
(tests/fuzz/fuzz_images.py): truncated PNG and JPEG, flipped bytes, garbage, 1x1,
16-bit, CMYK, EXIF-rotated, animated, greyscale with alpha, headers claiming
billions of pixels, a real decompression bomb.
"""
from __future__ import annotations

import random
import resource

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_cases import run_image_case, time_limit
from fuzz_images import IMAGE_KINDS, ImageCase, bomb_png, encode, image_case, png_with_header_size
from PIL import Image

from dwnb.image import MAX_IMAGE_PIXELS, from_image_bytes, load_image

_LIMIT_S = 60.0
_COMMON = [k for k in IMAGE_KINDS if k not in ("bomb", "large")]  # those two: once each, below

# Each example's randomness comes from one drawn seed (a Random the test makes from it):
# hypothesis's own st.randoms() records every draw, which made a case 10-20x slower.
_SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


def fuzz_settings(n: int) -> settings:
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@fuzz_settings(822)
@given(seed=_SEEDS)
def test_images_decode_correctly_or_raise_a_clear_value_error(seed: int, tmp_path) -> None:
    rng = random.Random(seed)
    case = image_case(rng, _COMMON)
    with time_limit(_LIMIT_S):
        run_image_case(case, tmp_path)


@fuzz_settings(120)
@given(seed=_SEEDS, kind=st.sampled_from(["exif", "animated", "huge_header"]))
def test_rotated_animated_and_huge_header_images(seed: int, kind: str, tmp_path) -> None:
    rng = random.Random(seed)
    case = image_case(rng, [kind])
    with time_limit(_LIMIT_S):
        run_image_case(case, tmp_path)


def test_a_decompression_bomb_is_refused_with_bounded_memory(tmp_path) -> None:
    data = bomb_png()  # 9000 x 9000, about 80 kB
    assert len(data) < 200_000
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for read in (lambda: from_image_bytes(data, "bomb"), lambda: load_image(_file(tmp_path, data))):
        with pytest.raises(ValueError, match="megapixels"):
            read()
    grown_mib = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown_mib < 64, f"refusing the bomb took {grown_mib:.0f} MiB"


def test_a_header_claiming_billions_of_pixels_is_refused() -> None:
    with pytest.raises(ValueError, match="megapixels"):
        from_image_bytes(png_with_header_size(100_000, 100_000), "header")
    assert 100_000 * 100_000 > MAX_IMAGE_PIXELS


def test_a_large_allowed_picture_is_downscaled(tmp_path) -> None:
    run_image_case(IMAGE_KINDS["large"][0](random.Random(0)), tmp_path)


@pytest.mark.parametrize("fmt", ["PNG", "JPEG"])
def test_every_truncation_of_a_small_image_is_handled(fmt: str, tmp_path) -> None:
    img = Image.fromarray(np.random.default_rng(0).integers(0, 255, (64, 80, 3), dtype=np.uint8))
    data = encode(img, fmt)
    for cut in range(0, len(data), max(1, len(data) // 60)):
        run_image_case(ImageCase("truncated", data[:cut], expect="any"), tmp_path)


def test_one_pixel_and_sixteen_bit_and_cmyk_and_la(tmp_path) -> None:
    with pytest.raises(ValueError, match="too small"):
        load_image(_file(tmp_path, encode(Image.new("RGB", (1, 1)), "PNG")))
    grey16 = Image.fromarray(np.full((70, 70), 32896, dtype=np.uint16))
    assert np.allclose(load_image(_file(tmp_path, encode(grey16, "PNG"))), 128, atol=1)
    cmyk = Image.new("CMYK", (70, 70), (0, 255, 255, 0))  # red
    assert np.allclose(load_image(_file(tmp_path, encode(cmyk, "TIFF")))[0, 0], (255, 0, 0), atol=2)
    la = Image.new("LA", (70, 70), (0, 0))  # black, fully transparent: white
    assert np.all(load_image(_file(tmp_path, encode(la, "PNG"))) == 255)


def _file(tmp_path, data: bytes):
    path = tmp_path / "image.bin"
    path.write_bytes(data)
    return path
