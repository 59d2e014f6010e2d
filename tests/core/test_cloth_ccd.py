"""CCD never lets a step end intersecting (or within the thickness): random and adversarial
trajectories, checked by the exact (CGAL) triangle-triangle test and by dense sampling."""
import numpy as np
import pytest

from dwnb import _core
from dwnb.core.cloth import ClothSolver, SolverSettings, has_intersections

c = _core.cloth
DMIN = 0.318e-3


def stencil_distance(kind, x):
    fn = c.point_triangle_distance if kind == "face_vertex" else c.edge_edge_distance
    return np.sqrt(fn(x, 0)[0])


@pytest.mark.parametrize("kind", ["face_vertex", "edge_edge"])
def test_additive_ccd_random_trajectories_stay_beyond_dmin(kind):
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(300):
        x = 0.01 * rng.normal(size=(4, 3))
        if stencil_distance(kind, x) <= 2 * DMIN:
            continue
        dx = 0.03 * rng.normal(size=(4, 3))
        toi = c.additive_ccd(kind, x, dx, DMIN)
        end = 1.0 if toi == np.inf else toi
        hits += toi < 1
        ts = np.linspace(0, end, 400)
        assert min(stencil_distance(kind, x + t * dx) for t in ts) > DMIN
    assert hits > 20  # the trajectories did collide


def one_triangle_scene(triangle, obstacle):
    rest = np.array([[[0, 0], [1, 0], [0, 1]]], dtype=float)
    tri = np.asarray(triangle, dtype=float)
    # rest shape = the triangle's own shape
    from dwnb.core.cloth import rest_positions_from_vertices
    return ClothSolver(tri, [[0, 1, 2]], rest_positions_from_vertices(tri, [[0, 1, 2]]),
                       obstacles=obstacle, settings=SolverSettings(self_collision=False))


OBSTACLE = (np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], dtype=float), np.array([[0, 2, 1], [0, 3, 2]]))


def end_state_is_safe(solver, dx, dox=None):
    alpha = solver.collision_free_step(dx, dox)
    assert 0 <= alpha <= 1
    V0 = solver.positions
    O0 = solver.obstacle_positions
    for t in np.linspace(0, 1, 41):  # the whole shortened trajectory, its end included
        V = V0 + t * alpha * dx
        O = O0 if dox is None else O0 + t * alpha * dox
        assert not has_intersections(V, [[0, 1, 2]], (O, OBSTACLE[1]))
    return alpha


def test_vertex_crossing_a_face_at_a_grazing_angle():
    tri = [[0.0, 0.002, 0.0], [0.05, 0.05, 0.0], [0.0, 0.05, 0.05]]
    s = one_triangle_scene(tri, OBSTACLE)
    dx = np.zeros((3, 3))
    dx[0] = [0.5, -0.004, 0.0]  # 0.46 degrees below the horizon, crossing y = 0 within the square
    alpha = end_state_is_safe(s, dx)
    assert alpha < 0.5
    assert has_intersections(s.positions + dx, [[0, 1, 2]], OBSTACLE)  # the unbounded step would cross


def test_edge_crossing_an_edge():
    # the cloth triangle's edge 0-1 (along z) passes down through the obstacle's diagonal (x = z)
    tri = [[0.2, 0.002, -0.3], [0.2, 0.002, 0.3], [0.2, 0.05, 0.0]]
    s = one_triangle_scene(tri, OBSTACLE)
    dx = np.tile([0.0, -0.01, 0.0], (3, 1))
    alpha = end_state_is_safe(s, dx)
    assert alpha < 0.2


def test_point_moving_exactly_through_a_vertex():
    tri = [[1.0, 0.003, 1.0], [1.05, 0.05, 1.0], [1.0, 0.05, 1.05]]  # vertex 0 above the obstacle corner (1, 0, 1)
    s = one_triangle_scene(tri, OBSTACLE)
    dx = np.zeros((3, 3))
    dx[0] = [0.0, -0.006, 0.0]
    alpha = end_state_is_safe(s, dx)
    assert alpha < 0.5


def test_obstacle_moving_through_the_cloth():
    tri = [[-0.1, 0.004, -0.1], [0.1, 0.004, -0.1], [0.0, 0.004, 0.1]]
    s = one_triangle_scene(tri, OBSTACLE)
    dox = np.tile([0.0, 0.01, 0.0], (4, 1))
    alpha = end_state_is_safe(s, np.zeros((3, 3)), dox)
    assert alpha < 0.4


def test_random_mesh_trajectories():
    rng = np.random.default_rng(3)
    limited = 0
    for trial in range(25):
        tri = np.array([[0, 0.004, 0], [0.1, 0.004, 0], [0, 0.004, 0.1]]) + [rng.uniform(-0.5, 0.4), 0, rng.uniform(-0.5, 0.4)]
        tri += 0.002 * np.abs(rng.normal(size=(3, 3))) * [0, 1, 0]
        s = one_triangle_scene(tri, OBSTACLE)
        dx = rng.normal(size=(3, 3)) * [0.05, 0.01, 0.05]
        limited += end_state_is_safe(s, dx) < 1
    assert limited > 5


def test_additive_ccd_is_never_nan_on_coplanar_and_parallel_edges_at_zero_thickness():
    # coplanar (and parallel) edge-edge stencils moving in their plane at dmin = 0: the
    # gap itself goes to zero on the way, where 0/0 once made the time of impact NaN
    rng = np.random.default_rng(1)
    for i in range(600):
        x = np.zeros((4, 3))
        x[:, :2] = rng.normal(size=(4, 2))
        dx = np.zeros((4, 3))
        dx[:, :2] = rng.normal(size=(4, 2))
        if i % 3 == 0:
            x[2:] = x[:2] + [[0.5, 0.5, 0]]
            dx[2:] = dx[:2]
        elif i % 3 == 1:
            x[3] = x[2] + 0.7 * (x[1] - x[0])
            dx[3] = dx[2]
        toi = c.additive_ccd("edge_edge", x, dx, 0.0)
        assert not np.isnan(toi)
        assert toi == np.inf or 0 <= toi <= 1
        if 0 < toi < 1:  # the stencil is still apart at the time given
            assert stencil_distance("edge_edge", x + toi * dx) > 0


@pytest.mark.parametrize("kind", ["face_vertex", "edge_edge"])
def test_additive_ccd_within_the_thickness_is_zero_whatever_the_motion(kind):
    x = (np.array([[0, 0, 1e-5], [-1, -1, 0], [1, -1, 0], [0, 1, 0]], float) if kind == "face_vertex"
         else np.array([[0, 0, 0], [1, 0, 0], [0.5, -1, 1e-5], [0.5, 1, 1e-5]], float))
    assert c.additive_ccd(kind, x, np.zeros((4, 3)), 1e-3) == 0  # no motion (was inf)
    assert c.additive_ccd(kind, x, np.ones((4, 3)), 1e-3) == 0  # a rigid translation
    touching = x.copy()
    touching[:, 2] = 0
    assert c.additive_ccd(kind, touching, np.ones((4, 3)), 0.0) == 0  # touching at dmin = 0
    # a motion that is not a number is never safe
    apart = x.copy()
    apart[(0 if kind == "face_vertex" else slice(2, 4)), 2] += 0.1
    assert c.additive_ccd(kind, apart, np.zeros((4, 3)), 1e-3) == np.inf
    assert c.additive_ccd(kind, apart, np.full((4, 3), np.nan), 1e-3) == 0
