"""Pattern-prediction metrics (METRICS.md) on hand-checkable cases."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS
from dwnb.predict.metrics import (chamfer_distance, evaluate_patterns, match_panels, outline_points,
                                panel_shape_l2, rotation_quaternion)
from dwnb.pattern import EdgeRef, Stitch, load_pattern

SKIRT = PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_4_panels.json"
TEE = PACKAGE_PATTERNS / "neuraltailor/basic_tee/tee.json"


def test_identical_patterns_score_perfectly():
    truth = load_pattern(TEE)
    m = evaluate_patterns([truth.copy()], [truth])
    assert m.panel_accuracy == 1 and m.edge_accuracy == 1
    assert m.shape_l2 == 0 and m.f_shape_l2 == 0 and m.rotation_l2 == 0 and m.translation_l2 == 0
    assert m.stitch_precision == 1 and m.stitch_recall == 1 and m.matching == "name"


def test_outline_points_and_shape_l2():
    panel = load_pattern(SKIRT).panels["front"]
    pts = outline_points(panel)
    assert pts.shape == (2 * len(panel.edges) + 1, 2)
    np.testing.assert_allclose(pts[0], pts[-1])  # a closed outline ends where it starts
    # quadratic edges contribute their own control point
    for i, e in enumerate(panel.edges):
        if e.curve.kind == "quadratic":
            np.testing.assert_allclose(pts[1 + 2 * i], panel.edge_control_points(i)[1], atol=1e-9)
    moved = panel.copy()
    moved.vertices = moved.vertices + [30.0, -5.0]  # translation does not change the centred shape
    assert panel_shape_l2(panel, moved) == pytest.approx(0, abs=1e-9)
    scaled = panel.copy()
    scaled.vertices = scaled.vertices * 1.1
    expected = 0.1 * np.linalg.norm(pts - pts.mean(0), axis=1).mean()
    assert panel_shape_l2(panel, scaled) == pytest.approx(expected, rel=1e-9)


def test_wrong_panel_count_and_edges():
    truth = load_pattern(SKIRT)
    pred = truth.copy()
    del pred.panels["left"]
    pred.stitches = [s for s in pred.stitches if "left" not in (s.a.panel, s.b.panel)]
    m = evaluate_patterns([pred], [truth])
    assert m.panel_accuracy == 0 and math.isnan(m.f_shape_l2)
    missing = panel_shape_l2(truth.panels["left"])
    assert m.shape_l2 == pytest.approx(missing / 4)
    assert m.stitch_precision == 1 and m.stitch_recall == pytest.approx(len(pred.stitches) / len(truth.stitches))


def test_stitch_matching_in_either_order_and_wrong_ones():
    truth = load_pattern(SKIRT)
    pred = truth.copy()
    s = pred.stitches[0]
    pred.stitches[0] = Stitch(s.b, s.a)  # same seam, other order: still right
    pred.stitches[1] = Stitch(EdgeRef("front", 0), EdgeRef("back", 0))  # not a true seam
    m = evaluate_patterns([pred], [truth])
    n = len(truth.stitches)
    assert m.stitch_precision == pytest.approx((n - 1) / n) and m.stitch_recall == pytest.approx((n - 1) / n)


def test_hungarian_matching_when_names_differ():
    truth = load_pattern(SKIRT)
    pred = truth.copy()
    rename = {"front": "p2", "back": "p0", "left": "p3", "right": "p1"}
    pred.panels = {rename[k]: v for k, v in pred.panels.items()}
    for k, p in pred.panels.items():
        p.name = k
    pred.stitches = [Stitch(EdgeRef(rename[s.a.panel], s.a.edge), EdgeRef(rename[s.b.panel], s.b.edge))
                     for s in truth.stitches]
    mapping, used = match_panels(truth, pred)
    assert used == "hungarian"
    # front and back are mirror images in this template, as are left and right:
    # either assignment is optimal, and the shape error is zero either way
    m = evaluate_patterns([pred], [truth])
    assert m.shape_l2 == pytest.approx(0, abs=1e-9) and m.matching == "hungarian"


def test_rotation_distance_handles_the_double_cover():
    q = rotation_quaternion([0, 180, 0])
    np.testing.assert_allclose(np.abs(q), [0, 0, 1, 0], atol=1e-12)
    truth = load_pattern(SKIRT)
    pred = truth.copy()
    pred.panels["front"].rotation = pred.panels["front"].rotation + [0, 360, 0]  # the same rotation
    assert evaluate_patterns([pred], [truth]).rotation_l2 == pytest.approx(0, abs=1e-9)


def test_bad_arguments():
    t = load_pattern(SKIRT)
    with pytest.raises(ValueError, match="predictions"):
        evaluate_patterns([t], [t, t])
    with pytest.raises(ValueError, match="method"):
        match_panels(t, t, method="closest")


def test_chamfer_distance_of_parallel_planes():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    f = np.array([[0, 1, 2], [0, 2, 3]])
    same = chamfer_distance(v, f, v, f, samples=4000)
    assert same < 1e-4  # only the sampling gap
    d = 0.02
    shifted = v + [0, 0, d]
    # a normal offset adds in quadrature to the in-plane sampling gap
    assert chamfer_distance(v, f, shifted, f, samples=4000) == pytest.approx(d * d + same, rel=0.1)
