"""`dwnb animate`: a garment on the default body walking one gait cycle, as an animated GLB."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("animate", help="drape a pattern and simulate it through one walking cycle "
                                       "(animated GLB; slow: see docs/drape.md, 'Animation')")
    p.add_argument("spec", type=Path, help="pattern JSON file")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="writes animation.glb and report.json")
    p.add_argument("--max-edge", type=float, default=2.0, metavar="CM", help="mesh resolution (default 2 cm)")
    length = p.add_mutually_exclusive_group()
    length.add_argument("--seconds", type=float, default=2.0, help="length of the cycle (default 2 s; frames are "
                                                                   "the solver's steps of 40 ms)")
    length.add_argument("--frames-per-keyframe", type=int, default=None, metavar="N",
                        help="instead of --seconds: N frames from each of the 4 keyframes to the next")
    p.add_argument("--pose-seconds", type=float, default=1.0,
                   help="how long the body takes from the design pose into the first keyframe (default 1 s)")
    p.add_argument("--settle-steps", type=int, default=50, help="most steps spent settling before the cycle")
    p.add_argument("--scale", type=float, default=1.0, help="scale the pattern first (Pattern.scaled; default 1)")
    p.add_argument("--height", type=float, default=None, metavar="CM", help="body height (default 170 cm)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dwnb.body import default_model, make_body, shape_for_height
    from dwnb.drape import DrapeConfig
    from dwnb.drape.animate import animate_gait
    from dwnb.pattern import load_pattern

    for name in ("max_edge", "seconds", "pose_seconds", "scale"):
        value = getattr(args, name)
        if not value > 0:
            raise ValueError(f"--{name.replace('_', '-')}: must be positive, got {value}")
    if args.frames_per_keyframe is not None and args.frames_per_keyframe < 1:
        raise ValueError(f"--frames-per-keyframe: must be at least 1, got {args.frames_per_keyframe}")
    pattern = load_pattern(args.spec)
    if args.scale != 1.0:
        pattern = pattern.scaled(args.scale)
    config = DrapeConfig(max_edge=args.max_edge, pose_seconds=args.pose_seconds, max_settle_steps=args.settle_steps)
    seconds = args.seconds if args.frames_per_keyframe is None else 4 * args.frames_per_keyframe * config.settings.dt
    args.out.mkdir(parents=True, exist_ok=True)
    body = make_body(shape_for_height(default_model(), args.height)) if args.height else None

    start = time.perf_counter()

    def progress(stage, step, total):
        if stage != "gait":  # frames are told by on_frame, with their figures
            print(f"[{time.perf_counter() - start:7.1f} s] {stage} {step}/{total}", file=sys.stderr, flush=True)

    def on_frame(k, s, iterations, distance):
        print(f"[{time.perf_counter() - start:7.1f} s] gait frame {k}: {s:.2f} s, {iterations} Newton iterations, "
              f"min distance {distance * 1000:.3f} mm", file=sys.stderr, flush=True)

    anim = animate_gait(pattern, body=body, seconds=seconds, config=config, progress=progress, on_frame=on_frame)
    size = anim.write_glb(args.out / "animation.glb")
    report = {"pattern": pattern.name, "spec": str(args.spec), "scale": args.scale, "max_edge_cm": args.max_edge,
              **anim.report()}
    (args.out / "report.json").write_text(json.dumps(report, indent=1, default=str) + "\n")
    r = report
    print(f"{pattern.name}: {r['garment_vertices']} vertices, {r['simulated_frames']} frames at "
          f"{r['mean_seconds_per_frame']} s per frame, {int(anim.newton_iterations.sum())} Newton iterations, "
          f"min distance {r['min_distance'] * 1000:.3f} mm, intersecting pairs {r['intersecting_pairs']}, "
          f"body self-intersection {'none' if anim.body_check.ok else anim.body_check.intersecting} "
          f"({anim.body_check.frames} frames checked); {r['wall_time']:.1f} s in all")
    print(f"wrote {args.out}/animation.glb ({size / 1e6:.1f} MB, {anim.num_frames} frames), report.json")
    return 0
