"""drape(): bad input fails fast; the shared patterns sew and drape into walking (coarse meshes)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS
from dwnb import PatternError, load_pattern, mesh_pattern
from dwnb.drape import DrapeConfig, drape

SKIRT = PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json"


def test_bad_input_is_rejected_before_simulating():
    with pytest.raises(TypeError, match="expected a Pattern or a Garment, got int"):
        drape(42)
    with pytest.raises(ValueError, match="nothing to drape"):
        drape([])
    broken = load_pattern(SKIRT)
    broken.stitches.append(broken.stitches[0])
    with pytest.raises(PatternError, match="two stitches"):
        drape(broken)


def _ipctk_intersects(result) -> bool:
    """ipctk's own intersection test on the garment as the solver simulated it, and the
    body. Welded seams share their vertices; where seams were left to the springs (open
    by under max_open_gap) the two sides of a stitch count as one vertex for adjacency
    (an edge leaving one side may pass a hair's breadth beyond the other side's corner,
    which is no crossing), so those garments go through ipctk's edge-triangle predicate
    pair by pair with that adjacency, every other pair tested."""
    import ipctk

    from dwnb.mesh.topology import weld_map

    pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(result.garments, result.offsets)])
    faces = result.weld[result.faces]
    BV, BF = result.body.skin
    V = np.vstack([result.vertices, BV])
    F = np.vstack([faces, BF + len(result.vertices)])
    if not len(pairs) or np.all(result.weld[pairs[:, 0]] == result.weld[pairs[:, 1]]):
        return ipctk.has_intersections(ipctk.CollisionMesh(V, ipctk.edges(F), F), V)
    from scipy.spatial import cKDTree

    n = len(result.vertices)
    rep = np.concatenate([weld_map(n, pairs), np.arange(len(BV)) + n])
    E = ipctk.edges(F)
    cloth_face = np.arange(len(F)) < len(faces)
    cloth_edge = (E < n).any(axis=1)
    centre = V[F].mean(axis=1)
    mid = V[E].mean(axis=1)
    reach = np.linalg.norm(V[F] - centre[:, None], axis=2).max() + \
        np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1).max() / 2
    # candidates: cloth edges against every face, body edges against cloth faces
    ce, be = np.flatnonzero(cloth_edge), np.flatnonzero(~cloth_edge)
    cand = []
    for edges, targets in ((ce, np.arange(len(F))), (be, np.flatnonzero(cloth_face))):
        hits = cKDTree(centre[targets]).query_ball_point(mid[edges], reach)
        k = np.array([len(h) for h in hits])
        cand.append(np.stack([np.repeat(edges, k), targets[np.concatenate([h for h in hits if h] or [[]]).astype(int)]], 1))
    e, f = np.concatenate(cand).T
    lo_e, hi_e = V[E[e]].min(1), V[E[e]].max(1)
    lo_f, hi_f = V[F[f]].min(1), V[F[f]].max(1)
    keep = np.all((lo_e <= hi_f) & (lo_f <= hi_e), axis=1)
    keep &= ~(rep[E[e]][:, :, None] == rep[F[f]][:, None, :]).any(axis=(1, 2))  # adjacent
    for e_, f_ in zip(e[keep], f[keep]):
        a, b, c = V[F[f_]]
        if ipctk.is_edge_intersecting_triangle(V[E[e_, 0]], V[E[e_, 1]], a, b, c):
            return True
    return False


def _reached(result, pose: str) -> bool:
    from dwnb.body import named_pose

    return np.allclose(result.body.pose.rotvecs, named_pose(pose).rotvecs)


def _check_drape(result, pose: str) -> None:
    from dwnb.core.cloth import ClothMaterial

    report = result.report
    assert report.intersecting_pairs == 0, report.notes
    assert _reached(result, pose), report.notes
    assert report.on_body
    assert report.max_stitch_gap < 2e-3
    assert report.max_strain <= ClothMaterial().strain_limit + 1e-6
    assert report.min_distance > ClothMaterial().thickness  # the barrier kept them apart
    # independently: ipctk finds no intersection of the cloth with itself or the body
    assert not _ipctk_intersects(result)
    # ... and would: one vertex moved into the middle of the body
    import dataclasses

    moved = result.vertices.copy()
    moved[result.weld[result.faces[0, 0]]] = result.body.vertices.mean(axis=0)
    assert _ipctk_intersects(dataclasses.replace(result, vertices=moved))


# The shared patterns of each source, sewn and moved into walking on the default body:
# the GarmentCode shirt from its A-pose, the NeuralTailor skirt and trousers from their T-pose.
# The shirt is cut for GarmentCode's smaller mean body: sewn at its own size on the default
# anny body its sleeves sit at 1.056 strain (the limit is 1.0608), and the arms cannot move
# without stretching them further; 4% up it has room (see docs/drape.md, "Sizing"). A uniform
# scale also moves the panels' placement outwards: at 8% up (the size this test used until
# 2026-12) the sleeves now land where sewing pulls them onto the arms (the gap stays 93 mm).
WALKING = [("garmentcode/shirt_mean_specification.json", 8.0, 1.04),
           ("neuraltailor/skirts/skirt_2_panels.json", 8.0, 1.0),
           ("neuraltailor/pants/pants_straight_sides.json", 8.0, 1.0)]


@pytest.mark.parametrize("path, max_edge, size", WALKING, ids=["shirt_mean", "skirt_2_panels", "pants_straight_sides"])
def test_shared_patterns_drape_into_walking(path, max_edge, size):
    pytest.importorskip("ipctk")

    pattern = load_pattern(PACKAGE_PATTERNS / path)
    if size != 1.0:
        pattern = pattern.scaled(size)
    result = drape(pattern, pose="walking", config=DrapeConfig(max_edge=max_edge, max_settle_steps=5))
    _check_drape(result, "walking")


def test_two_layers_keep_their_order():
    """Trousers under a long T-shirt: the trousers (the lower layer) are fitted first,
    the shirt over them; after the move into walking the shirt is still outside the
    trousers wherever it covers them."""
    pytest.importorskip("ipctk")

    # the template is cut for Korosteleva's smaller body: two sizes (16%) up, it fits the
    # default body (as it is, its armholes and shoulders stay ~3 cm open against the strain limit)
    tee = load_pattern(PACKAGE_PATTERNS / "neuraltailor/basic_tee/tee.json").scaled(1.16)
    pants = load_pattern(PACKAGE_PATTERNS / "neuraltailor/pants/pants_straight_sides.json")
    result = drape([tee, pants], pose="walking", config=DrapeConfig(max_edge=8.0, max_settle_steps=5))
    assert [g.pattern.name for g in result.garments] == [pants.name, tee.name]  # bottom layer first
    _check_drape(result, "walking")
    trousers, shirt = result.garment_vertices(0), result.garment_vertices(1)
    band = (shirt[:, 1] < trousers[:, 1].max() - 0.02) & (shirt[:, 1] > shirt[:, 1].min() + 0.02)
    assert band.sum() > 10
    from scipy.spatial import cKDTree

    body = result.body
    nearest = cKDTree(trousers).query(shirt[band])[1]
    outside = body.signed_distance(shirt[band]) > body.signed_distance(trousers[nearest]) - 1e-3
    assert outside.mean() > 0.95


def test_bad_garments_give_clear_errors():
    from dwnb.drape import DrapeError

    garment = mesh_pattern(load_pattern(SKIRT), max_edge=12.0)
    import dataclasses

    nan = garment.vertices.copy()
    nan[3] = np.nan
    with pytest.raises(ValueError, match="finite|NaN"):
        drape(dataclasses.replace(garment, vertices=nan))
    with pytest.raises(ValueError, match="empty|no faces|at least"):
        drape(dataclasses.replace(garment, faces=np.zeros((0, 3), dtype=np.int64)))
    # shrunk to a third (rest shape too), the skirt is placed inside the body: the pre-pass
    # frees its panels one by one, pushed apart, and then they cannot be sewn around it
    small = dataclasses.replace(garment, vertices=garment.vertices * 0.3, uv=garment.uv * 0.3)
    with pytest.raises(DrapeError, match="pre-pass|sewing: the largest stitch gap is still"):
        drape(small, pose=None, config=DrapeConfig(max_sew_steps=10))


def test_cli_rejects_bad_input(tmp_path, capsys):
    from dwnb.cli import main

    assert main(["drape", str(SKIRT), "--pose", "flying", "--out", str(tmp_path)]) == 2
    assert "unknown pose 'flying'" in capsys.readouterr().err
    assert main(["drape", str(tmp_path / "none.json"), "--out", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_writes_garment_body_and_report(tmp_path):
    import json

    from dwnb.cli import main

    assert main(["drape", str(SKIRT), "--pose", "a_pose", "--max-edge", "12", "--settle-steps", "3",
                 "--out", str(tmp_path)]) == 0
    for name in ("garment.obj", "garment.glb", "body.obj", "report.json"):
        assert (tmp_path / name).stat().st_size > 0
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["intersecting_pairs"] == 0


def test_a_step_the_solver_cannot_take_is_a_drape_error_naming_the_stage():
    """The solver giving up on a step (StepFailed: an iteration cap) is the drape's
    DrapeError, never the solver's exception leaking out (found by the random-drape
    campaign: a hooded jacket's sewing step hit max_newton_iterations)."""
    import dataclasses

    from dwnb.core.cloth import SolverSettings
    from dwnb.drape import DrapeError

    garment = mesh_pattern(load_pattern(SKIRT), max_edge=8.0)
    config = DrapeConfig(settings=dataclasses.replace(SolverSettings(), max_newton_iterations=1))
    with pytest.raises(DrapeError, match=r"sewing 'skirt_2_panels': the solver could not take sewing step 1 .*"
                                         r"Newton did not converge in 1 iterations"):
        drape(garment, pose=None, config=config)
