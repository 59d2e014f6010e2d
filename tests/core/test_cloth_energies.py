"""Every cloth energy's gradient and Hessian against central finite differences
(relative error < 1e-6), degenerate distance cases and near-parallel edges included."""
import numpy as np
import pytest

from dwnb import _core
from cloth_fd import fd_gradient, fd_jacobian, relative_error

c = _core.cloth
TENSION_FIELD = c.MembraneModel.TensionField
TOL = 1e-6


def check(value, grad, x, h=1e-6):
    """value(x) -> float, grad(x) -> gradient; checks grad vs FD(value) and hessian vs FD(grad)."""
    def f(y):
        return value(y)

    e, g, H = grad(x)
    assert relative_error(fd_gradient(f, x, h), g) < TOL
    assert relative_error(fd_jacobian(lambda y: grad(y)[1], x, h), H) < TOL
    assert np.allclose(H, H.T, rtol=0, atol=1e-9 * max(1.0, np.abs(H).max()))


def stencils_by_type(kind, count=3, seed=0):
    """Random stencils until every distance type has `count` examples."""
    rng = np.random.default_rng(seed)
    ntypes = 7 if kind == "pt" else 9
    fn = c.point_triangle_distance if kind == "pt" else c.edge_edge_distance
    found = {t: [] for t in range(ntypes)}
    for _ in range(20000):
        x = rng.normal(size=(4, 3))
        if kind == "ee":  # short edges far apart reach the point-point cases often
            x[1] = x[0] + 0.3 * rng.normal(size=3)
            x[3] = x[2] + 0.3 * rng.normal(size=3)
        t = fn(x, 0)[3]
        if len(found[t]) < count:
            found[t].append(x)
        if all(len(v) == count for v in found.values()):
            break
    assert all(len(v) == count for v in found.values()), {k: len(v) for k, v in found.items()}
    return [(t, x) for t, xs in found.items() for x in xs]


@pytest.mark.parametrize("t,x", stencils_by_type("pt"))
def test_point_triangle_distance(t, x):
    check(lambda y: c.point_triangle_distance(y, 0)[0], lambda y: c.point_triangle_distance(y, 2)[:3], x)
    assert c.point_triangle_distance(x, 0)[3] == t


@pytest.mark.parametrize("t,x", stencils_by_type("ee"))
def test_edge_edge_distance(t, x):
    check(lambda y: c.edge_edge_distance(y, 0)[0], lambda y: c.edge_edge_distance(y, 2)[:3], x)


def test_point_edge_distance_interior_and_ends():
    rng = np.random.default_rng(1)
    for _ in range(6):
        x = rng.normal(size=(3, 3))
        check(lambda y: c.point_edge_distance(y, 0)[0], lambda y: c.point_edge_distance(y, 2)[:3], x)


def near_parallel_edges(rng, angle):
    """Edge b in a plane 0.02 above edge a, turned by `angle` so that their projections cross mid-way:
    the closest points are interior (EA_EB) and far from any type boundary."""
    a0 = rng.normal(size=3)
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    n = np.cross(d, rng.normal(size=3))
    n /= np.linalg.norm(n)
    m = np.cross(n, d)
    b0 = a0 + 0.02 * n + 0.1 * d - 0.4 * np.sin(angle) * m
    return np.array([a0, a0 + d, b0, b0 + 0.8 * (np.cos(angle) * d + np.sin(angle) * m)])


def test_near_parallel_edge_distance():
    rng = np.random.default_rng(2)
    for angle in (1e-2, 1e-3):
        x = near_parallel_edges(rng, angle)
        assert c.edge_edge_distance(x, 0)[3] == 8  # EA_EB
        check(lambda y: c.edge_edge_distance(y, 0)[0], lambda y: c.edge_edge_distance(y, 2)[:3], x, h=1e-7)


def test_barrier_derivatives():
    shat = 2.5e-6
    for s in np.linspace(0.05, 0.95, 7) * shat:
        h = 1e-6 * s
        d1 = (c.barrier(s + h, shat) - c.barrier(s - h, shat)) / (2 * h)
        d2 = (c.barrier_first_derivative(s + h, shat) - c.barrier_first_derivative(s - h, shat)) / (2 * h)
        assert relative_error(d1, c.barrier_first_derivative(s, shat)) < TOL
        assert relative_error(d2, c.barrier_second_derivative(s, shat)) < TOL
    assert c.barrier(shat, shat) == 0 and c.barrier(2 * shat, shat) == 0
    assert c.barrier(0.0, shat) == np.inf and c.barrier(-1.0, shat) == np.inf


def contact_stencils(kind, rng, dhat, dmin, n):
    """Random stencils scaled so that their distance lies inside the barrier's active band (dmin, dmin + dhat)
    (distances scale linearly with the stencil)."""
    fn = c.point_triangle_distance if kind == "face_vertex" else c.edge_edge_distance
    out = []
    while len(out) < n:
        x = rng.normal(size=(4, 3))
        d = np.sqrt(fn(x, 0)[0])
        if d > 1e-3:
            out.append(x * ((dmin + rng.uniform(0.1, 0.9) * dhat) / d))
    return out


@pytest.mark.parametrize("kind", ["face_vertex", "edge_edge"])
def test_contact_potential_random(kind):
    rng = np.random.default_rng(3)
    dhat, dmin = 1e-3, 3e-4
    for x in contact_stencils(kind, rng, dhat, dmin, 12):
        check(lambda y: c.contact_potential(kind, y, dhat, dmin, 0.0, 0)[0],
              lambda y: c.contact_potential(kind, y, dhat, dmin, 0.0, 2)[:3], x, h=1e-10)


def test_contact_potential_mollified_near_parallel():
    rng = np.random.default_rng(4)
    dhat, dmin = 0.05, 0.01
    for angle in (3e-2, 1e-2):
        x = near_parallel_edges(rng, angle)
        eps_x = 1e-3 * np.sum((x[1] - x[0]) ** 2) * np.sum((x[3] - x[2]) ** 2)
        v, g, H, d = c.contact_potential("edge_edge", x, dhat, dmin, eps_x, 2)
        assert dmin < d < dmin + dhat and v > 0
        m = c.edge_edge_mollifier(x, eps_x, 0)[0]
        assert 0 < m < 1  # the mollifier is active
        check(lambda y: c.contact_potential("edge_edge", y, dhat, dmin, eps_x, 0)[0],
              lambda y: c.contact_potential("edge_edge", y, dhat, dmin, eps_x, 2)[:3], x, h=1e-8)


def test_mollifier():
    rng = np.random.default_rng(5)
    x = near_parallel_edges(rng, 1e-2)
    eps_x = 1e-3 * np.sum((x[1] - x[0]) ** 2) * np.sum((x[3] - x[2]) ** 2)
    check(lambda y: c.edge_edge_mollifier(y, eps_x, 0)[0], lambda y: c.edge_edge_mollifier(y, eps_x, 2), x, h=1e-8)


REST = np.array([[0.0, 0.0], [0.012, 0.0], [0.004, 0.01]])


@pytest.mark.parametrize("strain_limit", [0.0, 1.0608])
def test_membrane(strain_limit):
    rng = np.random.default_rng(6)
    args = (0.821e6, 0.243, 0.318e-3, strain_limit)
    X3 = np.c_[REST, np.zeros(3)]
    tested_active = False
    for scale in (0.97, 1.0, 1.03, 1.045):
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        x = (X3 * [scale, 1.0, 1.0]) @ R.T + rng.normal(size=3)
        x += 1e-4 * rng.normal(size=(3, 3))
        e = c.membrane_energy(x, REST, *args, False, 0)[0]
        if not np.isfinite(e):
            continue
        tested_active |= c.max_stretch(x, REST) > 1.03
        check(lambda y: c.membrane_energy(y, REST, *args, False, 0)[0],
              lambda y: c.membrane_energy(y, REST, *args, False, 2), x, h=1e-9)
    if strain_limit:
        assert tested_active  # the strain-limit barrier was part of the check
        over = X3 * [1.07, 1.0, 1.0]
        assert c.membrane_energy(over, REST, *args, False, 0)[0] == np.inf


def test_membrane_rest_is_minimum_and_projection_is_psd():
    X3 = np.c_[REST, np.zeros(3)]
    e, g, H = c.membrane_energy(X3, REST, 1e6, 0.3, 1e-3, 1.06, False, 2)
    assert abs(e) < 1e-20 and np.abs(g).max() < 1e-12
    rng = np.random.default_rng(7)
    x = X3 + 3e-3 * rng.normal(size=(3, 3))
    _, _, Hp = c.membrane_energy(x, REST, 1e6, 0.3, 1e-3, 0.0, True, 2)
    assert np.linalg.eigvalsh(Hp).min() > -1e-9 * np.abs(Hp).max()


def hinge_lengths(P):
    e0, e1, o0, o1 = P
    L = np.linalg.norm
    return [L(e1 - e0), L(o0 - e0), L(o0 - e1), L(o1 - e0), L(o1 - e1)]


def test_bending():
    P = np.array([[0, 0, 0], [0.01, 0, 0], [0.004, 0.008, 0], [0.006, -0.009, 0]], dtype=float)
    lengths = hinge_lengths(P)
    rng = np.random.default_rng(8)
    x = P + 1e-3 * rng.normal(size=(4, 3))
    check(lambda y: c.bending_energy(y, lengths, 1.2e-6, 0)[0], lambda y: c.bending_energy(y, lengths, 1.2e-6, 2), x, h=1e-8)
    # flat and rigidly moved: zero energy; a small fold by theta: ~ 3 k |e|^2 theta^2 / (A1 + A2)
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    assert c.bending_energy(P @ R.T + 1.0, lengths, 1.0, 0)[0] < 1e-20
    theta = 1e-3
    fold = P.copy()
    y, z = fold[3, 1], fold[3, 2]
    fold[3, 1], fold[3, 2] = y * np.cos(theta), -y * np.sin(theta)
    A = 0.5 * 0.01 * (0.008 + 0.009)
    expected = 3 * 0.01**2 * theta**2 / A
    assert relative_error(c.bending_energy(fold, lengths, 1.0, 0)[0], expected) < 1e-5


def test_springs():
    rng = np.random.default_rng(9)
    x = rng.normal(size=(2, 3))
    check(lambda y: c.spring_energy(y, 1000.0, 0)[0], lambda y: c.spring_energy(y, 1000.0, 2), x)


@pytest.mark.parametrize("scale", [0.3, 3.0])  # below and beyond eps: static-like and sliding
def test_friction(scale):
    rng = np.random.default_rng(10)
    eps = 4e-5
    w = [1.0, -0.2, -0.5, -0.3]
    n = rng.normal(size=3)
    for _ in range(4):
        dx = scale * eps * rng.normal(size=(4, 3))
        check(lambda y: c.friction_potential(y, w, n, 0.7, 0.2, eps, 0)[0],
              lambda y: c.friction_potential(y, w, n, 0.7, 0.2, eps, 2), dx, h=1e-12)
        H = c.friction_potential(dx, w, n, 0.7, 0.2, eps, 2)[2]
        assert np.linalg.eigvalsh(H).min() > -1e-9 * np.abs(H).max()


def principal_green_strains(x, rest):
    """e1 >= e2 of E = (F^T F - I) / 2 for the triangle x (3, 3) on its rest (3, 2)."""
    Dm = np.c_[rest[1] - rest[0], rest[2] - rest[0]]
    F = np.c_[x[1] - x[0], x[2] - x[0]] @ np.linalg.inv(Dm)
    e = np.linalg.eigvalsh(0.5 * (F.T @ F - np.eye(2)))
    return e[1], e[0]


# stretches (s1, s2) along two rest directions: taut, wrinkled (uniaxial tension with
# lateral compression), slack (both compressed)
TENSION_FIELD_STATES = {"taut": (1.03, 1.0), "wrinkled": (1.03, 0.95), "slack": (0.98, 0.96)}


@pytest.mark.parametrize("state", sorted(TENSION_FIELD_STATES))
@pytest.mark.parametrize("strain_limit", [0.0, 1.0608])
def test_tension_field_membrane(state, strain_limit):
    rng = np.random.default_rng(8)
    s1, s2 = TENSION_FIELD_STATES[state]
    E, nu, h = 0.821e6, 0.243, 0.318e-3
    args = (E, nu, h, strain_limit)
    X3 = np.c_[REST, np.zeros(3)]
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    x = (X3 * [s1, s2, 1.0]) @ R.T + rng.normal(size=3) + 1e-5 * rng.normal(size=(3, 3))
    e1, e2 = principal_green_strains(x, REST)
    lam = E * nu / (1 - nu * nu)
    mu = E / (2 * (1 + nu))
    nu_star = lam / (2 * mu + lam)
    region = "taut" if e2 >= -nu_star * e1 else ("wrinkled" if e1 > 0 else "slack")
    assert region == state
    value = lambda y: c.membrane_energy(y, REST, *args, False, 0, TENSION_FIELD)[0]
    check(value, lambda y: c.membrane_energy(y, REST, *args, False, 2, TENSION_FIELD), x, h=1e-9)
    ours, stvk = value(x), c.membrane_energy(x, REST, *args, False, 0, c.MembraneModel.StVK)[0]
    area = 0.5 * abs(np.linalg.det(np.c_[REST[1] - REST[0], REST[2] - REST[0]]))
    if state == "taut":
        assert relative_error(ours, stvk) < 1e-12
    elif state == "wrinkled":  # uniaxial: Young's modulus along the stretch, nothing across
        assert relative_error(ours, area * h * 0.5 * E * e1 * e1) < 1e-9 and ours < stvk
    elif strain_limit == 0:
        assert ours == 0.0 and stvk > 0
    # convex: the exact Hessian is positive semi-definite without projection
    _, _, H = c.membrane_energy(x, REST, E, nu, h, 0.0, False, 2, TENSION_FIELD)
    assert np.linalg.eigvalsh(H).min() >= -1e-9 * np.abs(H).max()


def test_tension_field_is_convex_along_random_lines():
    """f(x + t d) is convex in t through all three regions (the relaxation's point)."""
    rng = np.random.default_rng(9)
    X3 = np.c_[REST, np.zeros(3)]
    for _ in range(20):
        x0 = X3 + 1e-3 * rng.normal(size=(3, 3))
        d = 1e-3 * rng.normal(size=(3, 3))
        t = np.linspace(-1, 1, 41)
        f = np.array([c.membrane_energy(x0 + ti * d, REST, 0.821e6, 0.243, 0.318e-3, 0.0, False, 0, TENSION_FIELD)[0] for ti in t])
        assert np.all(f[:-2] - 2 * f[1:-1] + f[2:] >= -1e-12 * np.abs(f).max())
