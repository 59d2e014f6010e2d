"""Cloth solver benchmark (issue 5, b): the 50x50 drop on a 2,112-triangle sphere with dwnb's
Codim-IPC style solver and with newton's VBD (Vertex Block Descent, newton==1.8.0 on warp's CPU
back end), side by side in one run on one machine.

Both drop the same 1 m cloth (2,500 vertices) from 2 cm above the same sphere mesh (r = 0.3 m)
with cotton's mass (0.150 kg/m^2) and membrane stiffness (mu h, lambda h from E = 0.821 MPa,
nu = 0.243, h = 0.318 mm), each at its own usual time step: dwnb dt = 0.04 s (Codim-IPC), VBD
60 frames/s x 10 substeps x 10 iterations (newton's cloth examples). Reported: wall time per
simulated second, and the deepest penetration of any cloth vertex into the sphere (its signed
distance to the sphere mesh below zero), plus the smallest vertex-sphere distance and the exact
intersection test on the final state.

    python benchmarks/cloth_vs_newton.py [--seconds 0.5]

newton is not a dwnb dependency: pip install --no-deps newton==1.8.0 (needs warp-lang).
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh

from dwnb.core.cloth import ClothSolver, has_intersections, square_cloth
from dwnb.core.proximity import signed_distance

try:
    import newton
    import warp as wp
except ImportError as e:  # the peer is optional
    raise SystemExit(f"{e}: install the peer with  pip install --no-deps newton==1.8.0") from e
wp.config.quiet = True

RADIUS, HEIGHT = 0.3, 0.3 + 0.02
DENSITY, THICKNESS, YOUNG, POISSON = 472.6, 0.318e-3, 0.821e6, 0.243


def sphere(radius, count=(23, 23)):
    s = trimesh.creation.uv_sphere(radius=radius, count=list(count))
    return np.asarray(s.vertices), np.asarray(s.faces)


def signed_distances(points, S, SF):
    """Signed distance of each point to the sphere mesh (< 0 inside), m."""
    return signed_distance(S, SF, points)


def intersections(x, F, S, SF):
    """Exact tests on a final state: 'none', or which of cloth-sphere / cloth-cloth cross."""
    found = [name for name, hit in (("cloth-sphere", has_intersections(x, F, (S, SF), self_intersections=False)),
                                    ("cloth-cloth", has_intersections(x, F, None, self_intersections=True))) if hit]
    return " and ".join(found) or "none"


def run_dwnb(seconds, S, SF):
    V, F, uv = square_cloth(50, 1.0, height=HEIGHT)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(S, SF))
    steps = int(round(seconds / solver.settings.dt))
    deepest = 0.0
    t0 = time.perf_counter()
    its = []
    for _ in range(steps):
        st = solver.step()
        its.append(st.newton_iterations)
    wall = time.perf_counter() - t0
    x = solver.positions
    sd = signed_distances(x, S, SF)
    deepest = max(deepest, -sd.min())
    return dict(name="dwnb (IPC, dt 0.04)", wall=wall, steps=steps, sim=steps * solver.settings.dt, x=x, F=F,
                deepest=max(deepest, 0.0), min_sd=sd.min(), iterations=np.mean(its),
                intersects=intersections(x, F, S, SF))


def run_newton(seconds, S, SF, fps=60, substeps=10, iterations=10):
    V, F, _ = square_cloth(50, 1.0, height=HEIGHT)
    # newton is z up: (x, y, z)_dwnb -> (x, -z, y)_newton, a rotation
    to_n = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)
    Vn, Sn = V @ to_n.T, S @ to_n.T
    builder = newton.ModelBuilder()
    mu_h = YOUNG / (2 * (1 + POISSON)) * THICKNESS
    lam_h = YOUNG * POISSON / (1 - POISSON**2) * THICKNESS
    builder.add_cloth_mesh(pos=wp.vec3(0.0, 0.0, 0.0), rot=wp.quat_identity(), scale=1.0, vel=wp.vec3(0.0, 0.0, 0.0),
                           vertices=[wp.vec3(*p) for p in Vn], indices=F.reshape(-1).tolist(),
                           density=DENSITY * THICKNESS, tri_ke=mu_h, tri_ka=lam_h, tri_kd=1e-2,
                           edge_ke=1e-3, edge_kd=0.0, particle_radius=THICKNESS)
    cfg = builder.default_shape_cfg.copy()
    cfg.mu = 0.2
    builder.add_shape_mesh(body=-1, mesh=newton.Mesh(Sn, SF.reshape(-1)), cfg=cfg)
    builder.color(include_bending=True)
    model = builder.finalize(device="cpu")
    model.soft_contact_ke = 1.0e3
    model.soft_contact_kd = 1.0e-1
    model.soft_contact_mu = 0.2
    solver = newton.solvers.SolverVBD(model, iterations=iterations, particle_enable_self_contact=True,
                                      particle_self_contact_margin=THICKNESS, particle_self_contact_gap=THICKNESS)
    pipeline = newton.CollisionPipeline(model)
    contacts = pipeline.contacts()
    s0, s1, control = model.state(), model.state(), model.control()
    dt = 1.0 / (fps * substeps)
    frames = int(round(seconds * fps))

    def frame():
        nonlocal s0, s1
        for _ in range(substeps):
            s0.clear_forces()
            pipeline.collide(s0, contacts)
            solver.step(s0, s1, control, contacts, dt)
            s0, s1 = s1, s0

    t = time.perf_counter()
    frame()  # the first frame compiles warp's kernels: timed apart
    compile_s = time.perf_counter() - t
    deepest = 0.0
    t0 = time.perf_counter()
    for _ in range(frames - 1):
        frame()
        x = s0.particle_q.numpy() @ to_n  # back to y up
        deepest = max(deepest, -signed_distances(x, S, SF).min())
    wall = time.perf_counter() - t0
    x = s0.particle_q.numpy() @ to_n
    sd = signed_distances(x, S, SF)
    return dict(name=f"newton VBD ({fps} fps x {substeps} substeps x {iterations} it)", wall=wall,
                steps=(frames - 1) * substeps, sim=(frames - 1) / fps, x=x, F=F, deepest=max(deepest, 0.0),
                min_sd=sd.min(), compile=compile_s, intersects=intersections(x, F, S, SF))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=0.5, help="simulated time per solver")
    args = p.parse_args()
    S, SF = sphere(RADIUS)
    print(f"(b) 50x50 cloth (2,500 vertices) dropped on a {len(SF)}-triangle sphere, {args.seconds} s simulated")
    rows = [run_dwnb(args.seconds, S, SF), run_newton(args.seconds, S, SF)]
    for r in rows:
        extra = f", {r['iterations']:.1f} Newton it/step" if "iterations" in r else f", first frame (kernel build) {r['compile']:.1f} s"
        print(f"  {r['name']}: {r['wall'] / r['sim']:.2f} s per simulated second ({r['steps']} steps{extra}); "
              f"deepest penetration {r['deepest'] * 1e3:.3f} mm, smallest vertex-sphere distance "
              f"{r['min_sd'] * 1e3:.3f} mm, intersections at the end: {r['intersects']}")
    a, b = rows
    print(f"  time ratio newton / dwnb: {(b['wall'] / b['sim']) / (a['wall'] / a['sim']):.2f}x")


if __name__ == "__main__":
    main()
