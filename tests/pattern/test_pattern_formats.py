"""Reading and writing GarmentCode and NeuralTailor JSON, checked against the raw files."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS, PATTERN_FILES, SHARED_PATTERNS
from dwnb.pattern import CircleArc, CubicBezier, PatternError, QuadraticBezier, load_pattern, pattern_from_dict


def raw_in_cm(data: dict) -> dict:
    """The file's geometry in cm, straight from its JSON (an oracle independent of the loader)."""
    k = 100.0 / data.get("properties", {}).get("units_in_meter", 100)
    body = data["pattern"]
    order = body.get("panel_order") or list(body["panels"])
    panels = {}
    for name in order:
        p = body["panels"][name]
        edges = []
        for e in p["edges"]:
            c = e.get("curvature")
            if c is None:
                curve = ("straight",)
            elif isinstance(c, list):
                curve = ("quadratic", tuple(c))
            elif c["type"] == "quadratic":
                curve = ("quadratic", tuple(c["params"][0]))
            elif c["type"] == "cubic":
                curve = ("cubic", tuple(c["params"][0]), tuple(c["params"][1]))
            else:
                curve = ("circle", c["params"][0] * k, bool(c["params"][1]), bool(c["params"][2]))
            edges.append((tuple(e["endpoints"]), curve))
        panels[name] = {"vertices": np.array(p["vertices"], float) * k, "edges": edges,
                        "translation": np.array(p["translation"], float) * k, "rotation": np.array(p["rotation"], float)}
    stitches = [((s[0]["panel"], s[0]["edge"]), (s[1]["panel"], s[1]["edge"]), len(s) == 3) for s in body["stitches"]]
    return {"order": order, "panels": panels, "stitches": stitches}


def assert_same_geometry(a: dict, b: dict, atol: float = 1e-9):
    assert a["order"] == b["order"]
    assert a["stitches"] == b["stitches"]
    for name in a["order"]:
        pa, pb = a["panels"][name], b["panels"][name]
        np.testing.assert_allclose(pa["vertices"], pb["vertices"], rtol=0, atol=atol)
        np.testing.assert_allclose(pa["translation"], pb["translation"], rtol=0, atol=atol)
        np.testing.assert_allclose(pa["rotation"], pb["rotation"], rtol=0, atol=1e-12)
        assert len(pa["edges"]) == len(pb["edges"])
        for (ends_a, ca), (ends_b, cb) in zip(pa["edges"], pb["edges"]):
            assert ends_a == ends_b
            assert ca[0] == cb[0], (name, ca, cb)
            for x, y in zip(ca[1:], cb[1:]):
                np.testing.assert_allclose(np.asarray(x, float), np.asarray(y, float), rtol=0, atol=1e-12)


def test_bundled_copies_match_shared_originals():
    if not SHARED_PATTERNS.exists():
        pytest.skip("../shared/patterns is not beside this checkout")
    originals = sorted(p.relative_to(SHARED_PATTERNS) for p in SHARED_PATTERNS.rglob("*.json")
                       if p.name != "template_spec_with_comments.json")
    assert originals == sorted(p.relative_to(PACKAGE_PATTERNS) for p in PATTERN_FILES)
    for rel in originals:
        assert (SHARED_PATTERNS / rel).read_bytes() == (PACKAGE_PATTERNS / rel).read_bytes(), rel


def test_round_trip_garmentcode(pattern_file, tmp_path):
    original = json.loads(pattern_file.read_text())
    pattern = load_pattern(pattern_file)
    out = pattern.save(tmp_path / "saved.json")
    saved = json.loads(out.read_text())
    assert saved["properties"]["units_in_meter"] == 100
    assert saved["pattern"]["panel_order"] == list(pattern.panels)
    assert_same_geometry(raw_in_cm(saved), raw_in_cm(original))
    again = load_pattern(out)
    assert again == pattern
    assert again.parameters.keys() == pattern.parameters.keys()
    assert (again.constraints is None) == (pattern.constraints is None)


def test_round_trip_neuraltailor_keeps_units_and_parameters(tmp_path):
    for path in PATTERN_FILES:
        original = json.loads(path.read_text())
        if not any(isinstance(e.get("curvature"), list) for p in original["pattern"]["panels"].values()
                   for e in p["edges"]):
            continue
        pattern = load_pattern(path)
        assert pattern.source_format == "neuraltailor"
        saved = json.loads(pattern.save(tmp_path / path.name, format="neuraltailor").read_text())
        assert saved["properties"]["units_in_meter"] == original["properties"]["units_in_meter"]
        assert saved["parameters"] == original["parameters"]
        assert saved.get("constraints") == original.get("constraints")
        assert saved["parameter_order"] == original["parameter_order"]
        assert_same_geometry(raw_in_cm(saved), raw_in_cm(original))
        # NeuralTailor curvature stays a bare [x, y]
        first_curved = next(e for p in saved["pattern"]["panels"].values() for e in p["edges"] if "curvature" in e)
        assert isinstance(first_curved["curvature"], list)


def test_units_300_scale_to_cm():
    path = PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_4_panels.json"
    raw = json.loads(path.read_text())
    assert raw["properties"]["units_in_meter"] == 300
    pattern = load_pattern(path)
    name = next(iter(raw["pattern"]["panels"]))
    np.testing.assert_allclose(pattern.panels[name].vertices, np.array(raw["pattern"]["panels"][name]["vertices"]) / 3)


def test_panel_order_from_file_when_absent():
    path = PACKAGE_PATTERNS / "garmentcode/hoody_mean_specification.json"
    raw = json.loads(path.read_text())
    assert "panel_order" not in raw["pattern"]
    assert load_pattern(path).panel_order == list(raw["pattern"]["panels"])
    path = PACKAGE_PATTERNS / "garmentcode/shirt_mean_specification.json"
    raw = json.loads(path.read_text())
    assert load_pattern(path).panel_order == raw["pattern"]["panel_order"]
    assert raw["pattern"]["panel_order"] != list(raw["pattern"]["panels"])  # the file's key order differs


def test_all_curvature_kinds_are_read():
    kinds = set()
    for path in PATTERN_FILES:
        for panel in load_pattern(path).panels.values():
            kinds.update(type(e.curve).__name__ for e in panel.edges)
    assert kinds == {"Straight", "QuadraticBezier", "CubicBezier", "CircleArc"}


def test_right_wrong_and_labels_round_trip(tmp_path):
    data = json.loads((PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json").read_text())
    data["pattern"]["stitches"][0].append("right_wrong")
    data["pattern"]["panels"]["front"]["edges"][0]["label"] = "hem"
    pattern = pattern_from_dict(data)
    assert pattern.stitches[0].right_wrong and not pattern.stitches[1].right_wrong
    saved = json.loads(pattern.save(tmp_path / "s.json").read_text())
    assert saved["pattern"]["stitches"][0][2] == "right_wrong"
    assert saved["pattern"]["panels"]["front"]["edges"][0]["label"] == "hem"


def test_neuraltailor_writer_converts_or_refuses(tmp_path):
    pattern = load_pattern(PACKAGE_PATTERNS / "garmentcode/hoody_mean_specification.json")
    # circle edges of a hood are far from any single quadratic at a tight tolerance
    target = tmp_path / "hoody_nt.json"
    with pytest.raises(PatternError) as err:
        pattern.save(target, format="neuraltailor", tolerance=0.001)
    assert "panel '" in str(err.value) and "edge " in str(err.value) and "quadratic" in str(err.value)
    assert not target.exists(), "a refused conversion must not leave a file"

    # nearly straight cubic edges convert within the stated tolerance
    shirt = load_pattern(PACKAGE_PATTERNS / "garmentcode/shirt_mean_specification.json")
    tol = 1.0
    out = shirt.save(tmp_path / "shirt_nt.json", format="neuraltailor", tolerance=tol)
    back = load_pattern(out)
    for name, panel in shirt.panels.items():
        for i, e in enumerate(panel.edges):
            assert not isinstance(back.panels[name].edges[i].curve, (CubicBezier, CircleArc))
            a = panel.sample_edge(i, 200)
            b = back.panels[name].sample_edge(i, 2000)
            dev = np.linalg.norm(a[:, None] - b[None], axis=2).min(1).max()
            assert dev <= tol + 1e-6, (name, i, dev)


def test_circle_arc_geometry_matches_its_definition():
    arc = CircleArc(radius=5.0, large_arc=False, right=True)
    p0, p1 = np.array([0.0, 0.0]), np.array([6.0, 0.0])
    pts = arc.point(p0, p1, np.linspace(0, 1, 11))
    centre = np.array([3.0, 4.0])  # small arc to the right of +x lies below: centre above
    np.testing.assert_allclose(np.linalg.norm(pts - centre, axis=1), 5.0, atol=1e-12)
    assert (pts[1:-1, 1] < 0).all()
    assert math.isclose(arc.length(p0, p1), 5.0 * 2 * math.asin(3 / 5), rel_tol=1e-12)
    big = CircleArc(5.0, True, True).point(p0, p1, np.linspace(0, 1, 11))
    assert (big[1:-1, 1] < 1e-12).all() and big[:, 1].min() < -8


def test_bezier_arc_length_sampling_is_even():
    q = QuadraticBezier((0.5, 0.8))
    p0, p1 = np.array([0.0, 0.0]), np.array([10.0, 0.0])
    t = q.t_at_lengths(p0, p1, np.linspace(0, 1, 21))
    pts = q.point(p0, p1, t)
    # chord lengths of an even arc-length sampling of a smooth curve are nearly equal
    chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert chords.max() / chords.min() < 1.01
    # the total length agrees with a dense polyline
    dense = q.point(p0, p1, np.linspace(0, 1, 200001))
    assert math.isclose(q.length(p0, p1), np.linalg.norm(np.diff(dense, axis=0), axis=1).sum(), rel_tol=1e-8)
