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


def test_panels_placed_inside_the_body_are_moved_out_whole():
    """clear_panels: a front panel (z = 0.15 m) cutting 5 cm into a 0.18 m sphere moves
    along +z, its normal turned away from the garment's axis, in 5 mm steps until every
    vertex is the clearance outside; the back panel outside stays; a shallow one is left
    to the pre-pass by ``depth``; one max_shift cannot clear stays where it was."""
    import trimesh

    from dwnb.core.proximity import ProximityScene
    from dwnb.drape.prepass import clear_panels

    s = trimesh.creation.icosphere(3, radius=0.18)
    scene = ProximityScene([(np.asarray(s.vertices), np.asarray(s.faces))])
    g = np.linspace(-0.1, 0.1, 9)
    grid = np.array([[a, b] for b in g for a in g])
    quad = np.array([[i * 9 + j, i * 9 + j + 1, (i + 1) * 9 + j + 1] for i in range(8) for j in range(8)]
                    + [[i * 9 + j, (i + 1) * 9 + j + 1, (i + 1) * 9 + j] for i in range(8) for j in range(8)])
    front = np.c_[grid, np.full(81, 0.15)]
    back = np.c_[grid, np.full(81, -0.30)]
    x = np.concatenate([front, back])
    faces = np.concatenate([quad, quad + 81])
    face_panel = np.repeat([0, 1], len(quad))
    y, moved = clear_panels(x, faces, face_panel, scene, clearance=0.004)
    assert [k for k, _ in moved] == [0] and np.allclose(y[81:], x[81:])
    shift = y[:81] - x[:81]
    assert np.allclose(shift[:, :2], 0) and np.allclose(shift[:, 2], moved[0][1]) and moved[0][1] > 0
    assert scene.signed_distance(y[:81]).min() >= 0.004
    assert scene.signed_distance(y[:81] - [0, 0, 0.005]).min() < 0.004   # the first step that clears
    _, moved = clear_panels(x, faces, face_panel, scene, clearance=0.004, depth=0.2)
    assert moved == []
    y, moved = clear_panels(x, faces, face_panel, scene, clearance=0.004, max_shift=0.01)
    assert moved == [] and np.array_equal(y, x)


@pytest.mark.parametrize("name, pose, follows", [("garmentcode/dress_pencil_specification.json", "a_pose", True),
                                                 ("neuraltailor/basic_tee/tee.json", "t_pose", False)])
def test_a_graded_pattern_is_placed_where_the_pattern_was(bodies, name, pose, follows, tmp_path):
    """Pattern.scaled scales the translations about the source body's origin (the floor
    for GarmentCode): placement scales that body's key heights with it (frame_scale), so
    a dress graded x1.15 has its top the same scaled distance from the shoulder line as
    the dress as cut, not ~20 cm higher (NeuralTailor's frame, origin at the waist, is
    left as it was: SourceFrame.scales_with_pattern); the scale round-trips through a
    file, and a property that is not a sane number counts as 1."""
    from dwnb import Pattern

    pattern = load_pattern(PACKAGE_PATTERNS / name)
    graded = pattern.scaled(1.15)
    assert pattern.frame_scale == 1.0 and graded.frame_scale == pytest.approx(1.15)
    assert graded.scaled(1.1).frame_scale == pytest.approx(1.265)
    body = bodies[pose]
    marks = body_landmarks(body)
    tops = []
    for p in (pattern, graded):
        g = mesh_pattern(p, max_edge=8.0)
        offset, kind = placement_offset(p, g.vertices, body)
        assert kind == "upper"
        tops.append(float((g.vertices + offset)[:, 1].max()) - marks.shoulder_y)
    if follows:
        assert tops[1] == pytest.approx(1.15 * tops[0], abs=1e-6)
    else:  # the translations scaled about the waist, the top that much higher
        assert tops[1] - tops[0] > 0.02
    graded.save(tmp_path / "graded.json")
    assert Pattern.load(tmp_path / "graded.json").frame_scale == pytest.approx(1.15)
    for bad in ("big", float("nan"), -2.0, 1e9, None):
        q = pattern.copy()
        q.properties["design_frame_scale"] = bad
        assert q.frame_scale == 1.0
