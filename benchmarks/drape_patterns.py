"""`dwnb drape` at its defaults on every shared pattern (issue 15, item 6), as a user
would run it: graded to the default body where it is too small (or refused), sewn,
draped into walking, certified by the exact test (and ipctk's when installed).

    python benchmarks/drape_patterns.py [--patterns DIR] [--out DIR] [--only NAME ...] [--max-edge 2]

Resumable: each pattern's outcome is appended to OUT/results.jsonl and a pattern
already there is skipped. Prints a table: pattern, vertices, sizing, outcome (or the
error), wall time, Newton iterations, min distance, intersections.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def ipctk_check(folder: Path) -> bool | None:
    try:
        import ipctk
        import numpy as np
        import trimesh
    except ImportError:
        return None
    g = trimesh.load(folder / "garment.obj", process=False)
    # the welded seams' vertices, split in the OBJ by their panels' texture coordinates,
    # merged by position (else ipctk sees the two panels' coincident edges as crossing)
    g.merge_vertices(merge_tex=True, merge_norm=True)
    b = trimesh.load(folder / "body.obj", process=False)
    V = np.concatenate([g.vertices, b.vertices])
    F = np.concatenate([g.faces, b.faces + len(g.vertices)])
    return bool(ipctk.has_intersections(ipctk.CollisionMesh(V, ipctk.edges(F), F), V))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--patterns", type=Path, default=ROOT / "dwnb/data/patterns")
    ap.add_argument("--out", type=Path, default=Path("/tmp/dwnb_drape_patterns"))
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--max-edge", type=float, default=2.0)
    ap.add_argument("--timeout", type=float, default=3600.0, help="s per drape")
    ap.add_argument("--recheck", action="store_true", help="redo the ipctk check of the drapes already in OUT")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    log = args.out / "results.jsonl"
    if args.recheck and log.exists():
        rows = [json.loads(l) for l in log.read_text().splitlines()]
        for r in rows:
            if r["rc"] == 0:
                r["ipctk_intersecting"] = ipctk_check(args.out / r["pattern"].replace("/", "__").removesuffix(".json"))
        log.write_text("".join(json.dumps(r) + "\n" for r in rows))
    done = {json.loads(l)["pattern"] for l in log.read_text().splitlines()} if log.exists() else set()
    specs = sorted(p for p in args.patterns.rglob("*.json") if "template_spec" not in p.name)
    for spec in specs:
        name = str(spec.relative_to(args.patterns))
        if name in done or (args.only and not any(o in name for o in args.only)):
            continue
        folder = args.out / name.replace("/", "__").removesuffix(".json")
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "dwnb", "drape", str(spec), "--out", str(folder), "--max-edge", str(args.max_edge)]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
            rc, err = p.returncode, p.stderr.strip().splitlines()[-1:] if p.stderr.strip() else []
        except subprocess.TimeoutExpired:
            rc, err = -1, [f"timed out after {args.timeout:g} s"]
        row = {"pattern": name, "rc": rc, "seconds": round(time.perf_counter() - t0, 1),
               "error": err[0] if rc else None}
        if rc == 0:
            r = json.loads((folder / "report.json").read_text())
            row.update({k: r.get(k) for k in ("vertices", "frames", "newton_iterations", "min_distance",
                                              "intersecting_pairs", "max_strain", "on_body", "sizing")})
            row["ipctk_intersecting"] = ipctk_check(folder)
        with log.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(json.dumps(row), flush=True)
    rows = [json.loads(l) for l in log.read_text().splitlines()]
    ok = [r for r in rows if r["rc"] == 0]
    print(f"\n{len(ok)}/{len(rows)} draped; intersecting (dwnb) {sum(bool(r['intersecting_pairs']) for r in ok)}, "
          f"(ipctk) {sum(bool(r.get('ipctk_intersecting')) for r in ok)}")
    for r in rows:
        s = r.get("sizing") or {}
        print(f"{r['pattern']:55s} {'ok' if r['rc'] == 0 else 'FAILED':6s} {r['seconds']:7.1f} s  "
              f"x{s.get('scale', 1):<5g} {r.get('error') or ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
