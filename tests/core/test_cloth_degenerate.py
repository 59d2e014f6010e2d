"""The contact kernels on degenerate stencils (issue 20, item 1): coplanar, parallel,
collinear, coincident and touching stencils, zero motion, zero-length edges and
zero-area triangles, at sizes from 1e-8 to 1e4 m and far from the origin.

Every answer is checked against exact rational arithmetic (exact_stencils): distances
match it, a time of impact is never NaN, never lets the stencil come within dmin before
it, and is never later than a time at which the exact trajectory is within dmin (no false
negative). benchmarks/ccd_degenerate.py runs the same families with many more stencils
and compares the false-positive rate with ipctk's AdditiveCCD."""
import numpy as np
import pytest

from dwnb import _core
from exact_stencils import FAMILIES, check_toi, dmin_for, exact_sq, family_cases, roundoff

c = _core.cloth
KINDS = ("face_vertex", "edge_edge")
DISTANCE = {"face_vertex": c.point_triangle_distance, "edge_edge": c.edge_edge_distance}
OFFSETS = (0.0, 1.0, 1e4)  # m: the stencils are moved this far from the origin too


def _cases(kind, family, n, seed):
    """(x, dx, scale) of a family, each at one of OFFSETS (a fixed random direction)."""
    rng = np.random.default_rng([seed, 7])
    for i, (x, dx, s) in enumerate(family_cases(kind, family, n, seed)):
        direction = rng.normal(size=3)
        yield x + OFFSETS[i % len(OFFSETS)] * direction / np.linalg.norm(direction), dx, s


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("kind", KINDS)
def test_distances_match_exact_arithmetic_and_stay_finite(kind, family):
    for x, _, s in _cases(kind, family, 24, seed=1):
        d2, grad, hess, _ = DISTANCE[kind](x, 2)
        assert np.isfinite(d2) and np.isfinite(grad).all() and np.isfinite(hess).all(), (family, x)
        exact = float(exact_sq(kind, x))
        assert abs(np.sqrt(d2) - np.sqrt(exact)) <= roundoff(x, 0 * x) + 1e-9 * np.sqrt(exact), (family, s, d2, exact)


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("kind", KINDS)
def test_contact_potential_is_finite_outside_the_thickness(kind, family):
    for x, _, s in _cases(kind, family, 16, seed=2):
        d = np.sqrt(float(exact_sq(kind, x)))
        dmin, dhat = 0.25 * d, 0.5 * d + 1e-3 * s
        value, grad, hess, distance = c.contact_potential(kind, x, dhat, dmin)
        if 0.75 * d > 2 * roundoff(x, 0 * x):  # outside the thickness by more than the round-off
            assert np.isfinite(value) and np.isfinite(grad).all() and np.isfinite(hess).all(), (family, s)
        else:  # within the thickness (a touching stencil at dmin = 0): the barrier's +inf, never NaN
            assert not np.isnan(value)


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("kind", KINDS)
def test_additive_ccd_keeps_its_contract_on_degenerate_stencils(kind, family):
    """Never NaN, never unsafe, never a false negative (exactly, up to the round-off of a
    distance in double precision: exact_stencils.roundoff); dmin from 0 to three times the
    closest approach (above 1 the exact trajectory comes within dmin: an impact is due)."""
    counts = {"cases": 0, "witnesses": 0, "reported": 0}
    for i, (x, dx, s) in enumerate(_cases(kind, family, 24, seed=3)):
        factor = (0.0, 0.5, 0.9, 1.5, 2.0, 3.0)[i % 6]
        dmin, t_star = dmin_for(kind, x, dx, factor)
        toi = c.additive_ccd(kind, x, dx, dmin)
        assert toi == np.inf or 0.0 <= toi <= 1.0, toi
        r = check_toi(kind, x, dx, dmin, toi, t_star)
        assert not r["nan"], (family, s, factor)
        assert not r["unsafe"], (family, s, factor, toi)
        assert not r["false_negative"], (family, s, factor, toi, t_star)
        counts["cases"] += 1
        counts["witnesses"] += r["witness"]
        counts["reported"] += toi <= 1.0
    # the families do pass near contact: a test of impacts, not only of misses
    assert counts["witnesses"] >= 8, counts
    assert counts["reported"] >= counts["witnesses"]


@pytest.mark.parametrize("kind", KINDS)
def test_additive_ccd_with_zero_thickness_on_coplanar_crossings(kind):
    """dmin = 0 on stencils that cross in their plane: the exact trajectory touches (its
    distance is 0 at the crossing), so an impact must be reported, and it is not NaN."""
    rng = np.random.default_rng(4)
    for _ in range(40):
        if kind == "edge_edge":  # two segments in z = 0, the second sweeping across the first
            x = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, -0.5, 0]], float) + rng.uniform(-0.2, 0.2, (4, 3)) * [1, 0.2, 0]
            dx = np.zeros((4, 3))
            dx[2:] = [0, 1.5, 0]
        else:  # a point sweeping through the triangle's plane
            x = np.array([[0.2, 0.2, -1], [0, 0, 0], [1, 0, 0], [0, 1, 0]], float) + rng.uniform(-0.1, 0.1, (4, 3)) * [1, 1, 0]
            dx = np.zeros((4, 3))
            dx[0] = [0, 0, 2]
        toi = c.additive_ccd(kind, x, dx, 0.0)
        assert not np.isnan(toi)
        assert toi < 1.0, toi
