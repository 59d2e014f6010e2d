"""Fitting the body to synthetic photos, and the `dwnb body` / `dwnb pose` commands."""
from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mediapipe")

from dwnb import Camera, fit_body  # noqa: E402
from dwnb.body import default_model  # noqa: E402
from dwnb.body.metrics import COCO17, procrustes_error, root_aligned_error  # noqa: E402
from dwnb.body.synthetic import synthetic_photo  # noqa: E402
from dwnb.cli import main  # noqa: E402
from dwnb.body.fit import BodyFit  # noqa: E402
from dwnb.body.estimate import estimate_pose  # noqa: E402

CASES = [("walking", 20.0, 5.0), ("hands_on_hips", -30.0, 0.0), ("arms_up", 0.0, 10.0)]


def _photo(name, azimuth, elevation):
    body = default_model().body(pose=name)
    camera = Camera.framing(body.vertices, azimuth_deg=azimuth, elevation_deg=elevation, width=384, height=512)
    return body, camera, synthetic_photo(body, camera)


@pytest.fixture(scope="session")
def fits():
    out = []
    for case in CASES:
        body, camera, image = _photo(*case)
        out.append((body, camera, image, fit_body(image)))
    return out


def _camera_joints(body, camera):
    idx = [body.keypoint_names.index(n) for n in COCO17]
    return camera.to_camera(body.keypoints)[idx]


def test_round_trip_joint_error_under_10_cm(fits):
    errors = []
    for truth, true_camera, _, fit in fits:
        errors.append(root_aligned_error(_camera_joints(fit.body, fit.camera), _camera_joints(truth, true_camera)))
    assert np.mean(errors) < 0.10, errors
    assert max(errors) < 0.15, errors


def test_fit_beats_mediapipe_world_landmarks_after_procrustes(fits):
    from dwnb.body.estimate import COCO_FROM_MEDIAPIPE

    ours, theirs = [], []
    for truth, true_camera, _, fit in fits:
        t = _camera_joints(truth, true_camera)
        ours.append(procrustes_error(_camera_joints(fit.body, fit.camera), t))
        theirs.append(procrustes_error(fit.estimate.world_landmarks[[COCO_FROM_MEDIAPIPE[n] for n in COCO17]], t))
    assert np.mean(ours) < np.mean(theirs)
    assert np.mean(ours) < 0.05


def test_fitted_camera_reprojects_onto_the_landmarks(fits):
    for _, _, _, fit in fits:
        assert isinstance(fit, BodyFit) and isinstance(fit.camera, Camera)
        body, camera = fit  # unpacks
        uv, depth = camera.project(body.keypoints)
        assert (depth > 0).all()
        names = ("left_shoulder", "right_shoulder", "left_hip", "right_hip", "left_knee", "right_knee")
        mp = {"left_shoulder": 11, "right_shoulder": 12, "left_hip": 23, "right_hip": 24, "left_knee": 25,
              "right_knee": 26}
        err = [np.linalg.norm(uv[body.keypoint_names.index(n)] - fit.estimate.landmarks[mp[n]]) for n in names]
        assert np.median(err) < 10  # pixels


def test_fitted_body_is_upright_and_within_joint_limits(fits):
    from dwnb.body.fit import _limits

    lo, hi = _limits()
    for _, _, _, fit in fits:
        b = fit.body
        assert b.joint("head")[1] > b.joint("pelvis")[1] > b.joint("left_knee")[1]
        assert (b.pose.rotvecs >= lo - 0.05).all() and (b.pose.rotvecs <= hi + 0.05).all()


def test_fit_rejects_an_estimate_that_sees_too_little(fits):
    import dataclasses

    est = fits[0][3].estimate
    hidden = dataclasses.replace(est, visibility=np.zeros(33))
    with pytest.raises(ValueError, match="visible"):
        fit_body(hidden)


def test_a_waist_up_photo_is_fitted_to_what_is_in_frame(fits):
    """A photo cut above the knees: the parts in frame are said, the out-of-frame
    landmarks do not pull the body, and the visible ones are matched."""
    body, camera, image, _ = fits[0]
    uv, _ = camera.project(body.keypoints)
    cut = int(uv[[body.keypoint_names.index(n) for n in ("left_knee", "right_knee")], 1].min()) - 30
    est = estimate_pose(np.ascontiguousarray(image[:cut]))
    parts = est.parts_in_frame()
    assert parts["shoulders"] and parts["hips"] and not parts["ankles"] and not parts["knees"]
    fit = fit_body(est)
    fuv, _ = fit.camera.project(fit.body.keypoints)
    names = ("left_shoulder", "right_shoulder", "left_hip", "right_hip")
    err = [np.linalg.norm(fuv[fit.body.keypoint_names.index(n)] - uv[body.keypoint_names.index(n)]) for n in names]
    assert np.median(err) < 15  # pixels, in the uncropped photo's coordinates (the crop keeps the top)
    assert fit.body.joint("head")[1] > fit.body.joint("pelvis")[1] > fit.body.joint("left_knee")[1]


def test_fit_with_shape_runs_and_keeps_the_camera_consistent(fits):
    from dwnb.body.fit import FitSettings

    _, _, image, plain = fits[1]
    fit = fit_body(estimate_pose(image), settings=FitSettings(fit_shape=True, max_iterations=60))
    uv, _ = fit.camera.project(fit.body.keypoints)
    i = fit.body.keypoint_names.index("left_hip")
    assert np.linalg.norm(uv[i] - fit.estimate.landmarks[23]) < 15


def test_cli_body_from_measurements(tmp_path, capsys):
    import trimesh

    out = tmp_path / "body.obj"
    assert main(["body", "--height", "180", "--waist", "80", "--pose", "t_pose", "--out", str(out)]) == 0
    mesh = trimesh.load(out, force="mesh", process=False)
    assert abs(np.ptp(mesh.vertices[:, 1]) - 1.80) < 0.01
    assert "waist" in capsys.readouterr().out


def test_cli_body_bad_input(tmp_path, capsys):
    assert main(["body", "--pose", "moonwalk", "--out", str(tmp_path / "b.obj")]) == 2
    assert "unknown pose" in capsys.readouterr().err
    assert main(["body", "--height", "30", "--out", str(tmp_path / "b.obj")]) == 2
    assert main(["body", "--out", str(tmp_path / "b.txt")]) == 2


def test_cli_pose_writes_landmarks_overlay_body_camera(tmp_path, fits):
    from PIL import Image

    _, _, image, _ = fits[0]
    path = tmp_path / "photo.png"
    Image.fromarray(image).save(path)
    out = tmp_path / "out"
    assert main(["pose", str(path), "--out", str(out)]) == 0
    for name in ("landmarks.json", "overlay.png", "body.obj", "camera.json"):
        assert (out / name).is_file(), name
    cam = json.loads((out / "camera.json").read_text())
    Camera(np.array(cam["K"]), np.array(cam["R"]), np.array(cam["t"]), cam["width"], cam["height"])
    assert len(json.loads((out / "landmarks.json").read_text())["landmarks"]) == 33


def test_cli_pose_bad_input(tmp_path, capsys):
    assert main(["pose", str(tmp_path / "missing.jpg"), "--out", str(tmp_path)]) == 2
    assert "does not exist" in capsys.readouterr().err
