"""The 12 NeuralTailor garment classes as parametric templates, and a sampler of
their design parameters.

A template (Korosteleva's Garment-Pattern-Generator format, bundled under
``dwnb/data/patterns/neuraltailor/``) lists design ``parameters``, each with a
``type``, a ``range`` and an ``influence`` on panel edges, applied in
``parameter_order`` to the template (whose parameters are all at their neutral
value), followed by the ``constraints``:

- ``length``: each influenced (meta-)edge is scaled by the value. A meta-edge is a
  run of consecutive edges treated as one from the first start to the last end.
  The scaling acts on every vertex of the (meta-)edge along a line (``along``, or
  the (meta-)edge's own direction) about a fixed point: its start
  (``direction: end``), its end (``start``) or its midpoint (``both``).
  Curvature is relative to each edge, so curves follow.
- ``additive_length``: the same, adding the value (in the file's units) instead.
- ``curve``: the control point's y (or x and y, for two values) is scaled.
- ``length_equality`` constraints: the listed (meta-)edges are rescaled to the
  mean of their lengths (projected on their lines).

Sampling draws every parameter uniformly over its range (values within 1e-2 of
zero are pushed to +-1e-2, as zero is not invertible) and rejects designs whose
panels are invalid (self-intersecting, mostly) or whose seams drift from the
template's own length ratios (``seam_ratio_drift``): seams that match in the
template must still match; a gather the template intends (a waistband on a
wider skirt) may gather more or less, but must not turn around.
"""
from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dwnb.pattern import Pattern, PatternError, load_pattern

__all__ = ["TEMPLATE_CLASSES", "load_template", "apply_parameters", "sample_parameters", "sample_design",
           "DesignSample", "SamplingReport", "sample_designs", "seam_ratio_drift", "rejection_reason"]

DATA = Path(__file__).resolve().parent.parent / "data" / "patterns" / "neuraltailor"

#: The 12 classes of the NeuralTailor test split, with their template files.
TEMPLATE_CLASSES: dict[str, str] = {
    "tee": "basic_tee/tee.json",
    "tee_sleeveless": "basic_tee/tee_sleeveless.json",
    "jacket": "basic_tee/jacket.json",
    "jacket_hood": "basic_tee/jacket_hood.json",
    "pants_straight_sides": "pants/pants_straight_sides.json",
    "wb_pants_straight": "pants/wb_pants_straight.json",
    "skirt_2_panels": "skirts/skirt_2_panels.json",
    "skirt_4_panels": "skirts/skirt_4_panels.json",
    "skirt_8_panels": "skirts/skirt_8_panels.json",
    "dress_sleeveless": "combos/dress_sleeveless.json",
    "wb_dress_sleeveless": "combos/wb_dress_sleeveless.json",
    "jumpsuit_sleeveless": "combos/jumpsuit_sleeveless.json",
}

#: Largest relative change of a seam's length ratio (a / b) from the template's.
SEAM_RATIO_TOLERANCE = 0.05
_NEUTRAL = {"length": 1.0, "additive_length": 0.0, "curve": 1.0}


def load_template(name: str) -> Pattern:
    """The template of class ``name`` (one of TEMPLATE_CLASSES), in cm."""
    if name not in TEMPLATE_CLASSES:
        raise ValueError(f"name: unknown garment class {name!r} (classes: {', '.join(TEMPLATE_CLASSES)})")
    pattern = load_pattern(DATA / TEMPLATE_CLASSES[name])
    pattern.name = name
    return pattern


# --------------------------------------------------------------------------- applying values
def _meta_edge(panel, item) -> tuple[list[int], np.ndarray]:
    """Vertex ids along a (meta-)edge, start to end, and the unit extension line."""
    ids = item["id"] if isinstance(item["id"], list) else [item["id"]]
    verts = [panel.edges[ids[0]].start] + [panel.edges[i].end for i in ids]
    coords = panel.vertices[verts]
    line = np.asarray(item["along"], dtype=float) if "along" in item else coords[-1] - coords[0]
    norm = float(np.linalg.norm(line))
    if norm == 0:
        raise PatternError("a length parameter acts along a zero-length line", panel.name, ids[0])
    return verts, line / norm


def _extend(panel, item, value: float, multiplicative: bool) -> None:
    verts, line = _meta_edge(panel, item)
    coords = panel.vertices[verts]
    direction = item.get("direction", "both")
    if direction == "end":
        fixed = coords[0]
    elif direction == "start":
        fixed = coords[-1]
    elif direction == "both":
        fixed = (coords[0] + coords[-1]) / 2
    else:
        raise PatternError(f"unknown extension direction {direction!r} (start, end, both)", panel.name)
    projection = ((coords - fixed) @ line)[:, None] * line  # (k, 2)
    if multiplicative:
        new = coords - (1.0 - value) * projection
    else:
        norms = np.linalg.norm(projection, axis=1, keepdims=True)
        unit = np.divide(projection, norms, out=np.zeros_like(projection), where=norms > 1e-12)
        new = coords + value * unit
    panel.vertices[verts] = new


def _projected_length(panel, item) -> float:
    verts, line = _meta_edge(panel, item)
    c = panel.vertices[verts]
    return float(line @ (c[-1] - c[0]))


def _curve(panel, edge_id: int, value) -> None:
    from dwnb.pattern import QuadraticBezier

    edge = panel.edges[edge_id]
    if not isinstance(edge.curve, QuadraticBezier):
        raise PatternError("a curve parameter acts on an edge without curvature", panel.name, edge_id)
    x, y = edge.curve.control
    if isinstance(value, (list, tuple)):
        x, y = x * value[0], y * value[1]
    else:
        y = y * value
    panel.edges[edge_id] = type(edge)(edge.start, edge.end, QuadraticBezier((x, y)), edge.label, edge.extra)


def apply_parameters(template: Pattern, values: dict) -> Pattern:
    """A new pattern: ``template`` (all parameters neutral) with ``values``
    (parameter name -> value, or [x, y] for two-valued curves) applied in the
    template's parameter order, then its constraints. Missing names stay neutral."""
    unknown = set(values) - set(template.parameters)
    if unknown:
        raise ValueError(f"values: unknown parameters {sorted(unknown)} (template has {sorted(template.parameters)})")
    out = template.copy(share_influences=True)  # the influences are only read below
    cm_per_unit = 100.0 / float(template.properties.get("units_in_meter", 100))
    for name in template.parameter_order:
        spec = template.parameters[name]
        kind = spec["type"]
        if kind not in _NEUTRAL:
            raise PatternError(f"parameter {name!r}: unknown type {kind!r}")
        value = values.get(name, spec["value"])
        out.parameters[name]["value"] = value
        for influence in spec["influence"]:
            panel = out.panel(influence["panel"])
            for item in influence["edge_list"]:
                if kind == "curve":
                    _curve(panel, item, value)
                elif kind == "length":
                    _extend(panel, item, float(value), True)
                else:  # additive lengths are in the file's units
                    _extend(panel, item, float(value) * cm_per_unit, False)
    if out.constraints:  # the copy's constraints are the template's
        order = out.constraint_order or list(out.constraints)
        for cname in order:
            constraint = out.constraints[cname]
            if constraint["type"] != "length_equality":
                raise PatternError(f"constraint {cname!r}: unknown type {constraint['type']!r}")
            items = [(out.panel(inf["panel"]), item) for inf in constraint["influence"] for item in inf["edge_list"]]
            lengths = [_projected_length(p, item) for p, item in items]
            target = sum(lengths) / len(lengths)
            for (panel, item), length in zip(items, lengths):
                scale = target / length
                if not math.isclose(scale, 1.0):
                    _extend(panel, item, scale, True)
                item["value"] = scale
    return out


# --------------------------------------------------------------------------- sampling
def sample_parameters(template: Pattern, rng: np.random.Generator) -> dict:
    """Uniform values over every parameter's range (name -> value or [x, y])."""
    out: dict[str, float | list[float]] = {}
    for name in template.parameter_order:
        spec = template.parameters[name]
        if isinstance(spec["value"], list):
            out[name] = [_draw(r, rng) for r in spec["range"]]
        else:
            out[name] = _draw(spec["range"], rng)
    return out


def _draw(bounds, rng) -> float:
    lo, hi = float(bounds[0]), float(bounds[1])
    v = float(rng.uniform(lo, hi))
    if abs(v) < 1e-2:  # zero is not invertible; keep the sign
        v = 1e-2 if v >= 0 else -1e-2
    return v


def seam_ratio_drift(template: Pattern, pattern: Pattern) -> float:
    """How far the worst seam of ``pattern`` strays from what its template intends.

    A seam whose sides are equal in the template (within 1%) must stay equal: its
    drift is the relative change of its length ratio. A gather (one side longer
    in the template) may gather more or less, but the longer side must stay the
    longer: its drift is how far the ratio falls below 1 on that side.
    """
    worst = 0.0
    for s in template.stitches:
        r0 = template.edge_length(s.a) / template.edge_length(s.b)
        r1 = pattern.edge_length(s.a) / pattern.edge_length(s.b)
        if abs(r0 - 1.0) <= 0.01:
            drift = abs(r1 / r0 - 1.0)
        else:
            gathered = r1 if r0 > 1 else 1.0 / r1
            drift = max(0.0, 1.0 - gathered)
        worst = max(worst, drift)
    return worst


@dataclass(frozen=True)
class DesignSample:
    """One accepted design: its pattern, parameter values, and the draws rejected before it."""

    name: str
    pattern: Pattern
    values: dict
    tries: int
    rejected: Counter = field(default_factory=Counter)


def rejection_reason(template: Pattern, pattern: Pattern) -> str | None:
    """Why the sampler rejects ``pattern`` as a design of ``template`` (self_intersecting,
    degenerate, invalid, seam_ratio), or None where it is a valid design."""
    problems = pattern.problems()
    if problems:
        text = problems[0].detail
        if "self-intersecting" in text:
            return "self_intersecting"
        if "zero-length" in text or "encloses no area" in text:
            return "degenerate"
        return "invalid"
    if seam_ratio_drift(template, pattern) > SEAM_RATIO_TOLERANCE:
        return "seam_ratio"
    return None


def sample_design(template: Pattern, rng: np.random.Generator, max_tries: int = 100) -> DesignSample:
    """Draw parameter values until a valid design comes out (at most ``max_tries``)."""
    rejected: Counter = Counter()
    for tries in range(1, max_tries + 1):
        values = sample_parameters(template, rng)
        try:
            pattern = apply_parameters(template, values)
        except (PatternError, ZeroDivisionError, FloatingPointError):
            rejected["invalid"] += 1
            continue
        reason = rejection_reason(template, pattern)
        if reason is None:
            return DesignSample(template.name, pattern, values, tries, rejected)
        rejected[reason] += 1
    raise RuntimeError(f"{template.name}: no valid design in {max_tries} draws (rejected: {dict(rejected)})")


@dataclass(frozen=True)
class SamplingReport:
    """Accepted designs per class and rejected draws per class and reason."""

    accepted: Counter
    rejected: dict[str, Counter]

    def rejection_rate(self, name: str) -> float:
        bad = sum(self.rejected.get(name, Counter()).values())
        return bad / (bad + self.accepted[name]) if self.accepted[name] + bad else 0.0


def sample_designs(classes: str | Iterable[str], n: int, seed: int = 0,
                   max_tries: int = 100) -> tuple[list[DesignSample], SamplingReport]:
    """``n`` designs of each class, deterministic for ``seed`` (design k of class c
    depends only on (seed, c, k)). Returns (list of DesignSample, SamplingReport)."""
    classes = list(TEMPLATE_CLASSES) if classes == "all" else list(classes)
    samples: list[DesignSample] = []
    accepted: Counter[str] = Counter()
    rejected: dict[str, Counter[str]] = {}
    for name in classes:
        template = load_template(name)
        class_id = list(TEMPLATE_CLASSES).index(name)
        rejected[name] = Counter()
        for k in range(n):
            rng = np.random.default_rng([seed, class_id, k])
            sample = sample_design(template, rng, max_tries)
            samples.append(sample)
            accepted[name] += 1
            rejected[name] += sample.rejected
    return samples, SamplingReport(accepted, rejected)
