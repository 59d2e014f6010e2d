"""The pipeline benchmark: (1) per-stage and total time of `pipeline.run` on the CPU at
default settings, on the bundled demo photo; (2) the retrieval baseline's accuracy on
the test split of a generated dataset (METRICS.md), beside the majority-class answer
(the most common pattern of the training split).

    python benchmarks/pipeline.py --dataset /work/data/ref0 [--index PATH] [--views 1] [--no-time]

The test queries are the dataset's own renders: the photo is view_k.png and the
canonical image is that photo canonicalised by the offline warp (as the pipeline does);
the garment mask is the dataset's true mask (so this measures the predictor, not the
segmenter) or, with --segment, dwnb.segment's.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from dwnb.dataset.layout import view_garment_mask

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def time_pipeline(repeats: int = 1) -> dict:
    import dwnb

    image = ROOT / "dwnb" / "data" / "demo" / "person.png"
    pipe = dwnb.Pipeline.default()
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = pipe.run(image)
        runs.append({"seconds": dict(res.seconds), "total": time.perf_counter() - t0,
                     "drape": None if res.drape is None else res.drape.report.to_dict(),
                     "errors": res.errors, "class": res.prediction.garment_class})
    return runs[-1]


def _queries(root: Path, split: str, views: int, segment: bool):
    from PIL import Image

    from dwnb.canonicalise import OfflineCanonicaliser, warp_mask
    from dwnb.dataset.generate import finished_samples
    from dwnb.stages import PredictInput
    from dwnb.body.estimate import estimate_pose

    canon = OfflineCanonicaliser(size=384)
    for row in finished_samples(root):
        if row.get("split") != split:
            continue
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        if "views" not in meta:
            continue
        for view in meta["views"][:views]:
            photo = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
            try:
                pose = estimate_pose(photo)
            except ValueError:
                yield meta, None, "no person found"
                continue
            if segment:
                from dwnb.segment.offline import segment as seg_fn

                s = seg_fn(photo, pose)
                mask = s.upper if s.split else s.garment
            else:
                mask = view_garment_mask(folder, meta, view)
            c = canon(photo, pose=pose)
            cmask = warp_mask(mask, c)
            yield meta, PredictInput(canonical=c.image, canonical_mask=cmask,
                              canonical_landmarks=c.target_landmarks, photo=photo, photo_mask=mask,
                              photo_landmarks=pose.landmarks), None


def accuracy(root: Path, index_path, views: int, segment: bool, split: str = "test") -> dict:
    from dwnb.predict.metrics import evaluate_patterns
    from dwnb.predict.retrieval import RetrievalIndex, RetrievalPredictor
    from dwnb.pattern import Pattern
    from dwnb.pattern import pattern_from_dict

    index = RetrievalIndex.load(index_path)
    predictor = RetrievalPredictor(index)
    # the majority answer: the most common class of the training split, and its first design
    majority_class = Counter(index.classes).most_common(1)[0][0]
    majority = pattern_from_dict(index.patterns[index.classes.index(majority_class)], name="majority")
    preds, majors, truths, hits, skipped, true_classes = [], [], [], [], Counter(), []
    for meta, query, why in _queries(root, split, views, segment):
        if query is None:
            skipped[why] += 1
            continue
        truth = Pattern.load(root / "samples" / meta["class"] / meta["sample_id"] / "pattern.json")
        from dwnb.body import Shape, make_body

        body = make_body(Shape(**meta["body"]["shape"]), "t_pose")
        p = predictor(query, body=body)
        preds.append(p.pattern)
        majors.append(majority)
        truths.append(truth)
        hits.append(p.garment_class == meta["class"])
        true_classes.append(meta["class"])
    if not truths:
        raise SystemExit(f"{root}: no {split}-split samples with renders")
    m_ret = evaluate_patterns(preds, truths)
    m_maj = evaluate_patterns(majors, truths)
    return {"queries": len(truths), "skipped": dict(skipped), "class_accuracy": float(np.mean(hits)),
            "majority_class": majority_class,
            "majority_class_accuracy": float(np.mean([c == majority_class for c in true_classes])),
            "retrieval": m_ret.as_dict(),
            "majority": m_maj.as_dict(),
            "index_samples": len(index)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dataset", type=Path, default=None)
    ap.add_argument("--index", type=Path, default=None)
    ap.add_argument("--views", type=int, default=1)
    ap.add_argument("--segment", action="store_true", help="masks from dwnb.segment instead of the true ones")
    ap.add_argument("--no-time", action="store_true")
    ap.add_argument("--split", default="test", help="held-out split to query (test or val; the index holds train)")
    args = ap.parse_args(argv)
    if not args.no_time:
        t = time_pipeline()
        print("pipeline.run on dwnb/data/demo/person.png (defaults):")
        for k, v in t["seconds"].items():
            print(f"  {k:13s} {v:7.2f} s")
        print(f"  {'total':13s} {t['total']:7.2f} s   predicted class {t['class']}, errors {t['errors'] or 'none'}")
        if t["drape"]:
            d = t["drape"]
            print(f"  drape: {d['vertices']} vertices, {d['frames']} steps, {d['newton_iterations']} Newton iterations, "
                  f"intersecting pairs {d['intersecting_pairs']}, min distance {d['min_distance'] * 1000:.2f} mm")
    if args.dataset:
        a = accuracy(args.dataset, args.index, args.views, args.segment, args.split)
        a["split"] = args.split
        print(json.dumps(a, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
