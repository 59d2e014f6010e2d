"""Panel meshing: exact boundaries, quality, seam consistency, errors from C++."""
from __future__ import annotations

import json
import math
from collections import Counter

import numpy as np
import pytest
import trimesh


def cross2(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

from conftest import PACKAGE_PATTERNS
from dwnb import _core
from dwnb.mesh.garment import mesh_pattern, triangle_angles
from dwnb.pattern import PatternError, load_pattern, pattern_from_dict
from dwnb.mesh.sampling import edge_fractions

COARSE = 3.0  # cm: every shared pattern is meshed at this size in the suite


@pytest.fixture(scope="module")
def coarse_garments():
    cache = {}

    def get(path):
        if path not in cache:
            cache[path] = mesh_pattern(load_pattern(path), max_edge=COARSE)
        return cache[path]

    return get


def mesh_boundary_vertices(faces: np.ndarray) -> set[int]:
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() <= 2, "non-manifold panel mesh"
    return set(uniq[counts == 1].ravel().tolist())


def test_every_pattern_meshes_exactly(pattern_file, coarse_garments):
    g = coarse_garments(pattern_file)
    pattern = g.pattern
    fractions = edge_fractions(pattern, COARSE)
    # boundary vertices are exactly the edge samples, in order
    for (name, i), ids in g.edge_vertices.items():
        expected = pattern.panels[name].sample_edge_at(i, fractions[(name, i)])
        assert np.array_equal(g.uv[ids], expected), (name, i)
        spacing = np.linalg.norm(np.diff(expected, axis=0), axis=1)
        assert spacing.max() <= COARSE / 2 * (1 + 1e-6)
    assert mesh_boundary_vertices(g.faces) == set(g.boundary_vertices().tolist())
    # area within 0.5% of the panels' exact area
    for k, name in enumerate(g.panel_names):
        t = g.uv[g.faces[g.face_panel == k]]
        area = 0.5 * np.abs(cross2(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])).sum()
        exact = pattern.panels[name].area(spacing=0.01)
        assert abs(area - exact) / exact < 0.005, (name, area, exact)
    q = g.quality()
    assert q.max_edge <= COARSE * (1 + 1e-9)
    assert q.min_angle_regular >= 20.0 - 1e-9
    # 3D vertices are the panel placement of the uv, in metres
    for k, name in enumerate(g.panel_names):
        sel = g.vertex_panel == k
        np.testing.assert_allclose(g.vertices[sel], pattern.panels[name].to_3d(g.uv[sel]) / 100, atol=1e-12)


def test_faces_face_the_panel_front(coarse_garments):
    g = coarse_garments(PACKAGE_PATTERNS / "garmentcode/shirt_mean_specification.json")
    tri = g.vertices[g.faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    for k, name in enumerate(g.panel_names):
        front = g.pattern.panels[name].normal
        assert (normals[g.face_panel == k] @ front > 0).all(), name


def test_seams_are_consistent_and_do_not_twist(pattern_file, coarse_garments):
    g = coarse_garments(pattern_file)
    fractions = edge_fractions(g.pattern, COARSE)
    for k, s in enumerate(g.pattern.stitches):
        va = g.edge_vertices[(s.a.panel, s.a.edge)]
        vb = g.edge_vertices[(s.b.panel, s.b.edge)]
        assert len(va) == len(vb)
        # paired samples sit at the same arc-length fraction along the seam
        fa, fb = fractions[(s.a.panel, s.a.edge)], fractions[(s.b.panel, s.b.edge)]
        np.testing.assert_allclose(fa, fb if s.right_wrong else 1 - fb[::-1], atol=1e-12)
        pairs = g.stitch_pairs[g.stitch_of_pair == k]
        expected = np.stack([va, vb if s.right_wrong else vb[::-1]], axis=1)
        # a corner two edges of one panel share and are sewn from pairs with itself: no pair
        expected = expected[expected[:, 0] != expected[:, 1]]
        assert pairs.shape == expected.shape and (pairs == expected).all()
    # Weld the seams: the sewn garment must be a consistently oriented surface,
    # i.e. no directed edge appears twice (a twisted seam would repeat them).
    parent = np.arange(g.num_vertices)

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in g.stitch_pairs:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([find(v) for v in range(g.num_vertices)])
    f = roots[g.faces]
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    counts = Counter(map(tuple, directed.tolist()))
    twisted = [e for e, c in counts.items() if c > 1]
    assert not twisted, f"{len(twisted)} directed edges repeated after sewing"


@pytest.mark.parametrize("name", ["garmentcode/js_mean_all_specification.json", "neuraltailor/basic_tee/tee.json"])
def test_straight_seams_meet_when_laid_side_by_side(name, coarse_garments):
    g = coarse_garments(PACKAGE_PATTERNS / name)
    checked = 0
    for k, s in enumerate(g.pattern.stitches):
        pa, pb = g.pattern.panels[s.a.panel], g.pattern.panels[s.b.panel]
        if pa.edges[s.a.edge].curve.kind != "straight" or pb.edges[s.b.edge].curve.kind != "straight":
            continue
        if abs(pa.edge_length(s.a.edge) - pb.edge_length(s.b.edge)) > 1e-9:
            continue
        pairs = g.stitch_pairs[g.stitch_of_pair == k]
        a, b = g.uv[pairs[:, 0]], g.uv[pairs[:, 1]]
        # lay panel b beside panel a: the rigid 2D motion taking b's edge onto a's
        # edge reversed (b's end to a's start), mirrored so b lies on the other side
        ua, ub = a[-1] - a[0], b[-1] - b[0]
        rot = math.atan2(ua[1], ua[0]) - math.atan2(ub[1], ub[0])
        c, si = math.cos(rot), math.sin(rot)
        moved = (b - b[0]) @ np.array([[c, si], [-si, c]]) + a[0]
        np.testing.assert_allclose(moved, a, atol=1e-9)
        checked += 1
    assert checked >= 4


def test_right_wrong_pairs_start_with_start():
    data = json.loads((PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json").read_text())
    plain = mesh_pattern(pattern_from_dict(data), max_edge=4.0)
    data["pattern"]["stitches"][0].append("right_wrong")
    flipped = mesh_pattern(pattern_from_dict(data), max_edge=4.0)
    s = flipped.pattern.stitches[0]
    va = flipped.edge_vertices[(s.a.panel, s.a.edge)]
    vb = flipped.edge_vertices[(s.b.panel, s.b.edge)]
    p_flip = flipped.stitch_pairs[flipped.stitch_of_pair == 0]
    p_plain = plain.stitch_pairs[plain.stitch_of_pair == 0]
    assert (p_flip[:, 0] == va).all() and (p_flip[:, 1] == vb).all()
    assert (p_plain[:, 1] == plain.edge_vertices[(s.b.panel, s.b.edge)][::-1]).all()


def test_edges_sewn_from_their_shared_corner_pair_no_vertex_with_itself():
    # a dart: edges 0 and 3 of one square panel meet at vertex 0 and are sewn together
    # from that corner (a's start meets b's end), as a crotch point or an inseam is
    data = {"pattern": {"panels": {"p": {
        "vertices": [[0, 0], [20, 0], [20, 20], [0, 20]],
        "edges": [{"endpoints": [0, 1]}, {"endpoints": [1, 2]}, {"endpoints": [2, 3]}, {"endpoints": [3, 0]}],
        "translation": [0, 0, 0], "rotation": [0, 0, 0]}},
        "stitches": [[{"panel": "p", "edge": 0}, {"panel": "p", "edge": 3}]]}}
    g = mesh_pattern(pattern_from_dict(data), max_edge=5.0)
    assert len(g.stitch_pairs) > 0 and (g.stitch_pairs[:, 0] != g.stitch_pairs[:, 1]).all()
    assert len(g.stitch_of_pair) == len(g.stitch_pairs)
    corner = g.edge_vertices[("p", 0)][0]
    assert corner == g.edge_vertices[("p", 3)][-1] and corner not in g.stitch_pairs
    from dwnb import ClothSolver

    ClothSolver(g.vertices, g.faces, rest_positions=g.rest_positions, springs=g.stitch_pairs)  # accepted


def test_default_resolution_shirt_size_and_quality():
    g = mesh_pattern(load_pattern(PACKAGE_PATTERNS / "garmentcode/shirt_mean_specification.json"))
    q = g.quality()
    assert 10_000 <= g.num_vertices <= 20_000
    assert q.max_edge <= 1.0 + 1e-9 and q.min_angle >= 20.0
    assert g.rest_positions.shape == (len(g.faces), 3, 2)
    np.testing.assert_allclose(g.rest_positions, g.uv[g.faces] / 100)


def test_short_edges_are_graded_not_sliver():
    # js_mean_all has 0.9 mm edges next to long ones: uniform sampling gave 10 deg triangles
    g = mesh_pattern(load_pattern(PACKAGE_PATTERNS / "garmentcode/js_mean_all_specification.json"), max_edge=1.0)
    assert g.quality().min_angle_regular >= 20.0


@pytest.mark.parametrize("ext", [".obj", ".glb", ".ply"])
def test_export_with_uvs(ext, tmp_path, coarse_garments):
    g = coarse_garments(PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json")
    path = g.export(tmp_path / f"garment{ext}")
    mesh = trimesh.load(path, process=False, force="mesh")
    assert len(mesh.vertices) == g.num_vertices and len(mesh.faces) == len(g.faces)
    np.testing.assert_allclose(mesh.vertices, g.vertices, atol=1e-6)
    if ext != ".ply":
        np.testing.assert_allclose(mesh.visual.uv, g.atlas_uv(), atol=1e-6)
    uv = g.atlas_uv()
    assert uv.min() >= 0 and uv.max() <= 1


def test_export_rejects_unknown_format(tmp_path, coarse_garments):
    g = coarse_garments(PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json")
    with pytest.raises(ValueError, match="unsupported mesh format '.stl'"):
        g.export(tmp_path / "g.stl")


def test_mesh_pattern_rejects_bad_arguments():
    pattern = load_pattern(PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json")
    for bad in (0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="max_edge"):
            mesh_pattern(pattern, max_edge=bad)
    with pytest.raises(ValueError, match="min_angle"):
        mesh_pattern(pattern, min_angle=35)
    broken = pattern.copy()
    broken.stitches.append(broken.stitches[0])
    with pytest.raises(PatternError, match="two stitches"):
        mesh_pattern(broken)


def test_mesh_progress_can_cancel():
    pattern = load_pattern(PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_4_panels.json")
    seen = []
    mesh_pattern(pattern, max_edge=5.0, progress=lambda d, t, n: seen.append((d, t)))
    assert seen[-1] == (4, 4)
    with pytest.raises(RuntimeError, match="cancelled"):
        mesh_pattern(pattern, max_edge=5.0, progress=lambda d, t, n: d < 2)


# -- the C++ core directly -------------------------------------------------------------
def ellipse(n, a=20.0, b=12.0):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.ascontiguousarray(np.c_[a * np.cos(t), b * np.sin(t)])


def test_core_keeps_boundary_and_meets_bounds():
    boundary = ellipse(300)
    spacing = np.linalg.norm(np.diff(boundary, axis=0), axis=1).max()
    v, f = _core.triangulate_panel(boundary, 2 * spacing + 1e-9, 20.0)
    assert np.array_equal(v[: len(boundary)], boundary)
    assert mesh_boundary_vertices(f) == set(range(len(boundary)))
    assert triangle_angles(v, f).min() >= 20.0
    t = v[f]
    assert (cross2(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]) > 0).all()  # counter-clockwise
    assert np.linalg.norm(t - np.roll(t, 1, axis=1), axis=2).max() <= 2 * spacing + 1e-9
    # clockwise input gives the same kind of mesh
    v2, f2 = _core.triangulate_panel(np.ascontiguousarray(boundary[::-1]), 2 * spacing + 1e-9, 20.0)
    assert np.array_equal(v2[: len(boundary)], boundary[::-1])


@pytest.mark.parametrize("points, message", [
    (np.zeros((2, 2)), "at least 3 points"),
    (np.array([[0, 0], [1, 0], [np.nan, 1.0]]), "not finite"),
    (np.array([[0, 0], [1, 0], [1, 0], [0, 1.0]]), "coincide"),
    (np.array([[0, 0], [1, 1], [1, 0], [0, 1.0]]), "intersects itself"),
    (np.array([[0, 0], [1, 0], [2, 0.0]]), "intersects itself|encloses no area"),
])
def test_core_errors_are_value_errors(points, message):
    with pytest.raises(ValueError, match=message):
        _core.triangulate_panel(np.ascontiguousarray(points, dtype=float), 1.0, 20.0)


def test_core_argument_errors():
    square = np.ascontiguousarray([[0, 0], [4, 0], [4, 4], [0, 4.0]])
    with pytest.raises(ValueError, match="max_edge"):
        _core.triangulate_panel(square, -1.0, 20.0)
    with pytest.raises(ValueError, match="min_angle_deg"):
        _core.triangulate_panel(square, 1.0, 40.0)
    with pytest.raises(TypeError):  # float32 is not silently converted
        _core.triangulate_panel(square.astype(np.float32), 1.0, 20.0)
    with pytest.raises(TypeError):
        _core.triangulate_panel(np.zeros((4, 3)), 1.0, 20.0)
    with pytest.raises(RuntimeError, match="more than 100 vertices"):
        _core.triangulate_panel(square, 0.05, 20.0, max_vertices=100)


def test_core_progress_cancel_and_exceptions():
    boundary = ellipse(2000, 200, 120)
    calls = []
    with pytest.raises(RuntimeError, match="cancelled"):
        _core.triangulate_panel(boundary, 1.0, 20.0, progress=lambda n: calls.append(n) or False)
    assert calls

    def boom(n):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        _core.triangulate_panel(boundary, 1.0, 20.0, progress=boom)
