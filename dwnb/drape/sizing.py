"""Sizing a pattern to a body: waistbands lengthened to close around it.

NeuralTailor's waistband templates are 52 cm around whatever the design, less than
most bodies' waists; ``fit_waistbands`` lengthens them to the body's torso girth
at the height they are placed at (``placement``), plus an ease. The dataset
generator applies it before draping (docs/drape.md, "Sizing").
"""
from __future__ import annotations

import numpy as np

from dwnb.body import Body
from dwnb.drape.placement import body_landmarks, garment_kind, vertical_alignment
from dwnb.pattern import Panel, Pattern
from dwnb.units import CM

__all__ = ["fit_waistbands", "is_waistband", "torso_girth"]


def is_waistband(panel: Panel) -> bool:
    """A band that closes around the waist: NeuralTailor names them ``wb_*``."""
    name = panel.name.lower()
    return name.startswith("wb_") or "waistband" in name


def torso_girth(body: Body, y0: float, y1: float, step: float = 0.005) -> float:
    """The largest convex-hull perimeter (m) of the body's torso cross-sections between
    heights y0 and y1 (m): the length a band there must at least have to go around."""
    from scipy.spatial import ConvexHull

    V, _ = body.skin
    ls, rs = body.keypoint("left_shoulder"), body.keypoint("right_shoulder")
    cx, half = 0.5 * (ls[0] + rs[0]), 0.6 * abs(ls[0] - rs[0])
    best = 0.0
    for y in np.arange(min(y0, y1), max(y0, y1) + step / 2, step):
        pts = V[(np.abs(V[:, 1] - y) < 0.004) & (np.abs(V[:, 0] - cx) < half)][:, [0, 2]]
        if len(pts) >= 8:
            best = max(best, float(ConvexHull(pts).area))  # a 2D hull's "area" is its perimeter
    return best


def fit_waistbands(pattern: Pattern, body: Body, ease: float = 0.04) -> tuple[Pattern, float]:
    """A copy of ``pattern`` whose waistbands (``is_waistband``) are lengthened, where
    they would be too short to close around ``body`` at the height they are placed at,
    to that girth plus ``ease``; and the factor they were lengthened by (1.0: the pattern
    is returned unchanged).

    NeuralTailor's waistband templates are 52 cm around whatever the design, less than
    most bodies' waists (the default anny body's is 73.5 cm): sewn as they are, their
    side seams stay ~10 cm open against the strain limit. The bands are stretched along
    their length (their panel's x axis) about their centre; the seams to the trousers or
    skirt below are gathers already, and stay so. Garments without bands are untouched.
    """
    bands = [p for p in pattern.panels.values() if is_waistband(p)]
    if not bands:
        return pattern, 1.0
    corners = np.concatenate([p.to_3d(p.vertices) for p in pattern.panels.values()]) * CM
    kind = garment_kind(pattern, float(corners[:, 1].max()) / CM)
    _, dy = vertical_alignment(pattern, kind, body_landmarks(body))
    band_y = np.concatenate([p.to_3d(p.vertices)[:, 1] for p in bands]) * CM + dy
    girth = torso_girth(body, float(band_y.min()), float(band_y.max()))
    length = sum(float(np.ptp(p.vertices[:, 0])) for p in bands) * CM
    if girth <= 0 or length >= girth * (1 + ease):
        return pattern, 1.0
    factor = girth * (1 + ease) / length
    out = pattern.copy()
    for p in out.panels.values():
        if is_waistband(p):
            cx = 0.5 * (p.vertices[:, 0].min() + p.vertices[:, 0].max())
            p.vertices = p.vertices.copy()
            p.vertices[:, 0] = cx + (p.vertices[:, 0] - cx) * factor
    return out, float(factor)
