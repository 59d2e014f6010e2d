"""Placing patterns from GarmentCode and NeuralTailor frames on the dwnb body."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS
from dwnb import load_pattern, make_body, mesh_pattern
from dwnb.drape.placement import body_landmarks, design_pose, garment_kind, placement_offset


@pytest.fixture(scope="module")
def bodies():
    return {p: make_body(pose=p) for p in ("t_pose", "a_pose")}


def test_landmarks_of_the_default_body(bodies):
    for body in bodies.values():
        marks = body_landmarks(body)
        assert 1.38 < marks.shoulder_y < 1.47
        assert body.keypoint("left_hip")[1] < marks.waist_y < body.keypoint("left_shoulder")[1] - 0.2
        assert abs(marks.centre_x) < 0.01


@pytest.mark.parametrize("name, kind, pose", [
    ("garmentcode/shirt_mean_specification.json", "upper", "a_pose"),
    ("garmentcode/dress_pencil_specification.json", "upper", "a_pose"),
    ("neuraltailor/basic_tee/tee.json", "upper", "t_pose"),
    ("neuraltailor/skirts/skirt_2_panels.json", "lower", "t_pose"),
    ("neuraltailor/pants/pants_straight_sides.json", "lower", "t_pose"),
])
def test_garments_land_around_the_body(bodies, name, kind, pose):
    pattern = load_pattern(PACKAGE_PATTERNS / name)
    assert design_pose(pattern) == pose
    garment = mesh_pattern(pattern, max_edge=6.0)
    body = bodies[pose]
    offset, got = placement_offset(pattern, garment.vertices, body)
    assert got == kind == garment_kind(pattern, garment.vertices[:, 1].max() * 100)
    placed = garment.vertices + offset
    marks = body_landmarks(body)
    target = marks.shoulder_y if kind == "upper" else marks.waist_y
    assert abs(placed[:, 1].max() - target) < 0.08  # the garment's top at the body's attachment height
    sd = body.signed_distance(placed)
    assert (sd > -0.02).mean() > 0.97  # (nearly) all of it outside: the pre-pass frees the rest
    assert abs(placed[:, 0].mean() - marks.centre_x) < 0.05
