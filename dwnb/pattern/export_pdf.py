"""A pattern as a printable PDF: the layout tiled 1:1 over A4 or Letter pages.

Written by hand (PDF 1.4, uncompressed content streams, the standard Helvetica
font), no dependency. Page 1 says how to print (at 100%, "actual size"), holds
a 5 cm calibration square to check that, and a map of the tiles. Every other
page is one tile of the sheet at 1:1: the printable area (the page less
``margin`` cm each side) shows the sheet, and neighbouring tiles share an
``overlap`` cm strip, marked with dashed lines and arrows, so the pages can be
trimmed or overlapped and taped. A tile is labelled with its row letter and
column number ("B3": second row from the top, third column) and names its
neighbours.

The drawing itself (outlines with native Bezier curves, circle arcs as cubic
pieces, stitch colours, notches, letters, edge ids, the dashed seam
allowance) is one Form XObject in sheet cm, placed once per tile.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from dwnb.pattern._output import output_path
from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight
from dwnb.pattern.layout import Layout, PlacedPanel, layout_pattern
from dwnb.pattern.marks import (edge_anchors, ALLOWANCE_COLOUR, EDGE_ID_COLOUR, EDGE_ID_HEIGHT, LINE_WIDTH, NAME_HEIGHT, NOTCH_LENGTH,
                    OUTLINE_COLOUR, STITCH_LABEL_HEIGHT, STITCH_LABEL_INSET, STITCH_LINE_WIDTH,
                    fit_label, panel_centre, stitch_colour, stitch_label, stitches_by_edge)
from dwnb.pattern.pattern import Pattern
from dwnb.pattern.stitch import EdgeRef

__all__ = ["save_pdf", "layout_to_pdf", "PAPER_SIZES", "tile_grid"]

PT_PER_CM = 72 / 2.54
PAPER_SIZES = {"A4": (21.0, 29.7), "Letter": (21.59, 27.94)}  # portrait (width, height), cm
CALIBRATION_CM = 5.0
# Mean advance of a Helvetica character in em, to centre text without metrics.
_HELVETICA_ADVANCE = 0.6


def _n(v: float) -> str:
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _rgb(hex_colour: str) -> str:
    r, g, b = (int(hex_colour[k:k + 2], 16) / 255 for k in (1, 3, 5))
    return f"{_n(r)} {_n(g)} {_n(b)}"


def _pdf_string(text: str) -> str:
    raw = text.encode("latin-1", "replace").decode("latin-1")
    return "(" + raw.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)") + ")"


def _text(at, text: str, size: float, colour: str) -> str:
    """Centred text at ``at`` (2,) in the current user units."""
    x = at[0] - _HELVETICA_ADVANCE * size * len(text) / 2
    y = at[1] - 0.35 * size
    return f"BT {_rgb(colour)} rg /F1 {_n(size)} Tf {_n(x)} {_n(y)} Td {_pdf_string(text)} Tj ET\n"


# --------------------------------------------------------------------------- the drawing
def _arc_cubics(centre, r, a0, sweep) -> list[np.ndarray]:
    """Cubic Bezier pieces (3 points each: two controls and an end) of an arc,
    each at most 90 degrees (radial error < 3e-4 r)."""
    n = max(1, math.ceil(abs(sweep) / (math.pi / 2) - 1e-9))
    d = sweep / n
    k = 4 / 3 * math.tan(d / 4)
    out = []
    for j in range(n):
        a, b = a0 + j * d, a0 + (j + 1) * d
        p, q = np.array([math.cos(a), math.sin(a)]), np.array([math.cos(b), math.sin(b)])
        tp, tq = np.array([-p[1], p[0]]), np.array([-q[1], q[0]])
        out.append(centre + r * np.stack([p + k * tp, q - k * tq, q]))
    return out


def _edge_ops(placed: PlacedPanel, i: int) -> str:
    """Path operators drawing edge i from the current point (its start) to its end."""
    panel = placed.panel
    curve = panel.edges[i].curve
    p0, p1 = panel.endpoints(i)
    if isinstance(curve, Straight):
        q = placed.to_sheet(p1)
        return f"{_n(q[0])} {_n(q[1])} l\n"
    if isinstance(curve, (QuadraticBezier, CubicBezier)):
        c = placed.to_sheet(panel.edge_control_points(i))
        if isinstance(curve, QuadraticBezier):  # degree elevation
            c = np.stack([c[0] + 2 / 3 * (c[1] - c[0]), c[2] + 2 / 3 * (c[1] - c[2]), c[2]])
        else:
            c = c[1:]
        return " ".join(f"{_n(x)} {_n(y)}" for x, y in c) + " c\n"
    if isinstance(curve, CircleArc):
        centre, r, a0, sweep = curve.geometry(p0, p1)
        pieces = _arc_cubics(placed.to_sheet(centre), r, a0, sweep)
        pieces[-1][-1] = placed.to_sheet(p1)
        return "".join(" ".join(f"{_n(x)} {_n(y)}" for x, y in c) + " c\n" for c in pieces)
    raise TypeError(f"panel {panel.name!r}, edge {i}: unknown curve type {type(curve).__name__}")


def _drawing(layout: Layout, show_edge_ids: bool = True) -> str:
    """The content stream of the whole sheet, in sheet cm (y up, like PDF)."""
    out = [f"1 1 1 rg 0 0 {_n(layout.width)} {_n(layout.height)} re f\n", "1 J 1 j\n"]
    by_edge = stitches_by_edge(layout.pattern)
    for name, placed in layout.panels.items():
        panel = placed.panel
        if placed.allowance is not None:
            ring = placed.allowance
            out.append(f"{_rgb(ALLOWANCE_COLOUR)} RG {_n(LINE_WIDTH)} w [0.6 0.3] 0 d\n")
            out.append(f"{_n(ring[0, 0])} {_n(ring[0, 1])} m\n")
            out += [f"{_n(x)} {_n(y)} l\n" for x, y in ring[1:]]
            out.append("s [] 0 d\n")
        start = placed.to_sheet(panel.vertices[panel.edges[0].start])
        out.append(f"{_rgb(OUTLINE_COLOUR)} RG {_n(LINE_WIDTH)} w {_n(start[0])} {_n(start[1])} m\n")
        out += [_edge_ops(placed, i) for i in range(len(panel.edges))]
        out.append("s\n")
        labels = []
        anchors = edge_anchors(panel)
        for i in range(len(panel.edges)):
            ks = by_edge.get(EdgeRef(name, i), [])
            anchor = anchors[i]
            if ks:
                colour = stitch_colour(ks[0])
                s = placed.to_sheet(panel.endpoints(i)[0])
                a, b = placed.to_sheet(anchor.midpoint), placed.to_sheet(anchor.inset(NOTCH_LENGTH))
                out.append(f"{_rgb(colour)} RG {_n(STITCH_LINE_WIDTH)} w {_n(s[0])} {_n(s[1])} m\n"
                           + _edge_ops(placed, i) + "S\n"
                           + f"{_n(a[0])} {_n(a[1])} m {_n(b[0])} {_n(b[1])} l S\n")
                labels.append((placed.to_sheet(anchor.inset(STITCH_LABEL_INSET)),
                               ",".join(stitch_label(k) for k in ks), STITCH_LABEL_HEIGHT, colour))
            if show_edge_ids:
                labels.append((placed.to_sheet(anchor.edge_id_position()), str(i), EDGE_ID_HEIGHT, EDGE_ID_COLOUR))
        labels.append((placed.to_sheet(panel_centre(panel)), name, NAME_HEIGHT, OUTLINE_COLOUR))
        for at, text, height, colour in labels:
            at, height = fit_label(at, text, height, placed.bounds)
            out.append(_text(at, text, height * 0.75, colour))  # cap height ~ 0.72 em
    return "".join(out)


# --------------------------------------------------------------------------- tiles
def tile_grid(layout: Layout, paper: str = "A4", margin: float = 1.0, overlap: float = 1.0) -> tuple[int, int]:
    """(rows, columns) of pages that tile the layout's sheet."""
    area = _printable(paper, margin)
    step = area - overlap
    if (step <= 0).any():
        raise ValueError(f"overlap: {overlap} cm leaves no room on {paper} with {margin} cm margins")
    cols = max(1, math.ceil((layout.width - overlap) / step[0] - 1e-9))
    rows = max(1, math.ceil((layout.height - overlap) / step[1] - 1e-9))
    return rows, cols


def _printable(paper: str, margin: float) -> np.ndarray:
    if paper not in PAPER_SIZES:
        raise ValueError(f"paper: {paper!r} is not one of {', '.join(PAPER_SIZES)}")
    if not (isinstance(margin, (int, float)) and 0 <= margin < 5):
        raise ValueError(f"margin: must be between 0 and 5 cm, got {margin!r}")
    return np.array(PAPER_SIZES[paper]) - 2 * margin


def _tile_name(r: int, c: int) -> str:
    return f"{stitch_label(r)}{c + 1}"


def _tile_page(layout: Layout, r: int, c: int, rows: int, cols: int, paper: str, margin: float,
               overlap: float) -> str:
    """Content stream (in cm: the page's first operator scales points to cm) of tile (r, c)."""
    area = _printable(paper, margin)
    step = area - overlap
    x0 = c * step[0]
    y0 = layout.height - r * step[1] - area[1]  # sheet y at the bottom of the printable area
    w, h = area
    ops = [f"{_n(PT_PER_CM)} 0 0 {_n(PT_PER_CM)} 0 0 cm\n",
           f"q {_n(margin)} {_n(margin)} {_n(w)} {_n(h)} re W n\n",
           f"1 0 0 1 {_n(margin - x0)} {_n(margin - y0)} cm /Drawing Do Q\n",
           f"0 0 0 RG 0.02 w {_n(margin)} {_n(margin)} {_n(w)} {_n(h)} re S\n"]
    # the overlap strips shared with the right and lower neighbours
    ops.append("0.5 0.5 0.5 RG 0.02 w [0.3 0.2] 0 d\n")
    if c + 1 < cols:
        x = margin + w - overlap
        ops.append(f"{_n(x)} {_n(margin)} m {_n(x)} {_n(margin + h)} l S\n")
    if r + 1 < rows:
        y = margin + overlap
        ops.append(f"{_n(margin)} {_n(y)} m {_n(margin + w)} {_n(y)} l S\n")
    if c > 0:
        x = margin + overlap
        ops.append(f"{_n(x)} {_n(margin)} m {_n(x)} {_n(margin + h)} l S\n")
    if r > 0:
        y = margin + h - overlap
        ops.append(f"{_n(margin)} {_n(y)} m {_n(margin + w)} {_n(y)} l S\n")
    ops.append("[] 0 d\n")
    # crosshairs at the printable area's corners for lining pages up
    for cx in (margin, margin + w):
        for cy in (margin, margin + h):
            ops.append(f"0 0 0 RG 0.02 w {_n(cx - 0.4)} {_n(cy)} m {_n(cx + 0.4)} {_n(cy)} l S "
                       f"{_n(cx)} {_n(cy - 0.4)} m {_n(cx)} {_n(cy + 0.4)} l S\n")
    page_w, page_h = PAPER_SIZES[paper]
    label = f"{layout.pattern.name}  page {_tile_name(r, c)} (row {r + 1} of {rows}, column {c + 1} of {cols})"
    ops.append(_text((page_w / 2, page_h - margin / 2), label, min(0.35, margin * 0.5), "#000000"))
    hints = []
    if c > 0:
        hints.append(f"left: {_tile_name(r, c - 1)}")
    if c + 1 < cols:
        hints.append(f"right: {_tile_name(r, c + 1)}")
    if r > 0:
        hints.append(f"above: {_tile_name(r - 1, c)}")
    if r + 1 < rows:
        hints.append(f"below: {_tile_name(r + 1, c)}")
    text = f"overlap {overlap:g} cm (dashed)   " + "   ".join(hints)
    ops.append(_text((page_w / 2, margin / 2), text, min(0.3, margin * 0.45), "#555555"))
    return "".join(ops)


def _cover_page(layout: Layout, rows: int, cols: int, paper: str, margin: float, overlap: float) -> str:
    page_w, page_h = PAPER_SIZES[paper]
    ops = [f"{_n(PT_PER_CM)} 0 0 {_n(PT_PER_CM)} 0 0 cm\n"]
    lines = [
        (f"Sewing pattern: {layout.pattern.name}", 0.6),
        (f"{len(layout.pattern.panels)} panels, {len(layout.pattern.stitches)} stitches, "
         f"sheet {layout.width:.1f} x {layout.height:.1f} cm on {rows} x {cols} {paper} pages", 0.35),
        ("Print at 100% / actual size (no fit to page). The square below must measure 5 cm.", 0.35),
        (f"Pages overlap by {overlap:g} cm (dashed lines); join them as in the map.", 0.35),
        ("seam allowance: " + ("none" if layout.seam_allowance is None else f"{layout.seam_allowance:g} cm (dashed)"),
         0.35),
    ]
    y = page_h - margin - 1.0
    for text, size in lines:
        ops.append(_text((page_w / 2, y), text, size, "#000000"))
        y -= size * 2.2
    # calibration square, 5 cm, with its size written inside
    sx, sy = margin + 1.0, y - CALIBRATION_CM - 0.5
    ops.append(f"0 0 0 RG 0.03 w {_n(sx)} {_n(sy)} {_n(CALIBRATION_CM)} {_n(CALIBRATION_CM)} re S\n")
    ops.append(_text((sx + CALIBRATION_CM / 2, sy + CALIBRATION_CM / 2), "5 cm", 0.5, "#000000"))
    # the tile map: the sheet scaled into the rest of the page, the drawing under the page grid
    top = sy - 1.0
    box = np.array([page_w - 2 * margin, top - margin])
    area = _printable(paper, margin)
    step = area - overlap
    # the tile grid starts at the sheet's top-left corner and covers all of it
    grid = np.array([(cols - 1) * step[0] + area[0], (rows - 1) * step[1] + area[1]])
    scale = float(min(box / grid))
    ox = margin + (box[0] - grid[0] * scale) / 2
    oy = margin + (box[1] - grid[1] * scale) / 2 - (layout.height - grid[1]) * scale
    ops.append(f"q {_n(scale)} 0 0 {_n(scale)} {_n(ox)} {_n(oy)} cm /Drawing Do Q\n")
    for r in range(rows):
        for c in range(cols):
            x = ox + c * step[0] * scale
            y = oy + (layout.height - r * step[1] - area[1]) * scale
            ops.append(f"0.8 0 0 RG 0.02 w {_n(x)} {_n(y)} {_n(area[0] * scale)} {_n(area[1] * scale)} re S\n")
            ops.append(_text((x + area[0] * scale / 2, y + area[1] * scale / 2), _tile_name(r, c),
                             max(0.2, min(0.8, area[0] * scale / 4)), "#cc0000"))
    return "".join(ops)


# --------------------------------------------------------------------------- the file
def layout_to_pdf(layout: Layout, paper: str = "A4", margin: float = 1.0, overlap: float = 1.0,
                  show_edge_ids: bool = True) -> bytes:
    """The PDF file (bytes): a cover page and one page per tile, 1:1."""
    rows, cols = tile_grid(layout, paper, margin, overlap)
    page_w, page_h = (v * PT_PER_CM for v in PAPER_SIZES[paper])
    objects: list[bytes] = []  # object k+1 is objects[k]

    def add(body: bytes) -> int:
        objects.append(body)
        return len(objects)

    def stream(dictionary: str, content: str) -> bytes:
        data = content.encode("latin-1")
        return f"<< {dictionary} /Length {len(data)} >>\nstream\n".encode() + data + b"\nendstream"

    catalog = add(b"")  # filled in at the end
    pages = add(b"")
    font = add(b"<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica /Encoding /WinAnsiEncoding >>")
    drawing = add(stream(f"/Type /XObject /Subtype /Form /BBox [0 0 {_n(layout.width)} {_n(layout.height)}] "
                         f"/Resources << /Font << /F1 {font} 0 R >> >>", _drawing(layout, show_edge_ids)))
    resources = f"/Resources << /Font << /F1 {font} 0 R >> /XObject << /Drawing {drawing} 0 R >> >>"
    contents = [_cover_page(layout, rows, cols, paper, margin, overlap)]
    contents += [_tile_page(layout, r, c, rows, cols, paper, margin, overlap) for r in range(rows)
                 for c in range(cols)]
    kids = []
    for content in contents:
        body = add(stream("", content))
        kids.append(add(f"<< /Type /Page /Parent {pages} 0 R /MediaBox [0 0 {_n(page_w)} {_n(page_h)}] "
                        f"{resources} /Contents {body} 0 R >>".encode()))
    objects[catalog - 1] = f"<< /Type /Catalog /Pages {pages} 0 R >>".encode()
    objects[pages - 1] = (f"<< /Type /Pages /Kids [{' '.join(f'{k} 0 R' for k in kids)}] "
                          f"/Count {len(kids)} >>").encode()
    info = add(f"<< /Title {_pdf_string(layout.pattern.name)} /Producer (dwnb) >>".encode())
    out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
    offsets = []
    for k, obj in enumerate(objects, start=1):
        offsets.append(len(out))
        out += f"{k} 0 obj\n".encode() + obj + b"\nendobj\n"
    xref = len(out)
    out += f"xref\n0 {len(objects) + 1}\n0000000000 65535 f \n".encode()
    out += b"".join(f"{o:010d} 00000 n \n".encode() for o in offsets)
    out += (f"trailer\n<< /Size {len(objects) + 1} /Root {catalog} 0 R /Info {info} 0 R >>\n"
            f"startxref\n{xref}\n%%EOF\n").encode()
    return bytes(out)


def save_pdf(pattern: Pattern, path: str | Path, seam_allowance: float | None = None, paper: str = "A4",
             margin: float = 1.0, overlap: float = 1.0) -> Path:
    """Write ``pattern`` as a tiled 1:1 PDF on ``paper`` ("A4" or "Letter") pages
    with ``margin`` cm margins and ``overlap`` cm shared between neighbouring
    pages to ``path``; return it. ``seam_allowance`` (cm) adds the cutting line."""
    path = output_path(path)
    layout = layout_pattern(pattern, seam_allowance=seam_allowance)
    path.write_bytes(layout_to_pdf(layout, paper, margin, overlap))
    return path
