"""Photo framings: crops by body landmarks, directions, lenses and aspects, the parts
in frame, and COCO keypoints with their visibility."""
from __future__ import annotations

import json

import numpy as np
import pytest

from dwnb.body import make_body, named_pose
from dwnb.core.camera import Camera
from dwnb.dataset.framing import (ASPECTS, COCO17, DIRECTIONS, ELEVATIONS, FRAMINGS, LENSES, PARTS,
                                  fov_y_from_focal, in_frame, keypoints_2d, landmarks, random_framing,
                                  suited_framings)

ALL_IN = dict.fromkeys(PARTS, True)
# What each framing shows of the default body, from any direction and elevation.
EXPECTED = {
    "full_body": ALL_IN,
    "small_in_frame": ALL_IN,
    "knee_up": {"head_top": True, "eyes": True, "shoulders": True, "hips": True, "knees": True, "ankles": False,
                "feet": False},
    "waist_down": {"head_top": False, "eyes": False, "mouth": False, "chin": False, "hips": True, "knees": True,
                   "ankles": True, "feet": True},
    "chin_crop": {"head_top": False, "eyes": False, "mouth": False, "chin": True, "shoulders": True, "hips": True,
                  "ankles": False},
    "mouth_crop": {"head_top": False, "eyes": False, "mouth": True, "shoulders": True, "hips": True, "ankles": False},
    "torso": {"eyes": False, "mouth": False, "chin": False, "shoulders": True, "hips": True, "knees": False},
}
BOTH = ("upper", "lower")


@pytest.fixture(scope="module")
def body():
    return make_body(None, named_pose("a_pose"))


def test_coco17_are_the_bodys_first_keypoints(body):
    assert len(COCO17) == 17 and COCO17[0] == "nose" and COCO17[-1] == "right_ankle"
    assert body.keypoint_names[:17] == COCO17


def test_landmarks_lie_top_to_bottom(body):
    m = landmarks(body)
    order = ["head_top", "eyes", "nose", "mouth", "chin", "shoulders", "chest", "waist", "hips", "knees", "ankles",
             "soles"]
    heights = [m[n][1] for n in order]
    assert heights == sorted(heights, reverse=True), dict(zip(order, np.round(heights, 3)))
    assert m["head_top"][1] == pytest.approx(body.vertices[:, 1].max(), abs=1e-9)
    assert m["soles"][1] == pytest.approx(body.vertices[:, 1].min(), abs=1e-9)
    # the chin a few cm below the lips, on the face's front
    assert 0.02 < m["mouth"][1] - m["chin"][1] < 0.07 and m["chin"][2] > m["shoulders"][2] + 0.05


@pytest.mark.parametrize("name", list(FRAMINGS))
def test_each_framing_shows_its_parts_from_every_side(body, name):
    for k, direction in enumerate(DIRECTIONS):
        elevation = list(ELEVATIONS)[k % len(ELEVATIONS)]
        cam, d = random_framing(np.random.default_rng(k), body, kinds=BOTH, framing=name, direction=direction,
                                elevation=elevation, roll_deg=0)
        seen = in_frame(body, cam)
        assert seen == d["in_frame"]
        wrong = {p: seen[p] for p, want in EXPECTED[name].items() if seen[p] != want}
        assert not wrong, (direction, elevation, wrong)
        assert d["kept"] and d["framing"] == name and d["direction"] == direction


def test_small_in_frame_is_a_quarter_to_a_half_of_the_height_anywhere(body):
    rows, cols = [], []
    for seed in range(6):
        cam, d = random_framing(np.random.default_rng(seed), body, framing="small_in_frame", roll_deg=0)
        uv, _ = cam.project(body.vertices)
        fraction = (uv[:, 1].max() - uv[:, 1].min()) / cam.height
        assert 0.25 <= fraction <= 0.5 and d["person_fraction"] == pytest.approx(fraction, abs=1e-3)
        assert all(in_frame(body, cam).values())
        rows.append(uv[:, 1].mean() / cam.height)
        cols.append(uv[:, 0].mean() / cam.width)
    assert np.ptp(rows) > 0.1 and np.ptp(cols) > 0.1  # placed anywhere, not always centred


def test_back_view_sees_the_back(body):
    cam, d = random_framing(np.random.default_rng(3), body, framing="knee_up", direction="back")
    assert cam.centre[2] < 0 and 150 <= abs(d["azimuth_deg"]) <= 180
    # the nose is behind the head: in frame, not visible in the render's depth
    from dwnb.core.render import render

    kp = keypoints_2d(body, cam, render([(body.vertices, body.faces)], cam).depth)
    assert kp[COCO17.index("nose"), 2] == 1
    front, _ = random_framing(np.random.default_rng(3), body, framing="knee_up", direction="front")
    assert front.centre[2] > 0


def test_aspects_focal_lengths_and_directions_as_drawn(body):
    seen_aspects = set()
    for seed in range(30):
        cam, d = random_framing(np.random.default_rng(seed), body, kinds=BOTH, image_height=200)
        json.dumps(d)
        w, h = (int(x) for x in d["aspect"].split(":"))
        seen_aspects.add(d["aspect"])
        assert d["aspect"] in ASPECTS and cam.height == 200 and cam.width % 8 == 0
        assert cam.width == d["width"] and abs(cam.width / cam.height - w / h) < 8 / 200
        lo, hi = LENSES[d["lens"]][0]
        # a lens is only ever lengthened (25% at a time) where the drawn one cannot keep the framing
        steps = np.log(d["focal_mm"] / lo) / np.log(1.25)
        assert lo - 0.05 <= d["focal_mm"] and (d["focal_mm"] <= hi + 0.05 or steps >= 1 - 1e-3)
        assert d["fov_y_deg"] == pytest.approx(fov_y_from_focal(d["focal_mm"], w / h), abs=0.03)
        fy = cam.height / 2 / np.tan(np.radians(d["fov_y_deg"]) / 2)
        assert cam.K[1, 1] == pytest.approx(fy, rel=1e-3) and cam.K[0, 0] == cam.K[1, 1]
        a_lo, a_hi = DIRECTIONS[d["direction"]]["azimuth"]
        assert a_lo <= abs(d["azimuth_deg"]) <= a_hi
        e_lo, e_hi = {"eye_level": (-5, 8), "high_angle": (20, 40), "low_angle": (-25, -12)}[d["elevation"]]
        assert e_lo <= d["elevation_deg"] <= e_hi
        # the camera's pitch is the elevation (positive: looking down)
        assert -cam.R[2, 1] == pytest.approx(np.sin(np.radians(d["elevation_deg"])), abs=1e-3)
    assert len(seen_aspects) >= 4


def test_35mm_equivalence_by_the_diagonal():
    # a 3:2 frame is the 36 x 24 mm frame itself: 50 mm sees 2 atan(12 / 50) vertically
    assert fov_y_from_focal(50, 1.5) == pytest.approx(np.degrees(2 * np.arctan(12 / 50)))
    # the same lens sees less height in a square image, more in a tall one
    assert fov_y_from_focal(26, 9 / 16) > fov_y_from_focal(26, 1) > fov_y_from_focal(26, 4 / 3)
    assert 70 < fov_y_from_focal(24, 9 / 16) < 80 and 19 < fov_y_from_focal(105, 9 / 16) < 22


def test_wide_lenses_close_up_tele_far(body):
    _, d_near = random_framing(np.random.default_rng(0), body, framing="full_body", focal_mm=24, aspect="3:4",
                                  direction="front", roll_deg=0)
    _, d_far = random_framing(np.random.default_rng(0), body, framing="full_body", focal_mm=100, aspect="3:4",
                                direction="front", roll_deg=0)
    assert d_far["distance_m"] > 3.5 * d_near["distance_m"]
    assert all(d_near["in_frame"].values()) and all(d_far["in_frame"].values())


def test_offset_moves_the_person_across(body):
    def centre_u(offset):
        cam, _ = random_framing(np.random.default_rng(1), body, framing="full_body", aspect="1:1", direction="side",
                                offset=offset, roll_deg=0)
        uv, _ = cam.project(body.vertices)
        return uv[:, 0].min() / cam.width, uv[:, 0].max() / cam.width

    left, right = centre_u(-1.0), centre_u(1.0)
    assert left[0] < 0.05 and right[1] > 0.95 and left[1] < right[1] - 0.2


def test_same_seed_same_camera_and_overrides_leave_the_rest(body):
    a, da = random_framing(np.random.default_rng(7), body, kinds=BOTH)
    b, db = random_framing(np.random.default_rng(7), body, kinds=BOTH)
    assert da == db and np.array_equal(a.R, b.R) and np.array_equal(a.t, b.t) and np.array_equal(a.K, b.K)
    c, _ = random_framing(np.random.default_rng(8), body, kinds=BOTH)
    assert not np.array_equal(a.t, c.t)
    other = "1:1" if da["aspect"] != "1:1" else "4:5"
    _, de = random_framing(np.random.default_rng(7), body, kinds=BOTH, aspect=other)
    assert (de["framing"], de["direction"], de["azimuth_deg"], de["elevation_deg"]) == \
        (da["framing"], da["direction"], da["azimuth_deg"], da["elevation_deg"])


def test_framings_suit_the_garments_shown(body):
    assert "waist_down" not in suited_framings("upper") and "torso" in suited_framings("upper")
    lower = suited_framings(("lower",))
    assert "waist_down" in lower and not {"torso", "chin_crop", "mouth_crop"} & set(lower)
    assert set(suited_framings(("full",))) == set(FRAMINGS)
    for seed in range(12):
        _, d = random_framing(np.random.default_rng(seed), body, kinds=("lower",))
        assert d["framing"] in lower
    with pytest.raises(ValueError, match="kinds"):
        suited_framings(("hat",))
    with pytest.raises(ValueError, match="framing: expected one of"):
        random_framing(np.random.default_rng(0), body, framing="portrait")
    with pytest.raises(ValueError, match="aspect"):
        random_framing(np.random.default_rng(0), body, aspect="5:4")


def test_torso_goes_down_to_the_garments_hem(body):
    # a long top: a cylinder round the torso from the armpits to mid-thigh
    m = landmarks(body)
    hem = 0.5 * (m["hips"][1] + m["knees"][1])
    angle, y = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(hem, m["shoulders"][1] - 0.05, 10))
    top = np.column_stack([0.2 * np.cos(angle.ravel()), y.ravel(), 0.02 + 0.15 * np.sin(angle.ravel())])
    kw = {"framing": "torso", "direction": "front", "elevation": "eye_level", "roll_deg": 0, "aspect": "1:1"}
    plain, _ = random_framing(np.random.default_rng(0), body, **kw)
    dressed, d = random_framing(np.random.default_rng(0), body, garment_vertices=top, **kw)
    hem_rows = [cam.project(top[top[:, 1] < hem + 1e-6])[0][:, 1].max() for cam in (plain, dressed)]
    assert hem_rows[0] > plain.height and hem_rows[1] < dressed.height and d["in_frame"]["shoulders"]


def test_keypoints_out_of_frame_are_zero(body):
    cam, _ = random_framing(np.random.default_rng(0), body, framing="chin_crop", direction="front", roll_deg=0)
    kp = keypoints_2d(body, cam)
    assert kp.shape == (17, 3)
    for name in ("nose", "left_eye", "right_eye", "left_ankle", "right_ankle"):
        assert kp[COCO17.index(name)].tolist() == [0.0, 0.0, 0.0]
    for name in ("left_shoulder", "right_shoulder", "left_hip", "right_hip"):
        u, v, vis = kp[COCO17.index(name)]
        assert vis == 2 and 0 <= u < cam.width and 0 <= v < cam.height
    # a camera looking away sees nothing
    away = Camera.look_at(eye=(0, 1, 3), target=(0, 1, 6), width=64, height=64)
    assert not keypoints_2d(body, away)[:, 2].any() and not any(in_frame(body, away).values())


def test_occlusion_from_a_depth_buffer(body):
    from dwnb.core.render import render

    cam, _ = random_framing(np.random.default_rng(0), body, framing="full_body", direction="front",
                            elevation="eye_level", roll_deg=0, aspect="3:4")
    depth = render([(body.vertices, body.faces)], cam).depth
    kp = keypoints_2d(body, cam, depth)
    front_facing = ("nose", "left_eye", "right_eye", "left_shoulder", "right_shoulder", "left_hip", "right_hip",
                    "left_knee", "right_knee", "left_ankle", "right_ankle")
    assert all(kp[COCO17.index(n), 2] == 2 for n in front_facing), kp[:, 2]
    # a board held in front of the chest hides the shoulders and nothing below the hips
    m = landmarks(body)
    z = body.vertices[:, 2].max() + 0.05
    x0, x1, y0, y1 = -0.3, 0.3, m["chest"][1] - 0.05, m["shoulders"][1] + 0.05
    board = (np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]), np.array([[0, 1, 2], [0, 2, 3]]))
    hidden = keypoints_2d(body, cam, render([(body.vertices, body.faces), board], cam).depth)
    for name in ("left_shoulder", "right_shoulder"):
        assert hidden[COCO17.index(name), 2] == 1
    for name in ("nose", "left_knee", "right_knee", "left_ankle"):
        assert hidden[COCO17.index(name), 2] == 2
    # a synthetic buffer: something 10 cm in front of the left knee, nothing elsewhere
    u, v, _ = kp[COCO17.index("left_knee")]
    synthetic = np.full((cam.height, cam.width), np.inf)
    synthetic[int(v), int(u)] = cam.to_camera(body.keypoint("left_knee"))[0, 2] - 0.15
    vis = keypoints_2d(body, cam, synthetic)[:, 2]
    assert vis[COCO17.index("left_knee")] == 1 and (np.delete(vis, COCO17.index("left_knee")) == 2).all()
    with pytest.raises(ValueError, match="depth: expected shape"):
        keypoints_2d(body, cam, depth[:-1])
