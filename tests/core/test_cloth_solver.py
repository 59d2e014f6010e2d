"""The assembled incremental potential against finite differences, the standard drop scene,
kinematic vertices, springs, self-contact, progress/cancel, caps and their typed errors, and bad input."""
import numpy as np
import pytest
import trimesh

from dwnb import _core
from dwnb.core.cloth import (ClothMaterial, ClothSolver, SolverError, SolverSettings, StepFailed, has_intersections,
                             simulate, square_cloth)
from cloth_fd import fd_gradient, fd_jacobian, relative_error

THICKNESS = ClothMaterial().thickness
testing = _core.cloth.testing


def sphere(radius=0.2, subdivisions=2):
    s = trimesh.creation.icosphere(subdivisions, radius=radius)
    return np.asarray(s.vertices), np.asarray(s.faces)


def test_incremental_potential_matches_finite_differences():
    """Inertia, gravity, membrane with strain limit, bending, springs, barrier and lagged friction at once."""
    rng = np.random.default_rng(0)
    V, F, uv = square_cloth(5, 0.04)
    P, Q, _ = square_cloth(3, 0.2)
    V[:, 1] = THICKNESS + rng.uniform(0.3, 0.7, len(V)) * 1e-3  # every vertex in the barrier's band
    solver = ClothSolver(V, F, rest_uv=uv, velocities=0.05 * rng.normal(size=V.shape), fixed=[0],
                         springs=[[1, 7], [3, 20]], obstacles=(P, Q), material=ClothMaterial(friction=0.3),
                         settings=SolverSettings(dt=0.01))
    core = solver._core
    testing.begin_step(core, 1e3)
    assert testing.num_friction_stencils(core) > 0
    dof = core.dof_map()
    free = dof >= 0
    x0 = V + 2e-5 * rng.normal(size=V.shape) * [1, 0.2, 1]

    def embed(y):
        x = x0.copy()
        x[free] = y.reshape(-1, 3)
        return x

    y0 = x0[free].ravel()
    e, g, r, cidx, vals = testing.incremental_potential(core, x0, 2)
    assert np.isfinite(e)
    H = np.zeros((len(g), len(g)))
    np.add.at(H, (r, cidx), vals)
    fdg = fd_gradient(lambda y: testing.incremental_potential(core, embed(y), 0)[0], y0, 1e-8)
    assert relative_error(fdg, g) < 1e-6
    fdH = fd_jacobian(lambda y: testing.incremental_potential(core, embed(y), 1)[1], y0, 1e-8)
    assert relative_error(fdH, H) < 1e-6
    # the projected Hessian is positive semi-definite
    e, g, r, cidx, vals = testing.incremental_potential(core, x0, 2, True)
    Hp = np.zeros((len(g), len(g)))
    np.add.at(Hp, (r, cidx), vals)
    assert np.linalg.eigvalsh(Hp).min() > 0


def test_cloth_dropped_on_a_sphere_settles_without_intersection():
    V, F, uv = square_cloth(11, 0.5, height=0.23)
    S = sphere()
    # A solver tolerance 100x below the settle threshold, and the speed measured from
    # consecutive frames, so "settled" is not just "Newton stopped at its tolerance".
    settings = SolverSettings(newton_tolerance=1e-5)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=S, settings=settings)
    seen = []
    result = solver.simulate(130, progress=lambda i, st: seen.append(st.max_speed))
    assert len(seen) == 130 and not result.cancelled
    last = result.steps[-1]
    speeds = np.linalg.norm(np.diff(result.frames, axis=0), axis=2).max(axis=1) / settings.dt
    # After 5.2 s it still creeps at a few mm/s (friction 0.2 on a small sphere); with the
    # old default tolerance the same test read "< 1e-3 m/s" only because Newton stopped there.
    assert speeds[-1] < 1e-2 and speeds[-1] < 0.01 * speeds.max()  # m/s
    assert abs(last.max_speed - speeds[-1]) < 1e-6
    assert min(st.min_distance for st in result.steps) < 0.01  # it did land
    assert min(st.min_distance for st in result.steps) > THICKNESS
    assert max(st.max_strain for st in result.steps) < ClothMaterial().strain_limit
    assert not has_intersections(result.positions, F, S)
    assert result.positions[:, 1].min() < 0.1  # draped over, not stuck on top
    assert last.newton_iterations >= 1 and last.time_total > 0


def test_the_same_input_gives_the_same_drape_bit_for_bit():
    """The assembly sums fixed chunks in a fixed order: two runs agree exactly (with sums
    per thread, in whatever order the threads finished, they drifted apart in the last
    bits, and a marginal step could fail in one run and not the other)."""
    V, F, uv = square_cloth(21, 0.5, height=0.205)  # ~2,500 elements: two chunks
    runs = [ClothSolver(V, F, rest_uv=uv, obstacles=sphere()).simulate(8) for _ in range(2)]
    assert np.array_equal(runs[0].positions, runs[1].positions)
    assert [st.newton_iterations for st in runs[0].steps] == [st.newton_iterations for st in runs[1].steps]
    assert np.abs(runs[0].positions - V).max() > 0.01  # it moved: the drape did something


def test_one_thread_gives_the_drape_of_many():
    """Capping the core's threads (what a worker process sharing the machine does,
    dwnb.core.threads) changes the speed, not the result: the chunks and their order do
    not depend on how many threads run them."""
    import torch

    from dwnb.core.threads import core_max_threads, limit_threads

    V, F, uv = square_cloth(21, 0.5, height=0.205)
    default, torch_threads = core_max_threads(), torch.get_num_threads()
    try:
        assert limit_threads(1) == 1 and core_max_threads() == 1 and torch.get_num_threads() == 1
        one = ClothSolver(V, F, rest_uv=uv, obstacles=sphere()).simulate(6)
    finally:
        _core.set_max_threads(0)
        torch.set_num_threads(torch_threads)
    assert core_max_threads() == default
    many = ClothSolver(V, F, rest_uv=uv, obstacles=sphere()).simulate(6)
    assert np.array_equal(one.positions, many.positions)
    with pytest.raises(ValueError, match="at least 1 thread"):
        limit_threads(0)


def test_cholesky_orderings_give_the_same_drape():
    """CHOLMOD's fill-reducing orderings (SolverSettings.cholesky_ordering) change the
    factor's cost and its round-off, so the drape within Newton's tolerance (1e-3 m/s
    over a 40 ms step: 40 um an iteration), not more; an unknown one is refused."""
    V, F, uv = square_cloth(15, 0.5, height=0.205)
    runs = {o: ClothSolver(V, F, rest_uv=uv, obstacles=sphere(), settings=SolverSettings(cholesky_ordering=o)).simulate(4)
            for o in ("auto", "amd", "metis", "nesdis")}
    for o, run in runs.items():
        assert np.abs(run.positions - runs["auto"].positions).max() < 5e-4, o
        assert not has_intersections(run.positions, F, sphere()), o
        assert min(st.min_distance for st in run.steps) > THICKNESS, o
    with pytest.raises(ValueError, match="cholesky_ordering: expected one of"):
        ClothSolver(V, F, rest_uv=uv, settings=SolverSettings(cholesky_ordering="colamd"))


def test_self_contact_two_sheets_fall_onto_a_plane():
    V1, F1, uv1 = square_cloth(6, 0.1, height=0.004)
    V2, F2, uv2 = square_cloth(6, 0.1, height=0.012, center=(0.01, 0.0))
    V, F, uv = np.r_[V1, V2], np.r_[F1, F2 + len(V1)], np.r_[uv1, uv2]
    P, Q, _ = square_cloth(3, 0.4)
    result = simulate(V, F, 12, rest_uv=uv, obstacles=(P, Q), settings=SolverSettings(dt=0.02))
    assert not has_intersections(result.positions, F, (P, Q))
    assert all(st.min_distance > THICKNESS for st in result.steps)
    upper, lower = result.positions[len(V1):, 1], result.positions[: len(V1), 1]
    assert upper.min() > lower.max() - 1e-9 or upper.mean() > lower.mean() + THICKNESS


def test_fixed_vertices_follow_their_script_and_springs_pull():
    V, F, uv = square_cloth(5, 0.1)
    fixed = [0, 4]
    target = V[fixed] + [0.0, 0.01, 0.0]
    solver = ClothSolver(V, F, rest_uv=uv, fixed=fixed, springs=[[20, 24]], settings=SolverSettings(self_collision=False))
    d0 = np.linalg.norm(V[20] - V[24])
    for _ in range(5):
        solver.step(fixed_positions=target)
    assert np.allclose(solver.positions[fixed], target)
    assert np.linalg.norm(solver.positions[20] - solver.positions[24]) < d0


def test_moving_obstacle_lifts_the_cloth_without_crossing():
    V, F, uv = square_cloth(6, 0.2, height=0.0025)
    P, Q, _ = square_cloth(3, 0.4)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(P, Q), settings=SolverSettings(dt=0.02))
    for k in range(1, 6):
        st = solver.step(obstacle_vertices=P + [0, 0.004 * k, 0])
        assert st.min_distance > THICKNESS
    assert solver.positions[:, 1].min() > 0.02 + THICKNESS
    assert not has_intersections(solver.positions, F, (solver.obstacle_positions, Q))


@pytest.mark.parametrize("in_newton", [True, False], ids=["in_newton", "staged"])
def test_cloth_resting_on_a_moving_obstacle_is_carried_along(in_newton):
    # the cloth falls onto the plane and rests there at about the thickness; a fast lift
    # would let CCD move the plane almost nowhere: inside Newton the plane's vertices are
    # unknowns that push the cloth up; staged, the carried stage moves cloth and plane
    V, F, uv = square_cloth(6, 0.2, height=0.002)
    P, Q, _ = square_cloth(3, 0.4)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(P, Q),
                         settings=SolverSettings(dt=0.02, kinematic_in_newton=in_newton))
    for _ in range(6):
        solver.step()
    assert solver.min_distance() < THICKNESS + 1e-3       # resting on it
    st = solver.step(obstacle_vertices=P + [0, 0.03, 0])  # 3 cm in one 20 ms step
    if in_newton:
        assert st.al_vertices > 0 and st.staged_fallbacks == 0
    else:
        assert st.carried_stages >= 1 and st.al_vertices == 0
    assert np.array_equal(solver.obstacle_positions, P + [0, 0.03, 0])
    assert st.min_distance > THICKNESS
    assert solver.positions[:, 1].min() > 0.03 + THICKNESS
    assert not has_intersections(solver.positions, F, (solver.obstacle_positions, Q))


def test_a_failed_step_leaves_the_solver_as_it_was():
    V, F, uv = square_cloth(11, 0.5, height=0.205)
    S = sphere()
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=S, velocities=np.tile([0, -2.0, 0], (len(V), 1)),
                         settings=SolverSettings(max_newton_iterations=2))
    x0, v0, o0 = solver.positions, solver.velocities, solver.obstacle_positions
    with pytest.raises(RuntimeError, match="Newton did not converge"):
        solver.step(obstacle_vertices=S[0] + [0, 0.01, 0])
    assert np.array_equal(solver.positions, x0) and np.array_equal(solver.velocities, v0)
    assert np.array_equal(solver.obstacle_positions, o0)


def test_progress_can_cancel():
    V, F, uv = square_cloth(4, 0.1)
    result = simulate(V, F, 10, rest_uv=uv, progress=lambda i, st: i < 2)
    assert result.cancelled and len(result.frames) == 3 and len(result.steps) == 3


def test_caps_turn_a_stuck_solve_into_an_error():
    V, F, uv = square_cloth(11, 0.5, height=0.205)
    S = sphere()
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=S, velocities=np.tile([0, -2.0, 0], (len(V), 1)),
                         settings=SolverSettings(max_newton_iterations=2))
    with pytest.raises(RuntimeError, match="Newton did not converge"):
        solver.step()
    # a cap in iterations (no wall-clock cap: no outcome depends on the machine's speed):
    # the first step of a drop from rest needs more than one Newton iteration
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=S, settings=SolverSettings(max_newton_iterations=1))
    x0, v0 = solver.positions, solver.velocities
    with pytest.raises(RuntimeError, match="max_newton_iterations"):
        solver.step()
    assert np.array_equal(solver.positions, x0) and np.array_equal(solver.velocities, v0)


def test_a_failing_step_raises_step_failed_a_runtime_error():
    assert issubclass(StepFailed, SolverError) and issubclass(SolverError, RuntimeError)
    assert _core.StepFailed is StepFailed and _core.SolverError is SolverError
    V, F, uv = square_cloth(11, 0.5, height=0.205)
    S = sphere()
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=S, settings=SolverSettings(max_newton_iterations=1))
    with pytest.raises(StepFailed, match="Newton did not converge in 1 iterations") as failed:
        solver.step()
    assert isinstance(failed.value, RuntimeError) and isinstance(failed.value, SolverError)
    # the kinematic stages' cap: a pinned cloth vertex rests on the plane, which cannot
    # then be lifted past it
    V2, F2, uv2 = square_cloth(6, 0.2, height=0.002)
    P, Q, _ = square_cloth(3, 0.4)
    pinned = ClothSolver(V2, F2, rest_uv=uv2, obstacles=(P, Q), fixed=[0],
                         settings=SolverSettings(dt=0.02, max_kinematic_stages=4))
    for _ in range(4):
        pinned.step()
    x0, v0, o0 = pinned.positions, pinned.velocities, pinned.obstacle_positions
    with pytest.raises(StepFailed, match="could not reach their targets in 4 CCD-safe stages"):
        pinned.step(obstacle_vertices=P + [0, 0.03, 0])
    assert np.array_equal(pinned.positions, x0) and np.array_equal(pinned.velocities, v0)
    assert np.array_equal(pinned.obstacle_positions, o0)
    # bad input stays a ValueError, not a solver failure
    with pytest.raises(ValueError) as bad:
        solver.step(obstacle_vertices=np.full_like(S[0], np.nan))
    assert not isinstance(bad.value, SolverError)


def test_bad_input_raises_clear_errors():
    V, F, uv = square_cloth(4, 0.4, height=0.0)
    S = sphere(0.1)
    with pytest.raises(ValueError, match="intersects"):
        ClothSolver(V, F, rest_uv=uv, obstacles=S)  # the plane cuts through the sphere
    with pytest.raises(ValueError, match="within the thickness"):
        ClothSolver(V + [0, 0.1 + 1e-4, 0], F, rest_uv=uv, obstacles=(S[0], S[1]))
    bad = V.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        ClothSolver(bad, F, rest_uv=uv)
    with pytest.raises(ValueError, match="empty"):
        ClothSolver(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    flat = uv.copy()
    flat[F[2]] = flat[F[2][0]]  # collapse one rest triangle
    with pytest.raises(ValueError, match="degenerate rest triangle"):
        ClothSolver(V, F, rest_uv=flat)
    with pytest.raises(ValueError, match="rest_positions"):
        ClothSolver(V, F, rest_positions=np.zeros((len(F), 3)))
    with pytest.raises(ValueError, match="faces"):
        ClothSolver(V, F + 100, rest_uv=uv)
    solver = ClothSolver(V + [0, 1, 0], F, rest_uv=uv)
    with pytest.raises(ValueError, match="obstacle_vertices"):
        solver.step(obstacle_vertices=np.zeros((5, 3)))
