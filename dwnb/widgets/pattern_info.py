"""HTML tables describing a pattern: its panels, one panel's edges, its stitches.

Lengths are arc lengths in cm; a stitch's ratio is its longer side over its
shorter one, so 1.00 is a plain seam and anything above is a gather.
"""
from __future__ import annotations

from html import escape

from dwnb.pattern import CircleArc, CubicBezier, Pattern, QuadraticBezier
from dwnb.pattern.marks import stitch_label, stitches_by_edge
from dwnb.pattern.stitch import EdgeRef
from dwnb.widgets.colours import panel_colour, stitch_colour

__all__ = ["panels_table", "edges_table", "stitches_table", "pattern_info"]

GATHER = 1.01  # a ratio above this is shown as a gather
_TABLE = '<table class="{cls}" style="border-collapse:collapse;font-size:12px;margin-bottom:8px">'
_CELL = 'style="padding:1px 6px;text-align:{align}"'


def _swatch(colour: str) -> str:
    return (f'<span style="display:inline-block;width:10px;height:10px;background:{colour};'
            f'border:1px solid #555;margin-right:4px"></span>')


def _row(cells, aligns, cls: str = "") -> str:
    tds = "".join(f'<td {_CELL.format(align=a)}>{c}</td>' for c, a in zip(cells, aligns))
    return f'<tr class="{cls}">{tds}</tr>'


def _head(names) -> str:
    return "<tr>" + "".join(f'<th {_CELL.format(align="left")}>{escape(n)}</th>' for n in names) + "</tr>"


def _kind(curve) -> str:
    if isinstance(curve, QuadraticBezier):
        return "quadratic"
    if isinstance(curve, CubicBezier):
        return "cubic"
    if isinstance(curve, CircleArc):
        return "arc"
    return "straight"


def panels_table(pattern: Pattern) -> str:
    """One row per panel: tint, name, edge count, bounding box (cm) and area (cm^2)."""
    rows = [_TABLE.format(cls="dwnb-panels"), _head(["panel", "edges", "size cm", "area cm²"])]
    for k, name in enumerate(pattern.panel_order):
        panel = pattern.panels[name]
        (x0, y0), (x1, y1) = panel.bounds(spacing=0.5)
        name_cell = f'{_swatch(panel_colour(k))}<span class="dwnb-panel-name">{escape(name)}</span>'
        rows.append(_row([name_cell, str(len(panel.edges)), f"{x1 - x0:.1f} × {y1 - y0:.1f}", f"{panel.area(0.5):.0f}"],
                         ["left", "right", "right", "right"], "dwnb-panel-row"))
    return "".join(rows) + "</table>"


def edges_table(pattern: Pattern, name: str) -> str:
    """One row per edge of panel ``name``: id, kind, length, and the stitch sewing it."""
    panel = pattern.panel(name)
    by_edge = stitches_by_edge(pattern)
    rows = [_TABLE.format(cls="dwnb-edges"), _head(["edge", "kind", "length cm", "stitch"])]
    for i, edge in enumerate(panel.edges):
        ks = by_edge.get(EdgeRef(name, i), [])
        sewn = " ".join(f'{_swatch(stitch_colour(k))}{stitch_label(k)}' for k in ks)
        rows.append(_row([str(i), _kind(edge.curve), f"{panel.edge_length(i):.2f}", sewn],
                         ["right", "left", "right", "left"], "dwnb-edge-row"))
    return "".join(rows) + "</table>"


def stitches_table(pattern: Pattern) -> str:
    """One row per stitch: letter in its colour, both sides with their lengths, ratio."""
    rows = [_TABLE.format(cls="dwnb-stitches"), _head(["stitch", "a", "b", "ratio"])]
    for k, seam in enumerate(pattern.seams()):
        s = seam.stitch
        ratio = seam.ratio
        shown = f"<b>{ratio:.2f} gather</b>" if ratio > GATHER else f"{ratio:.2f}"
        rows.append(_row([f"{_swatch(stitch_colour(k))}{stitch_label(k)}",
                          f"{escape(s.a.panel)}:{s.a.edge} ({seam.length_a:.1f})",
                          f"{escape(s.b.panel)}:{s.b.edge} ({seam.length_b:.1f})", shown],
                         ["left", "left", "left", "right"], "dwnb-stitch-row"))
    return "".join(rows) + "</table>"


def pattern_info(pattern: Pattern) -> str:
    """The summary line, the panels table and the stitches table."""
    return (f'<div class="dwnb-pattern-info"><div style="font-size:12px;margin-bottom:6px">'
            f"{escape(pattern.summary())}</div>{panels_table(pattern)}{stitches_table(pattern)}</div>")
