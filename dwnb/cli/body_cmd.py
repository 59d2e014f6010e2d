"""`dwnb body`: write a body mesh of a given shape (phenotypes or measurements) and pose."""
from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from dwnb.body.poses import pose_names

    p = sub.add_parser("body", help="write a posed body mesh (anny), optionally from measurements")
    p.add_argument("--height", type=float, metavar="CM", help="body height in cm (default 170)")
    p.add_argument("--bust", type=float, metavar="CM", help="bust circumference in cm")
    p.add_argument("--waist", type=float, metavar="CM", help="waist circumference in cm")
    p.add_argument("--hips", type=float, metavar="CM", help="hip circumference in cm")
    p.add_argument("--gender", type=float, metavar="G", help="anny's gender phenotype, 0 female .. 1 male "
                   "(default: solved from the measurements)")
    p.add_argument("--pose", default="a_pose", metavar="NAME", help=f"one of: {', '.join(pose_names())} (default a_pose)")
    p.add_argument("--part", choices=["all", "body"], default="all",
                   help="'body': only the skin, the closed surface the simulator uses (default: all four parts)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE", help="body.obj (or .ply, .glb, .stl)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dwnb.body import default_model, named_pose, shape_for_height, shape_from_measurements
    from dwnb.body.body import Shape

    if args.out.suffix.lower() not in (".obj", ".ply", ".glb", ".stl"):
        raise ValueError(f"--out: unsupported mesh format {args.out.suffix!r} (use .obj, .ply, .glb or .stl)")
    if not args.out.parent.exists():
        raise ValueError(f"--out: folder {args.out.parent} does not exist")
    pose = named_pose(args.pose)
    if args.gender is not None and not 0 <= args.gender <= 1:
        raise ValueError(f"--gender: expected a value in [0, 1], got {args.gender}")
    model = default_model()
    circumferences = {k: getattr(args, k) for k in ("bust", "waist", "hips") if getattr(args, k) is not None}
    fixed = {"age": 0.5} if args.gender is None else {"age": 0.5, "gender": args.gender}
    if circumferences:
        fit = shape_from_measurements(height=args.height if args.height is not None else 170.0, model=model,
                                      fixed=fixed, **circumferences)
        shape = fit.shape
        report = ", ".join(f"{k} {getattr(fit.measured, k):.1f} cm ({fit.residual[k]:+.1f})"
                           for k in ("height", "bust", "waist", "hips"))
        print(f"shape from measurements: {report}")
    else:
        shape = shape_for_height(model, args.height if args.height is not None else 170.0,
                                 Shape(**{"gender": 0.5, **{k: v for k, v in fixed.items()}}))
    body = model.body(shape, pose)
    body.save(args.out, part=None if args.part == "all" else "body")
    phen = ", ".join(f"{k} {v:.3f}" for k, v in shape.to_dict().items())
    print(f"wrote {args.out} ({len(body.vertices)} vertices, pose {pose.name}, height {body.height * 100:.1f} cm; "
          f"phenotypes: {phen})")
    return 0
