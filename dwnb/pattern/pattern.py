"""The sewing pattern: ordered panels, stitches and the template's parameters."""
from __future__ import annotations

import copy as _copy
from dataclasses import dataclass, field
from dataclasses import replace as _replace
from pathlib import Path

import numpy as np

from dwnb.pattern.curves import CircleArc
from dwnb.pattern.errors import PatternError
from dwnb.pattern.formats import pattern_fields, pattern_to_dict, read_pattern_json, write_pattern_json
from dwnb.pattern.panel import Panel
from dwnb.pattern.stitch import EdgeRef, Stitch
from dwnb.pattern.validate import find_problems

__all__ = ["Pattern", "SeamReport", "load_pattern", "pattern_from_dict", "save_pattern"]


@dataclass(frozen=True)
class SeamReport:
    """Lengths of the two sides of one stitch (cm); ``ratio`` = longer / shorter.
    A ratio above 1 is a gather (e.g. a waistband sewn to a wider skirt), not an error."""

    stitch: Stitch
    length_a: float
    length_b: float

    @property
    def ratio(self) -> float:
        lo, hi = sorted((self.length_a, self.length_b))
        return hi / lo if lo > 0 else float("inf")


@dataclass(eq=False)
class Pattern:
    """A sewing pattern in centimetres.

    panels      panel name -> Panel, in the pattern's panel order
    stitches    seams between panel edges
    parameters, parameter_order, constraints, constraint_order
                the NeuralTailor template's design parameters, kept as in the
                file (lengths in ``properties['units_in_meter']`` units)
    properties  the file's ``properties`` block (curvature convention, units...)
    """

    panels: dict[str, Panel]
    stitches: list[Stitch] = field(default_factory=list)
    name: str = "pattern"
    parameters: dict = field(default_factory=dict)
    parameter_order: list = field(default_factory=list)
    constraints: dict | None = None
    constraint_order: list | None = None
    properties: dict = field(default_factory=dict)
    source_format: str = "garmentcode"
    extra: dict = field(default_factory=dict)

    # -- access ---------------------------------------------------------------
    @property
    def panel_order(self) -> list[str]:
        return list(self.panels)

    def panel(self, name: str) -> Panel:
        try:
            return self.panels[name]
        except KeyError:
            raise PatternError(f"no such panel (panels: {', '.join(self.panels)})", panel=name) from None

    def panel_index(self, name: str) -> int:
        return self.panel_order.index(name)

    def edge_length(self, ref: EdgeRef) -> float:
        return self.panel(ref.panel).edge_length(ref.edge)

    def stitch_of(self, ref: EdgeRef) -> Stitch | None:
        """The stitch that sews ``ref``, if any."""
        for s in self.stitches:
            if ref in s.refs:
                return s
        return None

    def seams(self) -> list[SeamReport]:
        return [SeamReport(s, self.edge_length(s.a), self.edge_length(s.b)) for s in self.stitches]

    def total_seam_length(self) -> float:
        """Sum over stitches of the longer side's length (cm)."""
        return float(sum(max(r.length_a, r.length_b) for r in self.seams()))

    def area(self) -> float:
        """Total fabric area (cm^2)."""
        return float(sum(p.area() for p in self.panels.values()))

    # -- checks ---------------------------------------------------------------
    def problems(self) -> list[PatternError]:
        """Every problem that makes this pattern unusable (empty when it is valid)."""
        return find_problems(self)

    def validate(self) -> "Pattern":
        """Raise PatternError listing every problem; return self when valid."""
        found = self.problems()
        if found:
            first = found[0]
            more = f" (and {len(found) - 1} more problems)" if len(found) > 1 else ""
            raise PatternError(first.detail + more, panel=first.panel, edge=first.edge, problems=found)
        return self

    # -- copies and comparison ---------------------------------------------------
    def copy(self, share_influences: bool = False) -> "Pattern":
        """An independent copy. ``share_influences``: each parameter's dict is copied
        (its value can be set) but its influence lists are shared with this pattern's,
        to be read only (``apply_parameters``, called many times a projection)."""
        new = _copy.copy(self)
        new.panels = {k: p.copy() for k, p in self.panels.items()}
        new.stitches = list(self.stitches)
        new.parameters = {k: dict(v) for k, v in self.parameters.items()} if share_influences \
            else _copy.deepcopy(self.parameters)
        new.parameter_order = list(self.parameter_order)
        new.constraints = _copy.deepcopy(self.constraints)
        new.constraint_order = None if self.constraint_order is None else list(self.constraint_order)
        new.properties = dict(self.properties)
        new.extra = _copy.deepcopy(self.extra)
        return new

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pattern):
            return NotImplemented
        return (
            self.panel_order == other.panel_order
            and all(self.panels[k] == other.panels[k] for k in self.panels)
            and self.stitches == other.stitches
        )

    def isclose(self, other: "Pattern", atol: float = 1e-9) -> bool:
        """Same panels, edges and stitches with coordinates equal within ``atol`` cm."""
        if self.panel_order != other.panel_order or self.stitches != other.stitches:
            return False
        for k, a in self.panels.items():
            b = other.panels[k]
            if a.edges != b.edges and not _edges_close(a, b, atol):
                return False
            if a.vertices.shape != b.vertices.shape or not np.allclose(a.vertices, b.vertices, rtol=0, atol=atol):
                return False
            if not (np.allclose(a.rotation, b.rotation, atol=atol) and np.allclose(a.translation, b.translation, atol=atol)):
                return False
        return True

    @property
    def frame_scale(self) -> float:
        """How much the pattern has been scaled (``scaled``) from the size of the body
        its panels were placed around, as ``properties['design_frame_scale']`` keeps it
        (files round-trip it); 1 where absent or not a number in [0.1, 10]. Its
        translations are that body's scaled too, so dwnb.drape.placement scales the
        source frame's key heights by it."""
        v = self.properties.get("design_frame_scale", 1.0)
        try:
            v = float(v)
        except (TypeError, ValueError):
            return 1.0
        return v if np.isfinite(v) and 0.1 <= v <= 10.0 else 1.0

    def scaled(self, factor: float) -> "Pattern":
        """A copy with every length times ``factor`` (outlines, circle radii, translations);
        Bezier control points are relative to their edges and stay. Seams keep matching,
        as a uniform scale keeps every ratio; angles and the design parameters stay. The
        translations being scaled about the source body's origin (the floor for
        GarmentCode), ``frame_scale`` is multiplied by ``factor`` so that placement
        brings the garment to the same place on the body."""
        factor = float(factor)
        if not (factor > 0 and np.isfinite(factor)):
            raise ValueError(f"factor: must be a positive finite number, got {factor}")
        new = self.copy()
        for panel in new.panels.values():
            panel.vertices = panel.vertices * factor
            panel.translation = panel.translation * factor
            panel.edges = [_replace(e, curve=CircleArc(e.curve.radius * factor, e.curve.large_arc, e.curve.right))
                           if isinstance(e.curve, CircleArc) else e for e in panel.edges]
        new.properties["design_frame_scale"] = self.frame_scale * factor
        return new

    # -- files ------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: object, name: str = "pattern") -> "Pattern":
        """A Pattern (cm) from a parsed GarmentCode or NeuralTailor JSON object (PatternError if malformed)."""
        return cls(**pattern_fields(data, name=name))

    @classmethod
    def load(cls, path: str | Path, validate: bool = True) -> "Pattern":
        """Load a GarmentCode or NeuralTailor JSON pattern (dialect detected). Raises
        PatternError for unreadable or malformed files and, when ``validate`` is true,
        for invalid geometry or stitches."""
        data, name = read_pattern_json(path)
        pattern = cls.from_dict(data, name=name)
        return pattern.validate() if validate else pattern

    def to_dict(self, format: str = "garmentcode", *, units_in_meter: float | None = None,
                tolerance: float = 0.05) -> dict:
        """The JSON object in ``format`` (dwnb.pattern.formats.pattern_to_dict)."""
        return pattern_to_dict(self, format=format, units_in_meter=units_in_meter, tolerance=tolerance)

    def save(self, path: str | Path, format: str = "garmentcode", *, units_in_meter: float | None = None,
             tolerance: float = 0.05) -> Path:
        """Write as JSON. The file is written only once the conversion has succeeded
        (a failed NeuralTailor conversion leaves no partial file)."""
        return write_pattern_json(self.to_dict(format=format, units_in_meter=units_in_meter, tolerance=tolerance),
                                  path)

    def summary(self) -> str:
        n_edges = sum(len(p.edges) for p in self.panels.values())
        return (f"{self.name}: {len(self.panels)} panels, {n_edges} edges, {len(self.stitches)} stitches, "
                f"seams {self.total_seam_length():.1f} cm, area {self.area():.0f} cm^2")


def _edges_close(a: Panel, b: Panel, atol: float) -> bool:
    if len(a.edges) != len(b.edges):
        return False
    for ea, eb in zip(a.edges, b.edges):
        if (ea.start, ea.end, ea.label, type(ea.curve)) != (eb.start, eb.end, eb.label, type(eb.curve)):
            return False
        va = np.array([v for v in vars(ea.curve).values()], dtype=object)
        vb = np.array([v for v in vars(eb.curve).values()], dtype=object)
        for x, y in zip(va, vb):
            if not np.allclose(np.asarray(x, dtype=float), np.asarray(y, dtype=float), rtol=0, atol=atol):
                return False
    return True


def load_pattern(path: str | Path, validate: bool = True) -> Pattern:
    """``Pattern.load``: a GarmentCode or NeuralTailor JSON pattern file."""
    return Pattern.load(path, validate=validate)


def pattern_from_dict(data: object, name: str = "pattern") -> Pattern:
    """``Pattern.from_dict``: a Pattern (cm) from a parsed JSON object."""
    return Pattern.from_dict(data, name=name)


def save_pattern(pattern: Pattern, path: str | Path, format: str = "garmentcode", *,
                 units_in_meter: float | None = None, tolerance: float = 0.05) -> Path:
    """``pattern.save(path, format)``."""
    return pattern.save(path, format=format, units_in_meter=units_in_meter, tolerance=tolerance)
