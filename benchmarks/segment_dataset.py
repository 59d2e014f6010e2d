"""Segmentation and canonicalisation measured on a generated dataset (issue 8, item 3).

    python benchmarks/segment_dataset.py DATASET_DIR [--split test] [--max 40]

For each rendered view of a draped sample:
- garment-mask IoU of dwnb.segment (mediapipe + GrabCut + skin model) against the
  view's true garment mask (the renderer's ids);
- for the offline canonicaliser: IoU of the view's true garment mask warped into the
  canonical view against the sample's true canonical mask, beside the same mask placed
  by the torso's similarity alone (no warp).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from dwnb.dataset.layout import view_garment_mask

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset", type=Path)
    ap.add_argument("--split", default=None, help="only this split (default: all)")
    ap.add_argument("--max", type=int, default=40, help="views at most")
    args = ap.parse_args(argv)

    import cv2
    from PIL import Image

    from dwnb.canonicalise import OfflineCanonicaliser, warp_mask
    from dwnb.dataset.generate import finished_samples
    from dwnb.body.estimate import estimate_pose
    from dwnb.segment.offline import mask_iou, segment

    root = args.dataset
    rows = [r for r in finished_samples(root) if args.split in (None, r.get("split"))]
    seg_iou, warp_iou, plain_iou, no_person = [], [], [], 0
    n = 0
    for row in rows:
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        if "canonical" not in meta:
            continue
        canonical_true = np.asarray(Image.open(folder / meta["canonical"]["mask"])) == 255
        size = canonical_true.shape[0]
        canon = OfflineCanonicaliser(size=size)
        for view in meta["views"]:
            if n >= args.max:
                break
            photo = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
            true = view_garment_mask(folder, meta, view)
            try:
                pose = estimate_pose(photo)
            except ValueError:
                no_person += 1
                continue
            n += 1
            s = segment(photo, pose)
            seg_iou.append(mask_iou(s.garment, true))
            c = canon(photo, pose=pose)
            warp_iou.append(mask_iou(warp_mask(true, c), canonical_true))
            placed = cv2.warpAffine(true.astype(np.uint8), c.warp.similarity, (size, size),
                                    flags=cv2.INTER_NEAREST) > 0
            plain_iou.append(mask_iou(placed, canonical_true))
    if not n:
        raise SystemExit(f"{root}: no rendered views")
    print(f"{root}: {n} views ({no_person} with no person found by mediapipe)")
    print(f"segment garment IoU vs true masks: mean {np.mean(seg_iou):.3f}, median {np.median(seg_iou):.3f}")
    print(f"canonical garment IoU: warp {np.mean(warp_iou):.3f} vs no warp {np.mean(plain_iou):.3f} "
          f"(warp better on {int(np.sum(np.array(warp_iou) > np.array(plain_iou)))}/{n})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
