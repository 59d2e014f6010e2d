"""True-to-scale exports (SVG, PNG, DXF; the PDF has test_export_pdf.py) and the
layout they share, checked against the pattern's own geometry (Panel.sample_edge)
with independent oracles: a small SVG path evaluator, ezdxf's reader, brute-force
point-to-segment distances."""
from __future__ import annotations

import glob
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf import bbox as dxf_bbox
from ezdxf.math import bulge_to_arc

from dwnb.pattern import (CircleArc, CubicBezier, Edge, EdgeRef, Panel, Pattern, QuadraticBezier, Stitch, Straight,
                          export_pattern, layout_pattern, load_pattern, pattern_to_svg, save_dxf, save_pdf, save_png,
                          save_svg, seam_allowance_outline)
from dwnb.pattern.export_dxf import DXF_INSUNITS, DXF_SCALE, dxf_layer_names
from dwnb.pattern.flatten import flatten_bezier, panel_bounds
from dwnb.pattern.layout import offset_polygon

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted(glob.glob(str(ROOT / "dwnb/data/patterns/**/*.json"), recursive=True))
IDS = [str(Path(f).relative_to(ROOT / "dwnb/data/patterns")) for f in FILES]
SVG_NS = "{http://www.w3.org/2000/svg}"
_cache: dict[str, Pattern] = {}


def pattern_of(path: str) -> Pattern:
    if path not in _cache:
        _cache[path] = load_pattern(path)
    return _cache[path]


def has_circles(pattern: Pattern) -> bool:
    return any(isinstance(e.curve, CircleArc) for p in pattern.panels.values() for e in p.edges)


# --------------------------------------------------------------------------- oracles
def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each of the (m, 2) points to the nearest of the segments a[k]-b[k] (brute force)."""
    best = np.full(len(points), np.inf)
    d = b - a
    ll = np.maximum((d * d).sum(1), 1e-300)
    for s in range(0, len(a), 400):
        w = points[:, None, :] - a[None, s:s + 400]
        t = np.clip((w * d[None, s:s + 400]).sum(-1) / ll[None, s:s + 400], 0, 1)
        dist = np.linalg.norm(w - t[..., None] * d[None, s:s + 400], axis=-1)
        best = np.minimum(best, dist.min(1))
    return best


def polyline_distance(points, polyline) -> np.ndarray:
    poly = np.asarray(polyline, dtype=float)
    return segment_distance(np.asarray(points, dtype=float), poly[:-1], poly[1:])


def ring_distance(points, ring) -> np.ndarray:
    ring = np.asarray(ring, dtype=float)
    return segment_distance(np.asarray(points, dtype=float), ring, np.roll(ring, -1, axis=0))


def densify(ring: np.ndarray, step: float) -> np.ndarray:
    """The closed ring (n, 2) with points added every ``step`` along each side."""
    seg = np.roll(ring, -1, axis=0) - ring
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step)).astype(int)
    return np.concatenate([ring[k] + np.linspace(0, 1, n[k], endpoint=False)[:, None] * seg[k] for k in range(len(ring))])


def inside(points: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of (m, 2) points against a closed ring (n, 2)."""
    x, y = points[:, 0:1], points[:, 1:2]
    a, b = ring[None, :, :], np.roll(ring, -1, axis=0)[None, :, :]
    crosses = (a[..., 1] > y) != (b[..., 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[..., 0] + (y - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    return ((crosses & (x < xc)).sum(1) % 2) == 1


def svg_arc_points(p0, rx, large, sweep, p1, n):
    """n+1 points of an SVG elliptical arc with rx == ry, no rotation (SVG 1.1 F.6.5)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    h = (p0 - p1) / 2
    r = max(rx, float(np.linalg.norm(h)))  # out-of-range radii are scaled up (F.6.6)
    d2 = float(h @ h)
    coef = math.sqrt(max(r * r - d2, 0.0) / d2) if d2 > 0 else 0.0
    if large == sweep:
        coef = -coef
    cprime = coef * np.array([h[1], -h[0]])
    centre = cprime + (p0 + p1) / 2
    a0 = math.atan2(h[1] - cprime[1], h[0] - cprime[0])
    a1 = math.atan2(-h[1] - cprime[1], -h[0] - cprime[0])
    dth = (a1 - a0) % (2 * math.pi)
    if not sweep and dth > 0:
        dth -= 2 * math.pi
    a = a0 + np.linspace(0, dth, n + 1)
    return centre + r * np.stack([np.cos(a), np.sin(a)], axis=1)


def svg_path_pieces(d: str, n: int = 400) -> list[np.ndarray]:
    """Evaluate an SVG path (absolute M, L, Q, C, A, Z only): one (n+1, 2) point array per drawing command."""
    tokens = re.findall(r"[MLQCAZ]|-?\d+(?:\.\d+)?(?:e-?\d+)?", d)
    pieces, cur, k = [], None, 0

    def nums(m):
        nonlocal k
        out = [float(t) for t in tokens[k:k + m]]
        k += m
        return out

    t = np.linspace(0, 1, n + 1)[:, None]
    while k < len(tokens):
        cmd = tokens[k]
        k += 1
        if cmd == "M":
            cur = np.array(nums(2))
        elif cmd == "L":
            p1 = np.array(nums(2))
            pieces.append((1 - t) * cur + t * p1)
            cur = p1
        elif cmd == "Q":
            c, p1 = np.array(nums(2)), np.array(nums(2))
            pieces.append((1 - t) ** 2 * cur + 2 * t * (1 - t) * c + t ** 2 * p1)
            cur = p1
        elif cmd == "C":
            c1, c2, p1 = np.array(nums(2)), np.array(nums(2)), np.array(nums(2))
            pieces.append((1 - t) ** 3 * cur + 3 * t * (1 - t) ** 2 * c1 + 3 * t ** 2 * (1 - t) * c2 + t ** 3 * p1)
            cur = p1
        elif cmd == "A":
            rx, ry, rot, large, sweep, x, y = nums(7)
            assert rx == ry and rot == 0
            pieces.append(svg_arc_points(cur, rx, int(large), int(sweep), (x, y), n))
            cur = np.array([x, y])
        elif cmd == "Z":
            pass
        else:  # pragma: no cover - the regex admits nothing else
            raise AssertionError(cmd)
    return pieces


def check_svg_geometry(pattern: Pattern, seam_allowance=None):
    """Every edge of every outline path in the SVG matches Panel.sample_edge to 0.01 cm."""
    layout = layout_pattern(pattern, seam_allowance=seam_allowance)
    root = ET.fromstring(pattern_to_svg(pattern, seam_allowance=seam_allowance))
    height = float(root.get("viewBox").split()[3])
    for name, placed in layout.panels.items():
        group = next(g for g in root.iter(f"{SVG_NS}g") if g.get("id") == name)
        d = group.find(f"{SVG_NS}path[@class='outline']").get("d")
        pieces = svg_path_pieces(d, n=200)
        assert len(pieces) == len(placed.panel.edges), name
        for i, piece in enumerate(pieces):
            piece = np.stack([piece[:, 0], height - piece[:, 1]], axis=1) - placed.offset  # back to the panel frame
            truth = placed.panel.sample_edge(i, 60)
            assert np.abs(piece[0] - truth[0]).max() < 1e-3 and np.abs(piece[-1] - truth[-1]).max() < 1e-3, (name, i)
            err = polyline_distance(truth, piece).max()
            back = polyline_distance(piece[::10], placed.panel.sample_edge(i, 400)).max()
            assert max(err, back) < 0.01, f"panel {name!r}, edge {i} ({type(placed.panel.edges[i].curve).__name__}): " \
                                          f"SVG path is {max(err, back):.4f} cm off"


# --------------------------------------------------------------------------- layout
@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_layout_places_every_panel_without_overlap_translating_only(path):
    pattern = pattern_of(path)
    layout = layout_pattern(pattern, seam_allowance=1.0)
    assert list(layout.panels) == list(pattern.panels)
    boxes = [p.extent for p in layout.panels.values()]
    for k, a in enumerate(boxes):
        assert (a[0] >= -1e-9).all() and (a[1] <= layout.size + 1e-9).all()
        for b in boxes[k + 1:]:
            apart = (a[1] + layout.gap - 1e-6 <= b[0]) | (b[1] + layout.gap - 1e-6 <= a[0])
            assert apart.any(), "panel extents overlap or are closer than the gap"
    for placed in layout.panels.values():  # translation only: the bounds move with the offset, same size
        own = placed.panel.bounds(spacing=0.05)
        assert np.allclose(placed.bounds - placed.offset, own, atol=2e-3)
        assert placed.allowance is not None


def test_layout_rejects_bad_arguments():
    pattern = pattern_of(FILES[0])
    with pytest.raises(ValueError, match="seam_allowance"):
        layout_pattern(pattern, seam_allowance=-1)
    with pytest.raises(ValueError, match="seam_allowance"):
        layout_pattern(pattern, seam_allowance=float("nan"))
    with pytest.raises(ValueError, match="gap"):
        layout_pattern(pattern, gap=-2)
    with pytest.raises(ValueError, match="row_width"):
        layout_pattern(pattern, row_width=1.0)
    with pytest.raises(ValueError, match="no panels"):
        layout_pattern(Pattern(panels={}))


# --------------------------------------------------------------------------- seam allowance
def test_offset_polygon_square_is_exact_in_both_orientations():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    for ring in (square, square[::-1]):
        out = offset_polygon(ring, 1.5)
        assert np.allclose(np.sort(out, axis=0), np.sort(np.array([[-1.5, -1.5], [11.5, -1.5], [11.5, 11.5],
                                                                   [-1.5, 11.5]]), axis=0))
        # same orientation as the input
        def area(p):
            return np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        assert np.sign(area(out)) == np.sign(area(ring))


def test_offset_polygon_clips_sharp_miters_and_cuts_concave_loops():
    spike = np.array([[0, 0], [20, 0], [0, 1]], dtype=float)  # a ~3 degree corner at (20, 0)
    out = offset_polygon(spike, 1.0, miter_limit=4.0)
    tip = out[out[:, 0] > 10]
    # unclipped, the miter would reach 1 / sin(1.43 deg) = 40 cm out; clipped, 4 cm along the bisector
    assert len(tip) == 2 and np.linalg.norm(tip - [20, 0], axis=1).max() < 4.2
    assert ring_distance(densify(out, 0.01), spike).min() == pytest.approx(1.0, abs=1e-9)  # never narrower
    ell = np.array([[0, 0], [10, 0], [10, 3], [3, 3], [3, 10], [0, 10]], dtype=float)  # concave corner at (3, 3)
    out = offset_polygon(ell, 1.0)
    assert len(out) == 6 and np.any(np.all(np.isclose(out, [4, 4]), axis=1))
    assert ring_distance(densify(out, 0.01), ell).min() == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(ValueError, match="distance"):
        offset_polygon(ell, -1.0)
    with pytest.raises(ValueError, match="at least 3"):
        offset_polygon(ell[:2], 1.0)


CURVY = [f for f in FILES if "garmentcode" in f or "aipparel/pred_0" in f or "aipparel/pred_1" in f]
CASES = [(f, 1.0) for f in FILES] + [(f, 0.6) for f in CURVY] + [(FILES[0], 2.5)]


@pytest.mark.parametrize("path, allowance", CASES, ids=[f"{Path(f).stem}-{a}" for f, a in CASES])
def test_seam_allowance_lies_outside_at_the_requested_distance(path, allowance):
    pattern = pattern_of(path)
    for panel in pattern.panels.values():
        ring = seam_allowance_outline(panel, allowance)
        outline = panel.outline(spacing=0.25)  # the true curves, densely: an oracle apart from flatten.py
        dense = densify(ring, 0.4)
        dist = ring_distance(dense, outline)
        assert dist.min() == pytest.approx(allowance, rel=0.02), f"panel {panel.name!r}: {dist.min():.4f} cm"
        assert not inside(dense, outline).any(), f"panel {panel.name!r}: allowance crosses into the panel"
        assert inside(outline, ring).all(), f"panel {panel.name!r}: outline pokes out of the allowance"


# --------------------------------------------------------------------------- SVG
@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_svg_has_a_group_per_panel_and_real_units(path, tmp_path):
    pattern = pattern_of(path)
    out = save_svg(pattern, tmp_path / "p.svg", seam_allowance=1.0)
    root = ET.parse(out).getroot()
    layout = layout_pattern(pattern, seam_allowance=1.0)
    assert root.get("width").endswith("cm") and root.get("height").endswith("cm")
    assert [float(v) for v in root.get("viewBox").split()] == pytest.approx([0, 0, layout.width, layout.height], abs=1e-4)
    assert float(root.get("width").removesuffix("cm")) == pytest.approx(layout.width, abs=1e-4)
    assert float(root.get("height").removesuffix("cm")) == pytest.approx(layout.height, abs=1e-4)
    assert root.find(f"{SVG_NS}title").text == pattern.name
    assert "1 user unit = 1 cm" in root.find(f"{SVG_NS}desc").text
    groups = {g.get("id"): g for g in root.iter(f"{SVG_NS}g")}
    assert set(groups) == set(pattern.panels)
    for name, g in groups.items():
        assert len(g.findall(f"{SVG_NS}path[@class='outline']")) == 1
        assert len(g.findall(f"{SVG_NS}polygon[@class='seam-allowance']")) == 1
        assert name in [t.text for t in g.iter(f"{SVG_NS}text")]
    # each stitch: both of its edges drawn in one colour, its letter at both
    strokes: dict[str, set] = {}
    for g in groups.values():
        for p in g.findall(f"{SVG_NS}path[@class='stitch']"):
            for letter in p.get("data-stitch").split(","):
                strokes.setdefault(letter, set()).add(p.get("stroke"))
    letters = [t.text for t in root.iter(f"{SVG_NS}text") if t.get("class") == "stitch-label"]
    for k, s in enumerate(pattern.stitches):
        label = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"[k] if k < 26 else None
        if label:
            assert len(strokes[label]) == 1
            assert sum(label in t.split(",") for t in letters) == 2 - (s.a == s.b)


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_svg_paths_follow_the_true_edges(path):
    check_svg_geometry(pattern_of(path))


def test_svg_arc_flags_for_every_arc_kind():
    """All four (large_arc, right) combinations, for both outline orientations, round-trip through SVG's A."""
    edges_ccw = [Edge(0, 1, CircleArc(6.0, False, True)), Edge(1, 2, CircleArc(6.0, True, True)),
                 Edge(2, 3, CircleArc(8.0, False, False)), Edge(3, 0, Straight())]
    v = [[0, 0], [10, 0], [10, 10], [0, 10]]
    panels = {"a": Panel("a", v, edges_ccw),
              "b": Panel("b", v[::-1], [Edge(0, 1, CircleArc(9.0, True, False)), Edge(1, 2, QuadraticBezier((0.5, 0.3))),
                                        Edge(2, 3, CubicBezier((0.2, -0.4), (0.7, 0.5))), Edge(3, 0, Straight())]),
              "with <odd> & 'name'": Panel("with <odd> & 'name'", v, [Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0)])}
    pattern = Pattern(panels=panels, stitches=[Stitch(EdgeRef("a", 3), EdgeRef("b", 3))], name="arcs & <curves>")
    check_svg_geometry(pattern)
    root = ET.fromstring(pattern_to_svg(pattern))  # escaping: still parses, ids and title intact
    assert {g.get("id") for g in root.iter(f"{SVG_NS}g")} == set(panels)
    assert root.find(f"{SVG_NS}title").text == "arcs & <curves>"


# --------------------------------------------------------------------------- DXF
def read_dxf(pattern: Pattern, tmp_path: Path, seam_allowance=None):
    out = save_dxf(pattern, tmp_path / "p.dxf", seam_allowance=seam_allowance)
    return ezdxf.readfile(out)


def box_of(entities) -> np.ndarray:
    e = dxf_bbox.extents(entities, fast=False)
    return np.array([[e.extmin.x, e.extmin.y], [e.extmax.x, e.extmax.y]])


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_dxf_reads_back_true_to_scale(path, tmp_path):
    pattern = pattern_of(path)
    doc = read_dxf(pattern, tmp_path)
    layout = layout_pattern(pattern)
    msp = doc.modelspace()
    assert doc.header["$INSUNITS"] == DXF_INSUNITS == 4 and DXF_SCALE == 10.0  # millimetres
    layers = dxf_layer_names(pattern)
    assert len(set(layers.values())) == len(pattern.panels)
    n_bulges = 0
    for name, placed in layout.panels.items():
        layer = layers[name]
        assert doc.layers.has_entry(layer)
        polys = msp.query(f'LWPOLYLINE[layer=="{layer}"]')
        assert len(polys) == 1 and polys[0].closed
        # the whole layer (outline and its TEXT) boxes to the panel's exact box, to 0.1 mm
        everything = msp.query(f'*[layer=="{layer}"]')
        assert len(msp.query(f'TEXT[layer=="{layer}"]')) >= 1
        assert np.abs(box_of(everything) - placed.bounds * DXF_SCALE).max() < 0.1, name
        assert np.abs(box_of(everything) - placed.panel.bounds(0.02) * DXF_SCALE - placed.offset * DXF_SCALE).max() < 0.1
        pts = list(polys[0].get_points("xyb"))
        n_bulges += sum(abs(b) > 1e-12 for _, _, b in pts)
        # flattening: the true outline, densely sampled, is within 0.1 mm of the polyline, and vice versa
        ring = flatten_dxf(pts)
        truth = np.vstack([placed.to_sheet(placed.panel.sample_edge(i, 100)) for i in range(len(placed.panel.edges))])
        assert ring_distance(truth * DXF_SCALE, ring).max() < 0.1, name
        # each arc segment is the pattern's circle: its centre and radius match CircleArc.geometry
        for i, edge in enumerate(placed.panel.edges):
            if isinstance(edge.curve, CircleArc):
                centre, r, _, sweep = edge.curve.geometry(*placed.panel.endpoints(i))
                start = placed.to_sheet(placed.panel.endpoints(i)[0]) * DXF_SCALE
                k = int(np.argmin([np.hypot(x - start[0], y - start[1]) for x, y, _ in pts]))
                x0, y0, b = pts[k]
                x1, y1, _ = pts[(k + 1) % len(pts)]
                assert np.sign(b) == np.sign(sweep)
                c, _, _, rr = bulge_to_arc((x0, y0), (x1, y1), b)
                assert np.allclose([c.x, c.y], placed.to_sheet(centre) * DXF_SCALE, atol=1e-6)
                assert rr == pytest.approx(r * DXF_SCALE, abs=1e-6)
    assert (n_bulges > 0) == has_circles(pattern)


def flatten_dxf(points_xyb) -> np.ndarray:
    """A closed LWPOLYLINE (x, y, bulge) as a dense ring, its arcs flattened with ezdxf's own bulge_to_arc."""
    out = []
    for k, (x, y, b) in enumerate(points_xyb):
        out.append((x, y))
        if abs(b) > 1e-12:
            x1, y1, _ = points_xyb[(k + 1) % len(points_xyb)]
            c, a0, a1, r = bulge_to_arc((x, y), (x1, y1), b)
            sweep = 4 * math.atan(b)
            a = math.atan2(y - c.y, x - c.x) + np.linspace(0, sweep, 200)[1:-1]
            out += list(zip(c.x + r * np.cos(a), c.y + r * np.sin(a)))
    return np.array(out)


def test_dxf_circle_patterns_have_bulges(tmp_path):
    for rel in ["garmentcode/hoody_mean_specification.json", "aipparel/pred_0.json", "aipparel/pred_1.json"]:
        pattern = pattern_of(str(ROOT / "dwnb/data/patterns" / rel))
        doc = read_dxf(pattern, tmp_path)
        bulges = [b for e in doc.modelspace().query("LWPOLYLINE") for _, _, b in e.get_points("xyb")]
        assert any(abs(b) > 1e-6 for b in bulges), rel


def test_dxf_seam_allowance_is_a_second_polyline_on_the_layer(tmp_path):
    pattern = pattern_of(str(ROOT / "dwnb/data/patterns/garmentcode/hoody_mean_specification.json"))
    doc = read_dxf(pattern, tmp_path, seam_allowance=1.5)
    layout = layout_pattern(pattern, seam_allowance=1.5)
    for name, layer in dxf_layer_names(pattern).items():
        polys = doc.modelspace().query(f'LWPOLYLINE[layer=="{layer}"]')
        assert len(polys) == 2 and all(p.closed for p in polys)
        allowance = layout.panels[name].allowance
        assert np.abs(box_of(polys) - np.stack([allowance.min(0), allowance.max(0)]) * DXF_SCALE).max() < 0.1


def test_dxf_layer_names_are_sanitised_and_unique():
    v = [[0, 0], [1, 0], [0, 1]]
    edges = [Edge(0, 1), Edge(1, 2), Edge(2, 0)]
    names = ["a/b", "a:b", "A<B", "0", "ok"]
    pattern = Pattern(panels={n: Panel(n, v, edges) for n in names})
    layers = dxf_layer_names(pattern)
    assert layers["ok"] == "ok"
    assert len({s.upper() for s in layers.values()}) == len(names)
    assert not any(re.search(r'[<>/\\":;?*|=`]', s) for s in layers.values())
    assert layers["0"] != "0"


def test_bezier_flattening_is_within_tolerance_and_adaptive():
    nodes = np.array([[0, 0], [3, 12], [9, -8], [12, 4]], dtype=float)
    t = np.linspace(0, 1, 5001)[:, None]
    curve = (1 - t) ** 3 * nodes[0] + 3 * t * (1 - t) ** 2 * nodes[1] + 3 * t ** 2 * (1 - t) * nodes[2] + t ** 3 * nodes[3]
    for tol in (0.1, 0.01, 0.001):
        poly = flatten_bezier(nodes, tol)
        assert polyline_distance(curve, poly).max() <= tol
        assert np.allclose(poly[0], nodes[0]) and np.allclose(poly[-1], nodes[-1])
    assert len(flatten_bezier(nodes, 0.001)) > 2 * len(flatten_bezier(nodes, 0.1))
    straightish = np.array([[0, 0], [1, 1e-4], [2, 0]], dtype=float)
    assert len(flatten_bezier(straightish, 0.01)) == 2


def test_exact_panel_bounds_match_dense_sampling():
    for path in FILES[:8]:
        for panel in pattern_of(path).panels.values():
            assert np.allclose(panel_bounds(panel), panel.bounds(spacing=0.01), atol=1e-3)


# --------------------------------------------------------------------------- PNG
def test_png_is_true_to_scale(tmp_path):
    from PIL import Image

    pattern = pattern_of(str(ROOT / "dwnb/data/patterns/garmentcode/hoody_mean_specification.json"))
    layout = layout_pattern(pattern, seam_allowance=1.0)
    out = save_png(pattern, tmp_path / "p.png", dpi=50.8, seam_allowance=1.0)  # 20 px per cm
    with Image.open(out) as im:
        assert im.format == "PNG" and im.mode == "RGB"
        assert im.size == (math.ceil(layout.width * 20 - 1e-9), math.ceil(layout.height * 20 - 1e-9))
        assert im.info["dpi"][0] == pytest.approx(50.8, abs=0.05)
        px = np.asarray(im)
    assert (px[0, 0] == 255).all() and (px[-1, -1] == 255).all()
    assert (px.sum(-1) < 100).any()  # black outlines
    colours = {tuple(c) for c in px.reshape(-1, 3)[::7]}
    assert (0x1f, 0x77, 0xb4) in colours  # stitch A's colour
    # a panel's outline lands where the layout says: its leftmost dark pixel column
    first = next(iter(layout.panels.values()))
    x_px = first.bounds[0, 0] * 20
    y_rows = slice(int((layout.height - first.bounds[1, 1]) * 20) + 5, int((layout.height - first.bounds[0, 1]) * 20) - 5)
    drawn = (px[y_rows] != 255).any(-1) & (px[y_rows] != 0x55).any(-1)  # ink, but not the grey allowance
    dark_cols = np.nonzero(drawn.any(0))[0]
    assert abs(dark_cols.min() - x_px) <= 2.5


def test_png_default_width_is_about_1500_px(tmp_path):
    from PIL import Image

    out = save_png(pattern_of(FILES[0]), tmp_path / "p.png")
    with Image.open(out) as im:
        assert 1495 <= im.size[0] <= 1501


# The PDF's tiling and 1:1 scale: tests/pattern/test_export_pdf.py.


# --------------------------------------------------------------------------- the dispatcher and bad input
def test_export_pattern_dispatches_by_extension(tmp_path):
    pattern = pattern_of(FILES[0])
    for ext, magic in ((".svg", b"<?xml"), (".PNG", b"\x89PNG"), (".dxf", b"  0\nSECTION"), (".pdf", b"%PDF")):
        out = export_pattern(pattern, tmp_path / f"p{ext}", seam_allowance=1.0)
        assert out.read_bytes().startswith(magic), ext


def test_bad_input_fails_clearly(tmp_path):
    pattern = pattern_of(FILES[0])
    with pytest.raises(ValueError, match=r"'\.xyz'.*\.svg, \.png, \.dxf, \.pdf"):
        export_pattern(pattern, tmp_path / "p.xyz")
    with pytest.raises(ValueError, match="no extension"):
        export_pattern(pattern, tmp_path / "p")
    for ext in (".svg", ".png", ".dxf", ".pdf"):
        with pytest.raises(ValueError, match="seam_allowance.*-1"):
            export_pattern(pattern, tmp_path / f"p{ext}", seam_allowance=-1)
        with pytest.raises(FileNotFoundError, match="does not exist"):
            export_pattern(pattern, tmp_path / "missing" / f"p{ext}")
    with pytest.raises(IsADirectoryError):
        save_svg(pattern, tmp_path)
    with pytest.raises(ValueError, match="dpi"):
        save_png(pattern, tmp_path / "p.png", dpi=-3)
    with pytest.raises(ValueError, match="paper"):
        save_pdf(pattern, tmp_path / "p.pdf", paper="A3")
