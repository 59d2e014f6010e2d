"""Can a garment be put on? A neckline narrower than the neck, trouser legs narrower
than the calves: refused before any simulation, with the lengths; designs that fit
(the shipped templates as cut) pass."""
import numpy as np
import pytest

from dwnb.body import make_body, named_pose
from dwnb.drape import DrapeError
from dwnb.drape.openings import check_openings, garment_openings, length_problems, neck_girth, opening_problems
from dwnb.mesh.garment import mesh_pattern
from dwnb.pattern.templates import apply_parameters, load_template

# a sampled design (campaign seed 0, case 82) whose collar is narrow: its drape stopped
# sewing with the shoulder seams 68 mm open over the neck after minutes
NARROW_NECK = {"collar_wide": 0.76, "fcollar_depth": 0.31, "bcollar_depth": 2.53, "top_length": 1.5,
               "top_wideness": 0.97, "sldepth": 1.84, "wb_thickness": 1.29, "skirt_length": 1.37,
               "skirt_wideness": 1.44}


@pytest.fixture(scope="module")
def t_body():
    return make_body(None, named_pose("t_pose"))


@pytest.mark.parametrize("garment_class", ["tee", "tee_sleeveless", "wb_dress_sleeveless", "jumpsuit_sleeveless",
                                           "pants_straight_sides", "jacket"])
def test_the_templates_as_cut_can_be_put_on(t_body, garment_class):
    assert opening_problems(load_template(garment_class), t_body) == []


def test_a_sewn_tee_has_its_neckline_sleeve_ends_and_hem_as_openings(t_body):
    g = mesh_pattern(load_template("tee"), max_edge=4.0)
    openings = garment_openings(g)
    assert len(openings) == 4  # neck, two sleeve ends, hem: the seams are not openings
    neck = max(openings, key=lambda o: o.centre[1])
    assert abs(neck.centre[0]) < 0.02 and 0.3 < neck.length < 0.8
    # the lengths are the pattern's (flat), not the placed mesh's: scaling the pattern scales them
    g2 = mesh_pattern(load_template("tee").scaled(1.2), max_edge=4.0)
    assert max(garment_openings(g2), key=lambda o: o.centre[1]).length == pytest.approx(1.2 * neck.length, rel=0.02)


def test_the_neck_is_narrower_than_the_shoulders_and_grows_with_the_body(t_body):
    from dwnb.body import default_model, shape_for_height

    n = neck_girth(t_body)
    assert 0.25 < n < 0.5
    tall = make_body(shape_for_height(default_model(), 195), named_pose("t_pose"))
    assert neck_girth(tall) > n


def test_a_neckline_narrower_than_the_neck_is_refused_with_both_lengths(t_body):
    design = apply_parameters(load_template("wb_dress_sleeveless"), NARROW_NECK)
    problems = opening_problems(design, t_body)
    assert len(problems) == 1 and "neckline" in problems[0]
    cut, neck = (float(v) for v in __import__("re").findall(r"([0-9.]+) cm", problems[0]))
    assert cut < neck == pytest.approx(neck_girth(t_body) * 100, abs=0.06)
    with pytest.raises(DrapeError, match="cannot be put on the body: its neckline"):
        check_openings(design, t_body)
    # one size larger around the neck (the collar parameter alone) and it goes on
    wider = apply_parameters(load_template("wb_dress_sleeveless"), {**NARROW_NECK, "collar_wide": 1.3})
    assert opening_problems(wider, t_body) == []


def test_trouser_legs_narrower_than_the_calves_are_refused(t_body):
    narrow = apply_parameters(load_template("jumpsuit_sleeveless"), {"leg_wideness": -18.0, "leg_length": 15.0})
    problems = opening_problems(narrow, t_body)
    assert any("legs are" in p and "body's legs" in p for p in problems), problems
    assert opening_problems(apply_parameters(load_template("jumpsuit_sleeveless"), {"leg_length": 15.0}), t_body) == []


def test_a_hem_at_the_floor_has_to_go_round_the_foot(t_body):
    template = load_template("pants_straight_sides")
    # (45 cm longer, the hem hangs 1 cm below the soles: refused for that too)
    long_narrow = apply_parameters(template, {"length": 42.0, "low_wideness": -10.0})
    (problem,) = opening_problems(long_narrow, t_body)
    assert "feet are" in problem and "at 3 cm height" in problem
    assert opening_problems(apply_parameters(template, {"length": 42.0, "low_wideness": 10.0}), t_body) == []


def test_an_opening_stretches_as_far_as_the_strain_limit_lets_the_cloth(t_body):
    # the neckline is 15% too small: refused at the cloth's 6.08%, not where cloth may stretch 20%
    design = apply_parameters(load_template("wb_dress_sleeveless"), NARROW_NECK)
    assert opening_problems(design, t_body, stretch=1.2) == []
    with pytest.raises(DrapeError, match="stretches 6.1% at most"):
        check_openings(design, t_body)


def test_drape_refuses_a_narrow_neckline_at_once(tmp_path, capsys):
    from dwnb.cli import main

    spec = tmp_path / "narrow.json"
    apply_parameters(load_template("wb_dress_sleeveless"), NARROW_NECK).save(spec)
    out = tmp_path / "drape"
    assert main(["drape", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "neckline is" in err and "cannot be put on the body" in err
    assert not out.exists()



def test_a_garment_longer_than_the_body_is_tall_is_told():
    from dwnb.body import default_model, shape_for_height
    from dwnb.drape.placement import placement_offset

    # campaign case 46's failure: a floor-length dress on a 151 cm body, its skirt's
    # front panel through the toes and the pre-pass refusing at every size
    short = make_body(shape_for_height(default_model(), 150), named_pose("t_pose"))
    tall = make_body(shape_for_height(default_model(), 185), named_pose("t_pose"))
    long_dress = apply_parameters(load_template("wb_dress_sleeveless"), {"skirt_length": 1.65})
    (problem,) = length_problems(long_dress, short)
    assert problem.startswith("its hem hangs") and "no floor" in problem
    below = float(__import__("re").findall(r"([0-9.]+) cm below", problem)[0])
    g = mesh_pattern(long_dress, max_edge=4.0)
    low = g.vertices[:, 1].min() + placement_offset(long_dress, g.vertices, short)[0][1]
    assert below == pytest.approx(-low * 100, abs=0.06)  # the soles are at 0
    assert length_problems(long_dress, tall) == [] and length_problems(load_template("wb_dress_sleeveless"), short) == []
    assert opening_problems(long_dress, short) == []  # the openings are another check


def test_the_dataset_refuses_a_design_longer_than_the_body_before_simulating():
    from dwnb.body import default_model, shape_for_height
    from dwnb.dataset.draped import _sew_sized
    from dwnb.pattern.kinds import kind_of_class

    shape = shape_for_height(default_model(), 150)
    long_dress = apply_parameters(load_template("wb_dress_sleeveless"), {"skirt_length": 1.65})
    with pytest.raises(RuntimeError, match="cannot be put on the body: its hem hangs"):
        _sew_sized([long_dress], [kind_of_class("wb_dress_sleeveless")], shape, make_body(shape, named_pose("t_pose")), None, 6.0)
