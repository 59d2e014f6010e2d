"""`dwnb run IMAGE --out DIR`: the whole pipeline on one photo."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

CANONICALISERS = ("offline", "gemini", "openai")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("run", help="photo -> sewing pattern and draped garment (the whole pipeline, offline by default)")
    p.add_argument("image", type=Path, help="photo of a dressed person (PNG, JPEG, ...)")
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
    p.set_defaults(func=run)


def _canonicaliser(name: str):
    if name == "offline":
        return None
    from dwnb.canonicalise import GeminiCanonicaliser, OpenAICanonicaliser

    return GeminiCanonicaliser() if name == "gemini" else OpenAICanonicaliser()


def _predictor(args: argparse.Namespace):
    """The predict stage the options name (None: the pipeline's default)."""
    name = args.predictor or ("retrieval" if args.index else "transformer" if args.model else None)
    if args.index and name == "transformer":
        raise ValueError("--index: only the retrieval predictor takes an index")
    if args.model and name == "retrieval":
        raise ValueError("--model: only the transformer predictor takes a model folder")
    if name == "retrieval":
        from dwnb.predict.retrieval import RetrievalPredictor

        return RetrievalPredictor(args.index)
    if name == "transformer":
        from dwnb.predict.transformer import TransformerPredictor

        return TransformerPredictor(args.model)
    return None


def run(args: argparse.Namespace) -> int:
    from dwnb.drape import DrapeConfig
    from dwnb.pipeline import Pipeline
    from dwnb.texture import PhotoTexturer

    if not args.image.is_file():
        raise ValueError(f"{args.image}: no such file")
    pipe = Pipeline(canonicaliser=_canonicaliser(args.canonicaliser), predictor=_predictor(args),
                    drape_config=DrapeConfig(max_edge=args.max_edge, max_settle_steps=15, allow_partial_pose=True),
                    drape=not args.no_drape, texture=not args.no_texture,
                    texturer=PhotoTexturer(texels_per_cm=args.texels_per_cm))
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
