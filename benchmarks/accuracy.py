"""The tables of docs/accuracy.md: every predictor, and the paper's ablations, on the
same split of a generated dataset (dwnb.predict.evaluate, METRICS.md's metrics).

    python benchmarks/accuracy.py --data DIR --model DIR [--ablations DIR] [--splits test,val]
        [--inputs truth,estimated] [--no-baselines] [--projections] [--compare NAME=DIR ...]
        [--chamfer N] [--canonical offline,none,true] [--json FILE]

--model is the transformer to compare with the baselines (default the shipped one);
--compare NAME=DIR ... adds other transformers (the previous model) to the same tables;
--ablations a folder holding abl_full, abl_no_canonical, abl_no_pose, abl_no_fusion
(each a `dwnb train` output, trained for the same steps: `dwnb train --ablation ...`).
Retrieval indexes the dataset's training split; majority answers its most common class.
--canonical (truth inputs) also scores every predictor with the canonical stream from
another source: none (zeros) or the sample's true canonical render (an upper bound).
--chamfer N drapes each predictor's prediction for the first view of up to N garments
(design x garment) of the split on that sample's body and gives the Chamfer distance to
the true drape (METRICS.md: symmetric mean squared distance in m^2, as the paper's CD
column, over the draped ones; "draped/tried" beside it).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

KEYS = ("answered", "class_accuracy", "panel_accuracy", "edge_accuracy", "shape_l2", "f_shape_l2",
        "translation_l2", "stitch_precision", "stitch_recall")
HEAD = "| predictor | examples | answered | class acc | panel acc | edge acc | shape L2 | F-shape L2 | " \
       "trans L2 | stitch P | stitch R | CD (m^2) |"


def fmt(key: str, v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if key in ("shape_l2", "f_shape_l2", "translation_l2"):
        return f"{v:.2f}"
    return f"{v:.1%}" if key != "answered" else f"{v:.0%}"


def row(name: str, m: dict, chamfer: dict | None = None) -> str:
    cd = "-"
    if chamfer and chamfer.get("designs"):
        v = chamfer.get("chamfer_distance", float("nan"))
        cd = (f"{v:.5f}" if not math.isnan(v) else "-") + f" ({chamfer['draped']}/{chamfer['designs']})"
    return f"| {name} | {m.get('examples', 0)} | " + " | ".join(fmt(k, m.get(k)) for k in KEYS) + f" | {cd} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, required=True)
    ap.add_argument("--model", type=Path, default=None)
    ap.add_argument("--ablations", type=Path, default=None)
    ap.add_argument("--no-baselines", action="store_true", help="transformers only (no retrieval, no majority)")
    ap.add_argument("--projections", action="store_true",
                    help="also the transformer with its predictions projected always and never")
    ap.add_argument("--compare", nargs="*", default=[], metavar="NAME=DIR",
                    help="more transformers in the same tables (e.g. the previous model)")
    ap.add_argument("--splits", default="test,val")
    ap.add_argument("--inputs", default="truth")
    ap.add_argument("--chamfer", type=int, default=0, metavar="N",
                    help="drape the predictions of up to N garments of the split for the Chamfer distance")
    ap.add_argument("--canonical", default="offline",
                    help="truth inputs' canonical stream, comma-separated: offline (the pipeline's), none, true")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    from dwnb.predict.evaluate import evaluate, examples, make_predictor

    runs: list[tuple[str, object]] = [("transformer", make_predictor("transformer", model=args.model))]
    if not args.no_baselines:
        runs += [("retrieval", make_predictor("retrieval", dataset=args.data)),
                 ("majority", make_predictor("majority", dataset=args.data))]
    if args.projections:
        for mode in ("never", "always"):
            runs.append((f"transformer, projection {mode}", make_predictor("transformer", model=args.model, project=mode)))
    for item in args.compare:
        name, _, folder = item.partition("=")
        runs.append((f"transformer: {name}", make_predictor("transformer", model=Path(folder))))
    if args.ablations:
        for name in ("full", "no_canonical", "no_pose", "no_fusion"):
            folder = args.ablations / f"abl_{name}"
            if folder.is_dir():
                runs.append((f"ablation: {name}", make_predictor("transformer", model=folder)))
    out: dict = {}
    for inputs in args.inputs.split(","):
        for split in args.splits.split(","):
            print(f"\n### {split} split, {inputs} inputs\n\n{HEAD}\n|" + " --- |" * (len(KEYS) + 3))
            sources = args.canonical.split(",") if inputs == "truth" else ["offline"]
            for source in sources:
                # the same inputs for every predictor
                prepared = list(examples(args.data, split, inputs, canonical=source))
                for name, predictor in runs:
                    if inputs == "estimated" and name.startswith("ablation"):
                        continue
                    label = name if source == "offline" else f"{name} (canonical: {source})"
                    r = evaluate(args.data, predictor, split=split, inputs=inputs, prepared=prepared,
                                 chamfer_designs=args.chamfer if source == "offline" else 0)
                    out[f"{inputs}/{split}/{label}"] = r
                    print(row(label, r["overall"], r["chamfer"]), flush=True)
            for name in [n for n in ("transformer", "retrieval") if f"{inputs}/{split}/{n}" in out]:
                print(f"\nper class, {name}:\n\n" + HEAD.replace("predictor", "class") + "\n|" + " --- |" * (len(KEYS) + 3))
                for k, m in out[f"{inputs}/{split}/{name}"]["per_class"].items():
                    print(row(k, m))
    if args.json:
        args.json.write_text(json.dumps(out, indent=1, default=str))


if __name__ == "__main__":
    main()
