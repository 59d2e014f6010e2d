"""Panel meshing: dwnb's CGAL mesher against Shewchuk's Triangle on the same boundaries.

For every bundled pattern, each panel's boundary is sampled exactly as
`dwnb.mesh_pattern` samples it (spacing <= max_edge / 2, seams matched). Both
meshers get that polygon with the same quality bounds: minimum angle 20 degrees,
boundary segments never split (Triangle's -Y), and a size bound: dwnb's is the
longest edge (max_edge); Triangle only bounds area, so it gets the area of an
equilateral triangle with side max_edge. One core, best of REPEATS runs.

    python benchmarks/mesh_vs_triangle.py [--max-edge 1.0] [--repeats 3]
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

try:
    import triangle
except ImportError:  # pragma: no cover
    sys.exit("this benchmark needs Shewchuk's Triangle: pip install triangle")

from dwnb import _core
from dwnb.mesh.garment import triangle_angles
from dwnb.pattern import load_pattern
from dwnb.mesh.sampling import edge_fractions

ROOT = Path(__file__).resolve().parents[1]


def boundaries(pattern, max_edge):
    fractions = edge_fractions(pattern, max_edge)
    for name, panel in pattern.panels.items():
        parts = [panel.sample_edge_at(i, fractions[(name, i)])[:-1] for i in range(len(panel.edges))]
        yield name, np.ascontiguousarray(np.concatenate(parts))


def best_of(fn, repeats):
    best, out = math.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def longest_edge(v, f):
    t = v[f]
    return float(np.linalg.norm(t - np.roll(t, 1, axis=1), axis=2).max())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-edge", type=float, default=1.0)
    ap.add_argument("--min-angle", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    area = math.sqrt(3) / 4 * args.max_edge**2
    opts = f"pq{args.min_angle}Ya{area:.6f}Q"

    # Triangle bounds area, not edge length: also find, per pattern, the largest area
    # bound (a fraction of the equilateral one) at which its longest edge is <= max_edge.
    factors = (1.0, 0.8, 0.65, 0.5, 0.4, 0.3, 0.25, 0.2)
    rows, matched = [], []
    for path in sorted((ROOT / "dwnb/data/patterns").rglob("*.json")):
        pattern = load_pattern(path)
        t_d = t_t = 0.0
        nv_d = nv_t = 0
        ang_d = ang_t = 180.0
        edge_d = edge_t = 0.0
        for _, b in boundaries(pattern, args.max_edge):
            seg = np.c_[np.arange(len(b)), (np.arange(len(b)) + 1) % len(b)]
            dt, (v, f) = best_of(lambda: _core.triangulate_panel(b, args.max_edge, args.min_angle), args.repeats)
            t_d += dt
            nv_d += len(v)
            ang_d = min(ang_d, float(triangle_angles(v, f).min()))
            edge_d = max(edge_d, longest_edge(v, f))
            dt, out = best_of(lambda: triangle.triangulate({"vertices": b, "segments": seg}, opts), args.repeats)
            t_t += dt
            v, f = out["vertices"], out["triangles"]
            nv_t += len(v)
            ang_t = min(ang_t, float(triangle_angles(v, f).min()))
            edge_t = max(edge_t, longest_edge(v, f))
        for factor in factors:
            t_m, nv_m, edge_m = 0.0, 0, 0.0
            for _, b in boundaries(pattern, args.max_edge):
                seg = np.c_[np.arange(len(b)), (np.arange(len(b)) + 1) % len(b)]
                o = f"pq{args.min_angle}Ya{area * factor:.6f}Q"
                dt, out = best_of(lambda: triangle.triangulate({"vertices": b, "segments": seg}, o), args.repeats)
                t_m += dt
                nv_m += len(out["vertices"])
                edge_m = max(edge_m, longest_edge(out["vertices"], out["triangles"]))
            if edge_m <= args.max_edge * (1 + 1e-9):
                break
        matched.append((factor, nv_m, t_m, edge_m))
        rows.append((path.relative_to(ROOT / "dwnb/data/patterns"), nv_d, t_d, ang_d, edge_d, nv_t, t_t, ang_t, edge_t))

    print(f"max edge {args.max_edge} cm, min angle {args.min_angle} deg, Triangle options '{opts}'")
    header = ("| pattern | dwnb vertices | dwnb s | dwnb min angle | dwnb max edge | Triangle vertices | "
              "Triangle s | Triangle min angle | Triangle max edge | time ratio dwnb/Triangle |")
    print(header)
    print("|" + "---|" * 10)
    for r in rows:
        name, nv_d, t_d, ang_d, edge_d, nv_t, t_t, ang_t, edge_t = r
        print(f"| {name} | {nv_d} | {t_d:.3f} | {ang_d:.1f} | {edge_d:.3f} | {nv_t} | {t_t:.3f} | {ang_t:.1f} | "
              f"{edge_t:.3f} | {t_d / t_t:.2f} |")
    td = sum(r[2] for r in rows)
    tt = sum(r[6] for r in rows)
    print(f"| **all {len(rows)} patterns** | {sum(r[1] for r in rows)} | {td:.3f} | {min(r[3] for r in rows):.1f} | "
          f"{max(r[4] for r in rows):.3f} | {sum(r[5] for r in rows)} | {tt:.3f} | {min(r[7] for r in rows):.1f} | "
          f"{max(r[8] for r in rows):.3f} | {td / tt:.2f} |")
    print("\nTriangle with the area bound shrunk until its longest edge is <= max edge as well:")
    print("| pattern | area factor | Triangle vertices | Triangle s | Triangle max edge | dwnb vertices | time ratio dwnb/Triangle |")
    print("|" + "---|" * 7)
    for r, m in zip(rows, matched):
        print(f"| {r[0]} | {m[0]} | {m[1]} | {m[2]:.3f} | {m[3]:.3f} | {r[1]} | {r[2] / m[2]:.2f} |")
    tm = sum(m[2] for m in matched)
    print(f"| **all** | | {sum(m[1] for m in matched)} | {tm:.3f} | {max(m[3] for m in matched):.3f} | "
          f"{sum(r[1] for r in rows)} | {td / tm:.2f} |")
    # the target: a garment of about 12,000 vertices in under 0.5 s on one core
    target = min(rows, key=lambda r: abs(r[1] - 12000))
    print(f"\nclosest to 12,000 vertices: {target[0]}: {target[1]} vertices in {target[2]:.3f} s (target < 0.5 s)")


if __name__ == "__main__":
    main()
