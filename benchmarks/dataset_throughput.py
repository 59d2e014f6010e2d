"""Dataset stage throughput: samples per minute per core for each stage of the draped
worker (sample, mesh, drape, re-pose, render), and the CPU-hours 25,000 samples with
10 views would take.

    python benchmarks/dataset_throughput.py DATASET_DIR [--designs 24] [--sized]

Sampling and meshing are timed here (``--designs`` designs spread over the classes, at
the dataset's max edge); drape, re-pose and render times come from the finished
samples' meta.json (each sample ran in one worker process on one core). Failed samples
(failures.jsonl) cost time too: their share is reported. ``--sized``: only the samples
made by a generator that sizes designs to the body (meta.json has ``sizing``).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset", type=Path)
    ap.add_argument("--designs", type=int, default=24)
    ap.add_argument("--sized", action="store_true", help="only samples whose meta.json has 'sizing'")
    args = ap.parse_args(argv)

    from dwnb.dataset.generate import finished_samples
    from dwnb.mesh.garment import mesh_pattern
    from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template, sample_design

    root = args.dataset
    manifest = json.loads((root / "manifest.json").read_text())
    runs = manifest.get("runs") or [manifest]
    max_edge = float(runs[-1].get("settings", {}).get("max_edge", 2.0))
    rows = finished_samples(root)
    metas = [json.loads((root / r["path"] / "meta.json").read_text()) for r in rows]
    keep = [("stage_seconds" in m) and (not args.sized or "sizing" in m) for m in metas]
    rows = [r for r, k in zip(rows, keep) if k]
    metas = [m for m, k in zip(metas, keep) if k]
    if not metas:
        raise SystemExit(f"{root}: no finished draped samples")
    failures = (root / "failures.jsonl").read_text().splitlines() if (root / "failures.jsonl").is_file() else []

    t_sample, t_mesh = [], []
    for k in range(args.designs):
        cls = list(TEMPLATE_CLASSES)[k % len(TEMPLATE_CLASSES)]
        t0 = time.perf_counter()
        d = sample_design(load_template(cls), np.random.default_rng(1000 + k))
        t1 = time.perf_counter()
        mesh_pattern(d.pattern, max_edge=max_edge)
        t2 = time.perf_counter()
        t_sample.append(t1 - t0)
        t_mesh.append(t2 - t1)

    views = [len(m.get("views", [])) for m in metas]
    stage = {"sample": np.mean(t_sample), "mesh": np.mean(t_mesh),
             "drape (T-pose)": np.mean([m["stage_seconds"]["drape_tpose"] for m in metas]),
             "re-pose": np.mean([m["stage_seconds"]["repose"] for m in metas]),
             "render (canonical + views)": np.mean([m["stage_seconds"]["render_canonical"] + m["stage_seconds"]["render_views"]
                                                    for m in metas])}
    per_view_render = np.mean([m["stage_seconds"]["render_views"] / max(len(m["views"]), 1) for m in metas])
    whole = np.mean([r["seconds"] for r in rows])
    reposed = sum(1 for m in metas if not m["drape"].get("repose_error"))
    by_class = defaultdict(list)
    for r in rows:
        by_class[r["class"]].append(r["seconds"])
    print(f"{root}: {len(metas)} finished samples ({np.mean(views):.1f} views each, max edge {max_edge} cm), "
          f"{len(failures)} failed; re-posed by simulation: {reposed}/{len(metas)}")
    print(f"{'stage':28s} {'s / sample':>11s} {'samples / min / core':>21s}")
    for name, sec in stage.items():
        print(f"{name:28s} {sec:11.2f} {60 / sec if sec > 0 else float('inf'):21.1f}")
    print(f"{'whole sample (worker)':28s} {whole:11.2f} {60 / whole:21.2f}")
    ten = whole - stage["render (canonical + views)"] + np.mean([m["stage_seconds"]["render_canonical"] for m in metas]) \
        + 10 * per_view_render
    print(f"with 10 views: {ten:.1f} CPU-s per sample (target 15); 25,000 samples: {25_000 * ten / 3600:.0f} CPU-hours")
    sized = [m["sizing"] for m in metas if "sizing" in m]
    if sized:
        ups = defaultdict(int)
        for z in sized:
            ups[z["size_up"]] += 1
        print("sizes that sewed: " + ", ".join(f"x{u:g}: {n}" for u, n in sorted(ups.items())) +
              f"; waistbands lengthened in {sum(1 for z in sized if z['waistband_factor'] != 1.0)}")
    print("per class (s / sample): " + ", ".join(f"{c} {np.mean(v):.0f} (n={len(v)})"
                                                 for c, v in sorted(by_class.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
