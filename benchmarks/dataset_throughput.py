"""Dataset throughput: CPU-seconds per design with all its images, split by stage, for
the draped worker (layout 2: an outfit or a garment, P poses, V photos per pose).

    python benchmarks/dataset_throughput.py DATASET_DIR
    python benchmarks/dataset_throughput.py --make 12 [--out DIR] [--seed 7]

With a dataset folder: the figures of its finished samples (each made in one worker
process; ``stage_cpu_seconds`` is that process's CPU time, solver threads included).
``--make N``: first makes N designs (round robin over the 12 classes, the worker's
defaults, one worker) into OUT, then reports on them. Target (issue 16): under 30
CPU-s per design for 20 images. The previous generator (layout 1) is given by its
recorded figure in docs/benchmarks.md ("Dataset (issue 7)"): 81.6 s per sample for one
pose and 2 views at 6 cm, 99.7% of it draping.

Also printed: per class the designs made and the failures by reason, the outfits'
share, how the poses were reached, and the images per design.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

TARGET_CPU_S = 30.0   # per design, 20 images
PREVIOUS = {"seconds_per_sample": 81.6, "images": 2, "poses": 1}  # layout 1, docs/benchmarks.md


def _reason(error: str) -> str:
    """A failure's reason, without its figures."""
    import re

    head = error.split(":", 2)
    text = ":".join(head[:2]) if len(head) > 2 else error
    return re.sub(r"[-+]?\d+(\.\d+)?", "#", text)[:90]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset", type=Path, nargs="?")
    ap.add_argument("--make", type=int, default=0, help="make this many designs first")
    ap.add_argument("--out", type=Path, default=None, help="where --make writes (default a temporary folder)")
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)

    from dwnb.dataset import generate
    from dwnb.dataset.generate import finished_samples
    from dwnb.pattern.templates import TEMPLATE_CLASSES

    root = args.dataset
    if args.make:
        root = args.out or Path(tempfile.mkdtemp(prefix="dwnb_throughput_"))
        classes = list(TEMPLATE_CLASSES)
        n = -(-args.make // len(classes))
        todo = [c for k in range(n) for c in classes][:args.make]
        for c in classes:  # one design at a time, so that --make N makes exactly N
            k = todo.count(c)
            if k:
                generate(root, classes=[c], n=k, views=5, seed=args.seed, workers=1, retries=0, worker="draped")
    if root is None:
        ap.error("give a dataset folder or --make N")
    rows = finished_samples(root)
    metas = [json.loads((root / r["path"] / "meta.json").read_text()) for r in rows]
    metas = [m for m in metas if m.get("layout") == 2]
    failures = [json.loads(l) for l in (root / "failures.jsonl").read_text().splitlines() if l.strip()] \
        if (root / "failures.jsonl").is_file() else []
    if not metas:
        raise SystemExit(f"{root}: no finished layout-2 draped samples")

    stages = sorted({k for m in metas for k in m["stage_cpu_seconds"]})
    cpu = {s: np.array([m["stage_cpu_seconds"].get(s, 0.0) for m in metas]) for s in stages}
    total = sum(cpu.values())
    images = np.array([len(m["views"]) for m in metas])
    poses = np.array([sum(1 for p in m["poses"] if "error" not in p) for m in metas])
    wanted = np.array([len(m["poses"]) for m in metas])
    print(f"{root}: {len(metas)} designs, {int(images.sum())} photos ({images.mean():.1f} per design, "
          f"{poses.mean():.2f} of {wanted.mean():.2f} poses reached), {len(failures)} failed designs")
    print(f"{'stage':24s} {'CPU-s / design':>15s} {'share':>7s}")
    for s in stages:
        print(f"{s:24s} {cpu[s].mean():15.2f} {cpu[s].sum() / total.sum():7.1%}")
    per20 = float(np.mean(total / np.maximum(images, 1) * 20))
    print(f"{'whole design':24s} {total.mean():15.2f}   (median {np.median(total):.1f}, max {total.max():.1f})")
    print(f"CPU-s per design for 20 images: {per20:.1f} (target {TARGET_CPU_S:g}: "
          f"{'met' if per20 < TARGET_CPU_S else f'not met, {per20 / TARGET_CPU_S:.2f}x over'})")
    prev20 = PREVIOUS["seconds_per_sample"] / PREVIOUS["images"] * 20
    print(f"previous generator (recorded): {PREVIOUS['seconds_per_sample']} s for {PREVIOUS['images']} images, "
          f"{prev20:.0f} s per 20 images at its rate; this one / previous per image: {per20 / prev20:.3f}")
    outfits = sum(1 for m in metas if len(m["garments"]) > 1)
    print(f"outfits: {outfits} of {len(metas)} ({outfits / len(metas):.0%}); garments per design "
          f"{np.mean([len(m['garments']) for m in metas]):.2f}")
    iters = [p["report"]["newton_iterations"] for m in metas for p in m["poses"] if "report" in p]
    print(f"poses: Newton iterations per pose mean {np.mean(iters):.0f}, T-pose drape "
          f"{np.mean([m['drape']['tpose']['newton_iterations'] for m in metas]):.0f}")
    made = Counter(m["class"] for m in metas)
    failed = defaultdict(Counter)
    for f in failures:
        failed[f["sample_id"].rsplit("_", 2)[0]][_reason(f["error"])] += 1
    print(f"{'class':22s} {'made':>5s} {'failed':>7s}  reasons")
    for c in TEMPLATE_CLASSES:
        nf = sum(failed[c].values())
        share = nf / max(made[c] + nf, 1)
        print(f"{c:22s} {made[c]:5d} {nf:7d}  {share:5.0%} " + "; ".join(f"{r} ({k})" for r, k in failed[c].items()))
    allf = sum(sum(v.values()) for v in failed.values())
    print(f"failed overall: {allf} of {allf + len(metas)} ({allf / max(allf + len(metas), 1):.1%}; target under 5%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
