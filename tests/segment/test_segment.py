"""Garment segmentation on synthetic photos whose true garment mask is known."""
from __future__ import annotations

import numpy as np
import pytest

import dwnb
from dwnb.body.synthetic import _SHORTS, _TOP, body_colors, synthetic_photo
from dwnb.core.camera import Camera
from dwnb.body.estimate import estimate_pose
from dwnb.core.render import RenderMesh, render
from dwnb.segment.offline import mask_iou, segment


def photo_with_truth(pose, azimuth):
    body = dwnb.make_body(pose=pose)
    cam = Camera.framing(body.vertices, azimuth_deg=azimuth, elevation_deg=5, width=384, height=512)
    image = synthetic_photo(body, cam)
    colours = body_colors(body)
    top = np.abs(colours - _TOP).sum(1) < 1e-6
    shorts = np.abs(colours - _SHORTS).sum(1) < 1e-6
    ids = render([RenderMesh(body.vertices, body.faces, colors=colours)], cam)
    fid = ids.face_id
    seen = fid >= 0
    truth = {}
    for name, label in (("top", top), ("shorts", shorts)):
        m = np.zeros(fid.shape, bool)
        m[seen] = label[body.faces[fid[seen]]].sum(1) >= 2
        truth[name] = m
    return image, truth, ids.alpha > 0.5


@pytest.mark.parametrize("pose, azimuth", [("a_pose", 10), ("walking", -25)])
def test_garment_masks_match_the_truth(pose, azimuth):
    image, truth, person = photo_with_truth(pose, azimuth)
    seg = segment(image, estimate_pose(image))
    garment = truth["top"] | truth["shorts"]
    assert mask_iou(seg.person, person) > 0.9
    assert mask_iou(seg.garment, garment) > 0.9       # measured 0.96 on these renders
    assert seg.split                                 # a blue top over grey shorts: two garments
    assert mask_iou(seg.upper, truth["top"]) > 0.8 and mask_iou(seg.lower, truth["shorts"]) > 0.7
    assert not (seg.garment & ~seg.person).any()


def test_mask_size_must_match():
    image, _, _ = photo_with_truth("a_pose", 0)
    pose = estimate_pose(image)
    with pytest.raises(ValueError, match="mask"):
        segment(image[:-10], pose)
    assert mask_iou(np.zeros((4, 4), bool), np.zeros((4, 4), bool)) == 1.0
