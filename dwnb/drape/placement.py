"""Placing a pattern's garment on a dwnb body.

A pattern's panel rotations and translations place it around the body it was
designed on, in that body's frame:

- GarmentCode (and AIpparel's predictions in its format): the GarmentCode mean
  body, in cm, origin on the floor, y up, facing +z, arms in an A-pose. Its
  shoulder line (the top of a shirt's torso panels) is at 140.6 cm and its
  natural waist (the top of its trousers and skirts) at 105.0 cm.
- NeuralTailor templates (and dwnb's own predictions): Korosteleva's T-posed
  SMPL body, in cm, y up, facing +z, origin between the navel and the waist: the
  shoulder line at 29.4 cm, the waist at -5.0 cm.

dwnb drapes a garment on an anny body in the design pose of its source (A-pose
for GarmentCode, T-pose otherwise), aligned by key heights: an upper garment
(whose top is above the source's mid-torso) has its top brought to the dwnb
body's shoulder line, a lower garment its top to the body's waist; horizontally
the garment is centred on the body's torso (x on the midline, z on the torso's
mid-depth at that height). Only a translation: the garment keeps its true size.
The body's shoulder line is the top of its skin above the shoulders (vertical
rays at half the shoulder width); its waist is the narrowest torso section
between the hip joints and the chest.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dwnb.body import Body
from dwnb.core.proximity import ProximityScene
from dwnb.pattern import Pattern
from dwnb.pattern.kinds import LOWER, UPPER
from dwnb.units import CM

__all__ = ["SOURCE_FRAMES", "Landmarks", "body_landmarks", "design_frame", "design_pose", "placement_offset", "garment_kind",
           "vertical_alignment"]


@dataclass(frozen=True)
class SourceFrame:
    shoulder_y: float  # cm
    waist_y: float     # cm
    pose: str          # the design pose of its body
    # whether a graded pattern's key heights scale with it (Pattern.frame_scale): yes for
    # GarmentCode, whose origin is on the floor (a dress graded x1.15 otherwise lands
    # ~20 cm high); not for NeuralTailor, whose origin is at the waist: its tee graded
    # x1.10 and placed the 3 cm lower that would give stopped sewing 34 mm open at the
    # shoulders, and sews from where it was (measured 2026-12-22, 2 cm)
    scales_with_pattern: bool = False


SOURCE_FRAMES = {
    "garmentcode": SourceFrame(140.6, 105.0, "a_pose", scales_with_pattern=True),
    "neuraltailor": SourceFrame(29.4, -5.0, "t_pose"),
}


@dataclass(frozen=True)
class Landmarks:
    """Key heights of a dwnb body (metres)."""

    shoulder_y: float
    waist_y: float
    centre_x: float


def design_frame(pattern: Pattern) -> str:
    """The source body frame a pattern's panels are placed in: its file's format, or the
    ``design_frame`` property a pattern converted from another format keeps."""
    frame = pattern.properties.get("design_frame", pattern.source_format)
    return frame if frame in SOURCE_FRAMES else "neuraltailor"


def design_pose(pattern: Pattern) -> str:
    """The named pose the pattern's garment was designed around."""
    return SOURCE_FRAMES[design_frame(pattern)].pose


def garment_kind(pattern: Pattern, top_y_cm: float) -> str:
    """'upper' when the garment's top (``top_y_cm``, in the pattern's own placement) is
    above its source body's mid-torso (scaled as the pattern is: ``frame_scale``), else
    'lower'."""
    frame = SOURCE_FRAMES[design_frame(pattern)]
    return UPPER if top_y_cm > (frame.shoulder_y + frame.waist_y) / 2 * _frame_scale(pattern, frame) else LOWER


def _frame_scale(pattern: Pattern, frame: SourceFrame) -> float:
    """The scale of the source body a graded pattern sits on (``SourceFrame.scales_with_pattern``)."""
    return pattern.frame_scale if frame.scales_with_pattern else 1.0


def body_landmarks(body: Body, scene: ProximityScene | None = None) -> Landmarks:
    """Shoulder line and waist height of a (T- or A-posed) body, from its skin; ``scene``, a
    ProximityScene over ``body.skin`` (a BodyObstacle's), is used instead of building one."""
    V, F = body.skin
    if scene is None:
        scene = ProximityScene([(V, F)])
    ls, rs = body.keypoint("left_shoulder"), body.keypoint("right_shoulder")
    centre_x = float((ls[0] + rs[0]) / 2)
    half = abs(float(ls[0] - rs[0])) / 4
    origins = np.array([[centre_x + half, V[:, 1].max() + 0.1, ls[2]], [centre_x - half, V[:, 1].max() + 0.1, rs[2]]])
    hits = scene.ray_cast(origins, np.tile([0.0, -1.0, 0.0], (2, 1)))
    if not hits.hit.all():
        raise ValueError("body: no skin above the shoulders (is it a closed body mesh?)")
    # the first hit from above may be the head's side; keep the lower, shoulder one
    shoulder_y = float(min(hits.points[:, 1]))
    hip_y = float(body.keypoint("left_hip")[1])
    chest_y = float(0.5 * (ls[1] + hip_y) + 0.25 * (ls[1] - hip_y))
    torso = np.abs(V[:, 0] - centre_x) < abs(ls[0] - rs[0])
    best, waist_y = np.inf, 0.5 * (hip_y + chest_y)
    for level in np.arange(hip_y + 0.05, chest_y, 0.005):
        band = torso & (np.abs(V[:, 1] - level) < 0.004)
        if band.sum() < 8:
            continue
        width = np.ptp(V[band, 0])
        if width < best:
            best, waist_y = width, float(level)
    return Landmarks(shoulder_y, waist_y, centre_x)


def vertical_alignment(pattern: Pattern, kind: str, marks: Landmarks) -> tuple[float, float]:
    """The body height (m) a garment of ``kind`` is attached at (shoulder line or waist)
    and the vertical shift (m) that brings its source frame's one there."""
    frame = SOURCE_FRAMES[design_frame(pattern)]
    target = marks.shoulder_y if kind == UPPER else marks.waist_y
    # a graded pattern (Pattern.scaled) sits on its source body scaled as much
    return target, target - (frame.shoulder_y if kind == UPPER else frame.waist_y) * CM * _frame_scale(pattern, frame)


def placement_offset(pattern: Pattern, vertices_m: np.ndarray, body: Body,
                     scene: ProximityScene | None = None) -> tuple[np.ndarray, str]:
    """The translation (3,) in metres that puts a garment placed by its pattern
    (vertices in metres, in the source frame) on ``body``, and the garment kind
    (``scene``: as in ``body_landmarks``)."""
    top_cm = float(vertices_m[:, 1].max()) / CM
    kind = garment_kind(pattern, top_cm)
    marks = body_landmarks(body, scene)
    target, dy = vertical_alignment(pattern, kind, marks)
    # horizontally: centre on the torso at the garment's attachment height
    V, _ = body.skin
    band = np.abs(V[:, 1] - target + (0.06 if kind == UPPER else -0.02)) < 0.01
    band &= np.abs(V[:, 0] - marks.centre_x) < 0.15
    body_z = float(0.5 * (V[band, 2].min() + V[band, 2].max())) if band.any() else 0.0
    g_band = np.abs(vertices_m[:, 1] + dy - target) < 0.15
    g = vertices_m[g_band] if g_band.any() else vertices_m
    garment_x = float(0.5 * (g[:, 0].min() + g[:, 0].max()))
    garment_z = float(0.5 * (g[:, 2].min() + g[:, 2].max()))
    return np.array([marks.centre_x - garment_x, dy, body_z - garment_z]), kind
