"""Loose Newton tolerance for the intermediate steps (issue 15): the NeuralTailor tee
draped twice on the default body, T-pose to walking, once with the strict tolerance
everywhere and once with ``DrapeConfig.intermediate_tolerance`` (sewing and pose steps)
loosened; the settle steps are strict in both.

    python benchmarks/drape_tolerance.py [--max-edge 2.0] [--loose 1e-2] [--pose walking]

Prints, per run, Newton iterations and factorisations per stage and the wall time, and
the settled garments' per-vertex distance (mean, 95th percentile, max) between the two
runs: the target is a mean under 2 mm and a 95th percentile under 5 mm.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def run(garment, pose: str, config) -> tuple:
    import dwnb
    from dwnb.core import cloth

    counts: dict = {}
    original = cloth.ClothSolver.step

    def counted(self, *a, **k):
        f = original(self, *a, **k)
        key = f"tol {self.newton_tolerance:g}"
        c = counts.setdefault(key, [0, 0, 0])
        c[0] += 1
        c[1] += f.newton_iterations
        c[2] += f.factorizations
        return f

    cloth.ClothSolver.step = counted
    t0 = time.perf_counter()
    try:
        result = dwnb.drape(garment, pose=pose, config=config)
    finally:
        cloth.ClothSolver.step = original
    return result, time.perf_counter() - t0, counts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-edge", type=float, default=2.0)
    ap.add_argument("--size", type=float, default=1.16)
    ap.add_argument("--pose", default="walking")
    ap.add_argument("--loose", type=float, default=1e-2, help="intermediate_tolerance of the loose run, m/s")
    args = ap.parse_args(argv)

    import dwnb

    pattern = dwnb.load_pattern(ROOT / "dwnb/data/patterns/neuraltailor/basic_tee/tee.json").scaled(args.size)
    garment = dwnb.mesh_pattern(pattern, max_edge=args.max_edge)
    base = dwnb.DrapeConfig(max_edge=args.max_edge)
    strict_tol = base.settings.newton_tolerance
    out = {}
    for name, tol in (("strict", strict_tol), ("loose", args.loose)):
        result, wall, counts = run(garment, args.pose, dataclasses.replace(base, intermediate_tolerance=tol))
        r = result.report
        out[name] = result
        print(f"{name:6s} intermediate tolerance {tol:g} m/s: wall {wall:.1f} s, {r.frames} frames, "
              f"{r.newton_iterations} Newton iterations, stages {r.stage_seconds}, "
              f"intersecting pairs {r.intersecting_pairs}, min distance {r.min_distance * 1000:.3f} mm")
        for key, (steps, its, facts) in counts.items():
            print(f"       steps at {key} m/s: {steps}, Newton iterations {its} ({its / max(steps, 1):.1f}/step), "
                  f"factorisations {facts}")
    d = np.linalg.norm(out["loose"].vertices - out["strict"].vertices, axis=1)
    print(f"settled garment, loose vs strict: mean {d.mean() * 1000:.2f} mm, 95th percentile "
          f"{np.percentile(d, 95) * 1000:.2f} mm, max {d.max() * 1000:.2f} mm over {len(d)} vertices "
          f"(targets: mean < 2 mm, 95th < 5 mm)")
    its = [out[k].report.newton_iterations for k in ("strict", "loose")]
    print(f"Newton iterations loose / strict: {its[1] / its[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
