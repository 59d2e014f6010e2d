"""The transformer's inputs (dwnb.predict.inputs)."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.body import make_body, named_pose
from dwnb.core.camera import Camera
from dwnb.predict.inputs import POSE_FEATURES, POSE_TOKENS, garment_image, mask_coverage, pose_from_body, pose_tokens


def test_garment_image_keeps_only_the_garment_letterboxed():
    img = np.zeros((100, 60, 3), np.uint8)
    img[:] = (200, 10, 10)
    mask = np.zeros((100, 60), bool)
    mask[20:70, 10:30] = True
    img[mask] = (10, 200, 10)
    out, m = garment_image(img, mask, size=64)
    assert out.shape == (64, 64, 3) and m.shape == (64, 64)
    # the garment's box fills the height (its taller side), grey off the garment
    assert m.any() and (out[m][:, 1] > 150).mean() > 0.95
    assert (out[~m] == 128).all(axis=1).mean() > 0.9
    rows = np.nonzero(m.any(1))[0]
    assert rows.min() <= 8 and rows.max() >= 55
    with pytest.raises(ValueError, match="no pixel"):
        garment_image(img, np.zeros_like(mask))
    with pytest.raises(ValueError, match="mask"):
        garment_image(img, mask[:50])


def test_mask_coverage_is_the_share_per_cell():
    m = np.zeros((70, 70), bool)
    m[:10, :10] = True
    c = mask_coverage(m)
    assert c.shape == (49,) and c[0] == pytest.approx(1.0) and c[1:].sum() == 0
    assert mask_coverage(np.ones((224, 224), bool)).min() == 1.0


def test_pose_from_body_projects_the_keypoints_and_feeds_pose_tokens():
    body = make_body(None, named_pose("a_pose"))
    cam = Camera.framing(body.vertices, azimuth_deg=20, width=192, height=256)
    pose = pose_from_body(body, cam)
    uv, _ = cam.project(body.keypoint("left_wrist")[None])
    assert np.allclose(pose.landmarks[15], uv[0])
    assert pose.visibility.min() == 1.0  # the whole body is in frame
    # hips' centre at the origin of the world landmarks, in the camera's axes (y down)
    assert np.allclose(0.5 * (pose.world_landmarks[23] + pose.world_landmarks[24]), 0, atol=1e-9)
    assert pose.world_landmarks[0, 1] < 0  # the nose is above the hips
    noisy = pose_from_body(body, cam, noise=0.01, rng=np.random.default_rng(0))
    assert 0 < np.abs(noisy.landmarks - pose.landmarks).mean() < 10
    t = pose_tokens(pose, body)
    assert t.shape == (POSE_TOKENS, POSE_FEATURES) and np.isfinite(t).all()
    uvs = t[0].reshape(33, 3)[:, :2]
    assert uvs.min() >= -1.0 - 1e-6 and uvs.max() <= 1.0 + 1e-6
    assert np.allclose(t[1, :66], body.pose.rotvecs.ravel(), atol=1e-6)
    assert (pose_tokens(pose, None)[1:] == 0).all()
    # out of frame: visibility 0
    crop = Camera.framing(body.vertices[body.vertices[:, 1] > 1.2], width=128, height=128)
    assert pose_from_body(body, crop).visibility[27] == 0.0  # the ankle
