"""The canonical view and the offline canonicaliser, on synthetic photos of anny."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mediapipe")
cv2 = pytest.importorskip("cv2")

from dwnb import Camera  # noqa: E402
from dwnb.body import default_model  # noqa: E402
from dwnb.body.synthetic import _TOP, background, body_colors, synthetic_photo  # noqa: E402
from dwnb.canonicalise import (CANONICAL_BACKGROUND, CANONICAL_HEIGHT_FRACTION,  # noqa: E402
                               CanonicalWarp, OfflineCanonicaliser, build_warp, canonical_camera, canonical_landmarks,
                               warp_mask)
from dwnb.canonicalise.warp import PART_NAMES  # noqa: E402
from dwnb.body.estimate import estimate_pose  # noqa: E402
from dwnb.core.render import render  # noqa: E402
from dwnb.segment.offline import mask_iou  # noqa: E402
from dwnb.stages import CanonicalImage, Canonicaliser  # noqa: E402

SIZE = 320
POSES = ("a_pose", "walking", "arms_down", "hands_on_hips")
BODY = slice(11, 29)  # shoulders to ankles


@pytest.fixture(scope="module")
def model():
    return default_model()


@pytest.fixture(scope="module")
def t_body(model):
    return model.body(None, "t_pose")


@pytest.fixture(scope="module")
def canonicaliser():
    return OfflineCanonicaliser(size=SIZE)


def top_mask(body, camera) -> np.ndarray:
    """The pixels where `camera` sees the top of body_colors (true labels, from face ids)."""
    top = np.all(np.isclose(body_colors(body), _TOP), axis=1)
    top_face = top[body.faces].sum(1) >= 2
    r = render([(body.vertices, body.faces)], camera)
    return (r.face_id >= 0) & top_face[np.maximum(r.face_id, 0)]


_scenes: dict = {}


@pytest.fixture(scope="module")
def scene(model, canonicaliser):
    def get(pose):
        if pose not in _scenes:
            body = model.body(None, pose)
            camera = Camera.framing(body.vertices, width=288, height=384)
            photo = synthetic_photo(body, camera)
            _scenes[pose] = body, camera, photo, canonicaliser(photo)
        return _scenes[pose]

    return get


def test_canonical_camera_frames_the_t_pose_from_the_front(model, t_body):
    camera = canonical_camera(t_body, 256)
    assert (camera.width, camera.height) == (256, 256)
    assert np.allclose(camera.R[2], [0, 0, -1])  # looks along -z at the body's front
    assert np.allclose(camera.R[0], [1, 0, 0])   # the body's left (+x) on the image's right
    fov = 2 * np.degrees(np.arctan(128 / camera.K[1, 1]))
    assert 8 < fov < 16 and camera.centre[2] > 5  # a long lens, far away
    mask = render([(t_body.vertices, t_body.faces)], camera).mask
    rows, cols = np.nonzero(mask.any(1))[0], np.nonzero(mask.any(0))[0]
    assert abs((rows[-1] - rows[0] + 1) / 256 - CANONICAL_HEIGHT_FRACTION) < 0.015
    assert abs((rows[0] + rows[-1] + 1) / 2 - 128) < 2 and abs((cols[0] + cols[-1] + 1) / 2 - 128) < 2
    assert cols[0] > 2 and cols[-1] < 253  # the arms' span fits too
    # the view depends only on the body's T-pose: the same shape in another pose gets the same camera
    posed = canonical_camera(model.body(None, "walking"), 256)
    assert np.allclose(posed.K, camera.K) and np.allclose(posed.R, camera.R) and np.allclose(posed.t, camera.t)
    assert np.allclose(canonical_camera(None, 256).t, camera.t)
    with pytest.raises(ValueError, match="size"):
        canonical_camera(t_body, 8)


def test_canonical_landmarks_are_where_mediapipe_finds_them(t_body):
    size = 384
    target = canonical_landmarks(t_body, size)
    assert target.shape == (33, 2) and np.allclose(target, canonical_landmarks(None, size))
    est = estimate_pose(synthetic_photo(t_body, canonical_camera(t_body, size)))
    seen = est.visibility > 0.5
    err = np.linalg.norm(est.landmarks - target, axis=1)[seen]
    assert seen.sum() >= 30
    assert np.median(err) < 5 and err.max() < 10  # pixels, the body ~325 px tall (~1.5 % of it)


def test_offline_canonicaliser_is_a_canonicaliser(scene):
    assert isinstance(OfflineCanonicaliser(), Canonicaliser) and OfflineCanonicaliser.name == "offline"
    _, _, photo, result = scene("a_pose")
    assert isinstance(result, CanonicalImage) and result.method == "offline" and result.prompt is None
    assert result.image.shape == (SIZE, SIZE, 3) and result.image.dtype == np.uint8
    assert (result.image[:4, :4] == CANONICAL_BACKGROUND).all()  # plain background
    info = result.info
    assert isinstance(result.warp, CanonicalWarp)
    assert info["source_landmarks"].shape == result.target_landmarks.shape == (33, 2)
    assert info["visibility"].shape == (33,) and info["seconds"]["total"] > 0
    assert result.warp.part_transforms.shape == (len(PART_NAMES), 2, 3)


@pytest.mark.parametrize("pose", POSES)
def test_warp_lands_the_person_on_the_canonical_layout(scene, pose):
    _, _, _, result = scene(pose)
    target = canonical_landmarks(None, SIZE)
    planned = np.linalg.norm(result.target_landmarks - target, axis=1)[BODY]
    assert np.median(planned) < 0.03 * SIZE
    found = estimate_pose(result.image)  # the person mediapipe sees in the output stands in the T-pose
    err = np.linalg.norm(found.landmarks - target, axis=1)[BODY]
    assert np.median(err) < 0.035 * SIZE and err.max() < 0.1 * SIZE


@pytest.mark.parametrize("pose", POSES)
def test_warp_beats_no_warp_on_the_garment_mask(model, t_body, scene, pose):
    body, camera, _, result = scene(pose)
    truth = top_mask(t_body, canonical_camera(t_body, SIZE))
    source = top_mask(body, camera)
    warp = result.warp
    warped = warp_mask(source, result)
    placed = cv2.warpAffine(source.astype(np.uint8), warp.similarity, (SIZE, SIZE), flags=cv2.INTER_NEAREST) > 0
    iou_warp, iou_placed = mask_iou(warped, truth), mask_iou(placed, truth)
    assert iou_warp > 0.8 and iou_warp > iou_placed + 0.05, (iou_warp, iou_placed)


def test_warp_mask_takes_the_warp_or_the_result(scene):
    _, _, photo, result = scene("a_pose")
    person = estimate_pose(photo).mask > 0.5
    a = warp_mask(person, result)
    assert a.shape == (SIZE, SIZE) and a.dtype == bool and a.any()
    assert np.array_equal(a, warp_mask(person, result.warp)) and np.array_equal(a, result.warp.warp_mask(person))
    with pytest.raises(ValueError, match="mask: expected shape"):
        warp_mask(person[:10], result)
    with pytest.raises(ValueError, match="warp: expected a CanonicalWarp"):
        warp_mask(person, {"nothing": 1})
    with pytest.raises(ValueError, match="has no warp"):
        warp_mask(person, CanonicalImage(result.image, "gemini"))


def test_unseen_limb_takes_the_default_t_pose(scene):
    _, _, _, result = scene("a_pose")
    info = result.info
    vis = info["visibility"].copy()
    vis[[13, 15, 17, 19, 21]] = 0.0  # the left elbow, wrist and hand hidden
    L = info["source_landmarks"].copy()
    L[[13, 15]] = L[11] + [1.0, 2.0]  # and their estimates garbage (folded onto the shoulder)
    warp = build_warp(L, vis, result.warp.source_shape, SIZE)
    trusted = dict(zip(PART_NAMES, warp.trusted))
    assert not trusted["left_upper_arm"] and not trusted["left_forearm"] and trusted["right_forearm"]
    target = canonical_landmarks(None, SIZE)
    shoulder, elbow, wrist = warp.target_landmarks[[11, 13, 15]]
    # straight out along the image's +u (the body's left), at about the default body's lengths
    assert abs(elbow[1] - shoulder[1]) < 0.02 * SIZE and abs(wrist[1] - shoulder[1]) < 0.02 * SIZE
    assert abs((wrist[0] - shoulder[0]) - (target[15, 0] - target[11, 0])) < 0.05 * SIZE


def test_a_partial_view_leaves_what_it_does_not_show_empty(scene, canonicaliser):
    """A photo cut above the knees: the canonical image shows the body down to the cut
    and nothing below it; its mask says which pixels the photo saw."""
    body, camera, photo, full = scene("a_pose")
    uv, _ = camera.project(body.keypoints)
    knee = int(uv[[body.keypoint_names.index(n) for n in ("left_knee", "right_knee")], 1].min())
    crop = np.ascontiguousarray(photo[:knee - 20])
    part = canonicaliser(crop, pose=estimate_pose(crop))
    assert full.mask is not None and part.mask is not None and part.mask.shape == part.image.shape[:2]
    ankle_row = int(full.target_landmarks[[27, 28], 1].mean())
    hip_row = int(full.target_landmarks[[23, 24], 1].mean())
    assert full.mask[ankle_row - 5:ankle_row + 5].any()          # the full view reaches the ankles
    assert not part.mask[ankle_row - 5:].any()                   # the cut view: nothing at the ankles
    assert part.mask[hip_row - 5:hip_row + 5].any()              # and its hips are there
    bg = np.array(CANONICAL_BACKGROUND)
    assert (np.abs(part.image[~part.mask].astype(int) - bg).max(axis=1) <= 2).mean() > 0.95


def test_bad_images_fail_early(canonicaliser):
    with pytest.raises(ValueError, match="dtype uint8"):
        canonicaliser(np.zeros((128, 128, 3), np.float32))
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        canonicaliser(np.zeros((128, 128), np.uint8))
    with pytest.raises(ValueError, match="too small"):
        canonicaliser(np.zeros((32, 32, 3), np.uint8))
    with pytest.raises(ValueError, match="numpy array"):
        canonicaliser("photo.png")
    empty = np.round(background(192, 256) * 255).astype(np.uint8)
    with pytest.raises(ValueError, match="no person"):
        canonicaliser(empty)
    with pytest.raises(ValueError, match="source_landmarks"):
        build_warp(np.zeros((17, 2)), np.ones(17), (256, 192), 128)
    with pytest.raises(ValueError, match="size"):
        OfflineCanonicaliser(size=10)
