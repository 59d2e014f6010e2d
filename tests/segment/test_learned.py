"""The learned garment segmenter: labels, letterboxing, `dwnb train-segmenter` end to
end on a tiny dataset (trained, resumed, saved as safetensors, loaded, run), and the
shipped model on the bundled demo photo."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dwnb.segment.model import SEG_CLASSES
from dwnb.segment.train import IGNORE, class_map, iou_per_class, letterbox_pair

DEMO = Path(__file__).resolve().parents[2] / "dwnb" / "data" / "demo"


def test_dataset_labels_become_segmenter_classes():
    labels = np.array([[0, 1, 2, 3, 4]], np.uint8)
    garments = [{"label": 2, "class": "tee"}, {"label": 3, "class": "skirt_8_panels"},
                {"label": 4, "class": "jacket_hood"}]
    got = [SEG_CLASSES[c] for c in class_map(labels, garments)[0]]
    assert got == ["background", "person", "upper", "lower", "outer"]
    assert SEG_CLASSES[class_map(np.array([[2]], np.uint8), [{"label": 2, "class": "jumpsuit_sleeveless"}])[0, 0]] \
        == "one_piece"
    with pytest.raises(ValueError, match="garment class"):
        class_map(labels, [{"label": 2, "class": "poncho"}])


def test_letterbox_keeps_the_labels_on_their_pixels_and_ignores_the_padding():
    img = np.zeros((40, 20, 3), np.uint8)
    cls = np.zeros((40, 20), np.uint8)
    cls[10:20, 5:10] = 3
    img[cls == 3] = 255
    a, b, M = letterbox_pair(img, cls, 64)
    assert a.shape == (64, 64, 3) and b.shape == (64, 64)
    assert (b == IGNORE).sum() > 0 and (b[:, :8] == IGNORE).all()  # the sides are padding
    assert ((a[..., 0] > 128) == (b == 3)).mean() > 0.98
    i, u = iou_per_class(b, b)["lower"]
    assert i == u > 0


@pytest.fixture(scope="module")
def trained(tiny_dataset, tmp_path_factory):
    from dwnb.cli import main

    out = tmp_path_factory.mktemp("seg") / "model"
    args = ["train-segmenter", "--data", str(tiny_dataset), "--out", str(out), "--steps", "6", "--val-every", "3",
            "--batch-size", "2", "--size", "64", "--threads", "2"]
    assert main(args) == 0
    return out, args


def test_train_segmenter_trains_resumes_and_ships_safetensors(trained, capsys):
    from dwnb.cli import main
    from dwnb.segment.learned import LearnedSegmenter

    out, args = trained
    lines = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [m["step"] for m in lines] == [3, 6] and set(lines[-1]["iou"]) == set(SEG_CLASSES)
    for name in ("model.safetensors", "config.json", "state.pt", "MODEL_CARD.md"):
        assert (out / name).is_file()
    assert main(args[:args.index("--steps")] + ["--steps", "9", "--val-every", "3", "--batch-size", "2",
                                               "--size", "64"]) == 0
    assert "resuming at step 6" in capsys.readouterr().err
    assert [json.loads(line)["step"] for line in (out / "metrics.jsonl").read_text().splitlines()] == [3, 6, 9]
    seg = LearnedSegmenter(out)
    photo = np.zeros((90, 70, 3), np.uint8)
    result = seg(photo)
    assert result.method == "learned" and result.person.shape == (90, 70) and result.info["classes"].shape == (90, 70)
    assert all(SEG_CLASSES.index(c) >= 2 for c, _ in result.garments)
    with pytest.raises(ValueError, match="expected \\(H, W, 3\\) uint8"):
        seg(np.zeros((5, 5), np.uint8))
    assert main(["train-segmenter", "--data", str(out), "--out", str(out.parent / "x"), "--size", "65"]) == 2
    with pytest.raises(ValueError, match="not a dwnb segmenter"):
        LearnedSegmenter(out.parent)


def _shipped() -> bool:
    from dwnb.segment.learned import shipped_segmenter_available

    return shipped_segmenter_available()


@pytest.mark.skipif(not _shipped(), reason="no shipped segmenter in this install")
def test_the_shipped_segmenter_finds_the_demo_garment_and_is_the_default():
    """The shipped model on the bundled render (a hooded jacket over plain underclothes):
    its person and garment agree with the GrabCut segmenter's on this plain render, it
    gives one garment, and the pipeline uses it with GrabCut as its fallback."""
    from PIL import Image

    import dwnb
    from dwnb.body.estimate import estimate_pose
    from dwnb.segment.learned import LearnedSegmenter
    from dwnb.segment.offline import segment

    photo = np.asarray(Image.open(DEMO / "person.png").convert("RGB"))
    learned, grabcut = LearnedSegmenter()(photo), segment(photo, estimate_pose(photo))

    def iou(a, b):
        return (a & b).sum() / (a | b).sum()

    assert iou(learned.person, grabcut.person) > 0.8 and iou(learned.garment, grabcut.garment) > 0.6
    assert len(learned.garments) == 1 and learned.garment_masks()[0].sum() > 0.6 * grabcut.garment.sum()
    seg = dwnb.Pipeline(drape=False).segmenter
    assert "learned" in getattr(seg, "name", "") and seg(photo, estimate_pose(photo)).method == "learned"
