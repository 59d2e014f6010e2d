"""A pattern as a printable PDF: the layout tiled 1:1 over A4 or Letter pages.

Written through matplotlib's PDF backend (``PdfPages`` and one ``Figure`` per
page, no pyplot and no change to rcParams, so two threads can write at once).
Page 1 says how to print (at 100%, "actual size"), holds a 5 cm calibration
square to check that, and a map of the tiles. Every other page is one tile of
the sheet at 1:1: the page is the paper's size in inches and one axes covers
its printable area (the page less ``margin`` cm each side) with data limits in
sheet cm, so one cm of the sheet is one cm of paper. Neighbouring tiles share an
``overlap`` cm strip, marked with dashed lines, and an arrow in the margin points
to each neighbour with its name, so the pages can be trimmed or overlapped and
taped. A tile is labelled with its row letter and column number ("B3": second
row from the top, third column).

The drawing (outlines with their true Bezier curves, circle arcs as cubic
pieces, stitch colours, notches, letters, edge ids, the dashed seam allowance)
is drawn on every tile a panel meets. A panel given a
:class:`~dwnb.pattern.panel_image.PanelImage` in ``textures`` has its fabric
under its outline, at its true place and 1:1: an image XObject (Flate
compressed) at the image's own resolution, cut on its texel grid to the texels
the tile shows, clipped to the outline, or to the seam-allowance polygon with
the edge texels extended over the allowance.
"""
from __future__ import annotations

import io
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from dwnb.pattern._output import output_path
from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight
from dwnb.pattern.errors import PatternError
from dwnb.pattern.layout import Layout, PlacedPanel, layout_pattern
from dwnb.pattern.limits import MAX_PDF_PAGES
from dwnb.pattern.marks import (ALLOWANCE_COLOUR, EDGE_ID_COLOUR, EDGE_ID_HEIGHT, LINE_WIDTH, NAME_HEIGHT,
                                NOTCH_LENGTH, OUTLINE_COLOUR, STITCH_LABEL_HEIGHT, STITCH_LABEL_INSET,
                                STITCH_LINE_WIDTH, edge_anchors, fit_label, panel_centre, stitch_colour,
                                stitch_label, stitches_by_edge)
from dwnb.pattern.panel_image import PanelImage, check_textures
from dwnb.pattern.pattern import Pattern
from dwnb.pattern.stitch import EdgeRef

if TYPE_CHECKING:
    from matplotlib.path import Path as MplPath

__all__ = ["save_pdf", "layout_to_pdf", "PAPER_SIZES", "tile_grid", "PT_PER_CM"]

PT_PER_CM = 72 / 2.54
PAPER_SIZES = {"A4": (21.0, 29.7), "Letter": (21.59, 27.94)}  # portrait (width, height), cm
CALIBRATION_CM = 5.0
# Font size (em) of a label as a share of its height on the sheet, as the
# hand-written PDF had it: the cap height is then about half the label's height.
_EM_PER_HEIGHT = 0.75
# Page furniture, in cm on paper: thin black lines, grey dashes for the overlap.
_THIN = 0.02
_OVERLAP_DASH = (0.3, 0.2)
_ALLOWANCE_DASH = (0.6, 0.3)
# A drawn panel reaches this far (cm) past its extent at most (line widths).
_INK = 0.5


def _pt(cm: float) -> float:
    return cm * PT_PER_CM


def _dashes(on: float, off: float, width: float) -> tuple[float, tuple[float, float]]:
    """A matplotlib dashed linestyle of ``on``/``off`` cm for a line ``width`` cm
    wide, whether or not rcParams scale dashes by the line width."""
    from matplotlib import rcParams

    unit = width if rcParams["lines.scale_dashes"] else 1 / PT_PER_CM
    return 0.0, (on / unit, off / unit)


# --------------------------------------------------------------------------- paths
def _arc_cubics(centre: np.ndarray, r: float, a0: float, sweep: float) -> list[np.ndarray]:
    """Cubic Bezier pieces (3 points each: two controls and an end) of an arc,
    each at most 45 degrees (radial error < 5e-6 r: 2.5 um on a 50 cm radius)."""
    n = max(1, math.ceil(abs(sweep) / (math.pi / 4) - 1e-9))
    d = sweep / n
    k = 4 / 3 * math.tan(d / 4)
    out = []
    for j in range(n):
        a, b = a0 + j * d, a0 + (j + 1) * d
        p, q = np.array([math.cos(a), math.sin(a)]), np.array([math.cos(b), math.sin(b)])
        tp, tq = np.array([-p[1], p[0]]), np.array([-q[1], q[0]])
        out.append(centre + r * np.stack([p + k * tp, q - k * tq, q]))
    return out


def _edge_pieces(placed: PlacedPanel, i: int) -> tuple[list[np.ndarray], list[int]]:
    """Vertices (sheet cm) and matplotlib Path codes drawing edge i from the
    current point (its start) to its end: a line, or cubic Bezier pieces."""
    from matplotlib.path import Path as MplPath

    panel = placed.panel
    curve = panel.edges[i].curve
    p0, p1 = panel.endpoints(i)
    if isinstance(curve, Straight):
        return [placed.to_sheet(p1)], [int(MplPath.LINETO)]
    if isinstance(curve, (QuadraticBezier, CubicBezier)):
        c = placed.to_sheet(panel.edge_control_points(i))
        if isinstance(curve, QuadraticBezier):  # degree elevation: PDF draws cubics only
            c = np.stack([c[0] + 2 / 3 * (c[1] - c[0]), c[2] + 2 / 3 * (c[1] - c[2]), c[2]])
        else:
            c = c[1:]
        return list(c), [int(MplPath.CURVE4)] * 3
    if isinstance(curve, CircleArc):
        centre, r, a0, sweep = curve.geometry(p0, p1)
        pieces = _arc_cubics(placed.to_sheet(centre), r, a0, sweep)
        pieces[-1][-1] = placed.to_sheet(p1)
        return [v for c in pieces for v in c], [int(MplPath.CURVE4)] * (3 * len(pieces))
    raise TypeError(f"panel {panel.name!r}, edge {i}: unknown curve type {type(curve).__name__}")


def _path(vertices: list[np.ndarray], codes: list[int]) -> MplPath:
    from matplotlib.path import Path as MplPath

    path = MplPath(np.array(vertices, dtype=float), codes)
    path.should_simplify = False  # print every vertex as given
    return path


def _outline_path(placed: PlacedPanel, stroke: bool = False) -> MplPath:
    """The closed outline of a placed panel as a matplotlib Path in sheet cm.

    ``stroke`` gives the version to stroke: matplotlib clips a stroked path to
    the page by moving the end of a line that leaves it onto the page's edge,
    and a Bezier after that line would then start there, bent out of shape (on
    the page too); so every curve that follows a line starts with a move to its
    true start, and the outline is closed by its last edge (round caps and
    joins make the seams invisible) rather than by a close that would return to
    that move."""
    from matplotlib.path import Path as MplPath

    panel = placed.panel
    vertices = [placed.to_sheet(panel.vertices[panel.edges[0].start])]
    codes = [int(MplPath.MOVETO)]
    for i in range(len(panel.edges)):
        v, c = _edge_pieces(placed, i)
        if stroke and c[0] == MplPath.CURVE4 and codes[-1] == MplPath.LINETO:
            vertices.append(vertices[-1])
            codes.append(int(MplPath.MOVETO))
        vertices += v
        codes += c
    if stroke:
        return _path(vertices, codes)
    return _path(vertices + [vertices[0]], codes + [int(MplPath.CLOSEPOLY)])


def _edge_path(placed: PlacedPanel, i: int) -> MplPath:
    from matplotlib.path import Path as MplPath

    v, c = _edge_pieces(placed, i)
    return _path([placed.to_sheet(placed.panel.endpoints(i)[0])] + v, [int(MplPath.MOVETO)] + c)


def _ring_path(ring: np.ndarray) -> MplPath:
    from matplotlib.path import Path as MplPath

    codes = [int(MplPath.MOVETO)] + [int(MplPath.LINETO)] * (len(ring) - 1) + [int(MplPath.CLOSEPOLY)]
    return _path(list(ring) + [ring[0]], codes)


# --------------------------------------------------------------------------- the drawing
class _PanelMarks(NamedTuple):
    """Everything drawn for one placed panel, in sheet cm, made once per file."""

    placed: PlacedPanel
    outline: MplPath                               # to stroke (see _outline_path), with Bezier codes
    allowance: MplPath | None                      # the seam allowance's closed polygon
    clip: MplPath                                  # what the fabric is clipped to: allowance, else outline
    clip_bounds: np.ndarray                        # (2, 2) cm
    strokes: list[tuple[MplPath, str]]             # (path, colour): stitched edges and their notches
    labels: list[tuple[np.ndarray, str, float, str]]  # (centre, text, em cm, colour), fitted to the panel
    fabric: PanelImage | None                      # extended over clip_bounds


def _panel_marks(placed: PlacedPanel, by_edge: dict, show_edge_ids: bool, texture: PanelImage | None) -> _PanelMarks:
    from matplotlib.path import Path as MplPath

    panel = placed.panel
    outline = _outline_path(placed, stroke=True)
    allowance, clip, clip_bounds = None, _outline_path(placed), placed.bounds
    if placed.allowance is not None:
        allowance = clip = _ring_path(placed.allowance)
        clip_bounds = np.stack([placed.allowance.min(0), placed.allowance.max(0)])
    strokes, labels = [], []
    anchors = edge_anchors(panel)
    for i in range(len(panel.edges)):
        ks = by_edge.get(EdgeRef(placed.name, i), [])
        anchor = anchors[i]
        if ks:
            colour = stitch_colour(ks[0])
            strokes.append((_edge_path(placed, i), colour))
            notch = placed.to_sheet([anchor.midpoint, anchor.inset(NOTCH_LENGTH)])
            strokes.append((_path(list(notch), [int(MplPath.MOVETO), int(MplPath.LINETO)]), colour))
            labels.append((placed.to_sheet(anchor.inset(STITCH_LABEL_INSET)),
                           ",".join(stitch_label(k) for k in ks), STITCH_LABEL_HEIGHT, colour))
        if show_edge_ids:
            labels.append((placed.to_sheet(anchor.edge_id_position()), str(i), EDGE_ID_HEIGHT, EDGE_ID_COLOUR))
    labels.append((placed.to_sheet(panel_centre(panel)), placed.name, NAME_HEIGHT, OUTLINE_COLOUR))
    fitted = []
    for at, text, height, colour in labels:
        at, height = fit_label(at, text, height, placed.bounds)
        fitted.append((at, text, height * _EM_PER_HEIGHT, colour))
    fabric = None if texture is None else texture.extended_to(clip_bounds - placed.offset)
    return _PanelMarks(placed, outline, allowance, clip, clip_bounds, strokes, fitted, fabric)


def _sheet_marks(layout: Layout, show_edge_ids: bool,
                 textures: Mapping[str, PanelImage] | None) -> list[_PanelMarks]:
    fabrics = check_textures(textures, layout.panels)
    by_edge = stitches_by_edge(layout.pattern)
    return [_panel_marks(placed, by_edge, show_edge_ids, fabrics.get(name)) for name, placed in layout.panels.items()]


def _draw_fabric(ax, marks: _PanelMarks, view: np.ndarray | None) -> None:
    """The panel's fabric under its outline, cut to the texels inside ``view``
    (2, 2) sheet cm (None: all), clipped to the outline or the allowance."""
    from matplotlib.patches import PathPatch

    placed, bounds = marks.placed, marks.clip_bounds
    if marks.fabric is None:
        return
    if view is not None:
        bounds = np.stack([np.maximum(bounds[0], view[0]), np.minimum(bounds[1], view[1])])
        if (bounds[1] <= bounds[0]).any():
            return
    crop = marks.fabric.cropped_to(bounds - placed.offset)
    if crop is None:
        return
    (x0, y0), (x1, y1) = crop.bounds + placed.offset
    # "none": the texels go into the file unsampled, each drawn as a square by the viewer
    im = ax.imshow(crop.image, extent=(x0, x1, y0, y1), origin="upper", interpolation="none", aspect="auto",
                   zorder=0)
    im.set_clip_path(PathPatch(marks.clip, transform=ax.transData))


def _draw_panel(ax, marks: _PanelMarks, scale: float, view: np.ndarray | None) -> None:
    """A panel's outline, allowance, stitches, notches and labels on ``ax`` (sheet
    cm); ``scale`` shrinks line widths and text with the drawing (the tile map).
    Labels wholly outside ``view`` (2, 2) sheet cm are left out: clipped away anyway."""
    from matplotlib.patches import PathPatch

    line = {"fill": False, "capstyle": "round", "joinstyle": "round", "zorder": 1}
    if marks.allowance is not None:
        ax.add_artist(PathPatch(marks.allowance, edgecolor=ALLOWANCE_COLOUR, linewidth=_pt(LINE_WIDTH * scale),
                                linestyle=_dashes(*_ALLOWANCE_DASH, LINE_WIDTH), **line))
    ax.add_artist(PathPatch(marks.outline, edgecolor=OUTLINE_COLOUR, linewidth=_pt(LINE_WIDTH * scale), **line))
    for path, colour in marks.strokes:
        ax.add_artist(PathPatch(path, edgecolor=colour, linewidth=_pt(STITCH_LINE_WIDTH * scale), **line))
    for at, text, size, colour in marks.labels:
        # a generous box: an em per character and two ems tall
        if view is not None and (np.abs(at - np.clip(at, view[0], view[1])) > size * np.array([len(text), 2])).any():
            continue
        _text(ax, at, text, size * scale, colour, zorder=2, clip_on=True)


def _draw_sheet(ax, sheet: list[_PanelMarks], scale: float = 1.0, view: np.ndarray | None = None,
                fabric: bool = True) -> None:
    """The panels that meet ``view`` (2, 2) sheet cm (None: all), with their fabric."""
    for marks in sheet:
        extent = marks.placed.extent
        if view is not None and ((extent[0] - _INK > view[1]).any() or (extent[1] + _INK < view[0]).any()):
            continue
        if fabric:
            _draw_fabric(ax, marks, view)
        _draw_panel(ax, marks, scale, view)


def _text(ax, at, text: str, size_cm: float, colour: str, **kwargs) -> None:
    """Centred text at ``at`` (2,) in ``ax``'s data cm, its em ``size_cm`` cm on paper;
    written as it is (a "$" in a panel name is no mathtext, and rcParams' usetex is ignored)."""
    if size_cm > 0:
        ax.text(float(at[0]), float(at[1]), text, fontsize=_pt(size_cm), color=colour, ha="center", va="center",
                fontfamily="sans-serif", usetex=False, parse_math=False, **kwargs)


# --------------------------------------------------------------------------- pages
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
    if isinstance(margin, bool) or not (isinstance(margin, (int, float)) and 0 <= margin < 5):
        raise ValueError(f"margin: must be between 0 and 5 cm, got {margin!r}")
    return np.array(PAPER_SIZES[paper]) - 2 * margin


def _tile_name(r: int, c: int) -> str:
    return f"{stitch_label(r)}{c + 1}"


class _Page:
    """A blank page: a Figure the paper's size, and its furniture placed in page
    cm (x right, y up from the lower-left corner) without the cost of an axes."""

    def __init__(self, paper: str):
        from matplotlib.figure import Figure
        from matplotlib.transforms import Affine2D

        page_w, page_h = PAPER_SIZES[paper]
        self.figure = Figure(figsize=(page_w / 2.54, page_h / 2.54), dpi=72, facecolor="white")
        self.transform = Affine2D().scale(1 / 2.54) + self.figure.dpi_scale_trans

    def add_artist(self, artist) -> None:
        artist.set_transform(self.transform)
        artist.set_zorder(3)  # over the sheet
        self.figure.add_artist(artist)

    def text(self, x: float, y: float, text: str, **kwargs) -> None:
        self.figure.text(x, y, text, transform=self.transform, zorder=3, **kwargs)


def _axes(fig, paper: str, rect: tuple[float, float, float, float], limits, zorder: float = 1):
    """Axes filling ``rect`` (x, y, width, height) page cm, data ``limits`` ((x0, y0), (x1, y1))."""
    page_w, page_h = PAPER_SIZES[paper]
    x, y, w, h = rect
    ax = fig.add_axes((x / page_w, y / page_h, w / page_w, h / page_h), zorder=zorder)
    ax.set_axis_off()
    ax.set_autoscale_on(False)
    (x0, y0), (x1, y1) = limits
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return ax


def _tile_origin(layout: Layout, r: int, c: int, area: np.ndarray, overlap: float) -> np.ndarray:
    """(2,) sheet cm of tile (r, c)'s lower-left corner; tile (0, 0) is the sheet's top left."""
    step = area - overlap
    return np.array([c * step[0], layout.height - r * step[1] - area[1]])


def _arrow(ax, tip: tuple[float, float], direction: tuple[float, float], size: float, name: str) -> None:
    """A filled triangle ``size`` cm long pointing along ``direction`` with its tip
    at ``tip`` (page cm), the neighbour's ``name`` behind it."""
    from matplotlib.patches import Polygon

    t, d = np.asarray(tip, dtype=float), np.asarray(direction, dtype=float)
    n = np.array([-d[1], d[0]])
    ax.add_artist(Polygon([t, t - size * d + 0.5 * size * n, t - size * d - 0.5 * size * n], closed=True,
                          facecolor="#555555", edgecolor="none"))
    _text(ax, t - 2.2 * size * d, name, size, "#555555")


def _tile_figure(layout: Layout, sheet_marks: list[_PanelMarks], r: int, c: int, rows: int, cols: int, paper: str,
                 margin: float, overlap: float):
    """The page of tile (r, c): the sheet at 1:1 in the printable area, its marks around."""
    area = _printable(paper, margin)
    w, h = area
    origin = _tile_origin(layout, r, c, area, overlap)
    page = _Page(paper)
    fig = page.figure
    view = np.stack([origin, origin + area])
    sheet = _axes(fig, paper, (margin, margin, w, h), view)
    _draw_sheet(sheet, sheet_marks, 1.0, view)
    thin = {"color": "#000000", "linewidth": _pt(_THIN)}
    page.add_artist(_rectangle((margin, margin), w, h, thin))
    dashed = {"color": "#808080", "linewidth": _pt(_THIN), "linestyle": _dashes(*_OVERLAP_DASH, _THIN)}
    if c + 1 < cols:  # the overlap strips shared with each neighbour
        _line(page, [margin + w - overlap] * 2, [margin, margin + h], dashed)
    if r + 1 < rows:
        _line(page, [margin, margin + w], [margin + overlap] * 2, dashed)
    if c > 0:
        _line(page, [margin + overlap] * 2, [margin, margin + h], dashed)
    if r > 0:
        _line(page, [margin, margin + w], [margin + h - overlap] * 2, dashed)
    for cx in (margin, margin + w):  # crosshairs at the printable area's corners for lining pages up
        for cy in (margin, margin + h):
            _line(page, [cx - 0.4, cx + 0.4], [cy, cy], thin)
            _line(page, [cx, cx], [cy - 0.4, cy + 0.4], thin)
    page_w, page_h = PAPER_SIZES[paper]
    label = f"{layout.pattern.name}  page {_tile_name(r, c)} (row {r + 1} of {rows}, column {c + 1} of {cols})"
    _text(page, (page_w / 2, page_h - margin / 2), label, min(0.35, margin * 0.5), "#000000")
    hints, size = [], min(0.3, margin * 0.4)
    for ok, where, rc, tip, d in ((c > 0, "left", (r, c - 1), (margin * 0.15, page_h / 2), (-1, 0)),
                                  (c + 1 < cols, "right", (r, c + 1), (page_w - margin * 0.15, page_h / 2), (1, 0)),
                                  (r > 0, "above", (r - 1, c), (margin + 1.0, page_h - margin * 0.15), (0, 1)),
                                  (r + 1 < rows, "below", (r + 1, c), (margin + 1.0, margin * 0.15), (0, -1))):
        if ok:
            hints.append(f"{where}: {_tile_name(*rc)}")
            if size > 0:
                _arrow(page, tip, d, size, _tile_name(*rc))
    text = f"overlap {overlap:g} cm (dashed)   " + "   ".join(hints)
    _text(page, (page_w / 2, margin / 2), text, min(0.3, margin * 0.45), "#555555")
    return fig


def _line(ax, xs: list[float], ys: list[float], style: dict) -> None:
    from matplotlib.lines import Line2D

    ax.add_artist(Line2D(xs, ys, **style))


def _rectangle(corner: tuple[float, float], w: float, h: float, style: dict):
    from matplotlib.patches import Rectangle

    return Rectangle(corner, w, h, fill=False, edgecolor=style["color"], linewidth=style["linewidth"])


def _cover_figure(layout: Layout, sheet_marks: list[_PanelMarks], rows: int, cols: int, paper: str, margin: float,
                  overlap: float):
    """Page 1: how to print, the calibration square and the map of the tiles."""
    page_w, page_h = PAPER_SIZES[paper]
    page = _Page(paper)
    fig = page.figure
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
        _text(page, (page_w / 2, y), text, size, "#000000")
        y -= size * 2.2
    # calibration square, 5 cm, with its size written inside
    sx, sy = margin + 1.0, y - CALIBRATION_CM - 0.5
    page.add_artist(_rectangle((sx, sy), CALIBRATION_CM, CALIBRATION_CM, {"color": "#000000", "linewidth": _pt(0.03)}))
    _text(page, (sx + CALIBRATION_CM / 2, sy + CALIBRATION_CM / 2), "5 cm", 0.5, "#000000")
    # the tile map: the sheet scaled into the rest of the page, the tile grid over it
    top = sy - 1.0
    box = np.array([page_w - 2 * margin, top - margin])
    area = _printable(paper, margin)
    step = area - overlap
    # the tile grid starts at the sheet's top-left corner and covers all of it
    grid = np.array([(cols - 1) * step[0] + area[0], (rows - 1) * step[1] + area[1]])
    scale = float(min(box / grid))
    ox = margin + (box[0] - grid[0] * scale) / 2
    oy = margin + (box[1] - grid[1] * scale) / 2 - (layout.height - grid[1]) * scale
    # an axes over the whole page whose data cm are sheet cm: page = (ox, oy) + scale * sheet
    sheet = _axes(fig, paper, (0.0, 0.0, page_w, page_h),
                  ((-ox / scale, -oy / scale), ((page_w - ox) / scale, (page_h - oy) / scale)), zorder=2)
    _draw_sheet(sheet, sheet_marks, scale, fabric=False)
    for r in range(rows):
        for c in range(cols):
            corner = _tile_origin(layout, r, c, area, overlap)
            sheet.add_artist(_rectangle((float(corner[0]), float(corner[1])), float(area[0]), float(area[1]),
                                        {"color": "#cc0000", "linewidth": _pt(0.02)}))
            _text(sheet, corner + area / 2, _tile_name(r, c), max(0.2, min(0.8, area[0] * scale / 4)), "#cc0000")
    return fig


# --------------------------------------------------------------------------- the file
def _save(pdf, fig) -> None:
    """Append ``fig`` as a page, every savefig argument given so that no rcParam
    (a "tight" bbox, a dpi, a colour) changes the page."""
    pdf.savefig(fig, dpi=72, facecolor="white", edgecolor="none", bbox_inches=fig.bbox_inches, pad_inches=0)


def layout_to_pdf(layout: Layout, paper: str = "A4", margin: float = 1.0, overlap: float = 1.0,
                  show_edge_ids: bool = True, *, textures: Mapping[str, PanelImage] | None = None) -> bytes:
    """The PDF file (bytes): a cover page and one page per tile, 1:1. ``textures``
    (panel name -> PanelImage) draws those panels' fabric under their outlines.
    PatternError when that is more than MAX_PDF_PAGES pages (dwnb.pattern.limits)."""
    from matplotlib.backends.backend_pdf import PdfPages

    rows, cols = tile_grid(layout, paper, margin, overlap)
    if rows * cols + 1 > MAX_PDF_PAGES:
        raise PatternError(f"the laid-out pattern is {layout.width / 100:.3g} x {layout.height / 100:.3g} m: "
                           f"{rows * cols + 1} {paper} pages, the limit is {MAX_PDF_PAGES} "
                           f"(dwnb.pattern.limits.MAX_PDF_PAGES)")
    sheet_marks = _sheet_marks(layout, show_edge_ids, textures)
    out = io.BytesIO()
    # no CreationDate: the same pattern writes the same bytes
    metadata = {"Title": layout.pattern.name, "Creator": "dwnb", "CreationDate": None}
    with PdfPages(out, metadata=metadata) as pdf:
        _save(pdf, _cover_figure(layout, sheet_marks, rows, cols, paper, margin, overlap))
        for r in range(rows):  # one page at a time, so only one page's artists are alive
            for c in range(cols):
                _save(pdf, _tile_figure(layout, sheet_marks, r, c, rows, cols, paper, margin, overlap))
    return out.getvalue()


def save_pdf(pattern: Pattern, path: str | Path, seam_allowance: float | None = None, paper: str = "A4",
             margin: float = 1.0, overlap: float = 1.0, *, textures: Mapping[str, PanelImage] | None = None) -> Path:
    """Write ``pattern`` as a tiled 1:1 PDF on ``paper`` ("A4" or "Letter") pages
    with ``margin`` cm margins and ``overlap`` cm shared between neighbouring
    pages to ``path``; return it. ``seam_allowance`` (cm) adds the cutting line;
    ``textures`` (panel name -> :class:`~dwnb.pattern.panel_image.PanelImage`)
    prints those panels' fabric under their outlines, 1:1."""
    path = output_path(path)
    layout = layout_pattern(pattern, seam_allowance=seam_allowance)
    path.write_bytes(layout_to_pdf(layout, paper, margin, overlap, textures=textures))
    return path
