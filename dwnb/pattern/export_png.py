"""A pattern as a true-to-scale PNG picture (Pillow).

The same drawing as :mod:`~dwnb.pattern.export_svg`, rasterised: the layout's
sheet at ``dpi`` pixels per inch (``dpi / 2.54`` pixels per cm), white
background, the same colours and marks, text in Pillow's default font. The dpi
is written into the PNG (its pHYs chunk), so an image viewer or printer that
honours it prints the panels at their real size. By default the dpi is chosen
so that the picture is about ``DEFAULT_WIDTH_PX`` pixels wide (and at most ten times
as tall).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from dwnb.pattern._output import output_path
from dwnb.pattern.flatten import flatten_edge, flatten_outline
from dwnb.pattern.layout import Layout, layout_pattern
from dwnb.pattern.marks import (edge_anchors, ALLOWANCE_COLOUR, EDGE_ID_COLOUR, EDGE_ID_HEIGHT, LINE_WIDTH, NAME_HEIGHT,
                    NOTCH_LENGTH, OUTLINE_COLOUR, STITCH_LABEL_HEIGHT, STITCH_LABEL_INSET, STITCH_LINE_WIDTH,
                    fit_label, panel_centre, stitch_colour, stitch_label, stitches_by_edge)
from dwnb.pattern.pattern import Pattern
from dwnb.pattern.stitch import EdgeRef

__all__ = ["save_png", "layout_to_image", "default_dpi", "DEFAULT_WIDTH_PX"]

DEFAULT_WIDTH_PX = 1500
# The default picture is at most this many times DEFAULT_WIDTH_PX tall (15,000 px, 68 MB as RGB).
DEFAULT_HEIGHT_RATIO = 10
# Dash pattern of the seam allowance (cm on, cm off), as in the SVG.
_DASH = (0.6, 0.3)
# Smallest text Pillow's default font stays legible at (px).
_MIN_TEXT_PX = 8
# Largest picture side (px): 100 000 px is 8.5 m at 300 dpi, past any printer.
_MAX_SIDE_PX = 100_000


def default_dpi(layout: Layout, width_px: int = DEFAULT_WIDTH_PX) -> float:
    """The dpi at which the layout's sheet is ``width_px`` pixels wide, or lower where
    that would make it more than ``DEFAULT_HEIGHT_RATIO`` times as tall (a sheet of one
    narrow, tall panel: at 1500 px wide it could be millions of pixels tall)."""
    return min(width_px * 2.54 / layout.width, DEFAULT_HEIGHT_RATIO * width_px * 2.54 / layout.height)


class _Raster:
    """Sheet (cm, y up) to pixels (y down) at ``scale`` px per cm."""

    def __init__(self, layout: Layout, scale: float):
        self.scale = scale
        self.height = layout.height

    def px(self, points) -> list[tuple[float, float]]:
        p = np.atleast_2d(np.asarray(points, dtype=float))
        return [(float(x * self.scale), float((self.height - y) * self.scale)) for x, y in p]

    def width(self, cm: float) -> int:
        return max(1, round(cm * self.scale))


def _dashed(draw, raster: _Raster, ring: np.ndarray, colour: str, width: int) -> None:
    """Draw the closed polyline ``ring`` (n, 2) cm dashed with _DASH."""
    pts = np.vstack([ring, ring[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])  # arc length at each point
    period = sum(_DASH)
    for start in np.arange(0.0, s[-1], period):
        stop = min(start + _DASH[0], s[-1])
        inside = s[(s > start) & (s < stop)]
        at = np.concatenate([[start], inside, [stop]])
        dash = np.stack([np.interp(at, s, pts[:, 0]), np.interp(at, s, pts[:, 1])], axis=1)
        draw.line(raster.px(dash), fill=colour, width=width)


def _font(px: float):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=max(_MIN_TEXT_PX, round(px)))
    except TypeError:  # Pillow built without FreeType: a fixed bitmap font
        return ImageFont.load_default()


def layout_to_image(layout: Layout, dpi: float | None = None, show_edge_ids: bool = True):
    """The laid-out pattern drawn as an RGB ``PIL.Image`` at ``dpi`` (default
    :func:`default_dpi`); its size is the sheet's in inches times dpi, rounded up."""
    from PIL import Image, ImageDraw

    dpi = default_dpi(layout) if dpi is None else dpi
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float)) or not math.isfinite(dpi) or dpi <= 0:
        raise ValueError(f"dpi: must be a positive number of pixels per inch, got {dpi!r}")
    scale = dpi / 2.54
    size = (math.ceil(layout.width * scale - 1e-9), math.ceil(layout.height * scale - 1e-9))
    if max(size) > _MAX_SIDE_PX:
        raise ValueError(f"dpi: {dpi:g} makes a {size[0]} x {size[1]} px picture, over {_MAX_SIDE_PX} px a side")
    raster = _Raster(layout, scale)
    image = Image.new("RGB", size, "white")
    draw = ImageDraw.Draw(image)
    tolerance = 0.25 / scale  # a quarter pixel
    by_edge = stitches_by_edge(layout.pattern)

    def text(at, label: str, height: float, colour: str, bounds) -> None:
        at, height = fit_label(at, label, height, bounds)
        draw.text(raster.px(at)[0], label, fill=colour, font=_font(height * scale), anchor="mm")

    for name, placed in layout.panels.items():
        panel = placed.panel
        if placed.allowance is not None:
            _dashed(draw, raster, placed.allowance, ALLOWANCE_COLOUR, raster.width(LINE_WIDTH))
        ring = placed.to_sheet(flatten_outline(panel, tolerance))
        draw.line(raster.px(np.vstack([ring, ring[:1]])), fill=OUTLINE_COLOUR, width=raster.width(LINE_WIDTH),
                  joint="curve")
        anchors = edge_anchors(panel)
        for i in range(len(panel.edges)):
            ks = by_edge.get(EdgeRef(name, i), [])
            anchor = anchors[i]
            if ks:
                colour = stitch_colour(ks[0])
                width = raster.width(STITCH_LINE_WIDTH)
                draw.line(raster.px(placed.to_sheet(flatten_edge(panel, i, tolerance))), fill=colour, width=width,
                          joint="curve")
                draw.line(raster.px(placed.to_sheet([anchor.midpoint, anchor.inset(NOTCH_LENGTH)])), fill=colour,
                          width=width)
                text(placed.to_sheet(anchor.inset(STITCH_LABEL_INSET)), ",".join(stitch_label(k) for k in ks),
                     STITCH_LABEL_HEIGHT, colour, placed.bounds)
            if show_edge_ids:
                text(placed.to_sheet(anchor.edge_id_position()), str(i), EDGE_ID_HEIGHT, EDGE_ID_COLOUR,
                     placed.bounds)
        text(placed.to_sheet(panel_centre(panel)), name, NAME_HEIGHT, OUTLINE_COLOUR, placed.bounds)
    return image


def save_png(pattern: Pattern, path: str | Path, dpi: float | None = None, seam_allowance: float | None = None,
             show_edge_ids: bool = True) -> Path:
    """Write ``pattern`` laid out flat as a PNG at ``dpi`` pixels per inch (default:
    about 1500 px wide) to ``path``, the dpi recorded in the file; return the path.
    ``seam_allowance`` (cm) adds the dashed cutting line."""
    path = output_path(path)
    layout = layout_pattern(pattern, seam_allowance=seam_allowance)
    dpi = default_dpi(layout) if dpi is None else dpi
    image = layout_to_image(layout, dpi, show_edge_ids=show_edge_ids)
    image.save(path, format="PNG", dpi=(dpi, dpi))
    return path
