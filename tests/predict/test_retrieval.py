"""The retrieval baseline's parts: skeleton features, crops, scaling, the index file."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.predict.retrieval import (SKELETON_FEATURES, RetrievalIndex, garment_crop, silhouette,
                                  skeleton_features)


def _skeleton(h=200, w=200):
    L = np.zeros((33, 2))
    L[11], L[12] = (120, 50), (80, 50)        # left/right shoulders (person's left on the image's right)
    L[13], L[14] = (150, 50), (50, 50)        # elbows: arms out (T-pose)
    L[15], L[16] = (180, 50), (20, 50)        # wrists
    L[23], L[24] = (112, 110), (88, 110)      # hips
    L[25], L[26] = (112, 150), (88, 150)      # knees
    L[27], L[28] = (112, 190), (88, 190)      # ankles
    return L


def _box(h, w, u0, u1, v0, v1):
    m = np.zeros((h, w), bool)
    m[v0:v1, u0:u1] = True
    return m


def test_skeleton_features_tell_sleeves_and_lengths_apart():
    L = _skeleton()
    vest = _box(200, 200, 80, 121, 45, 112)              # torso only
    tee = vest | _box(200, 200, 50, 151, 44, 57)          # plus sleeves to the elbows
    skirt = _box(200, 200, 85, 116, 100, 152)             # waist to the knees, across the legs
    trousers = _box(200, 200, 84, 93, 100, 192) | _box(200, 200, 107, 116, 100, 192)
    f = {k: dict(zip(SKELETON_FEATURES, skeleton_features(m, L)))
         for k, m in (("vest", vest), ("tee", tee), ("skirt", skirt), ("trousers", trousers))}
    assert f["tee"]["upper_arm"] > 0.9 and f["vest"]["upper_arm"] < 0.2
    assert f["tee"]["forearm"] < 0.2
    assert f["skirt"]["between_thighs"] > 0.9 and f["trousers"]["between_thighs"] < 0.2
    assert f["trousers"]["shin"] > 0.9 and f["skirt"]["shin"] < 0.2
    assert f["skirt"]["top"] > f["vest"]["top"] + 0.5    # starts at the waist, not the shoulders
    assert f["trousers"]["bottom"] > f["skirt"]["bottom"] + 0.5
    assert np.all(skeleton_features(np.zeros((200, 200), bool), L) == 0)


def test_crops_keep_only_the_garment():
    img = np.full((50, 60, 3), 200, np.uint8)
    img[10:20, 20:40] = (10, 200, 30)
    m = _box(50, 60, 20, 40, 10, 20)
    c = garment_crop(img, m, margin=0.0)
    assert c.shape == (10, 20, 3) and (c == (10, 200, 30)).all()
    s = silhouette(m, margin=0.0)
    assert s.shape == (10, 20, 3) and (s == 255).all()


def test_index_round_trip_and_checks(tmp_path):
    rng = np.random.default_rng(0)
    n, v, d = 3, 2, 1280
    unit = lambda *s: (lambda a: a / np.linalg.norm(a, axis=-1, keepdims=True))(rng.normal(size=s).astype(np.float32))
    ix = RetrievalIndex(("a", "b", "c"), ("tee", "tee", "skirt_2_panels"), ({"x": 1}, {"x": 2}, {"x": 3}),
                        np.array([170.0, 160, 180]), np.array([90.0, 85, 95]), unit(n, d), unit(n, d),
                        rng.normal(size=(n, len(SKELETON_FEATURES))), unit(n, v, d), unit(n, v, d),
                        rng.normal(size=(n, v, len(SKELETON_FEATURES))), np.array([[1, 1], [1, 0], [1, 1]], bool),
                        {"split": "train"})
    path = ix.save(tmp_path / "ix.safetensors")
    back = RetrievalIndex.load(path)
    assert back.sample_ids == ix.sample_ids and back.classes == ix.classes and back.patterns == ix.patterns
    assert np.allclose(back.canonical_rgb, ix.canonical_rgb, atol=1e-3)     # stored as float16
    assert (back.view_valid == ix.view_valid).all()
    with pytest.raises(FileNotFoundError, match="build one"):
        RetrievalIndex.load(tmp_path / "missing.safetensors")
    (tmp_path / "ix.json").write_text('{"sample_ids": ["a"], "classes": ["tee"], "patterns": [{}], "info": {}}')
    with pytest.raises(ValueError, match="disagree"):
        RetrievalIndex.load(path)
