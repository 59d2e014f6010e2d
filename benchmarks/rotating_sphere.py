"""Codim-IPC's cloth on a rotating sphere, with the parameters of Codim-IPC's own example.

The scene of Codim-IPC's `Projects/FEMShell/6_cloth_on_rotating_sphere.py` (ipc-sim/Codim-IPC,
read from its repository with its `Python/Drivers/FEMDiscreteShellBase.py` defaults and the
`input/` meshes it loads): a 1 m square cloth is dropped from 1 cm above a sphere of radius
0.15 m that stands 1 cm above a fixed 1 m square plate; from t = 1 s the sphere spins about
its vertical axis at 180 deg/s and friction winds the cloth around it. This script runs
until the sphere has made one full revolution (t = 3 s: 25 still steps and 50 spinning
steps of 40 ms, 7.2 degrees each), reports every step and checks the end state.

    python benchmarks/rotating_sphere.py [--steps 75] [--prefix 10] [--no-baseline]
        [--baseline-only] [--subdivisions 4] [--image docs/images/rotating_sphere.png]
        [--json out.json] [--state final.npz] [--baseline-only --compare-with out.json]

Parameters: Codim-IPC -> dwnb (dwnb.core.cloth.ClothMaterial / SolverSettings)

| Codim-IPC (script, driver defaults) | value | dwnb |
| --- | --- | --- |
| cloth `input/square8K.obj`, 1 m x 1 m, placed at y = +0.16 m | 8,282 vertices (unstructured, mean edge 12.1 mm) | `square_cloth(90, 1.0, height=0.16)`: 8,100 vertices, 15,842 faces, edge 11.2 mm (the brief's 90x90; not the same mesh) |
| sphere `input/sphere1K_0.3.obj` at the origin | r = 0.150-0.154 m, 1,239 vertices, mean edge 16.9 mm | `trimesh.creation.icosphere(4, 0.15)`: 2,562 vertices, 5,120 faces, edges 10.4-12.4 mm (as fine as the cloth; the flat faces lie at most 0.13 mm inside the sphere) |
| plate `input/square21.obj` at y = -0.16 m, all vertices Dirichlet (fixed) | 21 x 21 vertices, 1 m | `square_cloth(21, 1.0, height=-0.16)` as a second, still obstacle |
| sphere Dirichlet motion: axis (0, 1, 0) through the origin, 180 deg/s, `MDBC_tmin = 1` | spins when t > 1 s | 7.2 deg more each step from step 26 (the step starting at t = 1 s) on, right-handed about +y; exact rotations of the rest mesh, given by `step(obstacle_vertices=...)` |
| `dt`, `frame_dt` | 0.04 s | `SolverSettings.dt = 0.04` |
| `frame_num` | 100 frames (4 s) | 75 steps (3 s: the spin's first full revolution) |
| cotton `cloth_density_iso[0]` | 472.641509 kg/m^3 | `ClothMaterial.density` |
| cotton `cloth_thickness_iso[0]` (mass, membrane and bending thickness) | 0.318 mm | `ClothMaterial.thickness` |
| cotton `cloth_Ebase_iso[0]` x `membEMult` 0.01 | 0.821 MPa x 0.01 = 8,210 Pa | `ClothMaterial.young_modulus = 8210` |
| cotton `cloth_nubase_iso[0]` | 0.243 | `ClothMaterial.poisson_ratio` |
| bending: k = E h^3 / (24 (1 - nu^2)) x `bendingStiffMult` = bendEMult / membEMult = 0.1 / 0.01 | 0.1 x the cotton hinge constant = 1.169e-7 J | `ClothMaterial.bending_stiffness = 1.169e-7` (dwnb's hinge energy 3 k abs(e)^2 theta^2 / (A1 + A2) is Codim-IPC's k theta^2 abs(e) / hbar, hbar = (A1 + A2) / (3 abs(e))) |
| strain limit `s = cloth_SL_iso[0]` | 1.0608 | `ClothMaterial.strain_limit` |
| `sim.mu` (cloth-sphere, cloth-plate; `muComp`) | 0.4 | `ClothMaterial.friction = 0.4` |
| `muComp` cloth-cloth | 0.1 | not matched: dwnb has one coefficient, so self-contact uses 0.4 too |
| `epsv2` (friction's eps_v^2), `fricIterAmt` | 1e-6 m^2/s^2, 1 lagged iteration | `SolverSettings.friction_velocity = 1e-3` (lagged once at x_t, as dwnb always does) |
| `initialize_OIPC(1e-3, 0)`: dhat, offset | dhat 1 mm, contact offset 0 | `SolverSettings.dhat = 1e-3`; offset not matched: dwnb's contact offset is the thickness (0.318 mm), so the barrier reaches 1.318 mm and contacts rest >= 0.318 mm apart |
| kappa: 1e11 x mean vertex mass / (4e-16 b''(1e-16)) (IPC's), adapted | | the same formula (docs/cloth.md), clamped to [kappa_min, 100 kappa_min] |
| `PNTol` | 1e-3 (m/s) | `SolverSettings.newton_tolerance = 1e-3` (dwnb also stops on its decrement and stall tests) |
| gravity | (0, -9.81, 0) | the default |
| membrane (`Compute_Membrane_Energy`, `useNH = true`) | neo-Hookean on the first fundamental form | not matched: dwnb has StVK and its tension-field relaxation; the default tension field is used |
| strain-limit barrier stiffness `kappa_s` | 1e3, doubled up to 1e5 while the slack stays small; energy dt^2 V kappa_s b(...) | not matched: dwnb's is dt^2 A h Y b(...), Y = 8,210 Pa here (8x Codim-IPC's starting kappa_s) |
| scripted vertices (Codim-IPC's time integrator) | CCD-limited move, then a mass-weighted penalty 1e6..1e8 | dwnb's augmented Lagrangian inside Newton (docs/cloth.md, "Moving obstacles") |

Reported per step: wall time, Newton iterations, factorisations (StepFigures.factorizations),
PCG iterations, kinematic stages, AL updates, contacts, minimum distance, max strain, and
whether the end state intersects (dwnb's exact test). At the end: seconds per step (mean,
max; target under 3 s on 2 cores), the intersection tests of dwnb
(dwnb.core.cloth.has_intersections) and ipctk (CollisionMesh + has_intersections), the
smallest distance against the thickness, the largest strain.

Baseline: the same scene with SolverSettings(kinematic_in_newton=False,
reuse_factorization=False), the solver before the kinematic-motion and PCG changes (the
sphere moved in CCD-limited stages, a factorisation per Newton iteration), for the settle
and the first `--prefix` spinning steps, printed beside the same steps of the run above.
Machine-independent figures: Newton iterations, factorisations and PCG iterations per step.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict
from typing import Callable

import numpy as np
import trimesh

from dwnb.core.cloth import (ClothMaterial, ClothSolver, SolverSettings, has_intersections,
                             square_cloth)

# Codim-IPC 6_cloth_on_rotating_sphere.py with its driver's cotton (index 0) defaults
COTTON_E, MEMB_E_MULT, BEND_E_MULT = 0.821e6, 0.01, 0.1
DENSITY, THICKNESS, POISSON, STRAIN_LIMIT = 472.641509, 0.318e-3, 0.243, 1.0608
FRICTION, DT, DHAT, EPS_V, PN_TOL = 0.4, 0.04, 1e-3, 1e-3, 1e-3
RADIUS, CLOTH_Y, PLATE_Y = 0.15, 0.16, -0.16
SPIN_DEG_PER_S, SPIN_FROM_S = 180.0, 1.0
CLOTH_RES, PLATE_RES = 90, 21


def material() -> ClothMaterial:
    e_membrane = COTTON_E * MEMB_E_MULT
    # bending: Codim-IPC's k = E_memb h^3 / (24 (1 - nu^2)) x bendingStiffMult (bendEMult / membEMult)
    bending = e_membrane * (BEND_E_MULT / MEMB_E_MULT) * THICKNESS**3 / (24 * (1 - POISSON**2))
    return ClothMaterial(density=DENSITY, thickness=THICKNESS, young_modulus=e_membrane,
                         poisson_ratio=POISSON, bending_stiffness=bending, strain_limit=STRAIN_LIMIT,
                         friction=FRICTION)


def settings(baseline: bool = False) -> SolverSettings:
    # baseline: the solver before the kinematic-motion and PCG changes (staged obstacle motion,
    # a factorisation per Newton iteration)
    return SolverSettings(dt=DT, dhat=DHAT, friction_velocity=EPS_V, newton_tolerance=PN_TOL,
                          kinematic_in_newton=not baseline, reuse_factorization=not baseline)


def scene(subdivisions: int):
    V, F, uv = square_cloth(CLOTH_RES, 1.0, height=CLOTH_Y)
    s = trimesh.creation.icosphere(subdivisions=subdivisions, radius=RADIUS)
    S, SF = np.asarray(s.vertices, dtype=np.float64), np.asarray(s.faces, dtype=np.int64)
    P, PF, _ = square_cloth(PLATE_RES, 1.0, height=PLATE_Y)
    return V, F, uv, S, SF, P, PF


def spin_steps_before(dt: float = DT) -> int:
    """Steps before the spin: Codim-IPC moves the sphere in the steps that start at t > MDBC_tmin = 1 s
    (its t after 25 steps of 0.04 is 1.0000000000000002), so from step 26 on."""
    return int(round(SPIN_FROM_S / dt))


def sphere_angle(step: int, dt: float = DT) -> float:
    """Angle (rad) of the sphere at the end of 1-based step `step`."""
    return np.radians(SPIN_DEG_PER_S) * dt * max(0, step - spin_steps_before(dt))


def rotation_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # right-handed about +y


def ipctk_intersects(X, F, S_now, SF, P, PF):
    try:
        import ipctk
    except ImportError:
        return None
    V = np.concatenate([X, S_now, P])
    faces = np.concatenate([F, SF + len(X), PF + len(X) + len(S_now)])
    mesh = ipctk.CollisionMesh(V, ipctk.edges(faces), faces)
    return bool(ipctk.has_intersections(mesh, V))


def run(label: str, steps: int, baseline: bool, subdivisions: int, check_every: int, log=print,
        max_wall: float = float("inf"), start: dict | None = None, settle_checkpoint: str | None = None,
        on_step: Callable | None = None):
    """Steps 1..steps (or from a checkpoint of the settled state at t = 1 s: `start`), stopping
    cleanly once `max_wall` seconds have passed."""
    V, F, uv, S, SF, P, PF = scene(subdivisions)
    first = 1
    vel = None
    if start is not None:
        V, vel, first = start["X"], start["v"], int(start["step"]) + 1
    solver = ClothSolver(V, F, rest_uv=uv, velocities=vel, obstacles=[(S @ rotation_y(sphere_angle(first - 1)).T, SF), (P, PF)],
                         material=material(), settings=settings(baseline))
    rows, error, stopped = [], None, None
    log(f"[{label}] cloth {len(V)} vertices / {len(F)} faces, sphere {len(S)} vertices / {len(SF)} faces, "
        f"plate {len(P)} vertices; steps {first}-{steps} of {DT} s, spin from step {spin_steps_before() + 1}"
        + (" (from a saved state)" if start is not None else ""))
    log(f"[{label}] step   t(s)  deg   wall(s) cpu(s) newton factor   pcg stages  AL contacts  min d(mm)  strain  intersect")
    t_run = time.perf_counter()
    for k in range(first, steps + 1):
        if time.perf_counter() - t_run > max_wall:
            stopped = f"wall budget of {max_wall:.0f} s spent after step {k - 1}"
            log(f"[{label}] stopped: {stopped}")
            break
        a = sphere_angle(k)
        target = np.concatenate([S @ rotation_y(a).T, P])
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            f = solver.step(obstacle_vertices=target)
        except RuntimeError as exc:  # StepFailed / SolverError
            error = {"step": k, "type": type(exc).__name__, "message": str(exc)}
            log(f"[{label}] step {k} FAILED ({type(exc).__name__}): {exc}")
            break
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        X = solver.positions
        inter = None
        if check_every and (k % check_every == 0 or k == steps):
            inter = bool(has_intersections(X, F, [(solver.obstacle_positions[:len(S)], SF), (P, PF)]))
        row = {"step": k, "t": k * DT, "deg": float(np.degrees(a)), "wall": wall, "cpu": cpu, **asdict(f), "intersects": inter}
        rows.append(row)
        log(f"[{label}] {k:4d} {k * DT:6.2f} {np.degrees(a):5.1f} {wall:8.2f} {cpu:6.1f} {f.newton_iterations:6d} "
            f"{f.factorizations:6d} {f.pcg_iterations:5d} {f.kinematic_stages:6d} {f.al_updates:3d} "
            f"{f.num_contacts:8d} {f.min_distance * 1e3:10.4f} {f.max_strain:7.4f}  "
            f"{'-' if inter is None else inter}")
        if settle_checkpoint and k == spin_steps_before():
            np.savez_compressed(settle_checkpoint, X=X, v=solver.velocities, step=k)
        if on_step is not None:
            on_step(rows, {"X": X, "v": solver.velocities, "S": solver.obstacle_positions[:len(S)], "step": k})
    total = time.perf_counter() - t_run
    X = solver.positions
    S_now = solver.obstacle_positions[:len(S)]
    end = {"dwnb_intersects": bool(has_intersections(X, F, [(S_now, SF), (P, PF)])),
           "ipctk_intersects": ipctk_intersects(X, F, S_now, SF, P, PF), "wall_total": total, "stopped": stopped}
    return {"label": label, "rows": rows, "error": error, "end": end,
            "state": {"X": X, "v": solver.velocities, "F": F, "uv": uv, "S": S_now, "S0": S, "SF": SF, "P": P, "PF": PF}}


def mean(rows, key, lo=1, hi=10**9):
    v = [r[key] for r in rows if lo <= r["step"] <= hi]
    return float(np.mean(v)) if v else float("nan")


def summary(res, log=print):
    rows, spin0 = res["rows"], spin_steps_before() + 1
    walls = [r["wall"] for r in rows]
    dmin = min((r["min_distance"] for r in rows), default=float("nan"))
    strain = max((r["max_strain"] for r in rows), default=float("nan"))
    steps_done = len(rows)
    log(f"[{res['label']}] {steps_done} steps done"
        + (f"; stopped at step {res['error']['step']}: {res['error']['type']}: {res['error']['message']}"
           if res["error"] else "")
        + (f"; stopped: {res['end']['stopped']}" if res["end"].get("stopped") else ""))
    if not rows:
        return {}
    out = {
        "steps_done": steps_done, "error": res["error"],
        "sphere_turned_deg": rows[-1]["deg"],
        "wall_mean": float(np.mean(walls)), "cpu_mean": mean(rows, "cpu"), "wall_max": float(np.max(walls)), "wall_total": res["end"]["wall_total"],
        "wall_mean_settle": mean(rows, "wall", 1, spin0 - 1), "wall_mean_spin": mean(rows, "wall", spin0),
        "newton_mean": mean(rows, "newton_iterations"), "newton_mean_spin": mean(rows, "newton_iterations", spin0),
        "newton_max": int(max(r["newton_iterations"] for r in rows)),
        "factorizations_mean": mean(rows, "factorizations"),
        "factorizations_mean_spin": mean(rows, "factorizations", spin0),
        "pcg_mean": mean(rows, "pcg_iterations"),
        "stages_mean_spin": mean(rows, "kinematic_stages", spin0),
        "min_distance_mm": dmin * 1e3, "thickness_mm": THICKNESS * 1e3,
        "max_strain": strain, **{k: v for k, v in res["end"].items() if k != "wall_total"},
        "first_step": rows[0]["step"],
        "intersecting_steps": [r["step"] for r in rows if r["intersects"]],
    }
    log(f"[{res['label']}] seconds per step: mean {out['wall_mean']:.2f} (still {out['wall_mean_settle']:.2f}, "
        f"spinning {out['wall_mean_spin']:.2f}), max {out['wall_max']:.2f}, CPU {out['cpu_mean']:.2f} s/step; target 3 s on 2 cores: "
        f"ratio {out['wall_mean'] / 3.0:.2f} ({'met' if out['wall_mean'] < 3.0 else 'not met'}; "
        f"{os.cpu_count()} cores here)")
    log(f"[{res['label']}] Newton iterations per step: mean {out['newton_mean']:.1f} (spinning "
        f"{out['newton_mean_spin']:.1f}), max {out['newton_max']}; factorisations per step {out['factorizations_mean']:.2f} "
        f"(spinning {out['factorizations_mean_spin']:.2f}); PCG iterations per step {out['pcg_mean']:.1f}; "
        f"kinematic stages per spinning step {out['stages_mean_spin']:.2f}")
    log(f"[{res['label']}] min distance {out['min_distance_mm']:.4f} mm (thickness {out['thickness_mm']:.3f} mm: "
        f"{'above' if dmin > THICKNESS else 'NOT above'} by {out['min_distance_mm'] - out['thickness_mm']:.4f} mm); "
        f"max strain {strain:.4f} (limit {STRAIN_LIMIT}); sphere turned {out['sphere_turned_deg']:.0f} deg")
    log(f"[{res['label']}] intersections at the end: dwnb {out['dwnb_intersects']}, ipctk {out['ipctk_intersects']}; "
        f"steps whose end state intersects (dwnb): {out['intersecting_steps'] or 'none'}")
    return out


def compare(new, old, prefix, log=print):
    spin0 = spin_steps_before() + 1
    hi = spin0 + prefix - 1
    # compare the steps both runs did (a run stopped by its wall budget did fewer)
    done_both = {r["step"] for r in old["rows"]} & {r["step"] for r in new["rows"]}
    hi = min(hi, max((k for k in done_both if k >= spin0), default=spin0 - 1))
    log("baseline (staged sphere, a factorisation per Newton iteration) against this solver, same scene:")
    log(f"{'steps':>18s} | {'wall s/step':>22s} | {'CPU s/step':>22s} | {'Newton it/step':>22s} | "
        f"{'factorisations/step':>22s}")
    table = {}
    for name, lo, h in (("still 1-%d" % (spin0 - 1), 1, spin0 - 1), ("spinning %d-%d" % (spin0, hi), spin0, hi)):
        if not any(lo <= r["step"] <= h for r in old["rows"]):
            continue  # the baseline started after these steps (from the settled state)
        cells = []
        for key in ("wall", "cpu", "newton_iterations", "factorizations"):
            b, n = mean(old["rows"], key, lo, h), mean(new["rows"], key, lo, h)
            cells.append((b, n, b / n if n else float("nan")))
        table[name] = cells
        log(f"{name:>18s} | " + " | ".join(f"{b:6.2f} / {n:6.2f} = {r:5.2f}x" for b, n, r in cells))
    nb = len([r for r in old["rows"] if spin0 <= r["step"] <= hi])
    nn = len([r for r in new["rows"] if spin0 <= r["step"] <= hi])
    log(f"(baseline / this solver = ratio; spinning steps compared: {nb} (baseline), {nn} (this solver) of {prefix})")
    return table


def render_state(state, path: str, size: int = 400) -> None:
    from PIL import Image

    from dwnb import Camera, render
    from dwnb.core.render import RenderMesh

    X, F, uv = state["X"], state["F"], state["uv"]
    # cloth: 10 cm checks of two blues, so the twist shows; sphere: 8 sectors, turning with it
    checks = (np.floor((uv[:, 0] + 0.5) / 0.1) + np.floor((uv[:, 1] + 0.5) / 0.1)) % 2
    cloth_c = np.where(checks[:, None] > 0, [0.20, 0.40, 0.75], [0.85, 0.88, 0.95])
    S0 = state["S0"]
    sector = np.floor((np.arctan2(S0[:, 2], S0[:, 0]) + np.pi) / (np.pi / 4)) % 2
    sphere_c = np.where(sector[:, None] > 0, [0.85, 0.45, 0.25], [0.95, 0.80, 0.55])
    meshes = [RenderMesh(X, F, colors=cloth_c), RenderMesh(state["S"], state["SF"], colors=sphere_c),
              RenderMesh(state["P"], state["PF"], color=(0.6, 0.6, 0.6))]
    pts = np.vstack([X, state["S"]])  # framed on the cloth and the sphere (the plate runs off the edges)
    views = []
    for az, el in ((30, 25), (0, 80)):
        cam = Camera.framing(pts, azimuth_deg=az, elevation_deg=el, width=size, height=size, margin=1.05)
        views.append(render(meshes, cam, supersample=2, shading="phong").rgb)
    img = Image.fromarray(np.concatenate(views, axis=1), "RGB")
    img = img.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    img.save(path, optimize=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=75, help="steps of the run (default 75: t = 3 s, one revolution)")
    ap.add_argument("--prefix", type=int, default=10, help="spinning steps the baseline runs (default 10)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the baseline")
    ap.add_argument("--baseline-only", action="store_true", help="run the baseline alone")
    ap.add_argument("--subdivisions", type=int, default=4, help="icosphere subdivisions (4: 2,562 vertices)")
    ap.add_argument("--check-every", type=int, default=1, help="dwnb's exact intersection test every N steps (0: end only)")
    ap.add_argument("--image", default=None, help="render the final state here (PNG)")
    ap.add_argument("--json", default=None, help="write the per-step figures and summaries here")
    ap.add_argument("--state", default=None, help="save the final state (npz)")
    ap.add_argument("--max-wall", type=float, default=float("inf"), help="stop the run cleanly after this many s")
    ap.add_argument("--baseline-max-wall", type=float, default=float("inf"), help="the same for the baseline")
    ap.add_argument("--settled", default=None,
                    help="the run saves the settled state (t = 1 s) here; the baseline then starts from it "
                         "(its settle is not rerun) when --baseline-from-settled is given")
    ap.add_argument("--baseline-from-settled", action="store_true")
    ap.add_argument("--resume", default=None, help="go on from a --state file of a stopped run (with --json: its figures)")
    ap.add_argument("--compare-with", default=None,
                    help="with --baseline-only: a --json file of an earlier run to set the baseline beside")
    ap.add_argument("--render-state", default=None, help="only render a saved state (npz) to --image")
    args = ap.parse_args(argv)

    def log(msg):
        print(msg, flush=True)

    if args.render_state:
        st = dict(np.load(args.render_state))
        if "F" not in st:  # a per-step state: the meshes come from the scene
            _, F, uv, S0, SF, P, PF = scene(args.subdivisions)
            st = {"F": F, "uv": uv, "S0": S0, "SF": SF, "P": P, "PF": PF, **st}
        render_state(st, args.image)
        log(f"rendered {args.render_state} to {args.image} ({os.path.getsize(args.image) / 1024:.0f} KB)")
        return 0
    out = {"machine": {"cores": os.cpu_count()}}
    new = old = None
    if not args.baseline_only:
        start, before = None, []
        if args.resume:  # go on from a saved state (a run stopped by its wall budget), keeping its figures
            start = dict(np.load(args.resume))
            if args.json and os.path.exists(args.json):
                with open(args.json) as fh:
                    before = [r for r in json.load(fh)["new"]["rows"] if r["step"] <= int(start["step"])]
            log(f"resuming after step {int(start['step'])} ({len(before)} earlier steps' figures kept)")

        def progress(rows, st):  # the figures so far and the latest state, in case the run is stopped
            if args.json:
                with open(args.json, "w") as fh:
                    json.dump({**out, "new": {"rows": before + rows}}, fh, indent=1, default=float)
            if args.state:
                np.savez_compressed(args.state, **st)

        new = run("new", args.steps, False, args.subdivisions, args.check_every, log, max_wall=args.max_wall,
                  start=start, settle_checkpoint=args.settled, on_step=progress)
        new["rows"] = before + new["rows"]
        out["new"] = {"summary": summary(new, log), "rows": new["rows"]}
        if args.state and new["rows"]:
            np.savez_compressed(args.state, **new["state"], step=new["rows"][-1]["step"])
        if args.image and new["rows"]:
            render_state(new["state"], args.image)
            log(f"final state rendered to {args.image} ({os.path.getsize(args.image) / 1024:.0f} KB)")
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(out, fh, indent=1, default=float)
    if not args.no_baseline:
        start = dict(np.load(args.settled)) if args.baseline_from_settled else None
        old = run("baseline", spin_steps_before() + args.prefix, True, args.subdivisions, args.check_every, log,
                  max_wall=args.baseline_max_wall, start=start)
        out["baseline"] = {"summary": summary(old, log), "rows": old["rows"]}
        if new is None and args.compare_with:
            with open(args.compare_with) as fh:
                new = json.load(fh)["new"]
        if new is not None:
            out["comparison"] = compare(new, old, args.prefix, log)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
