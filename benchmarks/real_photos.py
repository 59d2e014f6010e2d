"""Garment kind on real photos: the pipeline (no drape) on every photo of
benchmarks/real_photos/ (photos.json: public photos with their licences, each garment
labelled with the nearest of the 12 classes), with each predictor on the same
segmented garment.

    python benchmarks/real_photos.py [--predictors transformer,retrieval] [--model DIR]
        [--compare NAME=DIR ...] [--json FILE]

A photo the pipeline refuses (no person found, too few landmarks, no garment) counts as
wrong for every predictor. The pipeline predicts one garment a photo today (the upper
garment where the segmenter splits the outfit, else the whole garment), so two scores:
"kind right" (the predicted class is one of the photo's labelled garments) and "main
right" (it is the photo's main garment: the lower garment, the dress or the jumpsuit).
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
    g = res.garments[0]
    query = PredictInput(canonical=res.canonical.image, canonical_mask=g.canonical_mask,
                         canonical_landmarks=res.canonical.target_landmarks, photo=res.image, photo_mask=g.mask,
                         photo_landmarks=res.pose.landmarks, pose=res.pose)
    row["split"] = bool(res.segmentation.split)
    for name, p in preds.items():
        pred = g.prediction if p is next(iter(preds.values())) else p(query, res.body)
        row[name] = {"class": pred.garment_class, "kind_right": pred.garment_class in row["kinds"],
                     "main_right": pred.garment_class == photo["main"],
                     "confidence": pred.info.get("confidence", {}).get("mean_token_probability")}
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
              ", ".join(f"{n} {r[n]['class']}" for n in preds)) + f"  (labels {', '.join(r['kinds'])})", flush=True)
    n = len(rows)
    refused = [r for r in rows if "refused" in r]
    print(f"\n{n} photos, {len(refused)} refused by the pipeline:",
          dict(Counter(r["refused"].split(":")[0] for r in refused)))
    print("| predictor | kind right | main right |\n| --- | --- | --- |")
    summary = {"photos": n, "refused": len(refused), "predictors": {}}
    for name in preds:
        kind = sum(r[name]["kind_right"] for r in rows if name in r)
        main_ = sum(r[name]["main_right"] for r in rows if name in r)
        summary["predictors"][name] = {"kind_right": kind / n, "main_right": main_ / n,
                                       "classes": dict(Counter(r[name]["class"] for r in rows if name in r))}
        print(f"| {name} | {kind}/{n} ({kind / n:.0%}) | {main_}/{n} ({main_ / n:.0%}) |")
    if args.json:
        args.json.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
