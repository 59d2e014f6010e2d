"""The dataset's pose sampling and reach order, and its outfit rules."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.body import named_pose
from dwnb.dataset.outfits import DRESSES, JACKETS, LOWERS, UPPERS, outfit_classes
from dwnb.dataset.poses import SAMPLE_POSES, pose_distance, reach_order, sample_poses
from dwnb.pattern.kinds import CLASS_KINDS


def test_pose_distance_is_the_largest_joint_turn():
    a, b = named_pose("t_pose"), named_pose("a_pose")
    assert pose_distance(a, a) == pytest.approx(0.0, abs=1e-9)
    d = pose_distance(a, b)
    assert d == pytest.approx(pose_distance(b, a))
    # the A-pose lowers the arms by tens of degrees from the T-pose
    assert np.radians(20) < d < np.radians(90)


def test_sample_poses_is_deterministic_distinct_and_from_the_library_or_blends():
    p1 = sample_poses(np.random.default_rng(5), 6, check_body=False)
    p2 = sample_poses(np.random.default_rng(5), 6, check_body=False)
    assert [p.name for p in p1] == [p.name for p in p2]
    assert len({p.name for p in p1}) == 6
    for p in p1:
        if p.name.startswith("blend:"):
            a, rest = p.name[len("blend:"):].split("+")
            b, t = rest.split("@")
            assert a in SAMPLE_POSES and b in SAMPLE_POSES and 0.25 <= float(t) <= 0.75
        else:
            assert p.name in SAMPLE_POSES
    with pytest.raises(ValueError, match="at least one"):
        sample_poses(np.random.default_rng(0), 0)


def test_blends_whose_body_crosses_itself_are_redrawn():
    poses = sample_poses(np.random.default_rng(1), 3, blend_share=1.0)
    from dwnb.body import make_body
    from dwnb.core.cloth import first_intersection

    for p in poses:
        V, F = make_body(None, p).skin
        assert first_intersection(V, F)[1] < 0, p.name


def test_reach_order_reaches_every_pose_from_one_already_reached():
    start = named_pose("t_pose")
    poses = [named_pose(n) for n in ("arms_down", "a_pose", "walking", "arms_crossed")]
    plan = reach_order(start, poses)
    assert sorted(t for t, _ in plan) == [0, 1, 2, 3]
    done = {-1}
    for target, source in plan:
        assert source in done
        done.add(target)
    # the A-pose is nearer the T-pose than arms along the body: it comes first, from the T-pose
    assert plan[0] == (1, -1)


def test_outfit_rules():
    rng = np.random.default_rng(0)
    for _ in range(200):
        c = str(rng.choice(list(CLASS_KINDS)))
        classes, i = outfit_classes(c, rng, 1.0)
        assert classes[i] == c
        if c == "jumpsuit_sleeveless":
            assert classes == [c]
        kinds = [CLASS_KINDS[x] for x in classes]
        if len(classes) == 2:
            # bottom layer first: the lower garment under the top, the dress under the jacket
            assert (kinds == ["lower", "upper"]) or (classes[0] in DRESSES and classes[1] in JACKETS), classes
    assert outfit_classes("tee", rng, 0.0) == (["tee"], 0)
    seen = {tuple(outfit_classes("jacket", np.random.default_rng(s), 1.0)[0]) for s in range(60)}
    assert any(c[0] in DRESSES for c in seen) and any(c[0] in LOWERS for c in seen)
    assert all(c[1] == "jacket" for c in seen) and len(UPPERS) == 4
    with pytest.raises(ValueError, match="garment_class"):
        outfit_classes("cape", rng)
    with pytest.raises(ValueError, match="outfit_share"):
        outfit_classes("tee", rng, 1.5)


def test_view_readers_handle_both_layouts(tmp_path):
    from PIL import Image

    from dwnb.dataset.layout import primary_label, view_garment_mask, view_pose

    labels = np.zeros((4, 6), np.uint8)
    labels[1, 2], labels[2, 3] = 2, 3
    Image.fromarray(labels, "L").save(tmp_path / "v_labels.png")
    meta2 = {"garments": [{"label": 2, "primary": False}, {"label": 3, "primary": True}],
             "poses": [{"index": 0, "name": "arms_down", "rotvecs": named_pose("arms_down").rotvecs.tolist()}]}
    view2 = {"labels": "v_labels.png", "pose": 0}
    assert primary_label(meta2) == 3
    assert view_garment_mask(tmp_path, meta2, view2).sum() == 1 and view_garment_mask(tmp_path, meta2, view2)[2, 3]
    assert view_garment_mask(tmp_path, meta2, view2, label=2)[1, 2]
    assert np.allclose(view_pose(meta2, view2).rotvecs, named_pose("arms_down").rotvecs)
    mask = np.where(labels > 0, 255, 128).astype(np.uint8)
    Image.fromarray(mask, "L").save(tmp_path / "v_mask.png")
    meta1 = {"body": {"pose": "walking"}}
    view1 = {"mask": "v_mask.png"}
    assert view_garment_mask(tmp_path, meta1, view1).sum() == 2
    assert view_pose(meta1, view1).name == "walking"
    with pytest.raises(ValueError, match="no primary"):
        primary_label({"garments": [{"label": 2}]})


def test_underclothes_cover_the_seat_under_an_upper_garment_but_not_the_hands():
    from dwnb.body import make_body
    from dwnb.dataset.appearance import body_look

    body = make_body(None, named_pose("hands_on_hips"))
    upper, desc = body_look(np.random.default_rng(0), body, "upper")
    full, _ = body_look(np.random.default_rng(0), body, "full")
    under = np.array(desc["underclothes_rgb"])
    pelvis = body.joint("pelvis")
    V = body.vertices
    # the seat: behind the pelvis, just below it
    seat = (V[:, 2] < pelvis[2] - 0.05) & (np.abs(V[:, 1] - (pelvis[1] - 0.03)) < 0.02) & (np.abs(V[:, 0]) < 0.1)
    assert seat.any()
    assert np.allclose(upper[seat], under, atol=2e-3)  # the description rounds to 3 decimals
    assert not np.allclose(full[seat], under, atol=2e-3)
    wrist = body.joint("left_wrist")
    hand = np.linalg.norm(V - wrist, axis=1) < 0.03
    assert hand.any() and not np.isclose(upper[hand], under, atol=2e-3).all(axis=1).any()
