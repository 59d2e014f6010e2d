"""`dwnb run IMAGE --out DIR`: the whole pipeline on one photo; `dwnb run FOLDER --out DIR`:
on every photo of a folder (dwnb.batch), locally or on Ray."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from dwnb.batch import CANONICALISERS, BatchOptions


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("run", help="photo -> sewing pattern and draped garment (the whole pipeline, offline by "
                                   "default); a folder of photos -> one output folder each and a summary")
    p.add_argument("image", type=Path, metavar="IMAGE_OR_FOLDER",
                   help="photo of a dressed person (PNG, JPEG, ...), or a folder of them")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.add_argument("--canonicaliser", choices=CANONICALISERS, default="offline",
                   help="offline pose-driven warp (default), or a hosted image model configured by environment "
                        "variables (docs/pipeline.md)")
    p.add_argument("--max-edge", type=float, default=6.0, metavar="CM", help="drape mesh resolution (default 6 cm)")
    p.add_argument("--no-drape", action="store_true", help="stop after the pattern (no cloth simulation)")
    p.add_argument("--no-texture", action="store_true", help="do not bake the photo's fabric into the pattern")
    p.add_argument("--texels-per-cm", type=float, default=5.0, metavar="N",
                   help="the texture's resolution on the pattern (default 5: 2 mm texels, finer than a photo's "
                        "pixel on the cloth; docs/texture.md)")
    p.add_argument("--predictor", choices=("transformer", "retrieval"), default=None,
                   help="the fusion transformer (default, where its model is installed) or the retrieval baseline")
    p.add_argument("--model", type=Path, default=None, metavar="DIR",
                   help="the transformer's folder (dwnb train --out; default the shipped model)")
    p.add_argument("--index", type=Path, default=None, help="retrieval index (default: the one shipped with dwnb)")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="a folder: photos run at once, in local processes or Ray workers (default 1)")
    p.add_argument("--ray", default=None, metavar="auto|ADDRESS",
                   help="a folder: each photo a Ray task, on a local cluster of --workers CPUs (auto) or the "
                        "cluster at ADDRESS")
    p.set_defaults(func=run)


def _options(args: argparse.Namespace) -> BatchOptions:
    return BatchOptions(canonicaliser=args.canonicaliser, max_edge=args.max_edge, drape=not args.no_drape,
                        texture=not args.no_texture, texels_per_cm=args.texels_per_cm, predictor=args.predictor,
                        model=str(args.model) if args.model else None, index=str(args.index) if args.index else None)


def run_folder(args: argparse.Namespace) -> int:
    """Every photo of the folder; exit 0 when all are done, 1 when some failed (see the summary)."""
    from dwnb.batch import print_progress
    from dwnb.batch import run_folder as run_all

    summary = run_all(args.image, args.out, _options(args), workers=args.workers, ray=args.ray,
                      progress=print_progress)
    s = summary.to_dict()
    rate = f", {s['photos_per_minute']:.2f} photos per minute" if s["photos_per_minute"] else ""
    print(f"{s['photos']} photos: {s['ok']} done, {s['failed']} failed ({s['skipped']} done before, skipped); "
          f"{s['seconds']:.1f} s{rate}; summary: {args.out / 'summary.json'}, {args.out / 'summary.csv'}")
    return 0 if summary.failed == 0 else 1


def run(args: argparse.Namespace) -> int:
    from dwnb.batch import build_pipeline

    if args.workers < 1:
        raise ValueError(f"--workers: must be at least 1, got {args.workers}")
    if args.image.is_dir():
        return run_folder(args)
    if args.workers != 1 or args.ray is not None:
        raise ValueError("--workers and --ray are for a folder of photos")
    if not args.image.is_file():
        raise ValueError(f"{args.image}: no such file or folder")
    pipe = build_pipeline(_options(args))
    start = time.perf_counter()
    tty = sys.stderr.isatty()

    def progress(stage, k, n):
        line = f"[{time.perf_counter() - start:6.1f} s] {stage} {k}/{n}"
        print("\r" + line + "\033[K" if tty else line, end="" if tty else "\n", file=sys.stderr, flush=True)

    result = pipe.run(args.image, progress=progress)
    if tty:
        print(file=sys.stderr)
    files = result.save(args.out)
    p = result.prediction
    conf = p.info.get("confidence", {}).get("mean_token_probability")
    print(f"{args.image.name}: {p.method}: {p.garment_class} ({p.pattern.name}, "
          + (f"confidence {conf:.2f}" if conf is not None else f"scale {p.scale:.3f}") + "); "
          f"total {result.total_seconds:.1f} s (" +
          ", ".join(f"{k} {v:.1f} s" for k, v in result.seconds.items()) + ")")
    if result.drape is not None:
        r = result.drape.report
        print(f"drape: {r.vertices} vertices, {r.frames} steps, intersecting pairs {r.intersecting_pairs}, "
              f"min distance {r.min_distance * 1000:.2f} mm, on body {r.on_body}")
    for k, g in enumerate(result.garments):
        if g.texture is not None:
            t = g.texture
            print(f"texture {k}: {100 * t.seen_share:.0f}% of the pattern seen in the photo, the rest filled "
                  f"({', '.join(sorted(set(t.fills.values())))}); {t.stats['seconds']['total']:.1f} s")
    for stage, msg in result.errors.items():
        print(f"warning: {stage} failed: {msg}", file=sys.stderr)
    print(f"wrote {args.out}/: " + ", ".join(files))
    return 0
