"""Cloth solver benchmark (issue 5), side by side in one run on one machine.

(a) a 50x50 cloth dropped on a ~2,000-triangle sphere: the contact work of one Newton
    iteration (broad phase, barrier + PSD Hessian, CCD) against ipctk 1.6.1's on the same
    configuration and step, and dwnb's total time per step;
(c) --rotating: Codim-IPC's cloth on a rotating sphere (friction twisting), ~8,000 vertices:
    time per step, Newton iterations, minimum distance.

    python benchmarks/cloth_vs_ipctk.py [--steps 15] [--rotating --rotating-steps 3]

ipctk is the test extra (pip install ipctk==1.6.1).
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh

from dwnb import _core
from dwnb.core.cloth import ClothSolver, SolverSettings, has_intersections, square_cloth

try:
    import ipctk
except ImportError as e:  # the peer is optional
    raise SystemExit(f"{e}: install the peer with  pip install ipctk==1.6.1") from e

THICKNESS, DHAT = 0.318e-3, 1e-3


def sphere(radius, count=(23, 23)):
    s = trimesh.creation.uv_sphere(radius=radius, count=list(count))
    return np.asarray(s.vertices), np.asarray(s.faces)


def best_of(f, repeats=5):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def ipctk_contact_work(V, F, uv, S, SF, dx):
    rest = np.concatenate([np.c_[uv[:, 0], np.zeros(len(uv)), uv[:, 1]], S])
    faces = np.concatenate([F, SF + len(V)])
    X = np.concatenate([V, S])
    X1 = np.concatenate([V + dx, S])
    mesh = ipctk.CollisionMesh(rest, ipctk.edges(faces), faces)
    potential = ipctk.BarrierPotential(DHAT, 1.0)
    collisions = ipctk.NormalCollisions()

    def broad():
        collisions.build(mesh, X, DHAT, THICKNESS, ipctk.LBVH())
    def barrier():
        g = potential.gradient(collisions, mesh, X)
        H = potential.hessian(collisions, mesh, X, ipctk.PSDProjectionMethod.CLAMP)
        return potential(collisions, mesh, X), g, H
    def ccd():
        return ipctk.compute_collision_free_stepsize(mesh, X, X1, THICKNESS, ipctk.LBVH(), ipctk.AdditiveCCD())
    tb, _ = best_of(broad)
    th, (value, _, _) = best_of(barrier)
    tc, alpha = best_of(ccd)
    return dict(broad_phase=tb, barrier_and_hessian=th, ccd=tc, barrier=value, alpha=alpha, stencils=len(collisions))


def drop(args):
    S, SF = sphere(0.3)
    V, F, uv = square_cloth(50, 1.0, height=0.3 + 0.02)
    print(f"(a) 50x50 cloth ({len(V)} vertices, {len(F)} faces) on a {len(SF)}-triangle sphere, dt 0.04 s")
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(S, SF))
    steps, prev = [], solver.positions
    t0 = time.perf_counter()
    for i in range(args.steps):
        st = solver.step()
        steps.append(st)
        print(f"  step {i:2d}: {st.newton_iterations:3d} it, {st.ccd_limited_steps:3d} CCD-limited, "
              f"{st.num_contacts:5d} contacts, min d {st.min_distance * 1e3:.4f} mm, strain {st.max_strain:.4f}, "
              f"{st.projected_iterations:3d} projected, {st.symbolic_analyses} analyses, "
              f"{st.time_total:.2f} s (assembly {st.time_assembly:.2f}, solve {st.time_solve:.2f}, "
              f"broad {st.time_broad_phase:.2f}, ccd {st.time_ccd:.2f})", flush=True)
        if i < args.steps - 1:
            prev = solver.positions
    wall = time.perf_counter() - t0
    x = solver.positions
    dx = x - prev  # the last step's motion as the CCD query
    ours = {k: [] for k in ("broad_phase", "barrier_and_hessian", "ccd", "combined_sweep")}
    for _ in range(5):
        w = _core.cloth.testing.time_contact_iteration(solver._core, dx)
        for k in ours:
            ours[k].append(w[k])
    ours = {k: min(v) for k, v in ours.items()} | {k: w[k] for k in ("barrier", "alpha", "stencils")}
    theirs = ipctk_contact_work(x, F, uv, S, SF, dx)
    contact = [s for s in steps if s.num_contacts > 0]
    print(f"  contact work of one Newton iteration at the step-{args.steps} state (best of 5, ms):")
    print(f"  {'':22s} {'dwnb':>9s} {'ipctk':>9s} {'ratio':>7s}")
    tot_o = tot_t = 0
    for k in ("broad_phase", "barrier_and_hessian", "ccd"):
        tot_o += ours[k]; tot_t += theirs[k]
        print(f"  {k:22s} {ours[k] * 1e3:9.2f} {theirs[k] * 1e3:9.2f} {theirs[k] / ours[k]:6.2f}x")
    print(f"  {'total':22s} {tot_o * 1e3:9.2f} {tot_t * 1e3:9.2f} {tot_t / tot_o:6.2f}x  (ipctk time / dwnb time)")
    per_it = ours["combined_sweep"] + ours["barrier_and_hessian"]
    print(f"  dwnb's solver does one sweep per iteration (CCD bound + the line search's stencils, "
          f"{w['sweep_candidates']} candidates): {ours['combined_sweep'] * 1e3:.2f} ms; per-iteration contact work "
          f"{per_it * 1e3:.2f} ms vs ipctk {tot_t * 1e3:.2f} ms = {tot_t / per_it:.2f}x")
    print(f"  same barrier value: dwnb {ours['barrier']:.12e}, ipctk {theirs['barrier']:.12e}; "
          f"CCD step: dwnb {ours['alpha']:.4f}, ipctk {theirs['alpha']:.4f}")
    print(f"  total: {wall:.1f} s for {args.steps} steps = {wall / args.steps:.2f} s/step "
          f"({np.mean([s.time_total for s in contact]) if contact else float('nan'):.2f} s/step in contact, "
          f"{np.mean([s.newton_iterations for s in contact]) if contact else 0:.1f} Newton it/step); "
          f"intersections: {has_intersections(x, F, (S, SF))}")


def rotating(args):
    S, SF = sphere(0.3)
    n = 90
    V, F, uv = square_cloth(n, 1.0, height=0.3 + 0.005)
    print(f"(c) cloth on a rotating sphere: {len(V)} vertices, {len(F)} faces, sphere {len(SF)} triangles, "
          f"friction 0.2, 1 rev/2.5 s after the first steps")
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(S, SF))
    omega = 2 * np.pi / 2.5
    t0 = time.perf_counter()
    done, its, dmin = 0, [], np.inf
    for i in range(args.rotating_steps):
        if time.perf_counter() - t0 > args.rotating_wall:
            break
        a = omega * 0.04 * (i + 1)
        R = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
        st = solver.step(obstacle_vertices=S @ R.T)
        print(f"  step {i:2d}: {st.newton_iterations:3d} it, {st.kinematic_stages} stages, {st.num_contacts:5d} contacts, "
              f"min d {st.min_distance * 1e3:.4f} mm, {st.time_total:.2f} s (assembly {st.time_assembly:.2f}, "
              f"solve {st.time_solve:.2f}, broad {st.time_broad_phase:.2f}, ccd {st.time_ccd:.2f}), "
              f"sphere turned {np.degrees(a):.0f} deg", flush=True)
        done += 1
        its.append(st.newton_iterations)
        dmin = min(dmin, st.min_distance)
    print(f"  {done} steps ({done * 0.04:.2f} s simulated, sphere turned {np.degrees(omega * 0.04 * done):.0f} deg): "
          f"{(time.perf_counter() - t0) / max(done, 1):.2f} s/step, {np.mean(its):.1f} Newton it/step, "
          f"smallest distance {dmin * 1e3:.4f} mm (thickness {THICKNESS * 1e3:.3f}), "
          f"intersections at the end: {has_intersections(solver.positions, F, (solver.obstacle_positions, SF))}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=15)
    p.add_argument("--rotating", action="store_true")
    p.add_argument("--rotating-steps", type=int, default=3)
    p.add_argument("--rotating-wall", type=float, default=float("inf"), help="stop (c) after this many seconds")
    p.add_argument("--skip-drop", action="store_true", help="run (c) alone")
    args = p.parse_args()
    if not args.skip_drop:
        drop(args)
    if args.rotating:
        rotating(args)
