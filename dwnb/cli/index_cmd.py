"""`dwnb index build DATASET --out FILE`: the retrieval baseline's index of a dataset's split."""
from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from dwnb.predict.retrieval import DEFAULT_INDEX

    p = sub.add_parser("index", help="build the retrieval baseline's index from a generated dataset")
    isub = p.add_subparsers(dest="index_command", metavar="ACTION")
    isub.required = True
    b = isub.add_parser("build", help="index one split of a dataset made by the 'draped' worker")
    b.add_argument("dataset", help="dataset folder (dwnb dataset generate --worker draped)")
    b.add_argument("--out", default=str(DEFAULT_INDEX), help=f"index file (default {DEFAULT_INDEX})")
    b.add_argument("--split", default="train", help="which split to index (default train)")
    b.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dwnb.predict.retrieval import build_index

    def bar(done: int, total: int) -> None:
        print(f"\rindexing {done}/{total}", end="\n" if done == total else "", file=sys.stderr, flush=True)

    index = build_index(args.dataset, split=args.split, progress=bar)
    path = index.save(args.out)
    print(f"{path}: {len(index)} samples of {len(set(index.classes))} classes")
    return 0
