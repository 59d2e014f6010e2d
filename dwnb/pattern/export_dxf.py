"""A pattern as a DXF drawing for CAD, plotters and cutting software (via ezdxf).

Units: millimetres (``$INSUNITS = 4``, ``$MEASUREMENT = 1``), the unit cutting
and CAD tools assume for metric drawings; the layout's cm are multiplied by 10
here and nowhere else. Coordinates are the layout's sheet (y up, like DXF).

Each panel gets a layer named after it (:func:`dxf_layer_names`) holding

- its outline as one closed LWPOLYLINE: straight edges as plain segments,
  circle edges as exact arc segments (bulge = tan(sweep / 4), positive for a
  counter-clockwise arc; one segment per quadrant the arc crosses), Beziers
  flattened to within ``tolerance`` (0.1 mm) of the true curve by adaptive
  subdivision, cut first at their extreme points so that the polyline's
  bounding box is the curve's;
- its name as TEXT at its centre and each stitch's letter as TEXT inside the
  midpoint of the stitched edge;
- with ``seam_allowance``, the cutting line as a second closed LWPOLYLINE.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from dwnb.pattern._output import output_path
from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight
from dwnb.pattern.flatten import arc_quadrant_angles, flatten_edge
from dwnb.pattern.layout import Layout, PlacedPanel, layout_pattern
from dwnb.pattern.marks import edge_anchors, NAME_HEIGHT, STITCH_LABEL_HEIGHT, STITCH_LABEL_INSET, fit_label, panel_centre, \
    stitch_label, stitches_by_edge
from dwnb.pattern.pattern import Pattern
from dwnb.pattern.stitch import EdgeRef

__all__ = ["save_dxf", "layout_to_dxf", "dxf_layer_names", "outline_vertices", "DXF_INSUNITS", "DXF_SCALE"]

DXF_INSUNITS = 4  # millimetres
DXF_SCALE = 10.0  # drawing units (mm) per pattern unit (cm)
# Largest distance (cm) between a flattened Bezier and the true curve: 0.1 mm,
# below what a cutting plotter or a pencil can show.
_TOLERANCE = 0.01
# Characters AutoCAD refuses in a layer name, and its length limit.
_BAD_LAYER_CHARS = re.compile(r'[<>/\\":;?*|=`,\x00-\x1f]')
_MAX_LAYER = 255


def dxf_layer_names(pattern: Pattern) -> dict[str, str]:
    """Panel name -> its DXF layer name: forbidden characters replaced by '_',
    made unique (case-insensitively, as DXF compares layer names) with a suffix."""
    out, used = {}, set()
    for name in pattern.panels:
        base = _BAD_LAYER_CHARS.sub("_", name).strip() or "panel"
        base = base[:_MAX_LAYER - 4]
        layer, n = base, 1
        while layer.upper() in used or layer in ("0", "Defpoints"):
            n += 1
            layer = f"{base}_{n}"
        used.add(layer.upper())
        out[name] = layer
    return out


def outline_vertices(placed: PlacedPanel, tolerance: float = _TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
    """The closed LWPOLYLINE of a placed panel's outline on the sheet (cm):
    vertices (k, 2) and bulges (k,), bulge[j] shaping the segment from vertex j to j+1."""
    panel = placed.panel
    pts, bulges = [], []
    for i, edge in enumerate(panel.edges):
        curve = edge.curve
        p0, p1 = panel.endpoints(i)
        if isinstance(curve, Straight):
            pts.append(p0)
            bulges.append(0.0)
        elif isinstance(curve, CircleArc):
            # One arc segment per quadrant: every extreme point is then a vertex, so
            # readers that box arcs approximately still get the exact extents.
            centre, r, a0, sweep = curve.geometry(p0, p1)
            cuts = np.concatenate([[a0], arc_quadrant_angles(a0, sweep), [a0 + sweep]])
            pts.append(p0)
            pts += list(centre + r * np.stack([np.cos(cuts[1:-1]), np.sin(cuts[1:-1])], axis=1))
            bulges += list(np.tan(np.diff(cuts) / 4))
        elif isinstance(curve, (QuadraticBezier, CubicBezier)):
            flat = flatten_edge(panel, i, tolerance)[:-1]
            pts += list(flat)
            bulges += [0.0] * len(flat)
        else:
            raise TypeError(f"panel {panel.name!r}, edge {i}: unknown curve type {type(curve).__name__}")
    return placed.to_sheet(np.array(pts)), np.array(bulges)


def layout_to_dxf(layout: Layout, tolerance: float = _TOLERANCE):
    """An ezdxf document (R2010) drawing the laid-out pattern in mm."""
    import ezdxf
    from ezdxf.enums import TextEntityAlignment

    pattern = layout.pattern
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = DXF_INSUNITS
    doc.header["$MEASUREMENT"] = 1  # metric
    doc.header["$EXTMIN"] = (0.0, 0.0, 0.0)
    doc.header["$EXTMAX"] = (layout.width * DXF_SCALE, layout.height * DXF_SCALE, 0.0)
    msp = doc.modelspace()
    layers = dxf_layer_names(pattern)
    by_edge = stitches_by_edge(pattern)
    for k, (name, placed) in enumerate(layout.panels.items()):
        layer = layers[name]
        doc.layers.add(layer, color=(k % 6) + 1)
        attribs = {"layer": layer}
        verts, bulges = outline_vertices(placed, tolerance)
        rows = [(x * DXF_SCALE, y * DXF_SCALE, 0.0, 0.0, b) for (x, y), b in zip(verts, bulges)]
        msp.add_lwpolyline(rows, format="xyseb", close=True, dxfattribs=attribs)
        if placed.allowance is not None:
            msp.add_lwpolyline([tuple(p * DXF_SCALE) for p in placed.allowance], format="xy", close=True,
                               dxfattribs={**attribs, "linetype": "DASHED"} if "DASHED" in doc.linetypes
                               else attribs)
        def text(label: str, at: np.ndarray, height: float) -> None:
            # kept inside the panel's box, so the layer's extents are the outline's
            at, height = fit_label(placed.to_sheet(at), label, height, placed.bounds)
            msp.add_text(label, height=height * DXF_SCALE, dxfattribs=attribs).set_placement(
                tuple(at * DXF_SCALE), align=TextEntityAlignment.MIDDLE_CENTER)

        text(name, panel_centre(placed.panel), NAME_HEIGHT)
        anchors = edge_anchors(placed.panel)
        for i in range(len(placed.panel.edges)):
            ks = by_edge.get(EdgeRef(name, i))
            if ks:
                anchor = anchors[i]
                text(",".join(stitch_label(k) for k in ks), anchor.inset(STITCH_LABEL_INSET), STITCH_LABEL_HEIGHT)
    return doc


def save_dxf(pattern: Pattern, path: str | Path, seam_allowance: float | None = None,
             tolerance: float = _TOLERANCE) -> Path:
    """Write ``pattern`` laid out flat as a DXF in mm to ``path``; return it.
    ``seam_allowance`` (cm) adds the cutting line; ``tolerance`` (cm) bounds the
    distance between a flattened Bezier and the true curve."""
    path = output_path(path)
    doc = layout_to_dxf(layout_pattern(pattern, seam_allowance=seam_allowance), tolerance)
    doc.saveas(path)
    return path
