"""Pose estimation with mediapipe's bundled legacy model, on synthetic photos."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("mediapipe")

from dwnb import Camera  # noqa: E402
from dwnb.body import default_model  # noqa: E402
from dwnb.body.synthetic import background, synthetic_photo  # noqa: E402
from dwnb.body.estimate import COCO_FROM_MEDIAPIPE, PoseEstimate, draw_landmarks, estimate_pose  # noqa: E402


@pytest.fixture(scope="session")
def scene():
    body = default_model().body(pose="walking")
    camera = Camera.framing(body.vertices, azimuth_deg=20, elevation_deg=5, width=384, height=512)
    return body, camera, synthetic_photo(body, camera)


def test_landmarks_land_on_the_rendered_body(scene):
    body, camera, image = scene
    est = estimate_pose(image)
    assert isinstance(est, PoseEstimate) and (est.width, est.height) == (384, 512)
    uv, _ = camera.project(body.keypoints)
    names = [n for n in COCO_FROM_MEDIAPIPE if "ear" not in n]
    truth = uv[[body.keypoint_names.index(n) for n in names]]
    found = est.landmarks[[COCO_FROM_MEDIAPIPE[n] for n in names]]
    err = np.linalg.norm(found - truth, axis=1)
    assert np.median(err) < 6 and err.max() < 20  # pixels, person ~450 px tall
    # world landmarks: metres, hip-centred, y down (the head above the hips has negative y)
    assert abs(est.world_landmarks[[23, 24]].mean(0)).max() < 0.05
    assert est.world_landmarks[0, 1] < -0.4
    assert est.mask.shape == (512, 384) and est.mask[image.sum(2) > 0].max() > 0.9
    d = est.to_dict()
    assert len(d["landmarks"]) == 33 and d["landmarks"][0]["name"] == "nose"


def test_overlay_draws_on_the_image(scene):
    _, _, image = scene
    est = estimate_pose(image)
    overlay = draw_landmarks(image, est, est.landmarks[:3])
    assert overlay.shape == image.shape and overlay.dtype == np.uint8
    assert (overlay != image).any(axis=2).sum() > 1000


def test_no_person_is_an_error():
    empty = np.round(background(384, 512) * 255).astype(np.uint8)
    with pytest.raises(ValueError, match="no person"):
        estimate_pose(empty)


def test_unreadable_images(tmp_path):
    with pytest.raises(OSError, match="does not exist"):
        estimate_pose(tmp_path / "missing.png")
    bad = tmp_path / "not_an_image.png"
    bad.write_text("hello")
    with pytest.raises(ValueError, match="not an image"):
        estimate_pose(bad)
    with pytest.raises(ValueError, match="expected an"):
        estimate_pose(np.zeros((10, 10, 2), np.uint8))


def test_several_people_takes_the_largest_and_warns():
    model = default_model()
    near = model.body(pose="arms_down")
    far = model.body(pose="a_pose")
    from dwnb.core.render import RenderMesh, render

    shift = np.array([1.1, 0.0, -1.5])
    camera = Camera.look_at([0.3, 0.95, 3.6], [0.3, 0.85, 0.0], width=640, height=480, fov_y_deg=45)
    from dwnb.body.synthetic import body_colors

    meshes = [RenderMesh(near.vertices, near.faces, colors=body_colors(near)),
              RenderMesh(far.vertices + shift, far.faces, colors=body_colors(far))]
    result = render(meshes, camera, supersample=2)
    bg = background(640, 480)
    a = result.alpha[..., None]
    image = np.round(np.clip(a * result.rgb / 255.0 + (1 - a) * bg, 0, 1) * 255).astype(np.uint8)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        est = estimate_pose(image)
    assert any("people" in str(w.message) for w in caught)
    uv, _ = camera.project(near.keypoints)
    nose = uv[near.keypoint_names.index("nose")]
    assert np.linalg.norm(est.landmarks[0] - nose) < 25  # the near (larger) person's nose


def _truth(body, camera, kinds=("shoulder", "hip", "knee", "elbow", "ankle")):
    names = [n for n in COCO_FROM_MEDIAPIPE if n.split("_")[-1] in kinds]
    uv, _ = camera.project(body.keypoints)
    return uv[[body.keypoint_names.index(n) for n in names]], [COCO_FROM_MEDIAPIPE[n] for n in names]


def test_the_landmark_model_on_a_person_region_finds_the_body(scene):
    """dwnb.body.roi_pose: the bundled landmark model run through OpenCV on a region
    around the person mask lands on the rendered body's keypoints."""
    from dwnb.body.estimate import _people_boxes
    from dwnb.body.roi_pose import landmarks_in_box

    body, camera, image = scene
    truth, idx = _truth(body, camera)
    roi = landmarks_in_box(image, _people_boxes(image)[0][1])
    err = np.linalg.norm(roi.pixels[idx] - truth, axis=1)
    assert roi.presence > 0.9 and np.median(err) < 6 and err.max() < 25  # pixels, person ~450 px tall
    assert roi.pixels.shape == (33, 2) and roi.world.shape == (33, 3) and roi.mask.shape == image.shape[:2]
    legacy = estimate_pose(image).mask > 0.5
    iou = ((roi.mask > 0.5) & legacy).sum() / ((roi.mask > 0.5) | legacy).sum()
    assert iou > 0.8, iou  # the same model's person mask, mapped back from its region
    with pytest.raises(ValueError, match="box"):
        landmarks_in_box(image, (10, 10, 5, 20))


def test_a_photo_the_detector_misses_is_estimated_from_the_person_mask(scene, monkeypatch):
    """Where mediapipe's face-based detector sees nobody (a chin crop, a back view), the
    person mask's region is used; a photo with nobody in it is still an error."""
    import dwnb.body.estimate as est_mod

    class Nobody:
        def process(self, image):
            class R:
                pose_landmarks = None
            return R()

    body, camera, image = scene
    truth, idx = _truth(body, camera)
    with monkeypatch.context() as m:
        m.setattr(est_mod, "_pose_solution", lambda: Nobody())
        est = estimate_pose(image)
        assert est.detector == "person mask" and est.to_dict()["detector"] == "person mask"
        assert np.median(np.linalg.norm(est.landmarks[idx] - truth, axis=1)) < 6
        empty = np.round(background(384, 512) * 255).astype(np.uint8)
        with pytest.raises(ValueError, match="no person found"):
            estimate_pose(empty)
    assert estimate_pose(image).detector == "pose detector"


def test_a_real_back_view_is_accepted():
    """A licensed real photo (benchmarks/real_photos) of a person from behind, which the
    detector alone refused: now estimated, with the shoulders above the hips."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "real_photos" / "images" / "unsplash_street_0107.jpg"
    est = estimate_pose(path)
    assert est.detector == "person mask"
    assert est.landmarks[[11, 12], 1].mean() < est.landmarks[[23, 24], 1].mean() < est.landmarks[[25, 26], 1].mean()
