"""A cloth resting on a sphere, the sphere then moved sideways (issue 15), through the public API.

A 30x30 cloth (0.6 m) is dropped on a 0.2 m sphere and left to settle; the sphere is
then moved along +x by `--speed` m/s for `--steps` steps of 40 ms (0.5 m/s: 2 cm a step,
2 m/s: 8 cm a step). Reports per moving step: Newton iterations, kinematic stages,
wall time; at the end the minimum distance and dwnb's exact intersection test.

    python benchmarks/sphere_sweep.py [--speed 0.5] [--speed 2.0] [--steps 10]

Machine-independent figures: Newton iterations and kinematic stages per step.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh

from dwnb import ClothSolver, SolverSettings
from dwnb.core.cloth import has_intersections, square_cloth

RADIUS = 0.2


def sphere(count: int = 24) -> tuple[np.ndarray, np.ndarray]:
    s = trimesh.creation.uv_sphere(radius=RADIUS, count=[count, count])
    return np.asarray(s.vertices, dtype=np.float64), np.asarray(s.faces, dtype=np.int64)


# the solver before issue 15: obstacles moved in CCD-limited stages, a factorisation per
# Newton iteration
PREVIOUS = SolverSettings(kinematic_in_newton=False, reuse_factorization=False)


def settled(settle_steps: int, settings: SolverSettings) -> tuple[ClothSolver, np.ndarray, np.ndarray]:
    S, SF = sphere()
    V, F, uv = square_cloth(30, size=0.6, height=RADIUS + 0.01)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=[(S, SF)], settings=settings)
    for _ in range(settle_steps):
        solver.step()
    return solver, S, SF


def sweep(speed: float, steps: int, settle_steps: int, settings: SolverSettings = SolverSettings()) -> dict:
    solver, S, SF = settled(settle_steps, settings)
    dt = solver.settings.dt
    rows = []
    error = None
    for k in range(steps):
        target = S + np.array([speed * dt * (k + 1), 0.0, 0.0])
        t0 = time.perf_counter()
        try:
            f = solver.step(target)
        except RuntimeError as exc:
            error = f"step {k + 1}: {exc}"
            break
        rows.append((f.newton_iterations, f.kinematic_stages, time.perf_counter() - t0, f.min_distance,
                     f.factorizations))
    X = solver.positions
    return {"speed": speed, "steps_done": len(rows), "error": error,
            "newton_per_step": [r[0] for r in rows], "stages_per_step": [r[1] for r in rows],
            "factorizations_per_step": [r[4] for r in rows],
            "seconds_per_step": [round(r[2], 3) for r in rows],
            "min_distance_mm": min((r[3] for r in rows), default=float("nan")) * 1e3,
            "intersecting": bool(has_intersections(X, solver.faces, [(solver.obstacle_positions, SF)])),
            "ipctk_intersecting": _ipctk_intersecting(X, solver.faces, solver.obstacle_positions, SF)}


def _ipctk_intersecting(X, F, S, SF):
    try:
        import ipctk
    except ImportError:
        return None
    V = np.concatenate([X, S])
    faces = np.concatenate([F, SF + len(X)])
    return bool(ipctk.has_intersections(ipctk.CollisionMesh(V, ipctk.edges(faces), faces), V))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, action="append", help="m/s (repeatable; default 0.5 and 2.0)")
    ap.add_argument("--steps", type=int, default=10, help="moving steps (default 10)")
    ap.add_argument("--settle-steps", type=int, default=15, help="steps the cloth settles first (default 15)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the previous solver's run")
    args = ap.parse_args()
    for speed in args.speed or [0.5, 2.0]:
        runs = [("now", SolverSettings())] + ([] if args.no_baseline else [("previous", PREVIOUS)])
        means = {}
        for name, settings in runs:
            r = sweep(speed, args.steps, args.settle_steps, settings)
            its = r["newton_per_step"]
            print(f"speed {speed:g} m/s ({speed * 40:g} mm/step), {name} solver: {r['steps_done']}/{args.steps} steps"
                  + (f", stopped: {r['error']}" if r["error"] else ""))
            if its:
                means[name] = (np.mean(its), np.mean(r["factorizations_per_step"]), np.mean(r["seconds_per_step"]))
                print(f"  Newton iterations per step: mean {np.mean(its):.1f}, max {max(its)}; factorisations per "
                      f"step: mean {means[name][1]:.1f}; kinematic stages per step: mean "
                      f"{np.mean(r['stages_per_step']):.1f}; seconds per step: mean {means[name][2]:.2f}")
                print(f"  min distance {r['min_distance_mm']:.4f} mm, intersecting: {r['intersecting']}, "
                      f"ipctk: {r['ipctk_intersecting']}")
        if len(means) == 2:
            (a, fa, ta), (b, fb, tb) = means["now"], means["previous"]
            print(f"  previous / now: Newton iterations {b / a:.1f}x, factorisations {fb / fa:.1f}x, wall {tb / ta:.1f}x")


if __name__ == "__main__":
    main()
