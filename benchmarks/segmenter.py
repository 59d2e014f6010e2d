"""The learned garment segmenter against the GrabCut segmenter (docs/benchmarks.md).

    python benchmarks/segmenter.py --data DIR [--model DIR] [--split test] [--limit N] [--json FILE]

On the split's photos (true masks from the dataset's label maps) and on the real photos
with hand-drawn masks (benchmarks/real_photos/garment_masks.json), the IoU of
- every learned class (dwnb.segment.model.SEG_CLASSES), where the photo shows it;
- the groupings both segmenters give: ``garment`` (every garment pixel), ``top`` (what
  is worn above the waist: upper, outer and one-piece garments) and ``lower``. GrabCut's
  ``upper`` / ``lower`` split is its top and lower; where it does not split, its whole
  garment counts as the top.
IoUs are pooled over the photos (intersections and unions summed); seconds per photo
are the segment stage alone (the pose estimate GrabCut needs is not counted).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent / "real_photos"
GROUPS = {"garment": ("upper", "lower", "one_piece", "outer"), "top": ("upper", "one_piece", "outer"),
          "lower": ("lower",)}


def hand_masks() -> dict:
    """{photo id: (photo, class map)} of the hand-drawn real-photo masks."""
    from PIL import Image, ImageDraw

    from dwnb.segment.model import SEG_CLASSES

    out = {}
    spec = json.loads((ROOT / "garment_masks.json").read_text())["photos"]
    files = {p["id"]: p["file"] for p in json.loads((ROOT / "photos.json").read_text())}
    for pid, entry in spec.items():
        photo = Image.open(ROOT / files[pid]).convert("RGB")
        cls = Image.new("L", photo.size, 0)
        draw = ImageDraw.Draw(cls)
        for g in entry["garments"]:  # in the listed order: a later polygon covers an earlier one
            for poly in g["polygons"]:
                draw.polygon([tuple(p) for p in poly], fill=SEG_CLASSES.index(g["class"]))
        out[pid] = (np.asarray(photo), np.asarray(cls))
    return out


def _groups_of_classes(cls: np.ndarray) -> dict:
    from dwnb.segment.model import SEG_CLASSES

    return {g: np.isin(cls, [SEG_CLASSES.index(c) for c in members]) for g, members in GROUPS.items()}


def _groups_of_segmentation(seg) -> dict:
    top = seg.upper if seg.split else seg.garment
    return {"garment": seg.garment, "top": top, "lower": seg.lower if seg.split else np.zeros_like(seg.garment)}


def _add(acc: dict, key: str, a: np.ndarray, b: np.ndarray, valid: np.ndarray) -> None:
    a, b = a & valid, b & valid
    if not b.any() and not a.any():
        return
    i, u = acc.setdefault(key, [0, 0])
    acc[key] = [i + int((a & b).sum()), u + int((a | b).sum())]


def score(photos, learned, grabcut: bool) -> dict:
    """Pooled IoUs and seconds of the learned segmenter (and GrabCut) over (photo, class map) pairs."""
    from dwnb.body.estimate import estimate_pose
    from dwnb.segment.model import SEG_CLASSES
    from dwnb.segment.offline import segment
    from dwnb.segment.train import IGNORE

    acc: dict = {"learned": {}, "grabcut": {}}
    seconds: dict = {"learned": [], "grabcut": []}
    refused = 0
    for img, truth in photos:
        valid = truth != IGNORE
        t = time.perf_counter()
        pred = learned.classes(img)
        seconds["learned"].append(time.perf_counter() - t)
        for c in SEG_CLASSES[1:]:
            _add(acc["learned"], c, pred == SEG_CLASSES.index(c), truth == SEG_CLASSES.index(c), valid)
        tg, pg = _groups_of_classes(truth), _groups_of_classes(pred)
        for g in GROUPS:
            _add(acc["learned"], "group:" + g, pg[g], tg[g], valid)
        if not grabcut:
            continue
        try:
            pose = estimate_pose(img)
        except ValueError:
            refused += 1
            for g in GROUPS:  # a refused photo: nothing found
                _add(acc["grabcut"], "group:" + g, np.zeros_like(tg[g]), tg[g], valid)
            continue
        t = time.perf_counter()
        seg = segment(img, pose)
        seconds["grabcut"].append(time.perf_counter() - t)
        sg = _groups_of_segmentation(seg)
        for g in GROUPS:
            _add(acc["grabcut"], "group:" + g, sg[g], tg[g], valid)
    return {name: {"iou": {k: (i / u if u else float("nan")) for k, (i, u) in a.items()},
                   "seconds_per_photo": float(np.mean(seconds[name])) if seconds[name] else float("nan")}
            for name, a in acc.items()} | {"photos": len(photos), "grabcut_refused": refused}


def table(title: str, result: dict) -> str:
    from dwnb.segment.model import SEG_CLASSES

    keys = ["group:garment", "group:top", "group:lower"] + list(SEG_CLASSES[1:])
    lines = [f"\n### {title} ({result['photos']} photos)\n", "| segmenter | " + " | ".join(
        k.replace("group:", "") for k in keys) + " | s / photo |", "| --- |" + " --- |" * (len(keys) + 1)]
    for name in ("learned", "grabcut"):
        r = result[name]
        if not r["iou"]:
            continue
        cells = [f"{r['iou'][k]:.3f}" if k in r["iou"] and r["iou"][k] == r["iou"][k] else "-" for k in keys]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {r['seconds_per_photo']:.3f} |")
    if result.get("grabcut_refused"):
        lines.append(f"\n(GrabCut: {result['grabcut_refused']} photos refused by the pose estimate, counted as empty.)")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, required=True)
    ap.add_argument("--model", type=Path, default=None)
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=None, help="at most this many dataset photos")
    ap.add_argument("--no-grabcut", action="store_true")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    import warnings

    from dwnb.segment.learned import LearnedSegmenter
    from dwnb.segment.train import dataset_photos

    warnings.filterwarnings("ignore")
    learned = LearnedSegmenter(args.model)
    synthetic = [(img, cls) for _, _, img, cls in dataset_photos(args.data, args.split, limit=args.limit)]
    out = {"dataset": score(synthetic, learned, not args.no_grabcut),
           "real": score(list(hand_masks().values()), learned, not args.no_grabcut)}
    print(table(f"{args.split} split of {args.data}", out["dataset"]))
    print(table("real photos, hand-drawn masks (benchmarks/real_photos/garment_masks.json)", out["real"]))
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
