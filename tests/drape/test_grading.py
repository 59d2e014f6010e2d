"""The girth check before a drape: a pattern too small around the body is graded up,
or refused with how much too small it is; one that fits is left as cut."""
from pathlib import Path

import numpy as np
import pytest

import dwnb
from dwnb.body import make_body, named_pose
from dwnb.drape import DrapeError, fit_check, grade_to_fit, size_to_body
from dwnb.drape.grading import body_girth, garment_girths
from dwnb.mesh.garment import mesh_pattern

PATTERNS = str(Path(__file__).resolve().parents[2] / "dwnb/data/patterns/neuraltailor")


@pytest.fixture(scope="module")
def t_body():
    return make_body(None, named_pose("t_pose"))


@pytest.fixture(scope="module")
def tee():
    return dwnb.load_pattern(PATTERNS + "/basic_tee/tee.json")


def test_girths_scale_with_the_pattern(tee):
    g = mesh_pattern(tee, max_edge=4.0)
    g2 = mesh_pattern(tee.scaled(1.2), max_edge=4.0)
    h = np.array([0.0])
    a, b = garment_girths(g, h), garment_girths(g2, h * 1.2)
    assert a[0] > 0.5  # the tee is more than 50 cm around at its origin's height
    assert b[0] == pytest.approx(1.2 * a[0], rel=0.03)


def test_body_girth_leaves_the_arms_out(t_body):
    chest = t_body.joint("spine3")[1]
    girth, region = body_girth(t_body, float(chest))
    assert region == "torso"
    assert 0.6 < girth < 1.3  # a chest, not a chest with the arms' span around it
    below_knee = t_body.joint("left_knee")[1] - 0.1
    assert body_girth(t_body, float(below_knee))[1] == "legs"


def test_a_tee_cut_for_a_smaller_body_is_graded_up_to_fit(t_body, tee):
    c = fit_check(tee, t_body)
    assert 1.0 < c.scale < 1.3  # NeuralTailor's tee is cut for a smaller body (docs/drape.md, "Sizing")
    assert c.garment_girth < c.body_girth
    graded, check = grade_to_fit(tee, t_body)
    assert check == c
    assert fit_check(graded, t_body).fits
    assert graded.name == tee.name
    # two sizes up (the size the benchmarks drape) fits as it is
    big = tee.scaled(1.16)
    same, check = grade_to_fit(big, t_body)
    assert check.fits and same is big


def test_a_pattern_far_too_small_is_refused_with_by_how_much(t_body, tee):
    with pytest.raises(DrapeError, match=r"too small for the body: \d+ cm around .* would need scaling by"):
        grade_to_fit(tee.scaled(0.6), t_body)


def test_size_to_body_also_lengthens_waistbands(t_body):
    p = dwnb.load_pattern(PATTERNS + "/skirts/skirt_waistband.json")
    sized, record = size_to_body(p, t_body)
    assert record["waistband_factor"] > 1.0  # NeuralTailor's 52 cm bands
    assert record["scale"] == 1.0  # the skirt itself goes around
    assert set(record["fit_check"]) >= {"scale", "height_m", "garment_girth_m", "body_girth_m", "region"}


def _v_hem_tube(tmp_path):
    """A tube of two 50 cm wide panels sewn at the sides (GarmentCode JSON), the front's
    hem a V 8 cm lower at the centre than at the side seams, the back's hem level."""
    import json

    front = {"translation": [0, 100, 15], "rotation": [0, 0, 0],
             "vertices": [[-25, 8], [0, 0], [25, 8], [25, 38], [-25, 38]],
             "edges": [{"endpoints": [i, (i + 1) % 5]} for i in range(5)]}
    back = {"translation": [0, 100, -15], "rotation": [0, 180, 0],
            "vertices": [[-25, 8], [25, 8], [25, 38], [-25, 38]],
            "edges": [{"endpoints": [i, (i + 1) % 4]} for i in range(4)]}
    spec = {"pattern": {"panels": {"front": front, "back": back}, "panel_order": ["front", "back"],
                        "stitches": [[{"panel": "front", "edge": 2}, {"panel": "back", "edge": 3}],
                                     [{"panel": "front", "edge": 4}, {"panel": "back", "edge": 1}]]},
            "parameters": {}, "parameter_order": [],
            "properties": {"curvature_coords": "relative", "normalize_panel_translation": False,
                           "normalized_edge_loops": True, "units_in_meter": 100}}
    path = tmp_path / "v_hem_specification.json"
    path.write_text(json.dumps(spec))
    return dwnb.load_pattern(path)


def test_a_hem_that_is_not_level_is_not_taken_for_the_girth(tmp_path):
    # Below the back's hem only part of the front is cloth: a plane there cuts the front
    # from hem to hem, not a loop around the body (GarmentCode's curved hems, circle-skirt
    # waists and tiered skirts were graded up by 1.25-1.28 for it, then could not be sewn).
    g = mesh_pattern(_v_hem_tube(tmp_path), max_edge=2.0)
    h = np.array([1.04, 1.20])  # m: inside the V; above it, where the tube is whole
    partial, whole = garment_girths(g, h)
    assert 0 < partial < 0.5 and whole == pytest.approx(1.0, rel=0.01)
    closed = garment_girths(g, h, closed_only=True)
    assert closed[0] == 0.0 and closed[1] == pytest.approx(whole)


def test_an_open_front_jacket_is_measured_around_as_worn(t_body, tee):
    # NeuralTailor's jacket is its tee with the front cut open on the centre line: closed
    # by its buttons it goes around the body as the tee does, so it is graded as the tee
    # is; its hooded jacket's fronts are cut 10 cm apart, and the cloth alone is measured
    jacket = dwnb.load_pattern(PATTERNS + "/basic_tee/jacket.json")
    a, b = fit_check(tee, t_body), fit_check(jacket, t_body)
    assert a.scale > 1.05 and b.scale == pytest.approx(a.scale, rel=0.01)
    hooded = dwnb.load_pattern(PATTERNS + "/basic_tee/jacket_hood.json")
    assert fit_check(hooded, t_body).scale == pytest.approx(a.scale, rel=0.01)
    # a cut ending on one free edge only (a panel cut off at one side) still does not close
    from dwnb.drape.grading import _front_closure

    V = np.array([[-0.3, 0, -0.1], [0.3, 0, 0.2]])
    assert _front_closure(np.array([[0.001, 0.5, 0.19]]), V) is None
    assert _front_closure(np.array([[0.0, 0.5, 0.19], [0.002, 0.5, 0.19]]), V) == 0.0
    assert _front_closure(np.array([[0.0, 0.5, -0.09], [0.002, 0.5, -0.09]]), V) is None  # at the back
    assert _front_closure(np.array([[-0.2, 0.5, 0.19], [0.2, 0.5, 0.19]]), V) is None  # far from the centre
