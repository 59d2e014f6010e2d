"""`dwnb dataset generate|stats|show`: make and inspect training data."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("dataset", help="generate or inspect a dataset of sampled, meshed garments")
    psub = p.add_subparsers(dest="dataset_command", metavar="ACTION")
    psub.required = True
    g = psub.add_parser("generate", help="sample designs of the 12 garment classes and make their files")
    g.add_argument("--classes", default="all", help="'all' or a comma-separated list of classes")
    g.add_argument("--n", type=int, default=10, help="designs per class")
    g.add_argument("--views", type=int, default=5, help="photos per pose (draped worker; the pattern worker makes none)")
    g.add_argument("--poses", type=int, default=None, help="poses per design beside the T-pose drape (draped worker, "
                   "default 4)")
    g.add_argument("--outfit-share", type=float, default=None,
                   help="fraction of samples worn as outfits (draped worker, default 0.5)")
    g.add_argument("--out", type=Path, required=True, metavar="DIR")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--ray", default=None, metavar="auto|ADDRESS",
                   help="run on a local Ray cluster ('auto') or an existing one (its address)")
    g.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    g.add_argument("--retries", type=int, default=2)
    g.add_argument("--retry-failed", action="store_true",
                   help="also redo samples an earlier run recorded as failed (skipped by default)")
    g.add_argument("--worker", default="pattern", choices=("pattern", "draped"),
                   help="what each sample holds: pattern (design, drawing, flat mesh) or draped (also the drape "
                        "of the design, or an outfit around it, on a random body, its canonical views, --poses poses "
                        "and --views photos of each; about a minute per sample)")
    g.add_argument("--max-edge", type=float, default=None, metavar="CM",
                   help="mesh size (default: 2 for the pattern worker, 6 for the draped one)")
    g.add_argument("--image-size", type=int, default=None, metavar="PX",
                   help="photo height (draped worker, default 256)")
    g.set_defaults(func=run_generate)
    s = psub.add_parser("stats", help="counts per class and split, failures and timings")
    s.add_argument("dir", type=Path)
    s.add_argument("--json", action="store_true", help="print the statistics as JSON")
    s.set_defaults(func=run_stats)
    v = psub.add_parser("show", help="a contact sheet of random finished samples' views, captioned")
    v.add_argument("dir", type=Path)
    v.add_argument("--n", type=int, default=24, help="views on the sheet")
    v.add_argument("--seed", type=int, default=0, help="picks the samples and views")
    v.add_argument("--out", type=Path, default=Path("sheet.png"), help="the image to write (.png or .jpg)")
    v.add_argument("--split", default=None, choices=("train", "val", "test"), help="only this split's samples")
    v.add_argument("--masks", action="store_true", help="draw the garments' outlines over the views")
    v.set_defaults(func=run_show)


def run_generate(args: argparse.Namespace) -> int:
    from dwnb.dataset import generate

    classes = "all" if args.classes == "all" else [c.strip() for c in args.classes.split(",") if c.strip()]

    def progress(done, total, sample_id):
        end = "\n" if done == total or not sys.stderr.isatty() else ""
        print(f"\r[{done}/{total}] {sample_id}\033[K" if sys.stderr.isatty() else f"[{done}/{total}] {sample_id}",
              end=end, file=sys.stderr, flush=True)

    report = generate(args.out, classes=classes, n=args.n, views=args.views, seed=args.seed, workers=args.workers,
                      pool=args.ray, retries=args.retries, worker=args.worker,
                      settings=_settings(args), progress=progress,
                      retry_failed=args.retry_failed)
    print(f"{args.out}: made {report.made}, skipped {report.skipped} (done or failed before), failed {len(report.failed)}, "
          f"retries {report.retried}, {report.seconds:.1f} s")
    for sid, err in report.failed.items():
        print(f"  failed {sid}: {err}", file=sys.stderr)
    return 1 if report.failed else 0


def _settings(args: argparse.Namespace) -> dict:
    """The worker settings given on the command line (the rest keep the worker's defaults)."""
    given = {"max_edge": args.max_edge, "image_size": args.image_size, "poses": args.poses,
             "outfit_share": args.outfit_share}
    return {k: v for k, v in given.items() if v is not None}


def run_stats(args: argparse.Namespace) -> int:
    from dwnb.dataset import dataset_stats

    stats = dataset_stats(args.dir)
    if args.json:
        print(json.dumps(stats, indent=1))
        return 0
    print(f"{args.dir}: {stats['samples']} samples; splits {stats['splits']}")
    for c, counts in stats["classes"].items():
        rej = stats["design_rejections"].get(c, {})
        print(f"  {c:22s} {counts}  {stats['seconds_per_sample'][c]:.2f} s/sample  design rejections {rej}")
    if stats["failures"]:
        print(f"  {len(stats['failures'])} failed samples (see failures.jsonl)")
    return 0


def run_show(args: argparse.Namespace) -> int:
    from dwnb.dataset.contact import save_contact_sheet

    print(save_contact_sheet(args.dir, args.out, n=args.n, seed=args.seed, split=args.split, masks=args.masks))
    return 0
