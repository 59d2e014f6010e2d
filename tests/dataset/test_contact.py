"""`dwnb dataset show`: a contact sheet of a dataset's views, in both sample layouts,
written by hand here (index.jsonl, manifest.json, samples/<class>/<id>/ with
meta.json, DONE and small images)."""
from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from dwnb.cli import main
from dwnb.dataset.contact import _BACKGROUND, _LETTERBOX, _OUTLINES, CELL, contact_sheet, view_tiles

COLOURS = [(200, 30, 30), (30, 200, 30), (30, 30, 200), (200, 200, 30)]


def _sample(root, cls, k, split, meta, files, done=True):
    sid = f"{cls}_0000_{k:06d}"
    path = f"samples/{cls}/{sid}"
    folder = root / path
    for name, image in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        image.save(folder / name)
    meta = {"sample_id": sid, "class": cls, "index": k, "seed": 0, "split": split, **meta}
    (folder / "meta.json").write_text(json.dumps(meta))
    if done:
        (folder / "DONE").write_text("ok\n")
    return {"sample_id": sid, "class": cls, "index": k, "seed": 0, "split": split, "worker": "draped",
            "seconds": 1.0, "path": path}


def _write_dataset(root, rows):
    (root / "manifest.json").write_text(json.dumps({"layout_version": 1, "generator": "dwnb", "runs": []}))
    (root / "index.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return root


def _square_view(colour, size=64):
    """A solid view and its mask: 255 on a garment square, 128 on the rest of a person."""
    image = Image.new("RGB", (size, size), colour)
    mask = np.zeros((size, size), np.uint8)
    mask[8:56, 16:48] = 128
    mask[20:40, 20:44] = 255
    return image, Image.fromarray(mask, "L")


@pytest.fixture
def current(tmp_path):
    """The current layout: view_<k>.png and view_<k>_mask.png, meta['class']."""
    root = tmp_path / "current"
    rows = []
    for k, (cls, split) in enumerate((("tee", "train"), ("skirt_2_panels", "test"), ("jacket", "train"))):
        image, mask = _square_view(COLOURS[k])
        views = [{"image": f"view_{v}.png", "mask": f"view_{v}_mask.png",
                  "view": {"kind": "eye_level", "azimuth_deg": 10.0}} for v in range(2)]
        files = {f"view_{v}.png": image for v in range(2)} | {f"view_{v}_mask.png": mask for v in range(2)}
        rows.append(_sample(root, cls, k, split, {"views": views, "body": {"pose": "walking"}}, files))
    return _write_dataset(root, rows)


@pytest.fixture
def outfits(tmp_path):
    """The new layout: portrait JPEG views per pose, a labels PNG, several garments."""
    root = tmp_path / "outfits"
    rows = []
    for k in range(2):
        image = Image.new("RGB", (48, 96), COLOURS[k])
        labels = np.zeros((96, 48), np.uint8)
        labels[10:45, 8:40] = 3    # the top
        labels[45:90, 10:38] = 7   # the skirt
        meta = {"class": "tee",
                "garments": [{"class": "tee", "label": 3}, {"class": "skirt_4_panels", "label": 7}],
                "poses": [{"name": "a_pose"}, {"name": "contrapposto"}],
                "views": [{"image": "pose_1/view_3.jpg", "labels": "pose_1/view_3_labels.png", "pose": 1,
                           "framing": {"framing": "knee_up", "direction": "front"}}]}
        files = {"pose_1/view_3.jpg": image, "pose_1/view_3_labels.png": Image.fromarray(labels, "L")}
        rows.append(_sample(root, "tee", k, "val", meta, files))
    return _write_dataset(root, rows)


def _colours(image) -> set:
    return {tuple(c) for c in np.asarray(image).reshape(-1, 3)}


def test_both_layouts_read_into_tiles(current, outfits):
    folder = current / "samples/tee/tee_0000_000000"
    tiles = view_tiles(folder, json.loads((folder / "meta.json").read_text()))
    assert [t.image.name for t in tiles] == ["view_0.png", "view_1.png"]
    assert tiles[0].garments == (("tee", 255),) and tiles[0].caption == ("tee", "eye_level / walking")
    folder = outfits / "samples/tee/tee_0000_000001"
    (tile,) = view_tiles(folder, json.loads((folder / "meta.json").read_text()))
    assert tile.image == folder / "pose_1/view_3.jpg" and tile.labels == folder / "pose_1/view_3_labels.png"
    assert tile.garments == (("tee", 3), ("skirt_4_panels", 7))
    assert tile.caption == ("tee+skirt_4_panels", "knee_up / contrapposto")
    assert view_tiles(folder, {"class": "tee", "parameters": {}}) == []  # a pattern-worker sample


def test_sheet_tiles_random_views_of_finished_samples(current):
    sheet = contact_sheet(current, n=5, seed=0)
    # five cells in ceil(sqrt(5 * 4 / 3)) = 3 columns, 2 rows
    cw, ch = CELL[0], CELL[1] + 2 * 12 + 2
    assert sheet.size == (3 * cw + 4 * 4, 2 * ch + 3 * 4)
    colours = _colours(sheet)
    assert set(COLOURS[:3]) <= colours and _OUTLINES[0] not in colours
    assert np.array_equal(np.asarray(contact_sheet(current, n=5, seed=0)), np.asarray(sheet))
    # one view of each sample first: three views show all three samples
    assert set(COLOURS[:3]) <= _colours(contact_sheet(current, n=3, seed=4))
    # a split's samples only
    assert _colours(contact_sheet(current, n=4, split="test")) & set(COLOURS) == {COLOURS[1]}


def test_portrait_views_are_letterboxed_and_outlined(outfits):
    sheet = np.asarray(contact_sheet(outfits, n=2, masks=True))
    cell = sheet[4:4 + CELL[1], 4:4 + CELL[0]]
    # a 1:2 view in a 3:4 cell: full height, bars left and right
    assert tuple(cell[CELL[1] // 2, 2]) == _LETTERBOX and tuple(cell[CELL[1] // 2, CELL[0] - 3]) == _LETTERBOX
    assert tuple(cell[2, CELL[0] // 2]) != _LETTERBOX
    colours = _colours(sheet)
    assert _OUTLINES[0] in colours and _OUTLINES[1] in colours  # both garments outlined
    assert _BACKGROUND in colours


def test_show_command_writes_the_sheet(current, tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert main(["dataset", "show", str(current), "--n", "4", "--seed", "1", "--masks", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    with Image.open(out) as im:
        assert im.mode == "RGB" and _OUTLINES[0] in _colours(im.convert("RGB"))


def test_a_missing_view_image_shows_as_such(current):
    (current / "samples/tee/tee_0000_000000/view_0.png").unlink()
    (current / "samples/tee/tee_0000_000000/view_1.png").unlink()
    sheet = contact_sheet(current, n=6)
    assert COLOURS[0] not in _colours(sheet) and COLOURS[1] in _colours(sheet)


def test_not_a_dataset_and_no_finished_samples(tmp_path, capsys):
    with pytest.raises(ValueError, match="not a dwnb dataset"):
        contact_sheet(tmp_path)
    assert main(["dataset", "show", str(tmp_path), "--out", str(tmp_path / "s.png")]) == 2
    assert "not a dwnb dataset (no manifest.json)" in capsys.readouterr().err
    root = tmp_path / "unfinished"
    image, mask = _square_view(COLOURS[0])
    row = _sample(root, "tee", 0, "train", {"views": [{"image": "view_0.png", "mask": "view_0_mask.png"}]},
                  {"view_0.png": image, "view_0_mask.png": mask}, done=False)
    _write_dataset(root, [row])
    with pytest.raises(ValueError, match="no finished samples"):
        contact_sheet(root)
    (root / "samples/tee/tee_0000_000000/DONE").write_text("ok\n")
    with pytest.raises(ValueError, match="no finished samples in split 'val'"):
        contact_sheet(root, split="val")
    with pytest.raises(ValueError, match="split: expected one of"):
        contact_sheet(root, split="holdout")
    assert contact_sheet(root, n=1).size[0] == CELL[0] + 8
