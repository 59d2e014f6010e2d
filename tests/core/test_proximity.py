"""Proximity queries against slow NumPy oracles (brute force over every face, edge
and vertex), plus the input checks at the boundary."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dwnb import ClosestPoints, ProximityScene, closest_points, contains, signed_distance

RNG = np.random.default_rng(1234)


# --- brute-force oracles (an independent formulation from the C++ kernels) ------------
def segment_points(P, A, B):
    """Closest points on segments A[j]B[j] to points P[i]: (n, m, 3) and parameters (n, m)."""
    AB = B - A                                           # (m, 3)
    t = np.einsum("nmk,mk->nm", P[:, None, :] - A[None], AB) / np.maximum((AB * AB).sum(1), 1e-300)
    t = np.clip(t, 0, 1)
    return A[None] + t[..., None] * AB[None], t


def brute_closest(V, F, P):
    """Distance, face, point of the closest point on mesh (V, F) to each point of P."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]        # (m, 3)
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    # Projection onto each plane, then its barycentrics by solving the 2x2 normal equations.
    h = np.einsum("nmk,mk->nm", P[:, None] - a[None], n)
    Q = P[:, None] - h[..., None] * n[None]             # (n, m, 3)
    e0, e1, w = b - a, c - a, Q - a[None]
    d00, d01, d11 = (e0 * e0).sum(1), (e0 * e1).sum(1), (e1 * e1).sum(1)
    d20, d21 = np.einsum("nmk,mk->nm", w, e0), np.einsum("nmk,mk->nm", w, e1)
    den = d00 * d11 - d01 * d01
    v = (d11 * d20 - d01 * d21) / den
    u = (d00 * d21 - d01 * d20) / den
    inside = (v >= 0) & (u >= 0) & (v + u <= 1)
    best = np.where(inside, np.abs(h), np.inf)
    bestpt = Q.copy()
    for A, B in ((a, b), (b, c), (c, a)):
        S, _ = segment_points(P, A, B)
        d = np.linalg.norm(P[:, None] - S, axis=2)
        take = d < best
        best = np.where(take, d, best)
        bestpt[take] = S[take]
    f = best.argmin(1)
    i = np.arange(len(P))
    return best[i, f], f, bestpt[i, f], best


def brute_segment_distance(P0, P1, Q0, Q1):
    """(n, m) distances between segments P0P1[i] and Q0Q1[j]: the interior critical point
    when it lies in [0, 1]^2, else the smallest endpoint-to-segment distance."""
    d1, d2 = (P1 - P0)[:, None], (Q1 - Q0)[None]
    r = P0[:, None] - Q0[None]
    a, e = (d1 * d1).sum(-1), (d2 * d2).sum(-1)
    b, c, f = (d1 * d2).sum(-1), (d1 * r).sum(-1), (d2 * r).sum(-1)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (b * f - c * e) / den
        t = (a * f - b * c) / den
    ok = (den > 1e-12 * a * e) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    interior = np.linalg.norm(P0[:, None] + np.nan_to_num(s)[..., None] * d1
                              - Q0[None] - np.nan_to_num(t)[..., None] * d2, axis=-1)
    best = np.where(ok, interior, np.inf)
    for X, (A, B) in ((P0, (Q0, Q1)), (P1, (Q0, Q1))):
        S, _ = segment_points(X, A, B)
        best = np.minimum(best, np.linalg.norm(X[:, None] - S, axis=2))
    for X, (A, B) in ((Q0, (P0, P1)), (Q1, (P0, P1))):
        S, _ = segment_points(X, A, B)
        best = np.minimum(best, np.linalg.norm(X[:, None] - S, axis=2).T)
    return best


def bumpy_sphere(subdivisions=2, radius=0.3, centre=(0, 0, 0), seed=0):
    """A closed, non-convex test mesh: an icosphere with radially jittered vertices."""
    s = trimesh.creation.icosphere(subdivisions, radius=radius)
    rng = np.random.default_rng(seed)
    V = s.vertices * (1 + 0.15 * rng.uniform(-1, 1, (len(s.vertices), 1))) + centre
    return V, np.asarray(s.faces)


def folded_sheet(nu=8, nw=30, gap=0.05, seed=0):
    """An open cloth-like strip folded back onto itself, layers `gap` apart: a mesh
    with many self-proximity pairs that are far apart on the surface."""
    rng = np.random.default_rng(seed)
    u, w = np.meshgrid(np.linspace(0, 0.3, nu), np.linspace(0, 1, nw), indexing="ij")
    length, r = 0.4, gap / 2
    s = w * (2 * length + np.pi * r)  # arc length along the folded path
    x = np.where(s < length, s, np.where(s < length + np.pi * r, length + r * np.sin((s - length) / r),
                                         2 * length + np.pi * r - s))
    z = np.where(s < length, 0.0, np.where(s < length + np.pi * r, r - r * np.cos((s - length) / r), gap))
    V = np.column_stack([u.ravel(), z.ravel(), x.ravel()]) + 0.003 * rng.normal(size=(nu * nw, 3))
    idx = np.arange(nu * nw).reshape(nu, nw)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return V, np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def brute_ring_near(F, rings, A, B):
    """Whether some vertex of element lists A[i] and B[j] are within `rings` edges."""
    n = F.max() + 1
    adj = np.zeros((n, n), bool)
    for k in range(3):
        adj[F[:, k], F[:, (k + 1) % 3]] = adj[F[:, (k + 1) % 3], F[:, k]] = True
    reach = np.eye(n, dtype=bool)
    for _ in range(rings):
        reach = reach | (reach.astype(int) @ adj.astype(int) > 0)
    return reach[A[:, :, None, None], B[None, None, :, :]].any(axis=(1, 3))  # (|A|, |B|)


# --- closest points ------------------------------------------------------------------------
@pytest.mark.parametrize("spread", [0.02, 1.0, 20.0])
def test_closest_points_match_brute_force(spread):
    V, F = bumpy_sphere(2)
    P = V[RNG.integers(len(V), size=300)] + spread * RNG.normal(size=(300, 3))
    r = closest_points(V, F, P)
    d, _, pt, _ = brute_closest(V, F, P)
    assert isinstance(r, ClosestPoints)
    np.testing.assert_allclose(r.distances, d, rtol=0, atol=1e-10)
    np.testing.assert_allclose(r.points, pt, rtol=0, atol=1e-10)
    # The barycentrics rebuild the point on the reported face.
    rebuilt = np.einsum("nk,nkj->nj", r.barycentrics, V[F[r.face_ids]])
    np.testing.assert_allclose(rebuilt, r.points, atol=1e-12)
    np.testing.assert_allclose(r.barycentrics.sum(1), 1, atol=1e-12)
    assert (r.barycentrics >= -1e-12).all()


def test_closest_points_on_the_surface_are_exact():
    V, F = bumpy_sphere(2)
    bary = RNG.dirichlet([1, 1, 1], size=200)
    faces = RNG.integers(len(F), size=200)
    P = np.einsum("nk,nkj->nj", bary, V[F[faces]])
    r = closest_points(V, F, P)
    np.testing.assert_allclose(r.distances, 0, atol=1e-12)
    np.testing.assert_allclose(r.points, P, atol=1e-12)


def test_scene_of_several_meshes_reports_the_mesh():
    A = bumpy_sphere(1, centre=(-0.5, 0, 0), seed=1)
    B = bumpy_sphere(2, centre=(0.5, 0, 0), seed=2)
    scene = ProximityScene([A, B])
    P = RNG.uniform(-1, 1, (400, 3))
    r = scene.closest_points(P)
    da, _, _, _ = brute_closest(*A, P)
    db, _, _, _ = brute_closest(*B, P)
    np.testing.assert_allclose(r.distances, np.minimum(da, db), atol=1e-10)
    np.testing.assert_array_equal(r.mesh_ids, np.where(da < db, 0, 1))
    only_b = scene.closest_points(P, mesh_id=1)
    np.testing.assert_allclose(only_b.distances, db, atol=1e-10)
    assert (only_b.mesh_ids == 1).all()
    near = scene.closest_points(P, max_distance=0.1)
    far = np.minimum(da, db) > 0.1
    assert np.isinf(near.distances[far]).all() and (near.face_ids[far] == -1).all()
    np.testing.assert_allclose(near.distances[~far], np.minimum(da, db)[~far], atol=1e-10)


def test_within_radius_matches_brute_force():
    V, F = bumpy_sphere(2)
    P = V[RNG.integers(len(V), size=100)] + 0.05 * RNG.normal(size=(100, 3))
    radius = 0.06
    hits = ProximityScene([(V, F)]).within_radius(P, radius)
    _, _, _, all_d = brute_closest(V, F, P)
    clear = np.abs(all_d - radius) > 1e-9  # pairs this close to the radius may go either way
    got = set(zip(hits.point_ids.tolist(), hits.face_ids.tolist()))
    want = set(zip(*np.nonzero((all_d <= radius) & clear)))
    undecided = set(zip(*np.nonzero(~clear)))
    assert want <= got and got - want <= undecided
    np.testing.assert_allclose(hits.distances, all_d[hits.point_ids, hits.face_ids], atol=1e-10)
    assert (hits.mesh_ids == 0).all()


def test_set_vertices_refits_like_a_fresh_scene():
    V, F = bumpy_sphere(2)
    scene = ProximityScene([(V, F)])
    P = RNG.normal(size=(200, 3)) * 0.5
    moved = V * 1.3 + np.array([0.2, -0.1, 0.05])
    scene.set_vertices(0, moved)
    d, _, _, _ = brute_closest(moved, F, P)
    np.testing.assert_allclose(scene.closest_points(P).distances, d, atol=1e-10)
    np.testing.assert_allclose(scene.vertices(0), moved)
    pairs = scene.point_triangle_pairs(0.05, 0, 0)
    fresh = ProximityScene([(moved, F)]).point_triangle_pairs(0.05, 0, 0)
    np.testing.assert_array_equal(pairs.vertex_ids, fresh.vertex_ids)
    np.testing.assert_array_equal(pairs.face_ids, fresh.face_ids)


# --- pair queries ----------------------------------------------------------------------------
def _check_pairs(got_a, got_b, got_d, all_d, distance, excluded=None):
    keep = np.ones_like(all_d, bool) if excluded is None else ~excluded
    clear = np.abs(all_d - distance) > 1e-9
    want = set(zip(*np.nonzero((all_d <= distance) & clear & keep)))
    undecided = set(zip(*np.nonzero(~clear & keep)))
    got = set(zip(got_a.tolist(), got_b.tolist()))
    assert len(got) == len(got_a), "pairs repeat"
    assert want <= got, f"missed {sorted(want - got)[:5]}"
    assert got - want <= undecided, f"extra {sorted(got - want - undecided)[:5]}"
    np.testing.assert_allclose(got_d, all_d[got_a, got_b], atol=1e-10)
    assert len(want) > 10  # the test means something


def test_point_triangle_pairs_between_meshes():
    A = bumpy_sphere(1, radius=0.3, seed=3)
    B = bumpy_sphere(2, radius=0.32, centre=(0.02, 0, 0), seed=4)
    scene = ProximityScene([A, B])
    distance = 0.03
    for a, b in ((0, 1), (1, 0)):
        (Va, Fa), (Vb, Fb) = (A, B)[a], (A, B)[b]
        pairs = scene.point_triangle_pairs(distance, a, b)
        _, _, _, all_d = brute_closest(Vb, Fb, Va)
        _check_pairs(pairs.vertex_ids, pairs.face_ids, pairs.distances, all_d, distance)


@pytest.mark.parametrize("rings", [0, 1, 2])
def test_point_triangle_self_pairs_exclude_neighbours(rings):
    V, F = folded_sheet(seed=5)
    distance = 0.06
    pairs = ProximityScene([(V, F)]).point_triangle_pairs(distance, exclude_rings=rings)
    _, _, _, all_d = brute_closest(V, F, V)
    excluded = brute_ring_near(F, rings, np.arange(len(V))[:, None], F)
    _check_pairs(pairs.vertex_ids, pairs.face_ids, pairs.distances, all_d, distance, excluded)


def test_edge_edge_pairs_between_meshes():
    A = bumpy_sphere(1, radius=0.3, seed=6)
    B = bumpy_sphere(2, radius=0.31, centre=(0.01, 0.01, 0), seed=7)
    scene = ProximityScene([A, B])
    Ea, Eb = scene.edges(0), scene.edges(1)
    distance = 0.02
    pairs = scene.edge_edge_pairs(distance, 0, 1)
    all_d = brute_segment_distance(A[0][Ea[:, 0]], A[0][Ea[:, 1]], B[0][Eb[:, 0]], B[0][Eb[:, 1]])
    _check_pairs(pairs.edge_ids_a, pairs.edge_ids_b, pairs.distances, all_d, distance)
    np.testing.assert_array_equal(pairs.edges_a, Ea[pairs.edge_ids_a])
    np.testing.assert_array_equal(pairs.edges_b, Eb[pairs.edge_ids_b])


@pytest.mark.parametrize("rings", [0, 1])
def test_edge_edge_self_pairs_exclude_neighbours(rings):
    V, F = folded_sheet(nu=6, nw=24, seed=8)
    scene = ProximityScene([(V, F)])
    E = scene.edges(0)
    assert len(E) == len(trimesh.Trimesh(V, F, process=False).edges_unique)
    distance = 0.06
    pairs = scene.edge_edge_pairs(distance, exclude_rings=rings)
    assert (pairs.edge_ids_a < pairs.edge_ids_b).all()
    all_d = brute_segment_distance(V[E[:, 0]], V[E[:, 1]], V[E[:, 0]], V[E[:, 1]])
    excluded = brute_ring_near(F, rings, E, E) | np.tri(len(E), dtype=bool)  # each unordered pair once
    _check_pairs(pairs.edge_ids_a, pairs.edge_ids_b, pairs.distances, all_d, distance, excluded)


def test_segment_distance_of_parallel_and_touching_edges():
    # Two meshes of one triangle each, with parallel edges 0.01 apart and overlapping.
    A = (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 2]]))
    B = (np.array([[0.5, -0.01, 0], [1.5, -0.01, 0], [0.5, -1, 0]], float), np.array([[0, 1, 2]]))
    scene = ProximityScene([A, B])
    pairs = scene.edge_edge_pairs(0.02, 0, 1)
    Ea, Eb = scene.edges(0), scene.edges(1)
    assert (0, 1) in {tuple(e) for e in pairs.edges_a} and (0, 1) in {tuple(e) for e in pairs.edges_b}
    k = [i for i in range(len(pairs.distances)) if tuple(Ea[pairs.edge_ids_a[i]]) == (0, 1)
         and tuple(Eb[pairs.edge_ids_b[i]]) == (0, 1)][0]
    assert abs(pairs.distances[k] - 0.01) < 1e-15


# --- rays, inside, signed distance ----------------------------------------------------------
def brute_rays(V, F, O, D):
    D = D / np.linalg.norm(D, axis=1, keepdims=True)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.cross(b - a, c - a)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.einsum("mk,nmk->nm", n, a[None] - O[:, None]) / (D @ n.T)
    X = O[:, None] + t[..., None] * D[:, None]
    ok = t >= 0
    for A, B in ((a, b), (b, c), (c, a)):  # same side of every edge as the normal
        ok &= np.einsum("nmk,mk->nm", np.cross(B - A, X - A[None]), n) >= 0
    t = np.where(ok, t, np.inf)
    return t.min(1), t.argmin(1)


def test_ray_cast_matches_brute_force():
    V, F = bumpy_sphere(2)
    O = RNG.normal(size=(300, 3))
    D = (RNG.normal(size=(300, 3)) * 0.3 - O) * RNG.uniform(0.1, 3, (300, 1))  # mostly towards the mesh
    hits = ProximityScene([(V, F)]).ray_cast(O, D)
    t, f = brute_rays(V, F, O, D)
    np.testing.assert_array_equal(hits.hit, np.isfinite(t))
    assert 30 < hits.hit.sum() < 290
    np.testing.assert_allclose(hits.distances[hits.hit], t[hits.hit], atol=1e-10)
    h = hits.hit
    rebuilt = np.einsum("nk,nkj->nj", hits.barycentrics[h], V[F[hits.face_ids[h]]])
    np.testing.assert_allclose(rebuilt, hits.points[h], atol=1e-10)
    np.testing.assert_array_equal(hits.face_ids[~h], -1)
    capped = ProximityScene([(V, F)]).ray_cast(O, D, tmax=0.5)
    np.testing.assert_array_equal(capped.hit, t <= 0.5)


def test_inside_and_signed_distance_of_a_closed_body():
    V, F = bumpy_sphere(3, seed=9)
    mesh = trimesh.Trimesh(V, F, process=False)
    assert mesh.is_watertight
    P = RNG.uniform(-0.4, 0.4, (2000, 3))
    d, _, _, _ = brute_closest(V, F, P)
    P, d = P[d > 1e-6], d[d > 1e-6]
    # Oracle for inside: the generalized winding number, summed over all faces.
    a, b, c = (V[F[:, k]][None] - P[:, None] for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    num = np.einsum("nmk,nmk->nm", a, np.cross(b, c))
    den = la * lb * lc + (a * b).sum(2) * lc + (b * c).sum(2) * la + (c * a).sum(2) * lb
    winding = np.arctan2(num, den).sum(1) / (2 * np.pi)
    inside = winding > 0.5
    assert 200 < inside.sum() < len(P) - 200
    np.testing.assert_array_equal(contains(V, F, P), inside)
    np.testing.assert_allclose(signed_distance(V, F, P), np.where(inside, -d, d), atol=1e-10)
    # Inverted orientation: still inside by the non-zero rule.
    np.testing.assert_array_equal(contains(V, F[:, ::-1], P), inside)


def test_inside_of_two_overlapping_parts():
    A = trimesh.creation.icosphere(2, radius=0.3)
    B = A.copy()
    B.apply_translation([0.3, 0, 0])
    V = np.vstack([A.vertices, B.vertices])
    F = np.vstack([A.faces, B.faces + len(A.vertices)])
    P = np.array([[0.15, 0, 0], [-0.2, 0, 0], [0.45, 0, 0], [0.9, 0, 0], [0.15, 0.4, 0]])
    np.testing.assert_array_equal(contains(V, F, P), [True, True, True, False, False])


# --- bad input -----------------------------------------------------------------------------
def _tri():
    return np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 2]])


@pytest.mark.parametrize("vertices, faces, match", [
    (np.zeros((0, 3)), np.zeros((0, 3), int), r"vertices: the mesh is empty"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.zeros((0, 3), int), r"faces: the mesh has no faces"),
    (np.array([[0, 0, 0], [1, np.nan, 0], [0, 1, 0]]), np.array([[0, 1, 2]]), r"vertices: vertex 1 is not finite"),
    (np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float), np.array([[0, 1, 2]]), r"faces: face 0 .* zero area"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 1]]), r"faces: face 0 .* zero area"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 3]]), r"faces: face 0 .* out of range"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, -1, 2]]), r"faces: face 0 .* out of range"),
    (np.zeros((3, 2)), np.array([[0, 1, 2]]), r"vertices: expected a \(n, 3\) array, got shape \(3, 2\)"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([0, 1, 2]), r"faces: expected a \(m, 3\) array"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0.0, 1, 2]]), r"faces: expected an integer"),
    (np.array([["a", "b", "c"]] * 3), np.array([[0, 1, 2]]), r"vertices: expected a float array"),
])
def test_bad_meshes_raise_value_error_naming_the_argument(vertices, faces, match):
    with pytest.raises(ValueError, match=match):
        closest_points(vertices, faces, np.zeros((1, 3)))


def test_faces_may_be_int32():
    V, F = _tri()
    r = closest_points(V, F.astype(np.int32), [[0.2, 0.2, 1.0]])
    np.testing.assert_allclose(r.distances, [1.0])


@pytest.mark.parametrize("points, match", [
    (np.zeros((4, 2)), r"points: expected an \(n, 3\) array, got shape \(4, 2\)"),
    (np.array([[0, np.inf, 0]]), r"points: row 0 is not finite"),
    (np.zeros(3), r"points: expected an \(n, 3\) array, got shape \(3,\)"),
])
def test_bad_points_raise(points, match):
    V, F = _tri()
    with pytest.raises(ValueError, match=match):
        closest_points(V, F, points)


def test_scene_arguments_are_checked():
    V, F = _tri()
    scene = ProximityScene([(V, F)])
    with pytest.raises(ValueError, match=r"meshes\[1\]\.faces: face 0 .* out of range"):
        ProximityScene([(V, F), (V, F + 1)])
    with pytest.raises(ValueError, match="meshes: expected at least one mesh"):
        ProximityScene([])
    with pytest.raises(ValueError, match=r"mesh_id: expected a mesh index in \[0, 1\), got 1"):
        scene.closest_points(np.zeros((1, 3)), mesh_id=1)
    with pytest.raises(ValueError, match=r"vertices: expected shape \(3, 3\) for mesh 0, got \(4, 3\)"):
        scene.set_vertices(0, np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"zero area"):
        scene.set_vertices(0, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="distance: expected a finite number"):
        scene.point_triangle_pairs(-1.0)
    with pytest.raises(ValueError, match="exclude_rings"):
        scene.edge_edge_pairs(0.1, exclude_rings=-1)
    with pytest.raises(ValueError, match="radius"):
        scene.within_radius(np.zeros((1, 3)), np.nan)
    with pytest.raises(ValueError, match="directions: row 0 has zero length"):
        scene.ray_cast(np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"directions: expected shape \(2, 3\)"):
        scene.ray_cast(np.zeros((2, 3)), np.ones((1, 3)))


def test_core_rechecks_values_without_the_wrapper():
    """The C++ core never trusts its caller: bad values reach it only through _core, and still raise."""
    from dwnb import _core

    V, F = _tri()
    with pytest.raises(ValueError, match=r"meshes\[0\] vertices: vertex 1 is not finite"):
        _core.ProximityScene([np.array([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]])], [F])
    with pytest.raises(ValueError, match=r"meshes\[0\] faces: face 0 has vertex index 5 out of range"):
        _core.ProximityScene([V], [np.array([[0, 1, 5]])])
    with pytest.raises(ValueError, match=r"meshes\[0\] faces: face 0 .* zero area"):
        _core.ProximityScene([V], [np.array([[0, 0, 2]])])
    with pytest.raises(TypeError):  # int32 faces are not converted silently at the core
        _core.ProximityScene([V], [F.astype(np.int32)]).closest_points(np.zeros((1, 3), np.float32), 1.0, -1)
