"""Every kind of bad pattern gives a PatternError that names the panel and edge."""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS
from dwnb.pattern import PatternError, load_pattern, pattern_from_dict

SKIRT = json.loads((PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json").read_text())


def skirt():
    return copy.deepcopy(SKIRT)


def problems_of(data):
    return [str(p) for p in pattern_from_dict(data).problems()]


def test_every_shared_pattern_is_valid(pattern_file):
    pattern = load_pattern(pattern_file)
    assert pattern.problems() == []
    assert all(r.ratio >= 1.0 for r in pattern.seams())


def test_open_loop_names_panel_and_edge():
    data = skirt()
    edges = data["pattern"]["panels"]["front"]["edges"]
    edges[2]["endpoints"] = [edges[2]["endpoints"][0], edges[0]["endpoints"][0]]
    msgs = problems_of(data)
    assert any(m.startswith("panel 'front', edge 2: open loop") for m in msgs), msgs
    with pytest.raises(PatternError) as err:
        pattern_from_dict(data).validate()
    assert err.value.panel == "front" and err.value.edge == 2
    assert isinstance(err.value, ValueError)


def test_self_intersecting_outline():
    data = {"pattern": {"panels": {"bow": {
        "vertices": [[0, 0], [10, 10], [10, 0], [0, 10]],
        "edges": [{"endpoints": [0, 1]}, {"endpoints": [1, 2]}, {"endpoints": [2, 3]}, {"endpoints": [3, 0]}],
        "translation": [0, 0, 0], "rotation": [0, 0, 0]}}, "stitches": []}}
    msgs = problems_of(data)
    assert msgs == ["panel 'bow', edge 0: self-intersecting outline (edge 0 crosses edge 2)"]


def test_a_very_long_outline_is_sampled_coarsely_and_still_checked():
    """A 90 m bow tie (within MAX_OUTLINE_CM) is sampled at most _MAX_CROSSING_SAMPLES
    times around, not every 0.5 cm (36,000 points, a quadratic test), and its crossing
    is still found; a 90 m rectangle has none."""
    from dwnb.pattern.validate import _MAX_CROSSING_SAMPLES, outline_self_intersections

    def panel_of(vertices):
        data = {"pattern": {"panels": {"p": {"vertices": vertices,
                "edges": [{"endpoints": [i, (i + 1) % 4]} for i in range(4)],
                "translation": [0, 0, 0], "rotation": [0, 0, 0]}}, "stitches": []}}
        return pattern_from_dict(data).panels["p"]

    bow = panel_of([[0, 0], [3000, 1500], [3000, 0], [0, 1500]])
    rect = panel_of([[0, 0], [3000, 0], [3000, 1500], [0, 1500]])
    assert _MAX_CROSSING_SAMPLES * 0.5 < 9000
    assert outline_self_intersections(bow) == [(0, 2)]
    assert outline_self_intersections(rect) == []


def test_curved_edge_crossing_the_outline():
    data = {"pattern": {"panels": {"p": {
        "vertices": [[0, 0], [10, 0], [10, 10], [0, 10]],
        "edges": [{"endpoints": [0, 1], "curvature": [0.5, 2.5]}, {"endpoints": [1, 2]}, {"endpoints": [2, 3]},
                  {"endpoints": [3, 0]}],
        "translation": [0, 0, 0], "rotation": [0, 0, 0]}}, "stitches": []}}
    msgs = problems_of(data)
    assert len(msgs) == 1 and "self-intersecting outline" in msgs[0] and msgs[0].startswith("panel 'p', edge 0")


def test_zero_length_edge():
    data = skirt()
    panel = data["pattern"]["panels"]["back"]
    a, b = panel["edges"][1]["endpoints"]
    panel["vertices"][b] = list(panel["vertices"][a])
    msgs = problems_of(data)
    assert any(m.startswith("panel 'back', edge 1: zero-length edge") for m in msgs), msgs


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_values(bad, tmp_path):
    data = skirt()
    data["pattern"]["panels"]["front"]["vertices"][1][0] = bad
    data["pattern"]["panels"]["back"]["translation"][2] = bad
    data["pattern"]["panels"]["back"]["edges"][0]["curvature"] = [0.5, bad]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))  # json writes NaN / Infinity literals
    with pytest.raises(PatternError) as err:
        load_pattern(path)
    msgs = [str(p) for p in err.value.problems]
    assert any(m.startswith("panel 'front': vertex 1 is not finite") for m in msgs), msgs
    assert any(m.startswith("panel 'back': translation is not finite") for m in msgs)
    assert any(m.startswith("panel 'back', edge 0: curvature is not finite") for m in msgs)


def test_stitch_names_missing_panel_or_edge():
    data = skirt()
    data["pattern"]["stitches"][0][0]["panel"] = "sleeve"
    data["pattern"]["stitches"][1][1]["edge"] = 17
    msgs = problems_of(data)
    assert any(m.startswith("panel 'sleeve', edge") and "does not exist" in m for m in msgs), msgs
    assert any("edge 17: stitch 1 names edge 17, which does not exist" in m for m in msgs), msgs


def test_edge_in_two_stitches():
    data = skirt()
    first = data["pattern"]["stitches"][0]
    data["pattern"]["stitches"].append([dict(first[0]), {"panel": "back", "edge": 0}])
    msgs = problems_of(data)
    ref = first[0]
    assert any(m.startswith(f"panel '{ref['panel']}', edge {ref['edge']}: edge is in two stitches") for m in msgs), msgs


def test_gathers_are_not_errors():
    pattern = load_pattern(PACKAGE_PATTERNS / "neuraltailor/combos/wb_dress_sleeveless.json")
    assert pattern.problems() == []
    assert max(r.ratio for r in pattern.seams()) > 2.0


@pytest.mark.parametrize("text, expected", [
    ('{"pattern": {', "malformed JSON at line 1"),
    ("[1, 2]", "must hold a JSON object"),
    ('{"panels": {}}', "missing key 'pattern'"),
    ('{"pattern": {"panels": {}}}', "non-empty object"),
    ('{"pattern": {"panels": {"a": {"edges": []}}}}', "panel 'a': panel is missing key 'vertices'"),
    ('{"pattern": {"panels": {"a": {"vertices": "xy", "edges": []}}}}', "'vertices' must be a list"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0], [1, "b"]], "edges": []}}}}', "vertex 1 must be a number"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0], [1, 0]], "edges": [{"endpoints": [0, 5]}]}}}}',
     "panel 'a', edge 0: endpoint 5 is not a vertex id"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0], [1, 0]], "edges": [{}]}}}}',
     "panel 'a', edge 0: edge is missing key 'endpoints'"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0], [1, 0]], "edges": [{"endpoints": [0, 1], '
     '"curvature": {"type": "spline", "params": []}}]}}}}', "unknown curvature type 'spline'"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0]], "edges": []}}, "stitches": [[{"panel": "a"}]]}}',
     "stitch 0: must be a list of two edge references"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0]], "edges": []}}, "panel_order": ["a", "b"]}}',
     "'panel_order' must list every panel exactly once"),
    ('{"pattern": {"panels": {"a": {"vertices": [[0, 0]], "edges": []}}}, "properties": {"units_in_meter": 0}}',
     "units_in_meter' must be a positive number"),
])
def test_malformed_files(text, expected, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(PatternError) as err:
        load_pattern(path)
    assert expected in str(err.value)


def test_missing_file(tmp_path):
    with pytest.raises(PatternError, match="no such file"):
        load_pattern(tmp_path / "nope.json")


def test_circle_radius_below_half_chord():
    data = {"pattern": {"panels": {"p": {
        "vertices": [[0, 0], [10, 0], [10, 10], [0, 10]],
        "edges": [{"endpoints": [0, 1], "curvature": {"type": "circle", "params": [2.0, 0, 1]}},
                  {"endpoints": [1, 2]}, {"endpoints": [2, 3]}, {"endpoints": [3, 0]}],
        "translation": [0, 0, 0], "rotation": [0, 0, 0]}}, "stitches": []}}
    assert problems_of(data) == ["panel 'p', edge 0: circle radius 2 cm is less than half the chord (5 cm)"]


def test_orientation_area_and_placement():
    pattern = load_pattern(PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json")
    front = pattern.panels["front"]
    assert front.is_counter_clockwise
    poly = front.outline(0.01)
    assert abs(front.area() - front.area(spacing=0.01)) / front.area() < 1e-4
    lo, hi = front.bounds()
    assert (poly >= lo - 1e-9).all() and (poly <= hi + 1e-9).all()
    # 3D placement: R [x, y, 0] + t with R = Rz Ry Rx
    p3 = front.to_3d(front.vertices)
    np.testing.assert_allclose(p3, front.vertices @ front.rotation_matrix[:, :2].T + front.translation)
    from dwnb.pattern import euler_xyz_to_matrix
    r = euler_xyz_to_matrix([90, 0, 0])
    np.testing.assert_allclose(r @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    r = euler_xyz_to_matrix([90, 90, 0])  # x first, then y
    np.testing.assert_allclose(r @ [0, 1, 0], [1, 0, 0], atol=1e-12)
