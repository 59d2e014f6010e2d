"""`dwnb mesh`: mesh a sewing pattern into a garment (OBJ/GLB/PLY + stitch pairs)."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from dwnb.mesh.garment import mesh_pattern
from dwnb.pattern import load_pattern


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("mesh", help="triangulate every panel and write the garment mesh with its stitch pairs")
    p.add_argument("spec", type=Path, help="pattern JSON file")
    p.add_argument("--max-edge", type=float, default=1.0, metavar="CM", help="longest triangle edge (default 1 cm)")
    p.add_argument("--min-angle", type=float, default=20.0, metavar="DEG", help="smallest triangle angle (default 20)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE", help="garment.obj, .glb or .ply")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.out.suffix.lower() not in (".obj", ".glb", ".ply"):
        raise ValueError(f"--out: unsupported mesh format {args.out.suffix!r} (use .obj, .glb or .ply)")
    if not args.out.parent.exists():
        raise ValueError(f"--out: folder {args.out.parent} does not exist")
    pattern = load_pattern(args.spec)
    start = time.perf_counter()

    def progress(done, total, name):
        if sys.stderr.isatty() and name:
            print(f"\rmeshing panel {done + 1}/{total} ({name})\033[K", end="", file=sys.stderr, flush=True)

    garment = mesh_pattern(pattern, max_edge=args.max_edge, min_angle=args.min_angle, progress=progress)
    elapsed = time.perf_counter() - start
    if sys.stderr.isatty():
        print("\r\033[K", end="", file=sys.stderr)
    garment.export(args.out)
    stitches_path = args.out.with_name(args.out.stem + ".stitches.json")
    stitches_path.write_text(json.dumps(garment.stitches_json()) + "\n")
    q = garment.quality()
    print(f"{pattern.name}: {garment.num_vertices} vertices, {len(garment.faces)} faces, "
          f"{len(garment.stitch_pairs)} stitch pairs, min angle {q.min_angle:.1f} deg, "
          f"max edge {q.max_edge:.3f} cm, meshed in {elapsed:.2f} s")
    print(f"wrote {args.out} and {stitches_path}")
    return 0
