"""Projection of a predicted pattern onto its class's design space (dwnb.predict.project)."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.drape.placement import design_frame
from dwnb.pattern.templates import load_template, sample_design, seam_ratio_drift
from dwnb.predict.project import needs_projection, project_pattern


def _noisy(pattern, sd_cm: float, seed: int = 1):
    out = pattern.copy()
    rng = np.random.default_rng(seed)
    for p in out.panels.values():
        p.vertices[:] += rng.normal(0.0, sd_cm, p.vertices.shape)
    return out


@pytest.mark.parametrize("garment_class", ["tee", "skirt_4_panels", "wb_pants_straight"])
def test_a_noisy_scaled_design_is_brought_back_to_its_design(garment_class):
    truth = sample_design(load_template(garment_class), np.random.default_rng(5)).pattern.scaled(1.2)
    noisy = _noisy(truth, 0.5)
    r = project_pattern(noisy, garment_class)
    assert r.applied and abs(r.scale - 1.2) < 0.02 and r.rms_cm < 1.0
    err = max(float(np.abs(r.pattern.panels[n].vertices - truth.panels[n].vertices).max()) for n in truth.panels)
    assert err < 1.0, err
    # a design of its class: seams as the template's, in the template's body frame
    assert seam_ratio_drift(load_template(garment_class), r.pattern) < 1e-6
    assert design_frame(r.pattern) == "neuraltailor" and needs_projection(r.pattern, garment_class) is None
    assert r.to_dict()["applied"] and set(r.to_dict()["values"]) == set(load_template(garment_class).parameters)


def test_what_needs_projecting_and_a_dropped_panel_comes_back():
    tee = load_template("tee_sleeveless")
    assert needs_projection(tee, "tee_sleeveless") is None
    broken = tee.copy()
    broken.panels["front"].vertices[:, 1] *= 1.3  # taller front: its side seams no longer match the back's
    assert "seam" in needs_projection(broken, "tee_sleeveless")
    template = load_template("skirt_4_panels")
    dropped = template.copy()
    del dropped.panels["back"]
    dropped.stitches = [s for s in dropped.stitches if "back" not in (s.a.panel, s.b.panel)]
    assert "back missing" in needs_projection(dropped, "skirt_4_panels")
    r = project_pattern(dropped, "skirt_4_panels")
    assert r.applied and set(r.pattern.panels) == set(template.panels)


def test_a_prediction_with_no_panel_of_its_class_is_left_as_it_is():
    tee = load_template("tee")
    r = project_pattern(tee, "skirt_2_panels")
    assert not r.applied and r.pattern is tee and "no panel" in r.why
