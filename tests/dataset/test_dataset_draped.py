"""The draped worker end to end: one sample of six classes (every kind, the waistband
designs, the jumpsuit; half of them drawn as outfits), two poses and two photos each, coarse meshes, small images; every file a finished sample
lists is there and loads, and the labels agree with the images."""
from __future__ import annotations

import json

import numpy as np
import pytest

from dwnb.dataset import generate
from dwnb.dataset.generate import finished_samples

COARSE = {"max_edge": 10.0, "image_size": 64, "supersample": 1, "max_settle_steps": 2, "pose_seconds": 0.3,
          "poses": 2}
CLASSES = ["tee", "jacket_hood", "pants_straight_sides", "skirt_8_panels", "wb_dress_sleeveless",
           "jumpsuit_sleeveless"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("draped")
    report = generate(root, classes=CLASSES, n=1, views=2, seed=3, workers=2, retries=0, worker="draped",
                      settings=COARSE)
    return root, report


def test_each_class_is_made_or_its_failure_recorded(tiny):
    root, report = tiny
    assert report.made + len(report.failed) == len(CLASSES)
    failures = [json.loads(line) for line in (root / "failures.jsonl").read_text().splitlines()] \
        if (root / "failures.jsonl").is_file() else []
    assert {f["sample_id"] for f in failures} == set(report.failed)
    assert all(f["error"] for f in failures)
    # most classes drape at these coarse settings (the failures are reported, by reason)
    assert report.made >= 4, report.failed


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
            if "<" in name:  # a family of files (garment_<i>_tpose.obj, pose_<k>/view_<j>.jpg)
                continue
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
        garments = meta["garments"]
        assert [g["layer"] for g in garments] == list(range(len(garments))) and sum(g["primary"] for g in garments) == 1
        assert garments[[g["primary"] for g in garments].index(True)]["class"] == row["class"]
        for g in garments:
            Pattern.load(folder / g["pattern"]).validate()
            assert len(trimesh.load(folder / g["tpose_obj"], force="mesh", process=False).faces) > 0
            assert Image.open(folder / g["texture"]).mode == "RGB"
            assert (np.asarray(Image.open(folder / g["canonical"]["mask"])) == 255).any()
        reached = [p for p in meta["poses"] if "error" not in p]
        assert reached and all(p["report"]["intersecting_pairs"] == 0 for p in reached)
        for p in reached:
            npz = np.load(folder / f"pose_{p['index']}" / "garments.npz")
            assert sorted(npz.files) == [f"garment_{i}" for i in range(len(garments))]
        assert len(meta["views"]) == 2 * len(reached)
        for view in meta["views"]:
            img = Image.open(folder / view["image"])
            assert img.size[1] == 64 and img.format == "JPEG"
            labels = np.asarray(Image.open(folder / view["labels"]))
            assert labels.shape == (64, img.size[0]) and set(np.unique(labels)) <= {0, 1} | {g["label"] for g in garments}
            assert set(view["camera"]) == {"K", "R", "t", "width", "height"}
            assert view["framing"]["framing"] in ("full_body", "knee_up", "waist_down", "chin_crop", "mouth_crop",
                                                  "torso", "small_in_frame")
            kp = np.array(view["keypoints_coco17"])
            assert kp.shape == (17, 3) and set(np.unique(kp[:, 2])) <= {0, 1, 2}
            assert isinstance(view["in_frame"]["eyes"], bool)
        assert meta["drape"]["tpose"]["intersecting_pairs"] == 0
        assert 0.85 <= meta["pattern_scale"] <= 1.35 * 1.16 + 1e-9
        assert set(meta["stage_cpu_seconds"]) == {"drape_tpose", "looks_and_canonical", "poses", "photos"}


def test_outfits_are_in_the_mix(tiny):
    root, _ = tiny
    metas = [json.loads((root / r["path"] / "meta.json").read_text()) for r in finished_samples(root)]
    # outfit_share 0.5 over 6 designs: some outfits, some single garments (or an outfit's
    # failure said in outfit_error)
    assert any(len(m["garments"]) > 1 or m["outfit_error"] for m in metas)
    assert any(len(m["garments"]) == 1 and not m["outfit_error"] for m in metas)
