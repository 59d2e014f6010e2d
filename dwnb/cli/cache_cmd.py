"""`dwnb cache`: build anny's body-model cache once per machine (a no-op when present)."""
from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("cache", help="build anny's body-model cache (once per machine; minutes)")
    p.add_argument("--clear", action="store_true", help="delete the cache first")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dwnb.body.cache import anny_cache_present, clear_anny_cache, ensure_anny_cache

    if args.clear:
        clear_anny_cache()
    present = anny_cache_present()
    folder = ensure_anny_cache()
    if present:
        print(f"dwnb: anny cache present in {folder}")
    return 0
