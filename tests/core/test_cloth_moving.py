"""Moving obstacles solved inside Newton (docs/cloth.md, "Moving obstacles"): the
augmented-Lagrangian term's derivatives, cloth resting on a sphere pushed sideways at 0.5
and 2 m/s, intersection-free, the obstacle ending on its targets, and the staged motion
as the fallback."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from cloth_fd import fd_gradient, fd_jacobian, relative_error

from dwnb import _core
from dwnb.core.cloth import ClothSolver, SolverSettings, has_intersections, square_cloth

testing = _core.cloth.testing
THICKNESS = 0.318e-3


def sphere(radius=0.1, count=12):
    s = trimesh.creation.uv_sphere(radius=radius, count=[count, count])
    return np.asarray(s.vertices, dtype=np.float64), np.asarray(s.faces, dtype=np.int64)


def test_augmented_lagrangian_term_matches_finite_differences():
    rng = np.random.default_rng(1)
    V, F, uv = square_cloth(4, 0.06, height=0.2)
    S, SF = sphere()
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(S, SF))
    core = solver._core
    testing.begin_step(core, 1e3)
    ids = np.array([3, 10, 17], dtype=np.int64)
    targets = S[ids] + rng.normal(size=(3, 3)) * 0.01
    lambdas = rng.normal(size=(3, 3)) * 1e-4
    y0 = S + 1e-3 * rng.normal(size=S.shape)
    ndof = len(core.dof_map()[core.dof_map() >= 0]) * 3

    def energy_of(z, order):
        y = y0.copy()
        y[ids] = z.reshape(-1, 3)
        return testing.kinematic_potential(core, V, y, ids, targets, lambdas, 50.0, order)

    e, g, r, c, v = energy_of(y0[ids].ravel(), 2)
    assert len(g) == ndof + 9 and np.isfinite(e)
    # the unknowns' block: the gradient and Hessian rows after the cloth's
    fdg = fd_gradient(lambda z: energy_of(z, 0)[0], y0[ids].ravel(), 1e-7)
    assert relative_error(fdg, g[ndof:]) < 1e-6
    H = np.zeros((len(g), len(g)))
    np.add.at(H, (r, c), v)
    fdH = fd_jacobian(lambda z: energy_of(z, 1)[1][ndof:], y0[ids].ravel(), 1e-7)
    assert relative_error(fdH, H[ndof:, ndof:]) < 1e-6
    # after the call the solver has its own DOFs again
    assert len(core.dof_map()[core.dof_map() >= 0]) * 3 == ndof


def resting_cloth(settings=SolverSettings()):
    S, SF = sphere(0.1, 14)
    V, F, uv = square_cloth(12, 0.3, height=0.1 + 0.01)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(S, SF), settings=settings)
    for _ in range(6):
        solver.step()
    return solver, S, SF


@pytest.mark.parametrize("speed", [0.5, 2.0])
def test_cloth_on_a_sphere_pushed_sideways_moves_with_it_inside_newton(speed):
    solver, S, SF = resting_cloth()
    dt = solver.settings.dt
    for k in range(4):
        target = S + [speed * dt * (k + 1), 0.0, 0.0]
        f = solver.step(target)
        assert f.staged_fallbacks == 0, f
        if k == 0:
            assert f.al_vertices > 0  # the sphere's vertices under the cloth were unknowns
        np.testing.assert_array_equal(solver.obstacle_positions, target)  # on its targets exactly
        assert f.min_distance > THICKNESS
        assert not has_intersections(solver.positions, solver.faces, [(solver.obstacle_positions, SF)])
    lag = S[:, 0].mean() + 4 * speed * dt - solver.positions[:, 0].mean()
    if speed <= 0.5:
        assert f.newton_iterations <= 40 and f.kinematic_stages <= 4  # inside Newton, not 16 stages a step
        assert abs(lag) < 0.02  # friction carries the cloth along (1.2 cm behind after 8 cm)
    else:
        # 50 m/s^2 is far beyond what friction (mu g = 2 m/s^2) can give the cloth: the sphere
        # slides out from under it, which is the right answer
        assert lag > 0.1


def test_staged_motion_when_off_is_the_previous_solver():
    solver, S, SF = resting_cloth(SolverSettings(kinematic_in_newton=False))
    f = solver.step(S + [0.02, 0.0, 0.0])
    assert f.al_vertices == 0 and f.al_updates == 0 and (f.kinematic_stages > 1 or f.carried_stages > 0)
    assert not has_intersections(solver.positions, solver.faces, [(solver.obstacle_positions, SF)])


def test_a_failed_moving_step_leaves_the_solver_as_it_was():
    solver, S, SF = resting_cloth()
    settings = solver.settings
    x, v, o = solver.positions, solver.velocities, solver.obstacle_positions
    strict = ClothSolver(x, solver.faces, rest_uv=square_cloth(12, 0.3)[2], velocities=v, obstacles=(o, SF),
                         settings=SolverSettings(max_newton_iterations=1, max_kinematic_stages=2))
    dofs = strict._core.dof_map().copy()
    with pytest.raises(_core.cloth.StepFailed):
        strict.step(o + [0.08, 0.0, 0.0])
    np.testing.assert_array_equal(strict.positions, x)
    np.testing.assert_array_equal(strict.obstacle_positions, o)
    np.testing.assert_array_equal(strict._core.dof_map(), dofs)  # no kinematic unknowns left behind
    assert settings.kinematic_in_newton
