"""A pattern as a true-to-scale SVG drawing.

One SVG user unit is one centimetre: the ``viewBox`` is the sheet of the
:class:`~dwnb.pattern.layout.Layout` in cm and ``width``/``height`` carry the
unit ("123.4cm"), so a viewer or printer at 100% reproduces the panels at
their real size. The pattern's y axis points up and SVG's down: a sheet point
(x, y) is written as (x, H - y), coordinates only (no transform), so the
numbers in the file are the layout's. That flip mirrors the sense of rotation,
hence an arc that runs counter-clockwise in the pattern gets SVG sweep flag 0.

Each panel is a ``<g id="panel name" class="panel">`` holding its outline (one
path; Beziers as ``Q``/``C``, circle edges as ``A`` commands), the dashed seam
allowance if asked, the stitched edges redrawn in their stitch's colour with a
notch tick and the stitch letter at their midpoint, the edge ids and the name.

A panel given a :class:`~dwnb.pattern.panel_image.PanelImage` in ``textures``
has its fabric first, under everything else in its group: an ``<image>`` (the
texels as a base64 PNG, ``preserveAspectRatio="none"``, its width and height
in cm at 1:1) clipped by a ``<clipPath>`` of the outline, or of the seam
allowance with the image's edge texels extended over it. Image rows run top
down in both the PanelImage and SVG, so the texels go in unflipped; only the
image's corner is flipped like every other point.
"""
from __future__ import annotations

import base64
import io
import math
from collections.abc import Mapping
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from dwnb.pattern._output import output_path
from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight
from dwnb.pattern.layout import Layout, PlacedPanel, layout_pattern
from dwnb.pattern.marks import (edge_anchors, ALLOWANCE_COLOUR, EDGE_ID_COLOUR, EDGE_ID_HEIGHT, LINE_WIDTH, NAME_HEIGHT,
                    NOTCH_LENGTH, OUTLINE_COLOUR, STITCH_LABEL_HEIGHT, STITCH_LABEL_INSET, STITCH_LINE_WIDTH,
                    fit_label, panel_centre, stitch_colour, stitch_label, stitches_by_edge)
from dwnb.pattern.panel_image import PanelImage, check_textures
from dwnb.pattern.pattern import Pattern
from dwnb.pattern.stitch import EdgeRef

__all__ = ["pattern_to_svg", "save_svg", "layout_to_svg"]

_XLINK = ' xmlns:xlink="http://www.w3.org/1999/xlink"'


def _num(v: float) -> str:
    """A coordinate to 1e-4 cm (a micrometre), without trailing zeros."""
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


class _Flip:
    """Sheet (cm, y up) to SVG user units (cm, y down)."""

    def __init__(self, height: float):
        self.height = height

    def pair(self, p) -> tuple[str, str]:
        return _num(p[0]), _num(self.height - p[1])

    def xy(self, p) -> str:
        return ",".join(self.pair(p))


def _edge_command(placed: PlacedPanel, i: int, flip: _Flip) -> str:
    """The SVG path command drawing edge i from its start (the current point) to its end."""
    panel = placed.panel
    curve = panel.edges[i].curve
    p0, p1 = (placed.to_sheet(p) for p in panel.endpoints(i))
    if isinstance(curve, Straight):
        return f"L{flip.xy(p1)}"
    if isinstance(curve, (QuadraticBezier, CubicBezier)):
        ctrl = placed.to_sheet(panel.edge_control_points(i)[1:-1])
        letter = "Q" if isinstance(curve, QuadraticBezier) else "C"
        return letter + " ".join(flip.xy(c) for c in ctrl) + f" {flip.xy(p1)}"
    if isinstance(curve, CircleArc):
        _, r, _, sweep = curve.geometry(*panel.endpoints(i))
        large = 1 if abs(sweep) > math.pi else 0
        sweep_flag = 0 if sweep > 0 else 1  # y flip: counter-clockwise becomes SVG's negative-angle sense
        return f"A{_num(r)},{_num(r)} 0 {large} {sweep_flag} {flip.xy(p1)}"
    raise TypeError(f"panel {panel.name!r}, edge {i}: unknown curve type {type(curve).__name__}")


def outline_path(placed: PlacedPanel, flip: _Flip) -> str:
    """The ``d`` of the closed outline path of a placed panel."""
    panel = placed.panel
    start = placed.to_sheet(panel.vertices[panel.edges[0].start])
    parts = [f"M{flip.xy(start)}"] + [_edge_command(placed, i, flip) for i in range(len(panel.edges))]
    return " ".join(parts) + " Z"


def edge_path(placed: PlacedPanel, i: int, flip: _Flip) -> str:
    """The ``d`` of an open path along edge i alone."""
    start = placed.to_sheet(placed.panel.endpoints(i)[0])
    return f"M{flip.xy(start)} {_edge_command(placed, i, flip)}"


def _text(p, flip: _Flip, text: str, size: float, colour: str, cls: str, bounds: np.ndarray,
          weight: str = "normal") -> str:
    p, size = fit_label(p, text, size, bounds)
    x, y = flip.pair(p)
    return (f'<text class="{cls}" x="{x}" y="{y}" font-size="{_num(size)}" fill="{colour}" '
            f'font-weight="{weight}" text-anchor="middle" dominant-baseline="central">{escape(text)}</text>')


def _png_base64(rgba: np.ndarray) -> str:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(out, format="PNG")
    return base64.b64encode(out.getvalue()).decode("ascii")


def _fabric(placed: PlacedPanel, texture: PanelImage, flip: _Flip, clip_id: str) -> list[str]:
    """The ``<clipPath>`` and the ``<image>`` of a panel's fabric, 1:1 under its outline."""
    if placed.allowance is None:
        clip = f'<path d="{outline_path(placed, flip)}"/>'
        bounds = placed.bounds
    else:
        clip = f'<polygon points="{" ".join(flip.xy(p) for p in placed.allowance)}"/>'
        bounds = np.stack([placed.allowance.min(0), placed.allowance.max(0)])
    image = texture.extended_to(bounds - placed.offset)
    (x0, _), (x1, y1) = image.bounds + placed.offset
    x, y = flip.pair((x0, y1))  # SVG places an image by its top-left corner
    w, h = image.size
    return [f'<clipPath id="{clip_id}">{clip}</clipPath>',
            f'<image class="fabric" x="{x}" y="{y}" width="{_num(w)}" height="{_num(h)}" preserveAspectRatio="none" '
            f'clip-path="url(#{clip_id})" xlink:href="data:image/png;base64,{_png_base64(image.image)}"/>']


def _panel_group(placed: PlacedPanel, flip: _Flip, by_edge: dict, show_edge_ids: bool,
                 fabric: list[str] | None = None) -> list[str]:
    panel = placed.panel
    lines = [f'<g id={quoteattr(placed.name)} class="panel">'] + (fabric or [])
    if placed.allowance is not None:
        pts = " ".join(flip.xy(p) for p in placed.allowance)
        lines.append(f'<polygon class="seam-allowance" points="{pts}" fill="none" stroke="{ALLOWANCE_COLOUR}" '
                     f'stroke-width="{_num(LINE_WIDTH)}" stroke-dasharray="0.6,0.3"/>')
    lines.append(f'<path class="outline" d="{outline_path(placed, flip)}" fill="none" stroke="{OUTLINE_COLOUR}" '
                 f'stroke-width="{_num(LINE_WIDTH)}" stroke-linejoin="round"/>')
    anchors = edge_anchors(panel)
    for i in range(len(panel.edges)):
        ks = by_edge.get(EdgeRef(placed.name, i), [])
        anchor = anchors[i]
        if ks:
            colour = stitch_colour(ks[0])
            label = ",".join(stitch_label(k) for k in ks)
            (x1, y1), (x2, y2) = flip.pair(placed.to_sheet(anchor.midpoint)), \
                flip.pair(placed.to_sheet(anchor.inset(NOTCH_LENGTH)))
            lines.append(f'<path class="stitch" data-stitch={quoteattr(label)} d="{edge_path(placed, i, flip)}" '
                         f'fill="none" stroke="{colour}" stroke-width="{_num(STITCH_LINE_WIDTH)}"/>')
            lines.append(f'<line class="notch" x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" stroke="{colour}" '
                         f'stroke-width="{_num(STITCH_LINE_WIDTH)}"/>')
            lines.append(_text(placed.to_sheet(anchor.inset(STITCH_LABEL_INSET)), flip, label,
                               STITCH_LABEL_HEIGHT, colour, "stitch-label", placed.bounds, "bold"))
        if show_edge_ids:
            lines.append(_text(placed.to_sheet(anchor.edge_id_position()), flip, str(i), EDGE_ID_HEIGHT,
                               EDGE_ID_COLOUR, "edge-id", placed.bounds))
    lines.append(_text(placed.to_sheet(panel_centre(panel)), flip, placed.name, NAME_HEIGHT,
                       OUTLINE_COLOUR, "panel-name", placed.bounds, "bold"))
    lines.append("</g>")
    return lines


def layout_to_svg(layout: Layout, show_edge_ids: bool = True, *,
                  textures: Mapping[str, PanelImage] | None = None) -> str:
    """The SVG document (str) drawing a laid-out pattern, 1 user unit = 1 cm;
    ``textures`` (panel name -> PanelImage) puts those panels' fabric under their outlines."""
    fabrics = check_textures(textures, layout.panels)
    pattern = layout.pattern
    w, h = layout.width, layout.height
    flip = _Flip(h)
    by_edge = stitches_by_edge(pattern)
    allowance = "none" if layout.seam_allowance is None else f"{layout.seam_allowance:g} cm (dashed)"
    desc = (f"Sewing pattern {pattern.name!r}: {len(pattern.panels)} panels, {len(pattern.stitches)} stitches, "
            f"true to scale (1 user unit = 1 cm, y flipped from the pattern's y-up frame). Seam allowance: "
            f"{allowance}. Coloured edges with the same letter are sewn together; grey numbers are edge ids.")
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg"{_XLINK if fabrics else ""} version="1.1" '
        f'width="{_num(w)}cm" height="{_num(h)}cm" '
        f'viewBox="0 0 {_num(w)} {_num(h)}" font-family="Helvetica, Arial, sans-serif">',
        f"<title>{escape(pattern.name)}</title>",
        f"<desc>{escape(desc)}</desc>",
        f'<rect class="background" x="0" y="0" width="{_num(w)}" height="{_num(h)}" fill="#ffffff"/>',
    ]
    for k, (name, placed) in enumerate(layout.panels.items()):
        fabric = _fabric(placed, fabrics[name], flip, f"fabric-clip-{k}") if name in fabrics else None
        lines += _panel_group(placed, flip, by_edge, show_edge_ids, fabric)
    lines.append("</svg>")
    return "\n".join(lines) + "\n"


def pattern_to_svg(pattern: Pattern, seam_allowance: float | None = None, show_edge_ids: bool = True, *,
                   textures: Mapping[str, PanelImage] | None = None) -> str:
    """The SVG document (str) of ``pattern`` laid out flat, true to scale (cm);
    ``seam_allowance`` (cm) adds a dashed cutting line outside each panel,
    ``textures`` (panel name -> PanelImage) each panel's fabric under its outline."""
    return layout_to_svg(layout_pattern(pattern, seam_allowance=seam_allowance), show_edge_ids=show_edge_ids,
                         textures=textures)


def save_svg(pattern: Pattern, path: str | Path, *, seam_allowance: float | None = None,
             show_edge_ids: bool = True, textures: Mapping[str, PanelImage] | None = None) -> Path:
    """Write :func:`pattern_to_svg` (``seam_allowance``, ``show_edge_ids``, ``textures``) to ``path``; return it."""
    path = output_path(path)
    text = pattern_to_svg(pattern, seam_allowance=seam_allowance, show_edge_ids=show_edge_ids, textures=textures)
    path.write_text(text, encoding="utf-8")
    return path
