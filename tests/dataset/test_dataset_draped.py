"""The draped worker end to end: one sample of every class, one view, coarse meshes,
small images; every file a finished sample lists is there and loads."""
from __future__ import annotations

import json

import numpy as np
import pytest

from dwnb.dataset import generate
from dwnb.dataset.generate import finished_samples
from dwnb.pattern.templates import TEMPLATE_CLASSES

COARSE = {"max_edge": 10.0, "image_size": 64, "supersample": 1, "max_settle_steps": 3, "pose_seconds": 0.2}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("draped")
    report = generate(root, classes="all", n=1, views=1, seed=3, workers=2, retries=0, worker="draped",
                      settings=COARSE)
    return root, report


def test_every_class_is_made_or_its_failure_recorded(tiny):
    root, report = tiny
    assert report.made + len(report.failed) == len(TEMPLATE_CLASSES)
    failures = [json.loads(line) for line in (root / "failures.jsonl").read_text().splitlines()] \
        if (root / "failures.jsonl").is_file() else []
    assert {f["sample_id"] for f in failures} == set(report.failed)
    assert all(f["error"] for f in failures)
    # most classes drape at these coarse settings (the failures are reported, by reason)
    assert report.made >= 8, report.failed


def test_every_listed_file_is_there_and_loads(tiny):
    import trimesh
    from PIL import Image

    from dwnb.pattern import Pattern

    root, _ = tiny
    rows = finished_samples(root)
    assert rows
    for row in rows:
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        for name in meta["files"]:
            path = folder / name
            assert path.is_file(), (row["sample_id"], name)
            if name.endswith(".png"):
                assert Image.open(path).size == (64, 64)
            elif name.endswith(".obj"):
                assert len(trimesh.load(path, force="mesh", process=False).faces) > 0
            elif name.endswith(".json"):
                json.loads(path.read_text())
        Pattern.load(folder / "pattern.json").validate()
        canonical = np.asarray(Image.open(folder / "canonical_mask.png"))
        assert (canonical == 255).any() and (canonical == 128).any()
        view = meta["views"][0]
        assert set(view["camera"]) == {"K", "R", "t", "width", "height"}
        assert view["view"]["kind"] in ("eye_level", "high_angle", "low_angle", "worms_eye", "dutch_angle")
        assert "made_by" in view and "made_by" in meta["canonical"]
        assert meta["drape"]["tpose"]["intersecting_pairs"] == 0
        assert 0.85 <= meta["pattern_scale"] <= 1.35
