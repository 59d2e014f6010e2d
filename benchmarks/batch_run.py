"""Photos per minute through `dwnb run FOLDER` (dwnb.batch): one process, local worker
processes and a local Ray cluster, on the same folder in one run.

    python benchmarks/batch_run.py [--photos 4] [--workers 2] [--no-drape] [--out DIR]

The folder holds copies of the bundled demo photos (the person and the outfit, in
turn), so every mode runs the same work. Each mode writes to a fresh output folder.
Prints per mode: photos per minute, the wall and CPU seconds per photo, the workers'
peak memory and the photos that failed; and the ratios to one process. The CPU count
and the pipeline's options are printed with them (machine-dependent: compare modes
within one run).
"""
from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "dwnb" / "data" / "demo"


def make_folder(folder: Path, n: int) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    sources = [DEMO / "person.png", DEMO / "outfit.jpg"]
    for i in range(n):
        src = sources[i % len(sources)]
        shutil.copyfile(src, folder / f"photo_{i:03d}{src.suffix}")


def run_mode(name: str, photos: Path, out: Path, options, workers: int, ray: str | None) -> dict:
    from dwnb.batch import run_folder

    t0 = time.perf_counter()
    summary = run_folder(photos, out, options, workers=workers, ray=ray)
    wall = time.perf_counter() - t0
    rows = summary.rows
    return {"mode": name, "photos": len(rows), "failed": summary.failed, "wall": wall,
            "per_minute": 60 * len(rows) / wall,
            "photo_seconds": sum(r.get("seconds", 0) for r in rows) / len(rows),
            "cpu_seconds": sum(r.get("cpu_seconds", 0) for r in rows) / len(rows),
            "peak_rss_mb": max(r.get("peak_rss_mb", 0) for r in rows)}


def main(argv: list[str] | None = None) -> int:
    from dwnb.batch import BatchOptions

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--photos", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-drape", action="store_true", help="the pattern stages only")
    ap.add_argument("--modes", default="local,processes,ray")
    ap.add_argument("--out", type=Path, default=None, help="keep the outputs here (default: a temporary folder)")
    args = ap.parse_args(argv)
    options = BatchOptions(drape=not args.no_drape, texture=not args.no_drape)
    root = args.out or Path(tempfile.mkdtemp(prefix="dwnb-batch-"))
    photos = root / "photos"
    make_folder(photos, args.photos)
    print(f"{args.photos} photos, {os.cpu_count()} CPUs, options {options}")
    results = []
    for mode in args.modes.split(","):
        workers, ray = {"local": (1, None), "processes": (args.workers, None), "ray": (args.workers, "auto")}[mode]
        r = run_mode(f"{mode} ({workers} worker{'s' * (workers > 1)})", photos, root / f"out_{mode}", options,
                     workers, ray)
        results.append(r)
        print(f"{r['mode']:22s} {r['per_minute']:6.2f} photos/min  wall {r['wall']:7.1f} s  "
              f"{r['photo_seconds']:6.1f} s and {r['cpu_seconds']:6.1f} CPU-s per photo  "
              f"peak {r['peak_rss_mb']:7.0f} MB  failed {r['failed']}", flush=True)
    base = results[0]["per_minute"]
    print("ratio to " + results[0]["mode"] + ": " + ", ".join(f"{r['mode']} x{r['per_minute'] / base:.2f}"
                                                             for r in results))
    if args.out is None:
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
