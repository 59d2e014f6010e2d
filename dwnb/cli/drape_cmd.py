"""`dwnb drape`: sew a pattern on the default body and move the body to a pose."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("drape", help="sew a pattern around a body and drape it into a pose (slow: see docs/drape.md)")
    p.add_argument("spec", type=Path, help="pattern JSON file")
    p.add_argument("--height", type=float, default=None, metavar="CM", help="body height (default 170 cm)")
    p.add_argument("--pose", default="walking", help="target pose name (dwnb body --help lists them)")
    p.add_argument("--max-edge", type=float, default=2.0, metavar="CM", help="mesh resolution (default 2 cm)")
    p.add_argument("--settle-steps", type=int, default=50, help="most steps spent settling")
    p.add_argument("--grade", choices=("auto", "none"), default="auto",
                   help="auto (default): a pattern too small around the body is graded up uniformly to fit (at "
                        "most x1.4, else refused with how much too small it is) and its waistbands lengthened; "
                        "none: drape it as cut")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dwnb.body import default_model, make_body, named_pose, pose_names, shape_for_height
    from dwnb.drape import DrapeConfig, drape, size_to_body
    from dwnb.drape.openings import check_openings
    from dwnb.drape.placement import design_pose
    from dwnb.pattern import load_pattern

    if args.pose not in pose_names():
        raise ValueError(f"--pose: unknown pose {args.pose!r} (poses: {', '.join(pose_names())})")
    pattern = load_pattern(args.spec)
    shape = shape_for_height(default_model(), args.height) if args.height else None
    body = make_body(shape) if args.height else None
    sizing: dict = {"grade": "none"}
    if args.grade == "auto":
        # refused here, at once, when it is far too small (DrapeError: exit 2 with the figures)
        design_body = make_body(shape, named_pose(design_pose(pattern)))
        pattern, sizing = size_to_body(pattern, design_body)
        check_openings(pattern, design_body)  # a neckline narrower than the neck: refused at once too
        if sizing["scale"] != 1.0 or sizing["waistband_factor"] != 1.0:
            print(f"{pattern.name}: graded x{sizing['scale']:g} to go around the body "
                  f"({sizing['fit_check']['garment_girth_m'] * 100:.0f} cm as cut where the body is "
                  f"{sizing['fit_check']['body_girth_m'] * 100:.0f} cm), waistbands x{sizing['waistband_factor']:g}",
                  file=sys.stderr)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    def progress(stage, step, total):
        line = f"[{time.perf_counter() - start:7.1f} s] {stage} {step}/{total}"
        print("\r" + line + "\033[K" if sys.stderr.isatty() else line, end="" if sys.stderr.isatty() else "\n",
              file=sys.stderr, flush=True)

    config = DrapeConfig(max_edge=args.max_edge, max_settle_steps=args.settle_steps)
    result = drape(pattern, body=body, pose=args.pose, config=config, progress=progress)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    garment = result.garments[0]
    import trimesh

    for i, g in enumerate(result.garments):
        name = "garment" if len(result.garments) == 1 else f"garment_{i}"
        mesh = trimesh.Trimesh(result.garment_vertices(i), g.faces,
                               visual=trimesh.visual.TextureVisuals(uv=g.atlas_uv()), process=False)
        mesh.export(args.out / f"{name}.glb")
        obj = mesh.export(file_type="obj", include_texture=True, write_texture=False)
        assert isinstance(obj, str)  # trimesh writes OBJ as text
        (args.out / f"{name}.obj").write_text(
            "\n".join(l for l in obj.splitlines() if not l.startswith(("mtllib", "usemtl"))) + "\n")
    result.body.save(args.out / "body.obj", part="body")
    report = result.report.to_dict() | {"pattern": pattern.name, "pose": args.pose, "max_edge_cm": args.max_edge,
                                        "vertices": garment.num_vertices, "sizing": sizing}
    (args.out / "report.json").write_text(json.dumps(report, indent=1, default=str) + "\n")
    r = result.report
    print(f"{pattern.name}: {r.vertices} vertices, {r.frames} steps, {r.newton_iterations} Newton iterations, "
          f"{r.wall_time:.1f} s; intersecting pairs {r.intersecting_pairs}, min distance {r.min_distance * 1000:.2f} mm, "
          f"max strain {r.max_strain:.3f}, stitch gap {r.max_stitch_gap * 1000:.2f} mm, on body {r.on_body}")
    print(f"wrote {args.out}/garment.obj, garment.glb, body.obj, report.json")
    return 0
