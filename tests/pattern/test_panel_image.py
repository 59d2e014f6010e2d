"""PanelImage (a panel's fabric in its own frame): validation, the texel grid kept
through extending and cropping, and the SVG export's fabric ``<image>``s, read
back with xml.etree and Pillow."""
from __future__ import annotations

import base64
import io
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from matplotlib.path import Path as MplPath
from PIL import Image

from dwnb.pattern import PanelImage, layout_pattern, load_pattern, pattern_to_svg, save_svg
from dwnb.pattern.flatten import flatten_outline, panel_bounds
from dwnb.pattern.panel_image import check_textures

ROOT = Path(__file__).resolve().parents[2]
HOODY = ROOT / "dwnb/data/patterns/garmentcode/hoody_mean_specification.json"
SVG = "{http://www.w3.org/2000/svg}"
XLINK_HREF = "{http://www.w3.org/1999/xlink}href"


def rgba(h: int, w: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (h, w, 4), dtype=np.uint8)


def panel_fabric(panel, texels_per_cm: float, seed: int = 0) -> PanelImage:
    """Random fabric over the panel's box, alpha 0 at the texels whose centre is outside the outline."""
    b = panel_bounds(panel)
    w, h = np.ceil((b[1] - b[0]) * texels_per_cm - 1e-9).astype(int)
    image = rgba(h, w, seed)
    xs = b[0, 0] + (np.arange(w) + 0.5) / texels_per_cm
    ys = b[0, 1] + h / texels_per_cm - (np.arange(h) + 0.5) / texels_per_cm
    xy = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    image[..., 3] = np.where(MplPath(flatten_outline(panel, 0.01)).contains_points(xy), 255, 0).reshape(h, w)
    return PanelImage(image, b[0], texels_per_cm)


# --------------------------------------------------------------------------- the type
def test_panel_image_bounds_and_validation():
    im = PanelImage(rgba(30, 20), np.array([-5.0, 2.0]), 4)
    assert im.shape == (30, 20) and im.texels_per_cm == 4.0 and isinstance(im.texels_per_cm, float)
    assert im.bounds == pytest.approx(np.array([[-5, 2], [0, 9.5]]))
    assert im.size == pytest.approx([5, 7.5])
    with pytest.raises(ValueError, match=r"image: expected shape \(H, W, 4\).*\(30, 20, 3\)"):
        PanelImage(rgba(30, 20)[..., :3], (0, 0), 4)
    with pytest.raises(ValueError, match=r"image: expected shape.*\(0, 20, 4\)"):
        PanelImage(rgba(0, 20), (0, 0), 4)
    with pytest.raises(ValueError, match="image: expected dtype uint8, got float64"):
        PanelImage(rgba(3, 2).astype(float), (0, 0), 4)
    with pytest.raises(ValueError, match="image: expected a .* numpy array, got list"):
        PanelImage([[[0, 0, 0, 0]]], (0, 0), 4)
    with pytest.raises(ValueError, match=r"origin: expected shape \(2,\)"):
        PanelImage(rgba(3, 2), (0, 0, 0), 4)
    with pytest.raises(ValueError, match="origin: must be finite"):
        PanelImage(rgba(3, 2), (np.nan, 0), 4)
    for bad in (0, -1.0, float("inf"), float("nan")):
        with pytest.raises(ValueError, match="texels_per_cm: must be a positive finite number"):
            PanelImage(rgba(3, 2), (0, 0), bad)
    for bad in (True, "4", None):
        with pytest.raises(ValueError, match="texels_per_cm: must be a number"):
            PanelImage(rgba(3, 2), (0, 0), bad)


def test_extended_to_keeps_the_texel_grid_and_fills_with_the_nearest_texel():
    image = np.zeros((4, 6, 4), dtype=np.uint8)
    image[1:3, 1:5] = [10, 20, 30, 255]   # the panel: the middle 2 x 4 texels
    image[1, 1] = [200, 0, 0, 255]        # its top-left texel, red
    im = PanelImage(image, (0.0, 0.0), 2.0)  # 3 x 2 cm
    big = im.extended_to([[-1.0, -0.6], [3.0, 2.5]])
    # whole texels: 2 left, 2 below (0.6 cm -> 1.2 -> 2), 0 right, 1 above
    assert big.shape == (4 + 1 + 2, 6 + 2)
    assert big.origin == pytest.approx([-1.0, -1.0])
    assert np.array_equal(big.image[1:5, 2:8][1:3, 1:5], image[1:3, 1:5])  # the old texels, in their places
    assert (big.image[..., 3] == 255).all()
    assert tuple(big.image[0, 0]) == (200, 0, 0, 255)  # the top-left corner takes the red texel's colour
    assert tuple(big.image[-1, -1]) == (10, 20, 30, 255)
    assert im.extended_to(im.bounds).shape == im.shape
    empty = PanelImage(np.zeros((2, 2, 4), dtype=np.uint8), (0, 0), 1.0)
    assert not empty.extended_to([[-1, -1], [3, 3]]).image.any()  # nothing to extend: transparent


def test_cropped_to_cuts_on_the_texel_grid():
    im = PanelImage(rgba(40, 30), (1.0, 2.0), 10.0)  # x 1..4, y 2..6 cm
    crop = im.cropped_to([[1.55, 3.0], [2.0, 10.0]])
    # columns 5 (x 1.5..1.6) to 10 (x 1.9..2.0); rows 0 (top, y 6) to 30 (y 3)
    assert crop.shape == (30, 5) and crop.origin == pytest.approx([1.5, 3.0])
    assert np.array_equal(crop.image, im.image[0:30, 5:10])
    assert im.cropped_to([[5, 5], [6, 6]]) is None
    assert im.cropped_to(im.bounds).shape == im.shape


def test_check_textures():
    im = PanelImage(rgba(2, 2), (0, 0), 1.0)
    assert check_textures(None, ["a"]) == {}
    assert check_textures({"a": im}, ["a", "b"]) == {"a": im}
    with pytest.raises(ValueError, match=r"textures: 'c' is not a panel of the pattern \(panels: a, b\)"):
        check_textures({"c": im}, ["a", "b"])
    with pytest.raises(ValueError, match=r"textures\['a'\]: expected a PanelImage, got str"):
        check_textures({"a": "fabric.png"}, ["a"])
    with pytest.raises(ValueError, match="textures: expected a mapping"):
        check_textures(im, ["a"])


# --------------------------------------------------------------------------- SVG
def decode(href: str) -> np.ndarray:
    prefix = "data:image/png;base64,"
    assert href.startswith(prefix)
    with Image.open(io.BytesIO(base64.b64decode(href[len(prefix):]))) as png:
        assert png.mode == "RGBA"
        return np.asarray(png)


@pytest.mark.parametrize("allowance", [None, 1.0])
def test_svg_puts_each_panels_fabric_under_it_at_one_to_one(allowance, tmp_path):
    pattern = load_pattern(HOODY)
    names = list(pattern.panels)[::2]
    tex = {name: panel_fabric(pattern.panels[name], 3.0 + k) for k, name in enumerate(names)}
    layout = layout_pattern(pattern, seam_allowance=allowance)
    root = ET.parse(save_svg(pattern, tmp_path / "p.svg", seam_allowance=allowance, textures=tex)).getroot()
    height = float(root.get("viewBox").split()[3])
    clips = {c.get("id"): c for c in root.iter(f"{SVG}clipPath")}
    assert len(list(root.iter(f"{SVG}image"))) == len(names) == len(clips)
    for g in root.iter(f"{SVG}g"):
        images = g.findall(f"{SVG}image")
        if g.get("id") not in tex:
            assert not images
            continue
        (image,) = images
        assert list(g)[1] is image  # first drawn after its clip path: under the outline and marks
        name, placed, im = g.get("id"), layout.panels[g.get("id")], tex[g.get("id")]
        assert image.get("preserveAspectRatio") == "none"
        x, y, w, h = (float(image.get(k)) for k in ("x", "y", "width", "height"))
        texels = decode(image.get(XLINK_HREF))
        tpc = im.texels_per_cm
        # texel size kept: the picture is exactly its texels at 1 / tpc cm each
        assert (w, h) == pytest.approx((texels.shape[1] / tpc, texels.shape[0] / tpc), abs=2e-4)
        # on im's texel grid, at origin + offset, y flipped (SVG places the top-left corner)
        steps = (np.array([x, height - y - h]) - placed.offset - im.origin) * tpc
        assert np.abs(steps - np.round(steps)).max() < 2e-3
        clip = clips[image.get("clip-path").removeprefix("url(#").removesuffix(")")]
        if allowance is None:
            # the image as given, at origin + offset
            assert (w, h) == pytest.approx((im.shape[1] / tpc, im.shape[0] / tpc), abs=2e-4)
            assert (x, height - y - h) == pytest.approx(tuple(placed.offset + im.origin), abs=2e-4)
            inside = im.image[..., 3] > 0
            assert np.array_equal(texels[inside], im.image[inside])  # the panel's texels as they were
            assert (texels[..., 3] == 255).all()  # the rest filled from the nearest
            assert clip[0].get("d") == g.find(f"{SVG}path[@class='outline']").get("d")
        else:
            # grown over the allowance: it covers the allowance polygon, the old texels where they were
            ring = placed.allowance
            assert x <= ring[:, 0].min() + 1e-4 and x + w >= ring[:, 0].max() - 1e-4
            assert height - y - h <= ring[:, 1].min() + 1e-4 and height - y >= ring[:, 1].max() - 1e-4
            top = height - (placed.offset[1] + im.bounds[1, 1])  # the given image's top edge, in SVG's y
            r0, c0 = np.round([(top - y) * tpc, (placed.offset[0] + im.origin[0] - x) * tpc]).astype(int)
            inner = texels[r0:r0 + im.shape[0], c0:c0 + im.shape[1]]
            inside = im.image[..., 3] > 0
            assert np.array_equal(inner[inside], im.image[inside])
            assert clip[0].tag == f"{SVG}polygon"
            assert clip[0].get("points") == g.find(f"{SVG}polygon[@class='seam-allowance']").get("points")


def test_untextured_svg_is_unchanged():
    pattern = load_pattern(HOODY)
    plain = pattern_to_svg(pattern, seam_allowance=1.0)
    assert pattern_to_svg(pattern, seam_allowance=1.0, textures={}) == plain
    assert "<image" not in plain and "xlink" not in plain
