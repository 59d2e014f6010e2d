"""The pattern drawing as inline SVG markup for an HTML widget.

It is :func:`dwnb.pattern.export_svg.pattern_to_svg` (true to scale, panel
names, stitched edges in matching colours with their letters) with these
changes for the screen: the sheet scales to the widget's width instead of
printing at its size in cm, so line widths become pixels; each outline is
filled with its panel's tint (the colour the 3D view gives that panel); and the
panel's name moves from ``id`` to ``data-panel``, since a page may hold several
drawings of one pattern and ids must be unique in it.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

from dwnb.pattern import Pattern
from dwnb.pattern.export_svg import pattern_to_svg
from dwnb.widgets.colours import panel_colour

__all__ = ["pattern_markup", "SVG_NS"]

SVG_NS = "http://www.w3.org/2000/svg"
TINT_OPACITY = 0.35
HIGHLIGHT_OPACITY = 0.75
# Pixels: the exports' widths are cm on paper, a hairline once the sheet is shrunk to a screen.
_SCREEN_WIDTHS = {"outline": 1.2, "stitch": 3.0, "notch": 2.0, "seam-allowance": 1.0}


def _strip_namespace(root: ET.Element) -> None:
    for el in root.iter():
        if el.tag.startswith("{"):
            el.tag = el.tag.split("}", 1)[1]


def pattern_markup(pattern: Pattern, highlight: str | None = None, seam_allowance: float | None = None,
                   max_height: int = 520) -> str:
    """``<svg>`` markup (str, no XML declaration) of ``pattern`` for inline HTML.

    highlight       a panel name drawn with a stronger tint and a thicker outline
    seam_allowance  cm, the dashed cutting line as in the exports
    max_height      pixels; the drawing fills the width up to this height
    """
    if highlight is not None and highlight not in pattern.panels:
        raise ValueError(f"highlight: no panel {highlight!r} (panels: {', '.join(pattern.panel_order)})")
    root = ET.fromstring(pattern_to_svg(pattern, seam_allowance=seam_allowance))
    _strip_namespace(root)
    root.set("xmlns", SVG_NS)
    for attr in ("width", "height"):
        root.attrib.pop(attr, None)
    root.set("class", "dwnb-pattern-svg")
    root.set("preserveAspectRatio", "xMidYMid meet")
    root.set("style", f"width:100%;height:auto;max-height:{int(max_height)}px")
    for el in root.iter():
        width = _SCREEN_WIDTHS.get(el.get("class", ""))
        if width is not None:  # line widths in screen pixels, whatever the drawing's scale
            el.set("stroke-width", str(width))
            el.set("vector-effect", "non-scaling-stroke")
    for group in root.iter("g"):
        if group.get("class") != "panel":
            continue
        name = group.attrib.pop("id")
        group.set("data-panel", name)
        (x0, y0), (x1, y1) = pattern.panels[name].bounds(spacing=0.5)
        tip = ET.Element("title")  # a hover names the panel where its label is too small to read
        tip.text = f"{name}: {x1 - x0:.1f} x {y1 - y0:.1f} cm"
        group.insert(0, tip)
        strong = name == highlight
        for path in group.iter("path"):
            if path.get("class") == "outline":
                path.set("fill", panel_colour(pattern.panel_index(name)))
                path.set("fill-opacity", str(HIGHLIGHT_OPACITY if strong else TINT_OPACITY))
                if strong:
                    path.set("stroke-width", str(2 * _SCREEN_WIDTHS["outline"]))
    return ET.tostring(root, encoding="unicode")
