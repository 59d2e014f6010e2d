"""The texture stage's time and accuracy against its resolution (texels per cm), in one
run on the same photos: per resolution the stage's wall and CPU seconds per garment
(atlas, bake, fill), the atlas size, and the colour errors of benchmarks/texture.py.

    .venv/bin/python benchmarks/texture_speed.py ~/dwnb-data/train --samples 4 --resolutions 5 7.5 10 15
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import texture as bench  # noqa: E402  (benchmarks/texture.py)


def main(argv: list[str] | None = None) -> int:
    from dwnb.texture import PhotoTexturer

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", type=Path)
    ap.add_argument("--samples", type=int, default=4)
    ap.add_argument("--resolutions", type=float, nargs="+", default=[5.0, 7.5, 10.0, 15.0])
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    folders = sorted(p.parent for p in args.dataset.glob("samples/*/*/meta.json"))[:args.samples]
    out = {"load_average": [round(x, 2) for x in os.getloadavg()], "samples": [f.name for f in folders],
           "resolutions": {}}
    for tpc in args.resolutions:
        texturer = PhotoTexturer(texels_per_cm=tpc)
        c0, t0 = time.process_time(), time.perf_counter()
        rows = []
        for f in folders:
            rows += [r for r in bench.measure_sample(f, texturer, limit_views=1) if "error" not in r]
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        s = bench.summarise(rows)["all"]
        out["resolutions"][str(tpc)] = {
            "garment_photos": len(rows),
            "stage_seconds_mean": s.get("seconds"), "stage_seconds_median": s.get("seconds_median"),
            "benchmark_cpu_seconds": round(cpu, 1), "benchmark_wall_seconds": round(wall, 1),
            "de_seen": s.get("de_seen"), "de_seen_photo_resolution": s.get("de_seen_photo_resolution"),
            "de_filled": s.get("de_filled"), "held_out_baked": s.get("held_out_baked")}
        print(json.dumps({tpc: out["resolutions"][str(tpc)]}), file=sys.stderr, flush=True)
    print(json.dumps(out, indent=1))
    if args.out:
        args.out.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
