"""Reading and writing sewing patterns.

Two JSON dialects are understood, both written by Korosteleva's tools:

- GarmentCodeData specifications (``*_specification.json``): curvature is an
  object ``{"type": "quadratic" | "cubic" | "circle", "params": [...]}``;
  usually ``units_in_meter: 100`` (cm) and a ``panel_order``.
- The older NeuralTailor / Garment-Pattern-Generator templates: curvature is a
  bare ``[x, y]`` (a quadratic control point), ``units_in_meter`` 300 or 100,
  design ``parameters`` and ``constraints``, usually no ``panel_order``.

A loaded :class:`Pattern` is always in centimetres. Panel order comes from
``panel_order`` when the file has one, otherwise from the order in which the
file lists its panels. Edges keep their file order and ids. Saving always
writes ``panel_order``.
"""
from __future__ import annotations

import copy
import json
import math
import numbers
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight, abs_to_rel
from dwnb.pattern.errors import PatternError
from dwnb.pattern.limits import (MAX_EDGES_PER_PANEL, MAX_JSON_DEPTH, MAX_NAME_CHARS, MAX_PANELS, MAX_PATTERN_BYTES,
                                 MAX_STITCHES, MAX_VERTICES_PER_PANEL, json_depth, size_text)
from dwnb.pattern.panel import Edge, Panel
from dwnb.pattern.stitch import EdgeRef, Stitch

if TYPE_CHECKING:
    from dwnb.pattern.pattern import Pattern

__all__ = ["read_pattern_json", "parse_pattern_text", "write_pattern_json", "pattern_fields", "pattern_to_dict", "FORMATS"]

FORMATS = ("garmentcode", "neuraltailor")
_PANEL_KEYS = {"vertices", "edges", "translation", "rotation", "label"}
_EDGE_KEYS = {"endpoints", "curvature", "label"}
_TOP_KEYS = {"pattern", "parameters", "parameter_order", "constraints", "constraint_order", "properties"}


# --------------------------------------------------------------------------- reading
def read_pattern_json(path: str | Path) -> tuple[object, str]:
    """The parsed JSON object of a pattern file and the pattern's name (the file's stem
    without GarmentCode's ``_specification``). PatternError for unreadable files, files
    over MAX_PATTERN_BYTES and JSON nested deeper than MAX_JSON_DEPTH."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_PATTERN_BYTES:
            raise PatternError(f"{path}: pattern file is {size_text(size)}, the limit is "
                               f"{size_text(MAX_PATTERN_BYTES)}")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PatternError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PatternError(f"{path}: cannot read ({exc})") from None
    return parse_pattern_text(text, str(path)), path.stem.removesuffix("_specification")


def parse_pattern_text(text: str, what: str = "pattern") -> object:
    """The parsed JSON of a pattern file's text; PatternError (naming ``what``) for
    malformed JSON, numbers Python cannot read and nesting deeper than MAX_JSON_DEPTH."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PatternError(f"{what}: malformed JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
    except RecursionError:
        raise PatternError(f"{what}: JSON nested more than {MAX_JSON_DEPTH} levels deep") from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise PatternError(f"{what}: malformed JSON: {exc}") from None
    depth = json_depth(data)
    if depth > MAX_JSON_DEPTH:
        raise PatternError(f"{what}: JSON nested more than {MAX_JSON_DEPTH} levels deep")
    return data


def _number(value, what: str, panel=None, edge=None) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise PatternError(f"{what} must be a number, got {type(value).__name__} {_short(value)}", panel, edge)
    try:
        return float(value)
    except OverflowError:
        digits = int(value.bit_length() * math.log10(2)) + 1 if isinstance(value, int) else 0
        raise PatternError(f"{what} is too large to be a number (about {digits} digits)", panel, edge) from None


def _short(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters (a message never quotes a whole file)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


def _name(value: str, what: str, panel=None, edge=None) -> str:
    if len(value) > MAX_NAME_CHARS:
        raise PatternError(f"{what} is {len(value)} characters long, the limit is {MAX_NAME_CHARS}",
                           None if panel is None else _short(panel, 40), edge)
    return value


def _vector(value, n: int, what: str, panel=None, edge=None) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise PatternError(f"{what} must be a list of {n} numbers, got {_short(value)}", panel, edge)
    return np.array([_number(v, what, panel, edge) for v in value])


def _require(obj: dict, key: str, what: str, panel=None, edge=None):
    if not isinstance(obj, dict):
        raise PatternError(f"{what} must be a JSON object, got {type(obj).__name__}", panel, edge)
    if key not in obj:
        raise PatternError(f"{what} is missing key {key!r}", panel, edge)
    return obj[key]


def _parse_curvature(raw, p0, p1, absolute: bool, scale: float, panel: str, edge: int):
    """File curvature to a Curve; ``absolute`` control points are in file units."""

    def rel(point, what):
        v = _vector(point, 2, what, panel, edge)
        if absolute:
            if np.array_equal(p0, p1):
                raise PatternError("zero-length edge cannot carry absolute curvature", panel, edge)
            v = abs_to_rel(p0, p1, v * scale)
        return (float(v[0]), float(v[1]))

    if isinstance(raw, (list, tuple)):  # NeuralTailor: a bare quadratic control point
        return QuadraticBezier(rel(raw, "curvature"))
    if not isinstance(raw, dict):
        raise PatternError(f"curvature must be [x, y] or an object, got {_short(raw)}", panel, edge)
    kind = _require(raw, "type", "curvature", panel, edge)
    params = _require(raw, "params", "curvature", panel, edge)
    if not isinstance(params, list):
        raise PatternError(f"curvature params must be a list, got {_short(params)}", panel, edge)
    if kind == "quadratic":
        if len(params) != 1:
            raise PatternError(f"quadratic curvature needs 1 control point, got {len(params)}", panel, edge)
        return QuadraticBezier(rel(params[0], "quadratic control point"))
    if kind == "cubic":
        if len(params) != 2:
            raise PatternError(f"cubic curvature needs 2 control points, got {len(params)}", panel, edge)
        return CubicBezier(rel(params[0], "cubic control point"), rel(params[1], "cubic control point"))
    if kind == "circle":
        if len(params) != 3:
            raise PatternError(f"circle curvature needs [radius, large_arc, right], got {_short(params)}", panel, edge)
        radius = _number(params[0], "circle radius", panel, edge) * scale
        flags = []
        for flag, what in zip(params[1:], ("large_arc", "right")):
            if flag not in (0, 1, True, False):
                raise PatternError(f"circle {what} must be 0 or 1, got {_short(flag)}", panel, edge)
            flags.append(bool(flag))
        return CircleArc(radius, flags[0], flags[1])
    raise PatternError(f"unknown curvature type {_short(kind)} (quadratic, cubic, circle)", panel, edge)


def _parse_panel(name: str, raw, scale: float, absolute: bool) -> Panel:
    if not isinstance(raw, dict):
        raise PatternError(f"must be a JSON object, got {type(raw).__name__}", name)
    vertices_raw = _require(raw, "vertices", "panel", name)
    if not isinstance(vertices_raw, list):
        raise PatternError("'vertices' must be a list of [x, y]", name)
    if len(vertices_raw) > MAX_VERTICES_PER_PANEL:
        raise PatternError(f"{len(vertices_raw)} vertices, the limit is {MAX_VERTICES_PER_PANEL}", name)
    vertices = np.array([_vector(v, 2, f"vertex {i}", name) for i, v in enumerate(vertices_raw)]).reshape(-1, 2) * scale
    edges_raw = _require(raw, "edges", "panel", name)
    if not isinstance(edges_raw, list):
        raise PatternError("'edges' must be a list", name)
    if len(edges_raw) > MAX_EDGES_PER_PANEL:
        raise PatternError(f"{len(edges_raw)} edges, the limit is {MAX_EDGES_PER_PANEL}", name)
    translation = _vector(raw.get("translation", [0, 0, 0]), 3, "translation", name) * scale
    rotation = _vector(raw.get("rotation", [0, 0, 0]), 3, "rotation", name)
    edges = []
    for i, e in enumerate(edges_raw):
        ends = _require(e, "endpoints", "edge", name, i)
        if (not isinstance(ends, list) or len(ends) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in ends)):
            raise PatternError(f"'endpoints' must be two vertex ids, got {_short(ends)}", name, i)
        for v in ends:
            if not 0 <= v < len(vertices):
                raise PatternError(f"endpoint {v} is not a vertex id (panel has {len(vertices)} vertices)", name, i)
        label = e.get("label")
        if label is not None and not isinstance(label, str):
            raise PatternError(f"edge label must be a string, got {_short(label)}", name, i)
        if label is not None:
            _name(label, "edge label", name, i)
        curve = Straight()
        if "curvature" in e and e["curvature"] is not None:
            curve = _parse_curvature(e["curvature"], vertices[ends[0]], vertices[ends[1]], absolute, scale, name, i)
        edges.append(Edge(ends[0], ends[1], curve, label, {k: v for k, v in e.items() if k not in _EDGE_KEYS}))
    label = raw.get("label")
    if label is not None and not isinstance(label, str):
        raise PatternError(f"panel label must be a string, got {_short(label)}", name)
    if label is not None:
        _name(label, "panel label", name)
    return Panel(name, vertices, edges, rotation, translation, label,
                 {k: v for k, v in raw.items() if k not in _PANEL_KEYS})


def _parse_stitch(raw, i: int) -> Stitch:
    where = f"stitch {i}"
    if not isinstance(raw, list) or len(raw) not in (2, 3):
        raise PatternError(f"{where}: must be a list of two edge references (and optionally 'right_wrong'), got {_short(raw)}")
    right_wrong = False
    if len(raw) == 3:
        if raw[2] != "right_wrong":
            raise PatternError(f"{where}: third element must be 'right_wrong', got {_short(raw[2])}")
        right_wrong = True
    refs = []
    for side in raw[:2]:
        if not isinstance(side, dict) or "panel" not in side or "edge" not in side:
            raise PatternError(f"{where}: an edge reference must be {{'panel': NAME, 'edge': ID}}, got {_short(side)}")
        if not isinstance(side["panel"], str):
            raise PatternError(f"{where}: panel must be a name, got {_short(side['panel'])}")
        _name(side["panel"], f"{where}: panel name")
        if not isinstance(side["edge"], int) or isinstance(side["edge"], bool):
            raise PatternError(f"{where}: edge must be an integer id, got {_short(side['edge'])}")
        refs.append(EdgeRef(side["panel"], side["edge"]))
    return Stitch(refs[0], refs[1], right_wrong)


def _detect_format(data: dict) -> str:
    panels = data["pattern"]["panels"]
    for panel in panels.values():
        for e in panel.get("edges", []):
            c = e.get("curvature") if isinstance(e, dict) else None
            if isinstance(c, list):
                return "neuraltailor"
            if isinstance(c, dict):
                return "garmentcode"
    params = data.get("parameters") or {}
    return "neuraltailor" if any(isinstance(p, dict) and "influence" in p for p in params.values()) else "garmentcode"


def _panel_order(order: object, panels_raw: dict) -> list[str]:
    """The file's ``panel_order`` checked against its panels (their file order when absent)."""
    if order is None:
        return list(panels_raw)
    if not isinstance(order, list) or not all(isinstance(n, str) for n in order):
        raise PatternError(f"'panel_order' must be a list of panel names, got {_short(order)}")
    if sorted(order) != sorted(panels_raw):
        missing = sorted(set(panels_raw) - set(order))
        extra = sorted(set(order) - set(panels_raw))
        twice = sorted({n for n in order if order.count(n) > 1}) if len(order) <= MAX_PANELS else []
        raise PatternError(f"'panel_order' must list every panel exactly once (missing {_short(missing)}, "
                           f"unknown {_short(extra)}, twice {_short(twice)})")
    return order


def pattern_fields(data: object, name: str = "pattern") -> dict:
    """The Pattern constructor's arguments (cm) from a parsed GarmentCode or NeuralTailor
    JSON object (``Pattern.from_dict`` builds the pattern from them)."""
    if not isinstance(data, dict):
        raise PatternError(f"a pattern file must hold a JSON object, got {type(data).__name__}")
    if json_depth(data) > MAX_JSON_DEPTH:
        raise PatternError(f"the pattern's JSON is nested more than {MAX_JSON_DEPTH} levels deep")
    body = _require(data, "pattern", "pattern file")
    panels_raw = _require(body, "panels", "'pattern'")
    if not isinstance(panels_raw, dict) or not panels_raw:
        raise PatternError("'pattern.panels' must be a non-empty object of named panels")
    stitches_raw = body.get("stitches", [])
    if not isinstance(stitches_raw, list):
        raise PatternError("'pattern.stitches' must be a list")
    if len(panels_raw) > MAX_PANELS:
        raise PatternError(f"'pattern.panels' has {len(panels_raw)} panels, the limit is {MAX_PANELS}")
    if len(stitches_raw) > MAX_STITCHES:
        raise PatternError(f"'pattern.stitches' has {len(stitches_raw)} stitches, the limit is {MAX_STITCHES}")
    for n in panels_raw:
        _name(n, "panel name", n)
    properties = data.get("properties", {}) or {}
    if not isinstance(properties, dict):
        raise PatternError("'properties' must be an object")
    units = properties.get("units_in_meter", 100)
    if (isinstance(units, bool) or not isinstance(units, numbers.Real)
            or not _number(units, "'properties.units_in_meter'") > 0 or not math.isfinite(float(units))):
        raise PatternError(f"'properties.units_in_meter' must be a positive number, got {_short(units)}")
    coords = properties.get("curvature_coords", "relative")
    if coords not in ("relative", "absolute"):
        raise PatternError(f"'properties.curvature_coords' must be 'relative' or 'absolute', got {_short(coords)}")
    scale = 100.0 / float(units)
    order = _panel_order(body.get("panel_order"), panels_raw)

    panels = {n: _parse_panel(n, panels_raw[n], scale, coords == "absolute") for n in order}
    stitches = [_parse_stitch(s, i) for i, s in enumerate(stitches_raw)]
    for key in ("parameters", "constraints"):
        if key in data and data[key] is not None and not isinstance(data[key], dict):
            raise PatternError(f"'{key}' must be an object")
    for key in ("parameter_order", "constraint_order"):
        if data.get(key) is not None and not isinstance(data[key], list):
            raise PatternError(f"'{key}' must be a list, got {type(data[key]).__name__}")
    return dict(
        panels=panels,
        stitches=stitches,
        name=name,
        parameters=copy.deepcopy(data.get("parameters", {}) or {}),
        parameter_order=list(data.get("parameter_order", []) or []),
        constraints=copy.deepcopy(data.get("constraints")),
        constraint_order=None if data.get("constraint_order") is None else list(data["constraint_order"]),
        properties=dict(properties),
        source_format=_detect_format(data),
        extra={k: copy.deepcopy(v) for k, v in data.items() if k not in _TOP_KEYS},
    )


# --------------------------------------------------------------------------- writing
def _num(x: float):
    """JSON number: ints stay ints when exact (keeps files tidy), floats round-trip exactly."""
    x = float(x)
    return int(x) if x.is_integer() and abs(x) < 2**53 else x


def _scale_parameters(parameters: dict, factor: float) -> dict:
    """Unit-dependent design parameters (additive lengths) rescaled by ``factor``."""
    out = copy.deepcopy(parameters)
    if factor == 1.0:
        return out
    for p in out.values():
        if isinstance(p, dict) and p.get("type") == "additive_length":
            if isinstance(p.get("value"), numbers.Real):
                p["value"] = p["value"] * factor
            if isinstance(p.get("range"), list):
                p["range"] = [v * factor if isinstance(v, numbers.Real) else v for v in p["range"]]
    return out


def quadratic_approximation(panel: Panel, i: int, tolerance: float) -> QuadraticBezier:
    """The quadratic Bezier closest to edge i (least squares on arc-length samples,
    refined by reparametrisation). Raises PatternError when its largest deviation
    from the edge exceeds ``tolerance`` cm."""
    p0, p1 = panel.endpoints(i)
    target = panel.sample_edge(i, 200)
    s = np.linspace(0.0, 1.0, len(target))
    t = s.copy()
    control = np.zeros(2)  # replaced by the first fit below
    for _ in range(6):
        w = 2 * t * (1 - t)
        rhs = target - ((1 - t) ** 2)[:, None] * p0 - (t**2)[:, None] * p1
        denom = float(w @ w)
        control = (w[:, None] * rhs).sum(0) / denom
        # reparametrise: closest parameter on the candidate for each target point
        dense_t = np.linspace(0.0, 1.0, 4001)
        dense = ((1 - dense_t) ** 2)[:, None] * p0 + (2 * dense_t * (1 - dense_t))[:, None] * control + (dense_t**2)[:, None] * p1
        d = np.linalg.norm(target[:, None, :] - dense[None, ::8, :], axis=2)
        t = dense_t[::8][np.argmin(d, axis=1)]
    dense_t = np.linspace(0.0, 1.0, 4001)
    dense = ((1 - dense_t) ** 2)[:, None] * p0 + (2 * dense_t * (1 - dense_t))[:, None] * control + (dense_t**2)[:, None] * p1
    fine_target = panel.sample_edge(i, 400)
    # two-sided deviation between the polylines (both densely sampled)
    err = max(_max_dist(fine_target, dense), _max_dist(dense[::4], fine_target))
    if err > tolerance:
        kind = panel.edges[i].curve.kind
        raise PatternError(
            f"{kind} edge cannot be written as one quadratic Bezier within {tolerance} cm "
            f"(best fit deviates {err:.3f} cm); the NeuralTailor format has only quadratic curves",
            panel.name, i)
    r = abs_to_rel(p0, p1, control)
    return QuadraticBezier((float(r[0]), float(r[1])))


def _max_dist(a: np.ndarray, b: np.ndarray) -> float:
    best = np.full(len(a), np.inf)
    for start in range(0, len(b), 512):
        d = np.linalg.norm(a[:, None, :] - b[None, start:start + 512, :], axis=2).min(1)
        best = np.minimum(best, d)
    return float(best.max())


def pattern_to_dict(pattern: Pattern, format: str = "garmentcode", units_in_meter: float | None = None,
                    tolerance: float = 0.05) -> dict:
    """The JSON object for ``pattern`` in ``format`` ('garmentcode' or 'neuraltailor').

    GarmentCode output is in cm (``units_in_meter`` 100 unless given). NeuralTailor
    output uses the source's units unless given, and converts cubic and circle
    edges to quadratic ones when the fit is within ``tolerance`` cm, otherwise
    raises PatternError naming the edge.
    """
    if format not in FORMATS:
        raise ValueError(f"format: must be one of {FORMATS}, got {format!r}")
    source_units = float(pattern.properties.get("units_in_meter", 100))
    if units_in_meter is None:
        units_in_meter = 100.0 if format == "garmentcode" else source_units
    if not units_in_meter > 0:
        raise ValueError(f"units_in_meter: must be positive, got {units_in_meter}")
    k = float(units_in_meter) / 100.0  # cm -> file units

    panels = {}
    for name, panel in pattern.panels.items():
        edges = []
        for i, e in enumerate(panel.edges):
            out: dict[str, object] = {"endpoints": [int(e.start), int(e.end)]}
            curve = e.curve
            if format == "neuraltailor" and isinstance(curve, (CubicBezier, CircleArc)):
                curve = quadratic_approximation(panel, i, tolerance)
            if isinstance(curve, QuadraticBezier):
                c = [_num(curve.control[0]), _num(curve.control[1])]
                out["curvature"] = c if format == "neuraltailor" else {"type": "quadratic", "params": [c]}
            elif isinstance(curve, CubicBezier):
                out["curvature"] = {"type": "cubic", "params": [[_num(v) for v in curve.control1],
                                                                [_num(v) for v in curve.control2]]}
            elif isinstance(curve, CircleArc):
                out["curvature"] = {"type": "circle",
                                    "params": [_num(curve.radius * k), int(curve.large_arc), int(curve.right)]}
            if e.label is not None:
                out["label"] = e.label
            out.update(copy.deepcopy(e.extra))
            edges.append(out)
        entry: dict[str, object] = {
            "translation": [_num(v * k) for v in panel.translation],
            "rotation": [_num(v) for v in panel.rotation],
            "vertices": [[_num(x * k), _num(y * k)] for x, y in panel.vertices],
            "edges": edges,
        }
        if panel.label is not None:
            entry["label"] = panel.label
        entry.update(copy.deepcopy(panel.extra))
        panels[name] = entry

    stitches = []
    for s in pattern.stitches:
        item: list[object] = [{"panel": s.a.panel, "edge": s.a.edge}, {"panel": s.b.panel, "edge": s.b.edge}]
        if s.right_wrong:
            item.append("right_wrong")
        stitches.append(item)

    properties = dict(pattern.properties)
    properties["curvature_coords"] = "relative"
    properties["units_in_meter"] = _num(units_in_meter)
    properties.setdefault("normalize_panel_translation", False)
    # The body frame the panels are placed in follows the source, not the file format:
    # a NeuralTailor pattern written as GarmentCode JSON still sits on NeuralTailor's
    # body (dwnb.drape.placement reads this key back).
    frame = pattern.properties.get("design_frame", pattern.source_format)
    if frame != format:
        properties["design_frame"] = frame
    else:
        properties.pop("design_frame", None)
    data = {
        "pattern": {"panels": panels, "stitches": stitches, "panel_order": list(pattern.panels)},
        "parameters": _scale_parameters(pattern.parameters, float(units_in_meter) / source_units),
        "parameter_order": list(pattern.parameter_order),
        "properties": properties,
    }
    if pattern.constraints is not None:
        data["constraints"] = copy.deepcopy(pattern.constraints)
        data["constraint_order"] = list(pattern.constraint_order or [])
    data.update(copy.deepcopy(pattern.extra))
    return data


def write_pattern_json(data: dict, path: str | Path) -> Path:
    """Write a pattern's JSON object; the file appears only once complete (written
    beside it, then renamed)."""
    path = Path(path)
    text = json.dumps(data, indent=2)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text + "\n", encoding="utf-8")
    tmp.replace(path)
    return path
