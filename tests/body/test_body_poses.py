"""Poses: the named library (no self-intersections), explicit rotations, interpolation."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.body import JOINTS, Pose, default_model, interpolate_poses, named_pose, pose_names


@pytest.fixture(scope="session")
def model():
    return default_model()


def test_library_has_the_poses_the_issue_names():
    for name in ("a_pose", "t_pose", "arms_down", "walking", "arms_crossed", "hands_on_hips"):
        assert name in pose_names()
    assert len(pose_names()) >= 9


@pytest.mark.parametrize("name", pose_names())
def test_named_pose_does_not_cross_itself(model, name):
    ipctk = pytest.importorskip("ipctk")
    V, F = model.body(pose=name).skin
    mesh = ipctk.CollisionMesh(V, ipctk.edges(F), F)
    assert not ipctk.has_intersections(mesh, V), f"{name}: the body intersects itself"


def test_anny_walking_like_legs_do_cross_so_the_check_can_fail(model):
    ipctk = pytest.importorskip("ipctk")
    crossed = Pose.from_rotations({"left_hip": [0.0, 0.0, -0.35], "right_hip": [0.0, 0.0, 0.35]})
    V, F = model.body(pose=crossed).skin
    assert ipctk.has_intersections(ipctk.CollisionMesh(V, ipctk.edges(F), F), V)


def test_explicit_rotations_move_the_right_joint(model):
    t = model.body(pose="t_pose")
    raised = model.body(pose={"left_shoulder": [0.0, 0.0, np.pi / 2]})  # +90 deg about z: the left arm up
    assert raised.joint("left_wrist")[1] > t.joint("left_shoulder")[1] + 0.4
    assert np.allclose(raised.joint("right_wrist"), t.joint("right_wrist"), atol=1e-9)
    bent = model.body(pose={"left_knee": [np.pi / 2, 0.0, 0.0]})  # knee flexion: the shin goes backwards
    assert bent.joint("left_ankle")[2] < t.joint("left_ankle")[2] - 0.3


def test_pose_validation():
    with pytest.raises(ValueError, match="unknown joint"):
        Pose.from_rotations({"tail": [0, 0, 0]})
    with pytest.raises(ValueError, match="not a rotation"):
        Pose.from_rotations({"head": np.eye(3) * 2})
    with pytest.raises(ValueError, match="shape"):
        Pose(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="unknown pose"):
        named_pose("moonwalk")
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        interpolate_poses(named_pose("t_pose"), named_pose("a_pose"), 1.5)


def test_interpolation_endpoints_and_slerp():
    a, b = named_pose("t_pose"), named_pose("walking")
    assert np.allclose(interpolate_poses(a, b, 0.0).rotvecs, a.rotvecs, atol=1e-9)
    assert np.allclose(interpolate_poses(a, b, 1.0).rotvecs, b.rotvecs, atol=1e-9)
    # from the identity, slerp scales each rotation vector
    assert np.allclose(interpolate_poses(a, b, 0.3).rotvecs, 0.3 * b.rotvecs, atol=1e-9)


def test_interpolated_motion_is_smooth(model):
    a, b = named_pose("t_pose"), named_pose("walking")
    ts = np.linspace(0, 1, 21)
    frames = np.array([model.body(pose=interpolate_poses(a, b, t)).vertices for t in ts])
    steps = np.linalg.norm(np.diff(frames, axis=0), axis=2).max(axis=1)  # (20,) largest vertex move per step
    total = np.linalg.norm(frames[-1] - frames[0], axis=1).max()
    assert steps.max() < 0.1 * total  # no jumps: each of 20 steps moves a vertex by under a tenth of the way
    assert steps.max() < 1.6 * steps.min()  # and about evenly (constant angular speed)
    second = np.linalg.norm(np.diff(frames, 2, axis=0), axis=2).max()
    assert second < 0.2 * steps.max()


def test_pose_dict_round_trip():
    p = named_pose("hands_on_hips")
    d = p.to_dict()
    q = Pose.from_rotations(d["rotvecs"], d["name"])
    assert np.allclose(p.rotvecs, q.rotvecs) and list(d["rotvecs"]) == list(JOINTS)
