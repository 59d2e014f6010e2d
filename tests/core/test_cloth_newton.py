"""The Newton solve's machinery: symbolic-analysis reuse, the two sparse Cholesky
back ends, the combined CCD / contact sweep, and a bound on Newton iterations."""
import numpy as np
import pytest
import trimesh

from dwnb import _core
from dwnb.core.cloth import ClothMaterial, ClothSolver, SolverSettings, has_intersections, square_cloth

# two drapes whose Newton solves stop one iteration apart in some step (thread-order
# round-off tipping a convergence test) end this far apart, measured 5e-5 m over 6 steps
ONE_ITERATION_APART = 2e-4


def sphere(radius=0.2, subdivisions=2):
    s = trimesh.creation.icosphere(subdivisions, radius=radius)
    return np.asarray(s.vertices), np.asarray(s.faces)


def drop(steps, membrane="tension_field", **settings):
    V, F, uv = square_cloth(9, 0.4, height=0.21)
    S = sphere()
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=S, material=ClothMaterial(membrane=membrane),
                         settings=SolverSettings(**settings))
    stats = [solver.step() for _ in range(steps)]
    return solver, stats, F, S


# The two comparisons below run the StVK membrane: the tension-field one has nearly
# energy-free compressed modes, so round-off alone (thread-order dependent assembly)
# picks among wrinkle patterns 2e-4 m apart after a few steps, which says nothing about
# the linear solvers compared here.
def test_symbolic_reuse_gives_the_same_steps():
    a, sa, _, _ = drop(6, membrane="stvk", linear_solver="ldlt", reuse_symbolic=True, reuse_factorization=False)
    b, sb, _, _ = drop(6, membrane="stvk", linear_solver="ldlt", reuse_symbolic=False, reuse_factorization=False)
    # the same Newton path; thread-order round-off in the parallel assembly can tip a
    # convergence test by one iteration, never more
    assert all(abs(x.newton_iterations - y.newton_iterations) <= 1 for x, y in zip(sa, sb))
    # equal up to the round-off of the parallel (thread-order dependent) assembly: where it
    # tips a convergence test, the runs end a step one Newton iteration apart (up to 5e-5 m
    # after 6 steps, measured on two identical direct runs)
    assert np.allclose(a.positions, b.positions, rtol=0, atol=ONE_ITERATION_APART)
    # without reuse every factorisation is analysed; with it only pattern changes are
    assert sum(s.symbolic_analyses for s in sa) < sum(s.symbolic_analyses for s in sb)
    assert sum(s.symbolic_analyses for s in sb) >= sum(s.newton_iterations for s in sb)
    assert all(s.pcg_iterations == 0 and s.factorizations >= s.newton_iterations for s in sa)


def test_factorisation_reuse_as_pcg_preconditioner_gives_the_same_steps():
    # PCG preconditioned by the last factorisation, to a relative residual of 1e-6:
    # the same drape as a factorisation per Newton iteration, with far fewer of them
    a, sa, _, _ = drop(6, membrane="stvk", reuse_factorization=True, pcg_tolerance=1e-6, pcg_max_iterations=30)
    b, sb, _, _ = drop(6, membrane="stvk", reuse_factorization=False)
    # within the solver's own convergence: the threaded assembly sums in an order that varies,
    # so even two direct runs can stop one Newton iteration apart, 5e-5 m from each other
    assert np.allclose(a.positions, b.positions, rtol=0, atol=ONE_ITERATION_APART)
    fa, fb = sum(s.factorizations for s in sa), sum(s.factorizations for s in sb)
    assert fb >= sum(s.newton_iterations for s in sb)
    assert fa < 0.8 * fb
    assert sum(s.pcg_iterations for s in sa) > 0
    assert all(s.time_factorization <= s.time_solve for s in sa)


def test_a_pcg_that_cannot_converge_refactorises():
    # zero PCG iterations allowed: every system is factorised, as without reuse
    a, sa, _, _ = drop(3, membrane="stvk", reuse_factorization=True, pcg_max_iterations=0)
    assert all(s.factorizations >= s.newton_iterations for s in sa)


@pytest.mark.skipif(not _core.cloth.cholmod_available(), reason="built without CHOLMOD")
def test_cholmod_and_simplicial_ldlt_agree():
    a, sa, _, _ = drop(5, membrane="stvk", linear_solver="cholmod")
    b, sb, _, _ = drop(5, membrane="stvk", linear_solver="ldlt")
    assert all(abs(x.newton_iterations - y.newton_iterations) <= 1 for x, y in zip(sa, sb))
    # two factorisations' round-off, carried through ~95 Newton iterations: 1.2e-6 m
    # measured, 1.04e-5 m since the converged step is taken (one solver ends a step one
    # iteration later, here the second), within the Newton tolerance (|p| < 4e-5 m per step)
    assert np.allclose(a.positions, b.positions, rtol=0, atol=4e-5)
    c, sc, _, _ = drop(5, membrane="stvk", linear_solver="cholmod_simplicial")
    assert np.allclose(a.positions, c.positions, rtol=0, atol=ONE_ITERATION_APART)


def test_unknown_linear_solver_is_an_error():
    with pytest.raises(ValueError, match="linear_solver"):
        drop(1, linear_solver="pardiso")


def test_newton_iterations_per_step_stay_bounded_on_a_drop():
    solver, stats, F, S = drop(12)
    contact = [s for s in stats if s.num_contacts > 0]
    assert contact, "the cloth did not reach the sphere"
    assert np.mean([s.newton_iterations for s in contact]) < 30
    assert min(s.min_distance for s in stats) > 0.318e-3
    assert not has_intersections(solver.positions, F, S)


def test_the_sweep_finds_every_stencil_a_static_query_finds():
    solver, _, _, _ = drop(4)
    core = solver._core
    w = _core.cloth.testing.time_contact_iteration(core, np.zeros_like(solver.positions))
    assert w["sweep_candidates"] >= w["stencils"] > 0
    assert w["alpha"] == 1.0


def test_scene_scaled_convergence_takes_no_more_iterations_to_the_same_state():
    # From the same in-contact state, one step with the default criterion (decrement /
    # stall tests) against the old strict |p|_inf / dt rule: no more Newton iterations and
    # the same end state within a few Newton tolerances' worth of motion.
    ref, _, F, S = drop(3, strict_convergence=True)
    x0, v0 = ref.positions, ref.velocities
    out = {}
    for strict in (True, False):
        solver, _, _, _ = drop(0, strict_convergence=strict)
        solver.set_state(x0, v0)
        st = solver.step()
        assert st.num_contacts > 0
        out[strict] = (solver.positions, st)
    (xs, ss), (xd, sd) = out[True], out[False]
    # never more iterations than the strict rule (on this small drop the decrement test
    # does not fire earlier; the 50x50 drop is where it saves iterations, docs/benchmarks.md)
    assert sd.newton_iterations <= ss.newton_iterations + 1  # +1: assembly round-off (see above)
    assert np.abs(xd - xs).max() < 2e-3  # m
    assert sd.min_distance > 0.318e-3
    assert not has_intersections(solver.positions, F, S)


def test_unknown_membrane_model_is_an_error():
    with pytest.raises(ValueError, match="membrane"):
        drop(1, membrane="neo_hookean")


def test_a_looser_newton_tolerance_takes_fewer_iterations_and_is_checked():
    V, F, uv = square_cloth(9, 0.4, height=0.21)
    S = sphere()
    a = ClothSolver(V, F, rest_uv=uv, obstacles=S)
    b = ClothSolver(V, F, rest_uv=uv, obstacles=S)
    assert b.newton_tolerance == SolverSettings().newton_tolerance
    b.newton_tolerance = 1e-1
    ia = sum(a.step().newton_iterations for _ in range(8))
    ib = sum(b.step().newton_iterations for _ in range(8))
    assert ib < ia
    assert not has_intersections(b.positions, F, S)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="newton_tolerance"):
            b.newton_tolerance = bad
    assert b.newton_tolerance == 1e-1


def test_friction_can_be_turned_off_between_steps_and_is_checked():
    # a cloth resting on a plate that then slides along +x: friction drags it along, and
    # with the solver's friction set to 0 (what dwnb.drape's frictionless retry does) the
    # same slide leaves it behind; the setting holds until changed and is validated
    V, F, uv = square_cloth(6, 0.2, height=0.003)
    P = np.array([[-0.3, 0.0, -0.3], [0.3, 0.0, -0.3], [0.3, 0.0, 0.3], [-0.3, 0.0, 0.3]])
    PF = np.array([[0, 2, 1], [0, 3, 2]])
    moved = {}
    for mu in (0.4, 0.0):
        s = ClothSolver(V, F, rest_uv=uv, obstacles=(P, PF), material=ClothMaterial(friction=0.4))
        for _ in range(4):
            s.step()
        assert s.friction == 0.4
        s.friction = mu
        x0 = s.positions[:, 0].mean()
        for k in range(1, 4):
            s.step(obstacle_vertices=P + [0.01 * k, 0.0, 0.0])
        assert s.friction == mu
        moved[mu] = s.positions[:, 0].mean() - x0
        assert not has_intersections(s.positions, F, (P + [0.03, 0.0, 0.0], PF))
    assert moved[0.4] > 0.01 and abs(moved[0.0]) < 0.002, moved
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="friction"):
            s.friction = bad
    assert s.friction == 0.0


def test_the_per_step_intersection_test_can_be_asked_for():
    # off by default (CCD keeps a checked start intersection-free); on, the same steps
    a, sa, F, S = drop(4, check_intersections=True)
    b, sb, _, _ = drop(4)
    assert [x.newton_iterations for x in sa] == pytest.approx([y.newton_iterations for y in sb], abs=1)
    assert not has_intersections(a.positions, F, S)


def test_blas_threads_is_checked_and_does_not_change_the_steps():
    a, sa, _, _ = drop(3, blas_threads=1)
    b, sb, _, _ = drop(3, blas_threads=0)  # as the process has it
    assert [x.newton_iterations for x in sa] == pytest.approx([y.newton_iterations for y in sb], abs=1)
    with pytest.raises(ValueError, match="blas_threads"):
        drop(1, blas_threads=-1)
