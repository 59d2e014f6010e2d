"""Garment kind on real photos: the pipeline (no drape) on every photo of
benchmarks/real_photos/ (photos.json: public photos with their licences, each garment
labelled with the nearest of the 12 classes), with each predictor on the same
segmented garment.

    python benchmarks/real_photos.py [--predictors transformer,retrieval] [--model DIR]
        [--compare NAME=DIR ...] [--json FILE]

A photo the pipeline refuses (no person found, too few landmarks, no garment) counts as
wrong for every predictor. The pipeline predicts every garment its segmenter finds
(one with the GrabCut segmenter: the top where it splits an outfit, else the whole
garment), so three scores: "kind right" (the first, outermost garment's predicted class
is one of the photo's labelled garments), "main right" (one of the predicted garments is
the photo's main garment: the lower garment, the dress or the jumpsuit) and "labelled
garments found" (of every photo's labelled garment kinds, those some predicted garment
names).
"""
from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent / "real_photos"


def predictors(names: list[str], model: Path | None, compare: list[str] = ()) -> dict:
    out = {}
    for name in names:
        if name == "transformer":
            from dwnb.predict.transformer import TransformerPredictor

            out[name] = TransformerPredictor(model, candidates=1)
        elif name == "retrieval":
            from dwnb.predict.retrieval import RetrievalPredictor

            out[name] = RetrievalPredictor()
        else:
            raise SystemExit(f"unknown predictor {name!r}")
    for item in compare:  # other transformers (the previous model) on the same garments
        from dwnb.predict.transformer import TransformerPredictor

        name, _, folder = item.partition("=")
        out[f"transformer: {name}"] = TransformerPredictor(folder, candidates=1)
    return out


def run_photo(photo: dict, preds: dict) -> dict:
    import dwnb
    from dwnb.stages import PredictInput

    row = {"id": photo["id"], "framing": photo["framing"], "main": photo["main"],
           "kinds": sorted({g["kind"] for g in photo["garments"]})}
    t0 = time.perf_counter()
    try:
        res = dwnb.Pipeline(drape=False, predictor=next(iter(preds.values()))).run(ROOT / photo["file"])
    except dwnb.PipelineError as exc:
        return row | {"refused": str(exc), "seconds": time.perf_counter() - t0}
    row["split"] = bool(res.segmentation.split)
    row["segmenter"] = res.segmentation.method
    labelled = [g["kind"] for g in photo["garments"] if g["kind"] != "other"]
    first = next(iter(preds.values()))
    for name, p in preds.items():
        classes = []
        for g in res.garments:  # every garment the segmenter found, outermost first
            query = PredictInput(canonical=res.canonical.image, canonical_mask=g.canonical_mask,
                                 canonical_landmarks=res.canonical.target_landmarks, photo=res.image,
                                 photo_mask=g.mask, photo_landmarks=res.pose.landmarks, pose=res.pose)
            classes.append((g.prediction if p is first else p(query, res.body)).garment_class)
        found = sum(1 for k in set(labelled) if k in classes)
        row[name] = {"class": classes[0], "classes": classes, "kind_right": classes[0] in row["kinds"],
                     "main_right": photo["main"] in classes, "garments_found": found,
                     "garments_labelled": len(set(labelled))}
    row["seconds"] = time.perf_counter() - t0
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--predictors", default="transformer,retrieval")
    ap.add_argument("--model", type=Path, default=None)
    ap.add_argument("--compare", nargs="*", default=[], metavar="NAME=DIR")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    photos = json.loads((ROOT / "photos.json").read_text())
    preds = predictors(args.predictors.split(","), args.model, args.compare)
    rows = []
    for k, photo in enumerate(photos, 1):
        r = run_photo(photo, preds)
        rows.append(r)
        print(f"[{k}/{len(photos)}] {r['id']}: " + (f"refused ({r['refused'][:70]})" if "refused" in r else
              ", ".join(f"{n} {'+'.join(r[n]['classes'])}" for n in preds)) + f"  (labels {', '.join(r['kinds'])})", flush=True)
    n = len(rows)
    refused = [r for r in rows if "refused" in r]
    print(f"\n{n} photos, {len(refused)} refused by the pipeline:",
          dict(Counter(r["refused"].split(":")[0] for r in refused)))
    print("| predictor | kind right | main right | labelled garments found |\n| --- | --- | --- | --- |")
    summary = {"photos": n, "refused": len(refused), "predictors": {}}
    for name in preds:
        kind = sum(r[name]["kind_right"] for r in rows if name in r)
        main_ = sum(r[name]["main_right"] for r in rows if name in r)
        labelled = sum(len({g["kind"] for g in p["garments"] if g["kind"] != "other"}) for p in photos)
        found = sum(r[name]["garments_found"] for r in rows if name in r)
        summary["predictors"][name] = {"kind_right": kind / n, "main_right": main_ / n,
                                       "garments_found": found / labelled,
                                       "classes": dict(Counter(r[name]["class"] for r in rows if name in r))}
        print(f"| {name} | {kind}/{n} ({kind / n:.0%}) | {main_}/{n} ({main_ / n:.0%}) | {found}/{labelled} "
              f"({found / labelled:.0%}) |")
    if args.json:
        args.json.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
