"""`dwnb train-segmenter --data DIR --out MODEL_DIR`: the garment segmenter, from a dataset."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("train-segmenter", help="train the garment segmenter on a generated dataset (resumable)")
    p.add_argument("--data", type=Path, required=True, metavar="DIR", help="dataset (dwnb dataset generate, layout 2)")
    p.add_argument("--out", type=Path, required=True, metavar="MODEL_DIR")
    p.add_argument("--steps", type=int, default=None, help="optimiser steps (default 1500)")
    p.add_argument("--batch-size", type=int, default=None)
    p.add_argument("--lr", type=float, default=None)
    p.add_argument("--val-every", type=int, default=None)
    p.add_argument("--size", type=int, default=None, help="the network's square input side in pixels (default 256)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import dataclasses

    from dwnb.segment.model import SegConfig
    from dwnb.segment.train import SegTrainConfig, train_segmenter

    given = {"steps": args.steps, "batch_size": args.batch_size, "lr": args.lr, "val_every": args.val_every}
    model = SegConfig() if args.size is None else dataclasses.replace(SegConfig(), size=args.size)
    if model.size % 32:
        raise ValueError(f"--size: a multiple of 32 (the encoder's stride), got {model.size}")
    tc = SegTrainConfig(seed=args.seed, threads=args.threads, model=model,
                        **{k: v for k, v in given.items() if v is not None})
    metrics = train_segmenter(args.data, args.out, tc, progress=lambda line: print(line, file=sys.stderr, flush=True))
    print(f"{args.out}: step {metrics.get('step')}, mean garment IoU {metrics.get('mean_garment_iou', float('nan')):.3f} "
          "(validation)")
    return 0
