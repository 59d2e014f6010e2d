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
