"""An outfit through the pipeline's drape stage: a top over a bottom on the bundled
photo's fitted body (docs/benchmarks.md, "Outfits").

    python benchmarks/outfit_drape.py [TOP_CLASS BOTTOM_CLASS] [--out DIR]

The photo's garment is split at the hips into two garments (a stand-in segmenter, so
that the figure does not depend on the segmenter's classes), and each is answered with
its class's template sized to the fitted body (`size_to_body`, as the predictors do);
`Pipeline.default()`'s drape stage then drapes them together, the bottom first. Prints
the stage times and the drape report (intersections between the layers and with the
body: the exact test; whether both are still on the body).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def split_at_the_hips(image, pose):
    from dwnb.segment.offline import segment

    seg = segment(image, pose)
    hip = int(0.5 * (pose.landmarks[23, 1] + pose.landmarks[24, 1]))
    top, bottom = seg.garment.copy(), seg.garment.copy()
    top[hip:], bottom[:hip] = False, False
    return dataclasses.replace(seg, garments=(("upper", top), ("lower", bottom)), method="split at the hips")


class Templates:
    """The top's class above the hips, the bottom's below: its template, sized to the body."""

    name = "templates"

    def __init__(self, top: str, bottom: str):
        self.top, self.bottom = top, bottom

    def __call__(self, query, body=None):
        from dwnb.pattern.templates import load_template
        from dwnb.predict.transformer import _size
        from dwnb.stages import PatternPrediction

        rows = np.nonzero(query.photo_mask.any(axis=1))[0]
        hip = 0.5 * (query.photo_landmarks[23, 1] + query.photo_landmarks[24, 1])
        k = self.top if rows.mean() < hip else self.bottom
        pattern, record = _size(load_template(k), body)
        pattern.name = k
        return PatternPrediction(pattern, k, "template", scale=float(record.get("scale", 1.0)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("classes", nargs="*", default=["tee", "wb_pants_straight"])
    ap.add_argument("--out", type=Path, default=None, help="also save the run (patterns, outfit GLB, report)")
    args = ap.parse_args()
    import dwnb

    top, bottom = (args.classes + ["tee", "wb_pants_straight"])[:2]
    t0 = time.perf_counter()
    res = dwnb.Pipeline(segmenter=split_at_the_hips, predictor=Templates(top, bottom)).run(
        ROOT / "dwnb" / "data" / "demo" / "person.png")
    rep = res.report()
    keys = ("intersecting_pairs", "min_distance", "on_body", "newton_iterations", "vertices", "garments", "wall_time")
    print(json.dumps({"seconds": rep["seconds"], "errors": rep["errors"],
                      "garments": [{"class": g["prediction"]["class"], "layer": g["layer"],
                                    "draped_with_the_others": g["draped_with_the_others"]} for g in rep["garments"]],
                      "drape": {k: rep["drape"][k] for k in keys} if rep["drape"] else None,
                      "total_seconds": round(time.perf_counter() - t0, 1)}, indent=1))
    if args.out:
        res.save(args.out)


if __name__ == "__main__":
    main()
