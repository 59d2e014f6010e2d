"""The anny body in dwnb's frame: conventions, parts, shapes, measurements, cache."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.body import (PHENOTYPES, Body, Shape, default_model, make_body, measure, shape_for_height,
                       shape_from_measurements)
from dwnb.body.cache import anny_cache_dir, anny_cache_present


@pytest.fixture(scope="session")
def model():
    return default_model()


@pytest.fixture(scope="session")
def t_body(model):
    return model.body(pose="t_pose")


def test_frame_y_up_facing_plus_z_left_on_plus_x(t_body):
    k = {n: t_body.keypoint(n) for n in t_body.keypoint_names}
    assert k["nose"][1] > k["left_shoulder"][1] > k["left_hip"][1] > k["left_knee"][1] > k["left_ankle"][1]
    # facing +z: the nose and the toes are in front of the ears and the heels
    assert k["nose"][2] > k["left_ear"][2] + 0.05
    assert k["left_big_toe"][2] > k["left_heel"][2] + 0.1
    # the body's left is +x (docs/camera.md)
    assert k["left_shoulder"][0] > 0.1 and k["right_shoulder"][0] < -0.1
    assert t_body.joint("left_wrist")[0] > 0.5  # T-pose: the arm straight out along +x
    assert abs(t_body.joint("left_wrist")[1] - t_body.joint("left_shoulder")[1]) < 0.05
    # soles on the floor, pelvis above the origin
    assert abs(t_body.vertices[:, 1].min()) < 1e-9
    assert np.allclose(t_body.joint("pelvis")[[0, 2]], 0.0, atol=0.02)


def test_default_body_is_170_cm_average(model, t_body):
    assert abs(t_body.height - 1.70) < 0.01
    shape = model.default_shape()
    assert all(getattr(shape, n) == 0.5 for n in PHENOTYPES if n != "height")
    assert make_body().pose.name == "a_pose"


@pytest.mark.parametrize("cm", [150.0, 185.0])
def test_requested_height_within_1_cm(model, cm):
    body = model.body(shape_for_height(model, cm), "t_pose")
    assert abs(body.height * 100 - cm) < 1.0


def test_parts_skin_is_closed_and_used_for_signed_distance(t_body):
    assert t_body.part_names == ("body", "eye_left", "eye_right", "mouth")
    counts = np.bincount(t_body.face_parts)
    assert counts[0] == 26692 and counts[1] == counts[2] == 140 and counts[3] == 448
    V, F = t_body.skin
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert (uses == 2).all()  # closed two-manifold: every edge shared by exactly two faces
    eye_centre = t_body.part("eye_left")[0].mean(0)
    assert t_body.part("eye_left")[0][:, 0].mean() > 0  # the body's left eye is on +x
    inside = 0.5 * (t_body.joint("pelvis") + t_body.joint("spine3"))
    outside = inside + np.array([0.0, 0.0, 1.0])
    d = t_body.signed_distance(np.array([inside, outside, eye_centre]))
    assert d[0] < -0.03 and d[1] > 0.5
    assert abs(d[2]) < 0.03  # the eyeballs sit in their sockets, against the skin


def test_body_is_frozen_and_validated(t_body):
    with pytest.raises(ValueError):
        t_body.vertices[0, 0] = 1.0
    with pytest.raises(ValueError, match="faces"):
        Body(t_body.vertices, t_body.faces + len(t_body.vertices), t_body.face_parts, t_body.part_names,
             t_body.joints, t_body.joint_names, t_body.keypoints, t_body.keypoint_names, t_body.shape, t_body.pose,
             "anny")
    with pytest.raises(ValueError, match="unknown part"):
        t_body.part("hair")


def test_shape_validation_and_shape_changes_the_body(model):
    with pytest.raises(ValueError, match="Shape.weight"):
        Shape(weight=1.5)
    with pytest.raises(ValueError, match="unknown phenotypes"):
        model.body({"wings": 1.0})
    thin = model.body(Shape(weight=0.1), "t_pose")
    heavy = model.body(Shape(weight=0.9), "t_pose")
    assert measure(Shape(weight=0.9), model).waist > measure(Shape(weight=0.1), model).waist + 5
    assert thin.vertices.shape == heavy.vertices.shape


def test_measurements_of_the_average_body_are_plausible(model):
    m = measure(Shape(), model)
    assert 155 < m.height < 170
    assert 70 < m.waist < m.bust < m.hips < 110


def test_shape_from_measurements_round_trip(model):
    truth = Shape(gender=0.3, age=0.5, muscle=0.6, weight=0.7, height=0.4, proportions=0.5)
    m = measure(truth, model)
    fit = shape_from_measurements(m.height, m.bust, m.waist, m.hips, model=model)
    assert fit.max_abs_residual < 0.5, fit.residual
    assert abs(model.body(fit.shape, "t_pose").height * 100 - m.height) < 1.0


def test_shape_from_measurements_reports_what_it_cannot_reach(model):
    fit = shape_from_measurements(165, bust=150, waist=60, hips=95, model=model)  # no such body in anny
    assert fit.max_abs_residual > 5
    assert set(fit.residual) == {"height", "bust", "waist", "hips"}


def test_bad_measurements(model):
    with pytest.raises(ValueError, match="at least one"):
        shape_from_measurements(model=model)
    with pytest.raises(ValueError, match="height"):
        shape_from_measurements(height=20, model=model)
    with pytest.raises(ValueError, match="outside what this shape reaches"):
        shape_for_height(model, 219)


def test_cache_keeps_only_the_compact_model(model):
    assert anny_cache_present()
    kept = [p.name for p in anny_cache_dir().rglob("*.safetensors")]
    assert len(kept) == 1 and kept[0].startswith("build_compact_model_data_")


def test_smplx_without_files_says_how_to_get_them(tmp_path):
    from dwnb.body import SmplxModel

    with pytest.raises(OSError, match="smpl-x.is.tue.mpg.de"):
        SmplxModel(tmp_path)
