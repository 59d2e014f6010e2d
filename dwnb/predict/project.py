"""Projection of a predicted pattern onto its class's design space.

The decoder writes every value of a pattern on its own (vertex by vertex), so nothing
makes a front panel's side seam as long as the back panel's, or a left sleeve the twin
of the right one: a prediction between the designs it has seen can come out with seams
that do not match (``seam_ratio_drift``) and then does not sew or drape. Every design
of the 12 classes is its template with design parameter values applied
(``dwnb.pattern.templates.apply_parameters``) and a uniform scale (the dataset's
``size_to_body``), so the nearest such design is a well-posed repair:

    minimise over values v (each within its template range) and scale s
        sum over panels and edges of |s * start(v) - start_predicted|^2
                                  + w_c |s * control(v) - control_predicted|^2
        + w_t sum over panels of |s * translation - translation_predicted|^2

(cm; edges matched by index, as the structured decoder writes the template's edges;
panels the decoder dropped are left out of the sum and come back from the template).
It is solved by bounded least squares (``scipy.optimize.least_squares``) from the
template's neutral values and a few random draws, and the projected design is kept
only where it is valid by the sampler's own test (no self-intersecting panel, seams
within the template's ratios). ``project_pattern`` returns the projection and what it
did: the values, the scale and the RMS distance to the prediction (cm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dwnb.pattern import Pattern, PatternError
from dwnb.pattern.curves import QuadraticBezier, rel_to_abs

__all__ = ["Projection", "project_pattern", "needs_projection"]

#: weights of the control-point and translation residuals against the vertices'
CONTROL_WEIGHT = 0.5
TRANSLATION_WEIGHT = 0.5
SCALE_RANGE = (0.6, 1.8)


@dataclass
class Projection:
    """pattern: the projected design (or the prediction where none was valid);
    applied: whether it replaced the prediction; why: a sentence on it; values, scale:
    the design's parameter values and scale; rms_cm: its RMS distance to the
    prediction over the residual's terms; evaluations: design evaluations spent."""

    pattern: Pattern
    applied: bool
    why: str
    values: dict = field(default_factory=dict)
    scale: float = 1.0
    rms_cm: float = float("nan")
    evaluations: int = 0

    def to_dict(self) -> dict:
        return {"applied": self.applied, "why": self.why, "scale": round(self.scale, 4),
                "rms_cm": None if math.isnan(self.rms_cm) else round(self.rms_cm, 3), "evaluations": self.evaluations,
                "values": {k: ([round(float(x), 4) for x in v] if isinstance(v, list) else round(float(v), 4))
                           for k, v in self.values.items()}}


def needs_projection(pattern: Pattern, garment_class: str, tolerance: float | None = None) -> str | None:
    """Why ``pattern`` (a prediction of ``garment_class``) is not sewable as its class
    intends, or None: a panel missing, an invalid panel, or a seam whose length ratio
    strays from the template's by more than ``tolerance`` (default the sampler's)."""
    from dwnb.pattern.templates import SEAM_RATIO_TOLERANCE, load_template, seam_ratio_drift

    template = load_template(garment_class)
    missing = [n for n in template.panels if n not in pattern.panels]
    if missing:
        return f"panels {', '.join(missing)} missing"
    problems = pattern.problems()
    if problems:
        return f"invalid: {problems[0].detail}"
    try:
        drift = seam_ratio_drift(template, pattern)
    except (KeyError, IndexError, ZeroDivisionError, PatternError) as exc:
        return f"seams not the template's ({exc})"
    limit = SEAM_RATIO_TOLERANCE if tolerance is None else tolerance
    if drift > limit:
        return f"a seam's length ratio strays {drift:.0%} from the template's (more than {limit:.0%})"
    return None


class _Space:
    """The design space of one template: unit coordinates <-> parameter values, and
    the residual of a design against a prediction."""

    def __init__(self, template: Pattern, target: Pattern):
        self.template = template
        self.slots: list[tuple[str, int | None, float, float]] = []  # (name, component, lo, hi)
        for name in template.parameter_order:
            spec = template.parameters[name]
            if isinstance(spec["value"], list):
                for k, r in enumerate(spec["range"]):
                    self.slots.append((name, k, float(r[0]), float(r[1])))
            else:
                self.slots.append((name, None, float(spec["range"][0]), float(spec["range"][1])))
        self.panels = [n for n in template.panel_order
                       if n in target.panels and len(target.panels[n].edges) == len(template.panels[n].edges)]
        self.target = self._features(target)
        self.evaluations = 0

    def values(self, u: np.ndarray) -> dict:
        out: dict = {}
        for (name, k, lo, hi), x in zip(self.slots, u):
            v = lo + float(np.clip(x, 0.0, 1.0)) * (hi - lo)
            if abs(v) < 1e-2:  # zero is not invertible (as the sampler)
                v = 1e-2 if v >= 0 else -1e-2
            if k is None:
                out[name] = v
            else:
                out.setdefault(name, [0.0] * len(self.template.parameters[name]["range"]))[k] = v
        return out

    def neutral(self) -> np.ndarray:
        u = []
        for name, k, lo, hi in self.slots:
            v = self.template.parameters[name]["value"]
            v = float(v[k] if k is not None else v)
            u.append((v - lo) / (hi - lo) if hi > lo else 0.5)
        return np.clip(np.array(u), 0.0, 1.0)

    def _features(self, pattern: Pattern) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        starts, controls, trans = [], [], []
        for n in self.panels:
            p = pattern.panels[n]
            for e in p.edges:
                a, b = p.vertices[e.start], p.vertices[e.end]
                starts.append(a)
                if isinstance(e.curve, QuadraticBezier):
                    controls.append(rel_to_abs(a, b, e.curve.control))
            trans.append(p.translation)
        return (np.array(starts, float).reshape(-1, 2), np.array(controls, float).reshape(-1, 2),
                np.array(trans, float).reshape(-1, 3))

    def design(self, u: np.ndarray) -> Pattern:
        from dwnb.pattern.templates import apply_parameters

        self.evaluations += 1
        return apply_parameters(self.template, self.values(u))

    def residual(self, z: np.ndarray) -> np.ndarray:
        u, s = z[:-1], float(z[-1])
        try:
            starts, controls, trans = self._features(self.design(u))
        except (PatternError, ZeroDivisionError, FloatingPointError, ValueError):
            return np.full(self.size, 1e3)
        ts, tc, tt = self.target
        if controls.shape != tc.shape:  # a curve parameter straightened an edge: far away
            return np.full(self.size, 1e3)
        return np.concatenate([(s * starts - ts).ravel(), math.sqrt(CONTROL_WEIGHT) * (s * controls - tc).ravel(),
                               math.sqrt(TRANSLATION_WEIGHT) * (s * trans - tt).ravel()])

    @property
    def size(self) -> int:
        ts, tc, tt = self.target
        return ts.size + tc.size + tt.size


def project_pattern(pattern: Pattern, garment_class: str, starts: int = 2, seed: int = 0,
                    max_evaluations: int = 1200, tolerance: float = 1e-6) -> Projection:
    """The design of ``garment_class`` nearest ``pattern`` (module doc): its template
    with values in their ranges, scaled uniformly within SCALE_RANGE. Returns the
    prediction itself (``applied`` False, with why) where no valid design comes out."""
    from scipy.optimize import least_squares

    from dwnb.pattern.templates import rejection_reason, load_template

    template = load_template(garment_class)
    space = _Space(template, pattern)
    if not space.panels:
        return Projection(pattern, False, "no panel of the prediction matches the template's")
    ts = space.target[0]
    own = space._features(template)[0]
    s0 = float(np.clip(np.sqrt((ts ** 2).sum() / max((own ** 2).sum(), 1e-9)), *SCALE_RANGE))
    rng = np.random.default_rng(seed)
    lo = np.r_[np.zeros(len(space.slots)), SCALE_RANGE[0]]
    hi = np.r_[np.ones(len(space.slots)), SCALE_RANGE[1]]
    best = None
    budget = max(50, max_evaluations // max(starts, 1))
    for k in range(max(starts, 1)):
        u0 = space.neutral() if k == 0 else rng.uniform(0.0, 1.0, len(space.slots))
        z0 = np.clip(np.r_[u0, s0], lo + 1e-9, hi - 1e-9)
        fit = least_squares(space.residual, z0, bounds=(lo, hi), x_scale=np.r_[np.full(len(space.slots), 0.1), 0.1],
                            diff_step=1e-3, max_nfev=budget, ftol=tolerance, xtol=tolerance)
        if best is None or fit.cost < best.cost:
            best = fit
    assert best is not None
    u, s = best.x[:-1], float(best.x[-1])
    rms = float(np.sqrt(2 * best.cost / max(space.size, 1)))
    try:
        design = space.design(u)
        reason = rejection_reason(template, design)
    except (PatternError, ZeroDivisionError, FloatingPointError, ValueError) as exc:
        reason = str(exc)
    if reason is not None:
        return Projection(pattern, False, f"the nearest design is not valid ({reason})", space.values(u), s, rms,
                          space.evaluations)
    projected = design.scaled(s)
    projected.name = pattern.name
    return Projection(projected, True, f"nearest {garment_class} design, {rms:.2f} cm RMS from the prediction",
                      space.values(u), s, rms, space.evaluations)
