"""`dwnb eval --data DIR`: METRICS.md's metrics of a predictor on a generated dataset."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

_COLUMNS = (("answered", "answered", "{:.0%}"), ("class_accuracy", "class acc", "{:.1%}"),
            ("panel_accuracy", "panel acc", "{:.1%}"), ("edge_accuracy", "edge acc", "{:.1%}"),
            ("shape_l2", "shape L2", "{:.2f}"), ("f_shape_l2", "F-shape L2", "{:.2f}"),
            ("rotation_l2", "rot L2", "{:.3f}"), ("translation_l2", "trans L2", "{:.2f}"),
            ("stitch_precision", "stitch P", "{:.1%}"), ("stitch_recall", "stitch R", "{:.1%}"))


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from dwnb.predict.evaluate import PREDICTORS

    p = sub.add_parser("eval", help="measure a predictor on a generated dataset's split (METRICS.md)")
    p.add_argument("--data", type=Path, required=True, metavar="DIR", help="dataset (dwnb dataset generate, layout 2)")
    p.add_argument("--split", default="test", choices=("test", "val", "train", "all"))
    p.add_argument("--predictor", default="transformer", choices=PREDICTORS)
    p.add_argument("--project", choices=("auto", "always", "never"), default="auto",
                   help="transformer: project predictions onto the class's design space (default auto: where "
                        "their seams do not match as the class's do)")
    p.add_argument("--model", type=Path, default=None, metavar="DIR",
                   help="the transformer's folder (dwnb train --out; default the shipped model)")
    p.add_argument("--train-data", type=Path, default=None, metavar="DIR",
                   help="where retrieval's index and majority's class counts come from (its training split; "
                        "default --data)")
    p.add_argument("--inputs", default="truth", choices=("truth", "estimated"),
                   help="truth: true pose (with landmark noise) and mask; estimated: mediapipe, the fit and the "
                        "segmenter, as a photo gets")
    p.add_argument("--views", type=int, default=None, help="at most this many views per design (default all)")
    p.add_argument("--designs", type=int, default=None, help="at most this many designs (default all)")
    p.add_argument("--chamfer", type=int, default=0, metavar="N",
                   help="drape the predictions of N designs (one view each) for the Chamfer distance (minutes each)")
    p.add_argument("--json", type=Path, default=None, metavar="FILE", help="also write the figures as JSON")
    p.set_defaults(func=run)


def _row(name: str, m: dict) -> str:
    cells = []
    for key, _, fmt in _COLUMNS:
        v = m.get(key)
        cells.append("-" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v))
    return f"| {name} | {m.get('examples', 0)} | " + " | ".join(cells) + " |"


def table(result: dict) -> str:
    """The figures of ``dwnb.predict.evaluate.evaluate`` as a Markdown table, overall first."""
    head = "| class | examples | " + " | ".join(c[1] for c in _COLUMNS) + " |"
    lines = [head, "|" + " --- |" * (len(_COLUMNS) + 2), _row("**all**", result["overall"])]
    lines += [_row(k, v) for k, v in result["per_class"].items()]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from dwnb.predict.evaluate import evaluate, make_predictor

    if args.predictor != "transformer" and args.model is not None:
        raise ValueError("--model: only the transformer predictor takes a model folder")
    predictor = make_predictor(args.predictor, dataset=args.train_data or args.data, model=args.model,
                               project=args.project)

    def bar(n: int, sample_id: str) -> None:
        if sys.stderr.isatty():
            print(f"\reval: {n} examples ({sample_id})\033[K", end="", file=sys.stderr, flush=True)

    result = evaluate(args.data, predictor, split=args.split, inputs=args.inputs, views=args.views,
                      designs=args.designs, chamfer_designs=args.chamfer, progress=bar)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    print(f"{args.predictor} on {args.data} ({args.split} split, {args.inputs} inputs): "
          f"{result['overall']['examples']} examples, {result['seconds_per_prediction']:.2f} s per prediction")
    print(table(result))
    c = result["chamfer"]
    if c["designs"]:
        print(f"Chamfer distance (drapes of {c['draped']} of {c['designs']} designs): {c['chamfer_distance']:.5f} m^2")
    if result["refusals"]:
        print(f"{len(result['refusals'])} refused, e.g. {result['refusals'][0]['why']}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1, default=str))
        print(f"wrote {args.json}")
    return 0
