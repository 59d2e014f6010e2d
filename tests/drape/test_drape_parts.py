"""Parts of draping that need no solver: the PBD pre-pass, layers, the waist band."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dwnb.drape import garment_layers, push_out_of_body, waist_triangles
from dwnb.drape.prepass import bending_pairs, mesh_edges
from dwnb.drape.waist import boundary_loops, shrink_rest_shape
from dwnb.core.proximity import signed_distance


def grid(n=12, size=0.4, z=0.0, y0=-0.2):
    xs = np.linspace(-size / 2, size / 2, n)
    ys = np.linspace(y0, y0 + size, n)
    X, Y = np.meshgrid(xs, ys)
    v = np.c_[X.ravel(), Y.ravel(), np.full(X.size, z)]
    f = []
    for i in range(n - 1):
        for j in range(n - 1):
            a = i * n + j
            f += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return v, np.array(f)


def tube(n_around=16, n_up=11, radius=0.15, height=0.4):
    a = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    ys = np.linspace(0, height, n_up)
    v = np.array([[radius * np.cos(t), y, radius * np.sin(t)] for y in ys for t in a])
    f = []
    for i in range(n_up - 1):
        for j in range(n_around):
            p, q = i * n_around + j, i * n_around + (j + 1) % n_around
            f += [[p, q, q + n_around], [p, q + n_around, p + n_around]]
    return v, np.array(f)


@pytest.fixture(scope="module")
def body():
    m = trimesh.creation.capsule(height=0.6, radius=0.12, count=[24, 24])
    m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # axis along y
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_prepass_frees_a_sheet_cutting_through_the_body(body):
    v, f = grid(z=0.05)  # a flat panel through the capsule (radius 12 cm)
    bv, bf = body
    assert (signed_distance(bv, bf, v) < 0).sum() > 10
    out, report = push_out_of_body(v, f, bv, bf, clearance=0.003, iterations=400)
    sd = signed_distance(bv, bf, out)
    assert sd.min() >= 0.003 - 1e-5
    assert report.moved_vertices > 10 and report.min_distance == pytest.approx(sd.min())
    edges = mesh_edges(f)
    rest = np.linalg.norm(v[edges[:, 1]] - v[edges[:, 0]], axis=1)
    now = np.linalg.norm(out[edges[:, 1]] - out[edges[:, 0]], axis=1)
    assert report.max_stretch == pytest.approx(np.max(np.abs(now / rest - 1)))
    # the stiff constraints carry the cloth along: far less strain than pushing vertices alone
    _, loose = push_out_of_body(v, f, bv, bf, clearance=0.003, stretch=0.0, bending=0.0, iterations=400,
                                max_strain=10.0)
    assert report.max_stretch < 0.6 * loose.max_stretch
    assert report.iterations > 1


def test_prepass_leaves_a_free_garment_alone(body):
    v, f = grid(z=0.3)
    out, report = push_out_of_body(v, f, *body)
    assert report.moved_vertices == 0 and np.array_equal(out, v) and report.iterations == 0


def test_prepass_moves_a_sheet_inside_the_body_out_whole(body):
    v, f = grid(n=6, size=0.05, z=0.0, y0=-0.02)  # a small sheet inside the body
    out, report = push_out_of_body(v, f, *body)
    assert report.max_stretch < 0.01 and signed_distance(*body, out).min() >= 0.003 - 1e-5


def test_prepass_reports_a_placement_it_cannot_free(body):
    # a sleeve of 5 cm radius inside a 12 cm limb: freeing it would stretch it 140%
    v, f = tube(radius=0.05, height=0.2)
    v[:, 1] -= 0.1
    with pytest.raises(RuntimeError, match="its placement is too deep in the body"):
        push_out_of_body(v, f, *body)
    v, f = grid(n=6, size=0.05, z=0.0, y0=-0.02)
    fixed = np.ones(len(v), bool)  # nothing may move: it cannot be freed
    with pytest.raises(RuntimeError, match="fixed vertices are inside the body"):
        push_out_of_body(v, f, *body, fixed=fixed, iterations=5)


@pytest.mark.parametrize("kw, message", [
    ({"clearance": -1.0}, "clearance"), ({"stretch": 2.0}, "stretch"), ({"bending": -0.1}, "bending")])
def test_prepass_bad_arguments(body, kw, message):
    v, f = grid()
    with pytest.raises(ValueError, match=message):
        push_out_of_body(v, f, *body, **kw)


def test_prepass_bad_meshes(body):
    v, f = grid()
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="garment_vertices: vertex 3 is not finite"):
        push_out_of_body(bad, f, *body)
    with pytest.raises(ValueError, match="body_vertices"):
        push_out_of_body(v, f, np.zeros((0, 3)), body[1])


def test_bending_pairs_are_opposite_vertices():
    v, f = grid(n=3)
    pairs = bending_pairs(f)
    interior_edges = len(mesh_edges(f)) - 8  # a 2x2-quad grid has 8 boundary edges
    assert len(pairs) == interior_edges
    for a, b in pairs:  # the two opposite vertices never share a face
        assert not any(a in face and b in face for face in f)


def test_layers_bottom_to_top():
    low_v, low_f = grid(y0=-0.5)
    high_v, high_f = grid(y0=0.0)
    v = np.vstack([high_v, low_v])
    f = np.vstack([high_f, low_f + len(high_v)])
    layers = garment_layers(v, f, np.zeros((0, 2), int))
    assert len(layers) == 2
    assert layers[0].min() == len(high_v)  # the low garment first
    # a stitch joins them into one garment
    joined = garment_layers(v, f, np.array([[0, len(high_v)]]))
    assert len(joined) == 1


def test_waist_band_and_shrink():
    v, f = tube()  # a skirt-like tube: waist loop at y = 0.4, hem at 0
    loops = boundary_loops(f)
    assert len(loops) == 2
    ids = waist_triangles(v, f, band=0.05)
    centroids = v[f[ids]].mean(axis=1)
    assert centroids[:, 1].min() > 0.4 - 0.05 - 0.04 and len(ids) < len(f) / 3
    rest = v[f][:, :, :2]
    shrunk = shrink_rest_shape(rest, ids, 0.9)
    area = lambda t: 0.5 * np.abs((t[:, 1, 0] - t[:, 0, 0]) * (t[:, 2, 1] - t[:, 0, 1])
                                  - (t[:, 1, 1] - t[:, 0, 1]) * (t[:, 2, 0] - t[:, 0, 0]))
    np.testing.assert_allclose(area(shrunk[ids]), 0.81 * area(rest[ids]))
    others = np.setdiff1d(np.arange(len(f)), ids)
    np.testing.assert_array_equal(shrunk[others], rest[others])
    with pytest.raises(ValueError, match="factor"):
        shrink_rest_shape(rest, ids, 1.5)


def test_shrink_respects_the_strain_limit():
    from dwnb.drape.waist import largest_stretch

    v, f = tube()
    rest = v[f][:, :, :2] * 0  # build a flat rest shape: unroll the tube
    ang = np.arctan2(v[:, 2], v[:, 0]) * 0.15
    flat = np.c_[ang, v[:, 1]]
    rest = flat[f]
    ok = np.abs(rest[:, :, 0].max(1) - rest[:, :, 0].min(1)) < 0.5  # drop the triangles across the unroll cut
    f, rest = f[ok], rest[ok]
    stretched = v * [1.05, 1.0, 1.05]  # already 5% wider than its rest shape around the tube
    base = largest_stretch(stretched, f, rest)
    assert np.allclose(base, 1.05, atol=0.02)
    ids = np.arange(len(f))
    out = shrink_rest_shape(rest, ids, 0.9, stretched, f, strain_limit=1.0608)
    after = largest_stretch(stretched, f, out)
    assert after.max() <= 0.99 * 1.0608 + 1e-9 and after.min() > base.min()


def test_skin_carry_follows_the_nearest_skin():
    from dwnb.core.cloth import skin_carry

    V0 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 3]])
    V1 = V0 + [0.1, 0, 0]
    x = np.array([[0.5, 0.5, 0.005], [0.5, 0.5, 0.025], [0.5, 0.5, 0.1]])
    c = skin_carry(x, V0, F, V1, near=0.01, far=0.04)
    assert np.allclose(c[0], [0.1, 0, 0]) and np.allclose(c[1], [0.05, 0, 0]) and np.allclose(c[2], 0)
    with pytest.raises(ValueError, match="far > near"):
        skin_carry(x, V0, F, V1, near=0.05, far=0.01)
    with pytest.raises(ValueError, match="obstacle_target"):
        skin_carry(x, V0, F, V1[:3])


def test_body_obstacle_is_moved_not_rebuilt():
    """One scene over the skin, refitted as the body moves: its queries and skin carry
    are those of a scene built on the moved body (dwnb.core.cloth.skin_carry)."""
    from types import SimpleNamespace

    from dwnb.body import interpolate_poses, make_body, named_pose
    from dwnb.core.cloth import skin_carry
    from dwnb.drape.obstacle import BodyObstacle

    a = make_body(pose="t_pose")
    b = make_body(pose=interpolate_poses(a.pose, named_pose("walking"), 0.2))
    obstacle = BodyObstacle(a)
    scene = obstacle.scene
    rng = np.random.default_rng(0)
    V = a.skin[0]
    x = V[rng.choice(len(V), 300)] + rng.normal(0.0, 0.01, (300, 3))
    carry = obstacle.move(b, cloth=x)
    assert obstacle.scene is scene and obstacle.body is b
    np.testing.assert_allclose(carry, skin_carry(x, *a.skin, b.skin[0]), atol=1e-12)
    assert np.abs(carry).max() > 0
    np.testing.assert_allclose(obstacle.signed_distance(x), b.signed_distance(x), atol=1e-12)
    assert obstacle.move(a) is None
    np.testing.assert_allclose(obstacle.signed_distance(x), a.signed_distance(x), atol=1e-12)
    with pytest.raises(ValueError, match="other faces"):
        obstacle.move(SimpleNamespace(skin=(V, a.skin[1][:-1])))


def test_only_the_solver_giving_up_splits_a_pose_step():
    from dwnb.drape import DrapeCancelled, DrapeError
    from dwnb.drape.motion import _solver_could_not_step

    from dwnb.core.cloth import SolverError, StepFailed

    assert _solver_could_not_step(StepFailed("cloth step: Newton did not converge in 500 iterations"))
    assert not _solver_could_not_step(SolverError("cloth step: the start state intersects"))  # not a step
    assert not _solver_could_not_step(RuntimeError("some other failure"))
    assert not _solver_could_not_step(DrapeError("sewing: ..."))
    assert not _solver_could_not_step(DrapeCancelled("cancelled during pose"))
    assert not _solver_could_not_step(ValueError("vertices: not finite"))


def test_garments_are_ordered_bottom_layer_first():
    from types import SimpleNamespace

    from dwnb.drape.outfit import layer_order

    v, f = grid()
    pieces = np.zeros((0, 2), int)
    garments = [SimpleNamespace(faces=f, stitch_pairs=pieces) for _ in range(3)]
    assert layer_order(garments, [v + [0, 0.5, 0], v - [0, 0.5, 0], v]) == [1, 2, 0]
    # a garment of two pieces (not sewn together) comes where its lowest piece comes
    two = SimpleNamespace(faces=np.vstack([f, f + len(v)]), stitch_pairs=pieces)
    assert layer_order([garments[0], two], [v, np.vstack([v + [0, 0.6, 0], v - [0, 0.1, 0]])]) == [1, 0]


def test_a_seam_that_will_not_close_is_named():
    from conftest import PACKAGE_PATTERNS
    from dwnb import load_pattern, mesh_pattern
    from dwnb.drape.sew import _widest_seam

    g = mesh_pattern(load_pattern(PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json"), max_edge=10.0)
    x = g.vertices.copy()
    k = len(g.stitch_pairs) // 2
    x[g.stitch_pairs[k, 1]] += [0.0, 0.0, 0.5]          # one pair 50 cm apart: its seam is the widest
    st = g.pattern.stitches[int(g.stitch_of_pair[k])]
    assert _widest_seam(x, g) == f" ({st.a.panel}:{st.a.edge} to {st.b.panel}:{st.b.edge})"
