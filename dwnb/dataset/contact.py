"""A contact sheet of a generated dataset: random finished samples' view images,
tiled with a caption each (the outfit's classes, the framing, the pose), the
garments' outlines drawn over them on request.

Two sample layouts are read (meta.json of a sample folder):

- views as {"image": "view_0.png", "mask": "view_0_mask.png", "view": {...}}, one
  garment of meta["class"] (255 in the mask), the pose in meta["body"]["pose"];
- views as {"image": "pose_1/view_3.jpg", "labels": "pose_1/view_3_labels.png",
  "pose": k, "framing": {"framing": ...}}, the garments in meta["garments"] as
  {"class", "label": the pixel value in the labels image}, the poses in
  meta["poses"] as {"name"}.

Paths are relative to the sample folder. Images of any aspect are letterboxed into
the same cell.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dwnb.dataset.generate import finished_samples
from dwnb.dataset.layout import SPLITS, read_manifest
from dwnb.image import erode_mask

__all__ = ["Tile", "view_tiles", "contact_sheet", "save_contact_sheet"]

CELL = (192, 256)          # px: the letterbox every view is fitted into, width x height
_CAPTION_LINES = 2
_LINE_PX = 12
_GAP = 4                   # px between cells
_BACKGROUND = (24, 24, 24)
_LETTERBOX = (56, 56, 56)
_TEXT = (235, 235, 235)
_MISSING = (255, 110, 110)
# outline colours, one per garment of a sample
_OUTLINES = ((255, 64, 64), (64, 220, 255), (255, 220, 0), (120, 255, 120), (255, 120, 255))


@dataclass(frozen=True)
class Tile:
    """One view to show: its image, its labels image (or None) with the pixel value of
    each garment in it (`garments`: (class, value) pairs), and its caption lines."""

    image: Path
    labels: Path | None
    garments: tuple
    caption: tuple


def _framing_name(view: dict) -> str:
    framing = view.get("framing")
    if isinstance(framing, dict):
        return str(framing.get("framing", "?"))
    if isinstance(framing, str):
        return framing
    old = view.get("view") or {}
    return str(old.get("framing") or old.get("kind") or "?")


def view_tiles(folder: str | Path, meta: dict) -> list[Tile]:
    """The views of one sample (its folder and meta.json's content) in either layout
    (see the module doc); a sample without views (the pattern worker's) has none."""
    folder = Path(folder)
    if "garments" in meta:
        garments = tuple((str(g["class"]), int(g["label"])) for g in meta["garments"])
    else:
        garments = ((str(meta.get("class", "?")), 255),)
    classes = "+".join(dict.fromkeys(c for c, _ in garments))
    poses = [p.get("name", "?") if isinstance(p, dict) else str(p) for p in meta.get("poses", [])]
    tiles = []
    for view in meta.get("views", []):
        if "pose" in view and isinstance(view["pose"], int) and 0 <= view["pose"] < len(poses):
            pose = poses[view["pose"]]
        else:
            pose = str(view.get("pose") or (meta.get("body") or {}).get("pose") or "?")
        labels = view.get("labels", view.get("mask"))
        tiles.append(Tile(folder / view["image"], folder / labels if labels else None, garments,
                          (classes, f"{_framing_name(view)} / {pose}")))
    return tiles


def _pick(root: Path, n: int, seed: int, split: str | None) -> list[Tile]:
    """n views of random finished samples: one view of each sample in a random order,
    then more of the same samples' other views while n is not reached."""
    rows = finished_samples(root)
    if split is not None:
        rows = [r for r in rows if r.get("split") == split]
    if not rows:
        where = f" in split {split!r}" if split is not None else ""
        raise ValueError(f"{root}: no finished samples{where} (index.jsonl lists none with a DONE file)")
    rng = np.random.default_rng(seed)
    first: list = []
    rest: list = []
    for k in rng.permutation(len(rows)):
        folder = root / rows[k]["path"]
        try:
            meta = json.loads((folder / "meta.json").read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"{folder / 'meta.json'}: cannot be read ({exc})") from None
        tiles = view_tiles(folder, meta)
        if not tiles:
            continue
        order = rng.permutation(len(tiles))
        first.append(tiles[order[0]])
        rest.extend(tiles[i] for i in order[1:])
        if len(first) >= n:
            break
    if not first:
        raise ValueError(f"{root}: no finished sample has view images (a dataset of the pattern worker?)")
    return (first + rest)[:n]


def _outline(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool: the pixels of `mask` with a 4-neighbour outside it."""
    return mask & ~erode_mask(mask)


def _font():
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=11)
    except (TypeError, OSError):  # a Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _fitted(text: str, draw, font, width: int) -> str:
    if draw.textlength(text, font=font) <= width:
        return text
    while text and draw.textlength(text + "...", font=font) > width:
        text = text[:-1]
    return text + "..."


def _cell(tile: Tile, masks: bool, cell: tuple[int, int], font):
    """One cell: the view letterboxed into `cell`, outlines, the caption below."""
    from PIL import Image, ImageDraw

    w, h = cell
    out = Image.new("RGB", (w, h + _CAPTION_LINES * _LINE_PX + 2), _BACKGROUND)
    draw = ImageDraw.Draw(out)
    draw.rectangle([0, 0, w - 1, h - 1], fill=_LETTERBOX)
    caption, colour = list(tile.caption), _TEXT
    try:
        with Image.open(tile.image) as im:
            image = im.convert("RGB")
    except OSError:
        image = None
        caption, colour = [f"missing {tile.image.name}", caption[0]], _MISSING
    if image is not None:
        scale = min(w / image.width, h / image.height)
        size = (max(1, round(image.width * scale)), max(1, round(image.height * scale)))
        shown = np.asarray(image.resize(size, Image.Resampling.BILINEAR)).copy()
        if masks and tile.labels is not None and tile.labels.is_file():
            with Image.open(tile.labels) as lab:
                labels = np.asarray(lab.convert("L").resize(size, Image.Resampling.NEAREST))
            for k, (_, value) in enumerate(tile.garments):
                shown[_outline(labels == value)] = _OUTLINES[k % len(_OUTLINES)]
        out.paste(Image.fromarray(shown), ((w - size[0]) // 2, (h - size[1]) // 2))
    for i, line in enumerate(caption[:_CAPTION_LINES]):
        draw.text((3, h + 1 + i * _LINE_PX), _fitted(line, draw, font, w - 6), fill=colour, font=font)
    return out


def contact_sheet(root: str | Path, n: int = 24, seed: int = 0, split: str | None = None, masks: bool = False,
                  cell: tuple[int, int] = CELL):
    """A PIL image of `n` views of random finished samples of the dataset at `root`
    (`split`: only that split's), each letterboxed into `cell` (width, height px) over
    a caption; `masks`: the garments' outlines drawn over each view. `seed` picks
    the samples and views."""
    from PIL import Image

    root = Path(root)
    read_manifest(root)  # ValueError for a folder that is not a dataset
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"n: expected a number of views >= 1, got {n!r}")
    splits = [s for s, _ in SPLITS]
    if split is not None and split not in splits:
        raise ValueError(f"split: expected one of {', '.join(splits)}, got {split!r}")
    tiles = _pick(root, n, seed, split)
    font = _font()
    cells = [_cell(t, masks, cell, font) for t in tiles]
    columns = min(len(cells), max(1, math.ceil(math.sqrt(len(cells) * cell[1] / cell[0]))))
    rows = math.ceil(len(cells) / columns)
    cw, ch = cells[0].size
    sheet = Image.new("RGB", (columns * cw + (columns + 1) * _GAP, rows * ch + (rows + 1) * _GAP), _BACKGROUND)
    for k, c in enumerate(cells):
        sheet.paste(c, (_GAP + (k % columns) * (cw + _GAP), _GAP + (k // columns) * (ch + _GAP)))
    return sheet


def save_contact_sheet(root: str | Path, out: str | Path, n: int = 24, seed: int = 0, split: str | None = None,
                       masks: bool = False) -> Path:
    """contact_sheet(...) written to `out` (format from its suffix, .png or .jpg); returns the path."""
    out = Path(out)
    if not out.parent.exists():
        raise OSError(f"folder {out.parent} does not exist")
    contact_sheet(root, n=n, seed=seed, split=split, masks=masks).save(out)
    return out
