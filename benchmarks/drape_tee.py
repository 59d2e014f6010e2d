"""Drape benchmark (issue 6): the NeuralTailor T-shirt on the default body, placed,
pre-passed, sewn and moved from the T-pose to walking.

    python benchmarks/drape_tee.py [--max-edge 1.8] [--pose walking] [--size 1.16] [--staged]

Run it with and without --staged for the previous solver's kinematic motion side by side.

Prints wall time, frames, Newton iterations per frame, the solver's time per phase
(assembly, linear solve, broad phase, CCD), minimum distance and intersections (the
drape's exact test, and ipctk's when installed).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-edge", type=float, default=2.0)  # 5,317 vertices (x1.16)
    # the template is cut for a smaller body than dwnb's default: two sizes up it fits
    # (docs/drape.md, "Sizing")
    ap.add_argument("--size", type=float, default=1.16)
    ap.add_argument("--pose", default="walking")
    ap.add_argument("--settle-steps", type=int, default=10)
    ap.add_argument("--staged", action="store_true",
                    help="the previous solver's kinematic motion (CCD-limited stages) instead of inside Newton")
    ap.add_argument("--pcg", action="store_true",
                    help="reuse_factorization: PCG preconditioned by the last factorisation first (off by default)")
    ap.add_argument("--pose-seconds", type=float, default=None, help="DrapeConfig.pose_seconds (default 1 s)")
    ap.add_argument("--dt", type=float, default=None, help="SolverSettings.dt, s")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="any SolverSettings field (repeatable), e.g. --set cholesky_ordering=nesdis")
    ap.add_argument("--pcg-tolerance", type=float, default=None)
    ap.add_argument("--pcg-iterations", type=int, default=None)
    args = ap.parse_args(argv)

    import dwnb
    from dwnb.core import cloth


    pattern = dwnb.load_pattern(ROOT / "dwnb/data/patterns/neuraltailor/basic_tee/tee.json")
    if args.size != 1.0:
        pattern = pattern.scaled(args.size)
    garment = dwnb.mesh_pattern(pattern, max_edge=args.max_edge)
    phases = {"assembly": 0.0, "solve": 0.0, "of which factorisation": 0.0, "of which analysis": 0.0, "broad phase": 0.0, "ccd": 0.0, "total": 0.0}
    iterations = []
    counts = {"kinematic stages": 0, "carried stages": 0, "AL updates": 0, "staged fallbacks": 0,
              "symbolic analyses": 0, "factorisations": 0, "PCG iterations": 0, "projected iterations": 0}
    original = cloth.ClothSolver.step

    def timed_step(self, *a, **k):
        f = original(self, *a, **k)
        phases["assembly"] += f.time_assembly
        phases["solve"] += f.time_solve
        phases["of which factorisation"] += f.time_factorization
        phases["of which analysis"] += f.time_analysis
        phases["broad phase"] += f.time_broad_phase
        phases["ccd"] += f.time_ccd
        phases["total"] += f.time_total
        iterations.append(f.newton_iterations)
        counts["kinematic stages"] += f.kinematic_stages
        counts["carried stages"] += f.carried_stages
        counts["AL updates"] += f.al_updates
        counts["staged fallbacks"] += f.staged_fallbacks
        counts["symbolic analyses"] += f.symbolic_analyses
        counts["factorisations"] += f.factorizations
        counts["PCG iterations"] += f.pcg_iterations
        counts["projected iterations"] += f.projected_iterations
        return f

    cloth.ClothSolver.step = timed_step
    t0 = time.perf_counter()
    try:
        config = dwnb.DrapeConfig(max_edge=args.max_edge, max_settle_steps=args.settle_steps)
        config = dataclasses.replace(config, settings=dataclasses.replace(config.settings,
                                                                          kinematic_in_newton=not args.staged,
                                                                          reuse_factorization=args.pcg))
        if args.pose_seconds is not None:
            config = dataclasses.replace(config, pose_seconds=args.pose_seconds)
        if args.dt is not None:
            config = dataclasses.replace(config, settings=dataclasses.replace(config.settings, dt=args.dt))
        for item in args.set:
            name, _, value = item.partition("=")
            kind = type(getattr(config.settings, name))
            value = (value.lower() in ("1", "true", "yes")) if kind is bool else kind(value)
            config = dataclasses.replace(config, settings=dataclasses.replace(config.settings, **{name: value}))
        if args.pcg_tolerance is not None:
            config = dataclasses.replace(config, settings=dataclasses.replace(config.settings, pcg_tolerance=args.pcg_tolerance))
        if args.pcg_iterations is not None:
            config = dataclasses.replace(config, settings=dataclasses.replace(config.settings,
                                                                              pcg_max_iterations=args.pcg_iterations))
        result = dwnb.drape(garment, pose=args.pose, config=config)
    finally:
        cloth.ClothSolver.step = original
    wall = time.perf_counter() - t0
    r = result.report
    total_it = max(sum(iterations), 1)
    print(f"tee x{args.size:g} at {args.max_edge} cm: {garment.num_vertices} vertices, T-pose -> {args.pose}, "
          f"kinematic motion {'staged' if args.staged else 'inside Newton'}")
    print(f"wall {wall:.1f} s; stages {r.stage_seconds}")
    print(f"frames {r.frames}, Newton iterations {r.newton_iterations} ({r.newton_iterations / max(r.frames, 1):.1f} per frame)")
    print("over all steps: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    print("time per Newton iteration: " + ", ".join(f"{k} {1000 * v / total_it:.1f} ms" for k, v in phases.items()))
    print(f"min distance {r.min_distance * 1000:.3f} mm, intersecting pairs {r.intersecting_pairs}, "
          f"max strain {r.max_strain:.4f}, stitch gap at welding {r.max_stitch_gap * 1000:.2f} mm, on body {r.on_body}")
    print("notes:", "; ".join(r.notes))
    print("Newton iterations per step:", iterations)
    try:
        import ipctk

        from dwnb.mesh.topology import weld_map

        pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(result.garments, result.offsets)])
        F = weld_map(len(result.vertices), pairs)[result.faces]
        BV, BF = result.body.skin
        V = np.concatenate([result.vertices, BV])
        faces = np.concatenate([F, BF + len(result.vertices)])
        mesh = ipctk.CollisionMesh(V, ipctk.edges(faces), faces)
        print("ipctk.has_intersections:", ipctk.has_intersections(mesh, V))
    except ImportError:
        print("ipctk not installed: the independent check was skipped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
