"""animate_gait and `dwnb animate`: the gait's poses (mirror_pose, the passing pose), the
body's self-intersection check, the animated GLB, and one coarse, short cycle of the
NeuralTailor skirt through the CLI (the figures of the real 2 s cycles: docs/drape.md)."""
from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS
from dwnb.body import JOINTS, Pose, interpolate_poses, make_body, mirror_pose, named_pose, pose_names

SKIRT = PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_4_panels.json"


def _glb_json(path) -> dict:
    data = path.read_bytes()
    magic, version, total = struct.unpack_from("<4sII", data)
    assert (magic, version, total) == (b"glTF", 2, len(data))
    length, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    return json.loads(data[20:20 + length])


# --- poses -----------------------------------------------------------------------------

def test_mirror_pose_swaps_left_and_right_and_is_an_involution():
    walking = named_pose("walking")
    mirrored = mirror_pose(walking)
    assert mirrored.name == "walking_mirrored"
    flip = np.array([1.0, -1.0, -1.0])  # a rotation mirrored through x = 0
    for joint in JOINTS:
        twin = joint.replace("left_", "@").replace("right_", "left_").replace("@", "right_")
        np.testing.assert_array_equal(mirrored.rotation(twin), walking.rotation(joint) * flip)
    # the walking legs: the left behind (extended hip), the right ahead; mirrored, the other way round
    assert walking.rotation("left_hip")[0] > 0 > walking.rotation("right_hip")[0]
    assert mirrored.rotation("right_hip")[0] > 0 > mirrored.rotation("left_hip")[0]
    twice = mirror_pose(mirrored)
    np.testing.assert_array_equal(twice.rotvecs, walking.rotvecs)
    assert twice.name == "walking"
    symmetric = named_pose("a_pose")
    np.testing.assert_array_equal(mirror_pose(symmetric).rotvecs, symmetric.rotvecs)
    with pytest.raises(ValueError, match="expected a Pose"):
        mirror_pose("walking")  # type: ignore[arg-type]


def test_mirrored_pose_gives_the_mirror_image_of_the_body():
    from scipy.spatial import cKDTree

    V, _ = make_body(None, "walking").skin
    W, _ = make_body(None, mirror_pose(named_pose("walking"))).skin
    d, _ = cKDTree(W).query(V * [-1.0, 1.0, 1.0])
    assert d.max() < 5e-3  # anny's mesh is symmetric up to a few mm


def test_passing_pose_has_the_legs_nearly_together_and_the_swing_knee_bent():
    assert "walking_passing" in pose_names()
    passing, walking = named_pose("walking_passing"), named_pose("walking")
    thigh = [np.degrees(abs(passing.rotation(j)[0])) for j in ("left_hip", "right_hip")]
    assert max(thigh) < abs(np.degrees(walking.rotation("right_hip")[0])) / 2
    assert np.degrees(passing.rotation("left_knee")[0]) > 20 > np.degrees(passing.rotation("right_knee")[0])


def test_gait_path_passes_through_the_keyframes():
    from dwnb.drape.animate import gait_keyframes
    from dwnb.drape.motion import PosePath

    keys = gait_keyframes()
    assert [k.name for k in keys] == ["walking", "walking_passing", "walking_mirrored", "walking_passing_mirrored"]
    path = PosePath(None, keys + [keys[0]])
    for i, t in enumerate((0.0, 0.25, 0.5, 0.75, 1.0)):
        np.testing.assert_allclose(path.pose_at(t).rotvecs, keys[i % 4].rotvecs, atol=1e-9)
    mid = interpolate_poses(keys[1], keys[2], 0.5)
    np.testing.assert_allclose(path.pose_at(0.375).rotvecs, mid.rotvecs, atol=1e-9)
    with pytest.raises(ValueError, match="two or more"):
        PosePath(None, keys[:1])
    with pytest.raises(ValueError, match="increasing times"):
        PosePath(None, keys[:2], times=[0.0, 0.5])


# --- the body's self-intersection check ----------------------------------------------

def test_body_check_finds_the_frame_that_crosses_itself():
    from dwnb.drape.animate import check_body_frames

    crossed = Pose.from_rotations({"left_hip": [0.0, 0.0, -0.35], "right_hip": [0.0, 0.0, 0.35]})
    bodies = [make_body(None, "walking"), make_body(None, crossed), make_body(None, "walking_passing")]
    check = check_body_frames(bodies)
    assert check.frames == 3 and not check.ok
    assert [k for k, _, _ in check.intersecting] == [1]
    assert check.to_dict()["intersecting_frames"][0][0] == 1


# --- the GLB --------------------------------------------------------------------------

def test_glb_round_trips_through_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    from dwnb.drape.glb import AnimatedMesh, read_animated_glb, write_animated_glb

    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    frames = np.stack([V + [0.0, 0.1 * k, 0.0] for k in range(3)])
    path = tmp_path / "a.glb"
    size = write_animated_glb(path, [AnimatedMesh("tet", F, frames)], np.array([0.0, 0.04, 0.08]))
    assert size == path.stat().st_size and size % 4 == 0
    gltf = _glb_json(path)
    assert [n["name"] for n in gltf["nodes"]] == ["frame_000", "frame_001", "frame_002"]
    assert "scale" not in gltf["nodes"][0] and gltf["nodes"][1]["scale"] == [0.0, 0.0, 0.0]
    assert len(gltf["animations"][0]["channels"]) == 3
    scene = trimesh.load(path)
    assert len(scene.geometry) == 3
    tops = sorted(g.vertices[:, 1].max() for g in scene.geometry.values())
    np.testing.assert_allclose(tops, [1.0, 1.1, 1.2], atol=1e-6)
    back = read_animated_glb(path)
    assert len(back) == 3 and all(len(f) == 1 for f in back)
    np.testing.assert_array_equal(back[2][0][0], frames[2].astype(np.float32))
    np.testing.assert_array_equal(back[0][0][1], F)
    with pytest.raises(ValueError, match="times must increase"):
        write_animated_glb(path, [AnimatedMesh("tet", F, frames)], np.zeros(3))
    with pytest.raises(ValueError, match="expected frames of shape"):
        write_animated_glb(path, [AnimatedMesh("tet", F, frames[:2])], np.arange(3.0))


# --- one coarse, short cycle through the CLI --------------------------------------------

@pytest.fixture(scope="module")
def short_cycle(tmp_path_factory):
    """The 4-panel skirt at 10 cm: 3 steps into walking, 1 settle step, then a cycle of
    one frame per keyframe (4 frames of 40 ms)."""
    from dwnb.cli import main

    out = tmp_path_factory.mktemp("animate")
    code = main(["animate", str(SKIRT), "--max-edge", "10", "--frames-per-keyframe", "1", "--pose-seconds", "0.12",
                 "--settle-steps", "1", "--out", str(out)])
    return code, out


def test_cli_writes_the_animation_and_its_report(short_cycle, capsys):
    code, out = short_cycle
    assert code == 0
    report = json.loads((out / "report.json").read_text())
    assert report["frames"] == 5 and report["simulated_frames"] == 4 and report["completed"]
    assert len(report["seconds_per_frame"]) == len(report["newton_iterations_per_frame"]) == 4
    assert report["intersecting_pairs"] == 0
    assert report["body_self_intersection"] == {**report["body_self_intersection"], "frames_checked": 5,
                                                "intersecting_frames": [], "ok": True}
    from dwnb.core.cloth import ClothMaterial

    assert report["min_distance"] > ClothMaterial().thickness
    assert report["drape"]["intersecting_pairs"] == 0


def test_animation_glb_loads_with_every_frame(short_cycle):
    trimesh = pytest.importorskip("trimesh")
    _, out = short_cycle
    gltf = _glb_json(out / "animation.glb")
    assert len(gltf["nodes"]) == 5
    assert [m["name"] for m in gltf["materials"]] == ["garment", "body"]
    scene = trimesh.load(out / "animation.glb")
    assert len(scene.geometry) == 2 * 5  # each frame's garment and body
    sizes = sorted({len(g.vertices) for g in scene.geometry.values()})
    assert len(sizes) == 2 and sizes[1] > 10_000  # the garment's vertices, the skin's
    from dwnb.drape.glb import read_animated_glb

    frames = read_animated_glb(out / "animation.glb")
    report = json.loads((out / "report.json").read_text())
    assert len(frames) == report["frames"]
    assert [len(m[0]) for m in frames[0]] == [report["garment_vertices"], report["body_vertices"]]
    # the body moves from frame to frame, and is back in the first keyframe at the end
    first, middle, last = (frames[k][1][0] for k in (0, 2, 4))
    assert np.abs(middle - first).max() > 0.05
    np.testing.assert_allclose(last, first, atol=1e-4)


def test_cli_reports_bad_input_in_one_line(tmp_path, capsys):
    from dwnb.cli import main

    assert main(["animate", str(tmp_path / "none.json"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dwnb animate: error:") and "no such file" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()
    assert main(["animate", str(SKIRT), "--seconds", "0", "--out", str(tmp_path / "out")]) == 2
    assert "--seconds: must be positive" in capsys.readouterr().err


@pytest.mark.slow
def test_trousers_walk_a_full_cycle_intersection_free(tmp_path):
    """The NeuralTailor trousers at 8 cm through the whole 2 s cycle (50 frames)."""
    from dwnb import load_pattern
    from dwnb.drape import DrapeConfig
    from dwnb.drape.animate import animate_gait

    pattern = load_pattern(PACKAGE_PATTERNS / "neuraltailor/pants/pants_straight_sides.json")
    anim = animate_gait(pattern, config=DrapeConfig(max_edge=8.0, max_settle_steps=5))
    assert anim.completed and anim.num_frames == 51
    assert anim.intersecting_pairs == 0 and anim.body_check.ok
    assert anim.write_glb(tmp_path / "a.glb") > 0
