"""The barrier, distances and mollifier against ipctk 1.6.1 (a test-only dependency) on random
configurations with the same dhat and dmin: relative agreement to 1e-9."""
import numpy as np
import pytest

from dwnb import _core
from dwnb.core.cloth import ClothMaterial, ClothSolver, SolverSettings, square_cloth
from cloth_fd import relative_error

ipctk = pytest.importorskip("ipctk")
c = _core.cloth
TOL = 1e-9


def test_barrier_function_matches_ipctk():
    rng = np.random.default_rng(0)
    for _ in range(200):
        shat = 10 ** rng.uniform(-8, -2)
        s = rng.uniform(0.001, 1.0) * shat
        assert relative_error(c.barrier(s, shat), ipctk.barrier(s, shat)) < TOL
        assert relative_error(c.barrier_first_derivative(s, shat), ipctk.barrier_first_derivative(s, shat)) < TOL
        assert relative_error(c.barrier_second_derivative(s, shat), ipctk.barrier_second_derivative(s, shat)) < TOL


def test_distances_and_mollifier_match_ipctk():
    rng = np.random.default_rng(1)
    for _ in range(300):
        x = rng.normal(size=(4, 3))
        d2, g, _, _ = c.point_triangle_distance(x)
        assert relative_error(d2, ipctk.point_triangle_distance(*x)) < TOL
        assert relative_error(g, ipctk.point_triangle_distance_gradient(*x)) < 1e-8
        d2, g, _, _ = c.edge_edge_distance(x)
        assert relative_error(d2, ipctk.edge_edge_distance(*x)) < TOL
        assert relative_error(g, ipctk.edge_edge_distance_gradient(*x)) < 1e-8
        eps_x = rng.uniform(0.1, 3.0)
        m, gm, _ = c.edge_edge_mollifier(x, eps_x)
        assert relative_error(m, ipctk.edge_edge_mollifier(*x, eps_x)) < TOL
        assert relative_error(gm, ipctk.edge_edge_mollifier_gradient(*x, eps_x)) < TOL


def two_sheets_over_plane(seed):
    """A random configuration with vertex-face, edge-edge (crossing) and self contacts inside the active band:
    two cloth sheets (one mesh, the upper one turned by 30 degrees) over a plane obstacle."""
    rng = np.random.default_rng(seed)
    thickness, dhat = 0.318e-3, 1e-3
    V1, F1, uv1 = square_cloth(7, 0.03)
    V2, F2, uv2 = square_cloth(7, 0.03)
    a = np.radians(30)
    R = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    V2 = V2 @ R.T
    V1[:, 1] = thickness + rng.uniform(0.2, 0.8, len(V1)) * dhat
    V2[:, 1] = V1[:, 1].max() + thickness + rng.uniform(0.2, 0.6, len(V2)) * dhat
    V = np.concatenate([V1, V2])
    F = np.concatenate([F1, F2 + len(V1)])
    uv = np.concatenate([uv1, uv2 @ R[[0, 2]][:, [0, 2]].T])
    P, Q, _ = square_cloth(4, 0.06)
    return V, F, uv, P, Q, thickness, dhat


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_contact_potential_and_gradient_match_ipctk_on_a_mesh(seed):
    V, F, uv, P, Q, thickness, dhat = two_sheets_over_plane(seed)
    solver = ClothSolver(V, F, rest_uv=uv, obstacles=(P, Q), material=ClothMaterial(friction=0.0),
                         settings=SolverSettings(dhat=dhat))
    core = solver._core
    c.testing.begin_step(core, 0.0)
    e0, g0, *_ = c.testing.incremental_potential(core, V, 1)
    c.testing.begin_step(core, 1.0)
    e1, g1, *_ = c.testing.incremental_potential(core, V, 1)
    ours, our_grad = e1 - e0, g1 - g0

    # ipctk on the same combined mesh: cloth (rest = its flat layout) then the plane
    rest = np.concatenate([np.c_[uv[:, 0], np.zeros(len(uv)), uv[:, 1]], P])
    faces = np.concatenate([F, Q + len(V)])
    X = np.concatenate([V, P])
    mesh = ipctk.CollisionMesh(rest, ipctk.edges(faces), faces)
    collisions = ipctk.NormalCollisions()
    collisions.build(mesh, X, dhat, thickness)
    assert len(collisions) > 0
    potential = ipctk.BarrierPotential(dhat, 1.0)
    theirs = potential(collisions, mesh, X)
    their_grad = potential.gradient(collisions, mesh, X)[: 3 * len(V)]
    assert ours > 0
    assert relative_error(ours, theirs) < TOL
    assert relative_error(our_grad, their_grad) < TOL
