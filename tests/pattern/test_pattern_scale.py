"""Pattern.scaled: a uniform scale of every length, seams and design frame kept."""
from __future__ import annotations

import numpy as np
import pytest


def test_scale_pattern_scales_every_length_and_keeps_seams():
    from dwnb.pattern.templates import load_template, sample_design

    d = sample_design(load_template("skirt_2_panels"), np.random.default_rng(3))
    p = d.pattern
    before = p.copy()
    q = p.scaled(1.1)
    q.validate()
    assert q.total_seam_length() == pytest.approx(1.1 * p.total_seam_length(), rel=1e-7)
    assert q.area() == pytest.approx(1.21 * p.area(), rel=1e-7)
    assert p.isclose(before, atol=0) and q.panels.keys() == p.panels.keys()  # a copy: the original is untouched


def test_design_frame_survives_garmentcode_json(tmp_path):
    from dwnb.drape.placement import design_pose
    from dwnb.pattern import Pattern
    from dwnb.pattern.templates import load_template, sample_design

    d = sample_design(load_template("tee"), np.random.default_rng(0))
    assert design_pose(d.pattern) == "t_pose"
    d.pattern.save(tmp_path / "p.json")                   # GarmentCode JSON (cm)
    back = Pattern.load(tmp_path / "p.json")
    assert back.source_format == "garmentcode" and design_pose(back) == "t_pose"
    assert design_pose(back.scaled(1.05)) == "t_pose"




def test_scaled_scales_circle_radii_and_refuses_bad_factors():
    from dwnb.pattern import load_pattern
    from dwnb.pattern.curves import CircleArc

    root = __import__("pathlib").Path(__file__).resolve().parents[2] / "dwnb/data/patterns"
    found = False
    for path in sorted(root.rglob("*.json")):
        p = load_pattern(path)
        arcs = [(k, i) for k, panel in p.panels.items() for i, e in enumerate(panel.edges)
                if isinstance(e.curve, CircleArc)]
        if not arcs:
            continue
        found = True
        q = p.scaled(2.0)
        for k, i in arcs:
            assert q.panels[k].edges[i].curve.radius == pytest.approx(2 * p.panels[k].edges[i].curve.radius)
            assert q.panels[k].edge_length(i) == pytest.approx(2 * p.panels[k].edge_length(i), rel=1e-9)
        break
    assert found, "no bundled pattern has a circle edge"
    with pytest.raises(ValueError, match="factor"):
        p.scaled(0.0)
    with pytest.raises(ValueError, match="factor"):
        p.scaled(float("nan"))
