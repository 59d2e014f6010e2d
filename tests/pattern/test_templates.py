"""The 12 NeuralTailor class templates and their design-parameter sampler."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.pattern import pattern_from_dict
from dwnb.pattern.templates import (TEMPLATE_CLASSES, apply_parameters, load_template, sample_design, sample_designs,
                            sample_parameters, seam_ratio_drift)


def square_template(parameters, order, constraints=None, units=100):
    data = {"pattern": {"panels": {"p": {
        "vertices": [[0, 0], [10, 0], [10, 10], [0, 10]],
        "edges": [{"endpoints": [0, 1]}, {"endpoints": [1, 2]}, {"endpoints": [2, 3], "curvature": [0.5, 0.2]},
                  {"endpoints": [3, 0]}],
        "translation": [0, 0, 0], "rotation": [0, 0, 0]}}, "stitches": []},
        "parameters": parameters, "parameter_order": order, "properties": {"units_in_meter": units}}
    if constraints:
        data["constraints"] = constraints
        data["constraint_order"] = list(constraints)
    return pattern_from_dict(data)


def length_param(edge, direction, kind="length", along=None):
    item = {"id": edge, "direction": direction}
    if along is not None:
        item["along"] = along
    return {"type": kind, "value": 1 if kind == "length" else 0, "range": [0.5, 2],
            "influence": [{"panel": "p", "edge_list": [item]}]}


@pytest.mark.parametrize("direction, expected", [
    ("end", [[0, 0], [20, 0], [10, 10], [0, 10]]),
    ("start", [[-10, 0], [10, 0], [10, 10], [0, 10]]),
    ("both", [[-5, 0], [15, 0], [10, 10], [0, 10]]),
])
def test_length_parameter_moves_the_right_vertices(direction, expected):
    t = square_template({"w": length_param(0, direction)}, ["w"])
    p = apply_parameters(t, {"w": 2.0})
    np.testing.assert_allclose(p.panels["p"].vertices, expected, atol=1e-12)
    assert p.parameters["w"]["value"] == 2.0 and t.parameters["w"]["value"] == 1


def test_additive_length_is_in_file_units_and_along_a_vector():
    t = square_template({"h": length_param(1, "end", "additive_length", along=[0, 1])}, ["h"], units=300)
    # the square is 10 units = 3.33 cm; +6 units = +2 cm along y, applied to the edge's end
    p = apply_parameters(t, {"h": 6.0})
    np.testing.assert_allclose(p.panels["p"].vertices[2], np.array([10, 10]) / 3 + [0, 2], atol=1e-12)


def test_meta_edge_stretches_inner_vertices():
    params = {"m": {"type": "length", "value": 1, "range": [0.5, 2],
                    "influence": [{"panel": "p", "edge_list": [{"id": [1, 2], "direction": "end"}]}]}}
    t = square_template(params, ["m"])
    p = apply_parameters(t, {"m": 2.0})
    v = p.panels["p"].vertices
    # meta-edge from vertex 1 (10, 0) to vertex 3 (0, 10): both later vertices move along its line
    np.testing.assert_allclose(v[1], [10, 0])
    np.testing.assert_allclose(v[3], [-10, 20], atol=1e-12)
    np.testing.assert_allclose(v[2], [10, 10] + np.array([-5, 5]) * 1.0, atol=1e-12)


def test_curve_parameter_scales_the_control():
    params = {"c": {"type": "curve", "value": 1, "range": [-1, 2], "influence": [{"panel": "p", "edge_list": [2]}]},
              "c2": {"type": "curve", "value": [1, 1], "range": [[0, 1], [0, 2]],
                     "influence": [{"panel": "p", "edge_list": [2]}]}}
    t = square_template(params, ["c", "c2"])
    p = apply_parameters(t, {"c": 3.0, "c2": [0.5, 0.5]})
    assert p.panels["p"].edges[2].curve.control == pytest.approx((0.25, 0.3))


def test_length_equality_constraint_equalises_to_the_mean():
    constraints = {"eq": {"type": "length_equality", "influence": [
        {"panel": "p", "edge_list": [{"id": 0, "direction": "end", "value": 1}, {"id": 2, "direction": "end", "value": 1}]}]}}
    t = square_template({"w": length_param(0, "end")}, ["w"], constraints)
    p = apply_parameters(t, {"w": 2.0})  # edge 0 -> 20 cm, edge 2 stays 10: both become 15
    v = p.panels["p"].vertices
    np.testing.assert_allclose(v, [[0, 0], [15, 0], [10, 10], [-5, 10]], atol=1e-12)
    assert p.constraints["eq"]["influence"][0]["edge_list"][0]["value"] == pytest.approx(0.75)


def test_bad_values():
    t = square_template({"w": length_param(0, "end")}, ["w"])
    with pytest.raises(ValueError, match="unknown parameters"):
        apply_parameters(t, {"nope": 1.0})
    with pytest.raises(ValueError, match="unknown garment class"):
        load_template("poncho")


@pytest.mark.parametrize("name", list(TEMPLATE_CLASSES))
def test_every_class_samples_valid_designs(name):
    template = load_template(name)
    assert template.parameters, name
    if not template.constraints:  # neutral values give back the template
        neutral = apply_parameters(template, {})
        for k, panel in template.panels.items():
            np.testing.assert_allclose(neutral.panels[k].vertices, panel.vertices, atol=1e-9)
    samples, report = sample_designs([name], n=3, seed=7)
    assert report.accepted[name] == 3
    rate = report.rejection_rate(name)
    print(f"{name}: rejection rate {rate:.3f} {dict(report.rejected[name])}")
    for s in samples:
        assert s.pattern.problems() == []
        assert seam_ratio_drift(template, s.pattern) <= 0.05
        assert s.pattern.panel_order == template.panel_order
        moved = max(np.abs(s.pattern.panels[k].vertices - template.panels[k].vertices).max() for k in template.panels)
        assert moved > 0.1  # the design really differs from the template


def test_sampling_is_deterministic_and_covers_ranges():
    a, _ = sample_designs(["tee", "skirt_4_panels"], n=2, seed=3)
    b, _ = sample_designs(["tee", "skirt_4_panels"], n=2, seed=3)
    c, _ = sample_designs(["tee", "skirt_4_panels"], n=2, seed=4)
    assert [s.values for s in a] == [s.values for s in b]
    assert [s.values for s in a] != [s.values for s in c]
    template = load_template("jacket_hood")
    rng = np.random.default_rng(0)
    draws = [sample_parameters(template, rng) for _ in range(400)]
    for name, spec in template.parameters.items():
        values = np.array([d[name] for d in draws], dtype=float)
        lo, hi = np.array(spec["range"], dtype=float).T if isinstance(spec["value"], list) else spec["range"]
        span = np.asarray(hi) - np.asarray(lo)
        assert (values.min(0) - lo <= 0.03 * span).all() and (hi - values.max(0) <= 0.03 * span).all(), name


def test_rejections_are_counted_by_reason():
    # widening the top edge a lot while the curved top bulges down makes panels cross themselves
    params = {"c": {"type": "curve", "value": 1, "range": [-30, 30], "influence": [{"panel": "p", "edge_list": [2]}]}}
    t = square_template(params, ["c"])
    t.name = "square"
    rng = np.random.default_rng(1)
    total = 0
    for _ in range(10):
        s = sample_design(t, rng, max_tries=200)
        assert s.tries == sum(s.rejected.values()) + 1
        assert s.pattern.panels["p"].edges[2].curve.control[1] < 2.0  # deeper dips cross the bottom edge
        total += s.rejected["self_intersecting"]
    assert total > 0
