"""The offline EfficientNet-Lite0 backbone."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("efficientnet_lite_pytorch", reason="backbone wheels not installed (make installs them)")

from dwnb.backbone import FEATURE_DIM, ImageEncoder, letterbox  # noqa: E402


def stripes(h, w, period, vertical=True):
    x = np.arange(w if vertical else h)
    line = ((x // period) % 2 * 200 + 30).astype(np.uint8)
    img = np.broadcast_to(line[None, :] if vertical else line[:, None], (h, w)).copy()
    return np.stack([img, img // 2, 255 - img], axis=2)


def test_letterbox_keeps_aspect():
    img = np.full((100, 50, 3), 255, np.uint8)
    out = letterbox(img, 224)
    assert out.shape == (224, 224, 3)
    cols = np.nonzero((out == 255).all(axis=(0, 2)))[0]
    assert 110 <= len(cols) <= 114 and out[0, 0, 0] == 128


def test_embeddings_are_unit_deterministic_and_discriminative():
    enc = ImageEncoder(batch_size=2)
    a = stripes(200, 150, 10)
    a2 = a.copy()
    a2[:5] = 0  # a small change
    b = stripes(200, 150, 40, vertical=False)
    e = enc.embed([a, a2, b])
    assert e.shape == (3, FEATURE_DIM) and e.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(e, axis=1), 1, atol=1e-5)
    np.testing.assert_allclose(enc.embed([a])[0], e[0], atol=1e-5)  # batch-independent
    assert e[0] @ e[1] > e[0] @ e[2]  # the near copy is nearer than a different image
    t = enc.tokens(a)
    assert t.shape == (1, 49, FEATURE_DIM)


def test_bad_images():
    enc = ImageEncoder()
    with pytest.raises(ValueError, match="at least one"):
        enc.embed([])
    with pytest.raises(ValueError, match="uint8"):
        enc.embed([np.zeros((10, 10, 3))])
