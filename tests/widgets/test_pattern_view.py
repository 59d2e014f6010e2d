"""The pattern drawing and its tables: every panel named and tinted, each stitch in one colour."""
from __future__ import annotations

import pytest

from dwnb.pattern.marks import stitch_colour, stitch_label
from dwnb.pattern.templates import load_template
from dwnb.widgets import PatternView
from dwnb.widgets.colours import panel_colour
from dwnb.widgets.edits import scale_panel

from .helpers import SVG, panel_groups, svg_root


def test_pattern_view_draws_every_panel_with_its_name_and_tint(skirt):
    view = PatternView(skirt)
    assert view.children == (view.svg, view.info)
    root = svg_root(view.svg.value)
    groups = panel_groups(root)
    assert list(groups) == skirt.panel_order
    ns = SVG
    for k, (name, g) in enumerate(groups.items()):
        assert g.get("id") is None  # names move to data-panel: ids must be unique in a page
        assert [t.text for t in g.iter(ns + "text") if t.get("class") == "panel-name"] == [name]
        outline = [p for p in g.iter(ns + "path") if p.get("class") == "outline"]
        assert len(outline) == 1 and outline[0].get("fill") == panel_colour(k)
    assert root.get("width") is None and "width:100%" in root.get("style")


def test_pattern_view_draws_both_sides_of_each_stitch_in_its_colour(skirt):
    root = svg_root(PatternView(skirt).svg.value)
    paths = [p for p in root.iter(SVG + "path") if p.get("class") == "stitch"]
    for k in range(len(skirt.stitches)):
        sides = [p for p in paths if p.get("data-stitch") == stitch_label(k)]
        assert len(sides) == 2
        assert {p.get("stroke") for p in sides} == {stitch_colour(k)}


def test_pattern_view_lists_panels_and_stitches_and_marks_gathers(skirt):
    view = PatternView(skirt)
    for name in skirt.panel_order:
        assert f'<span class="dwnb-panel-name">{name}</span>' in view.info.value
    assert view.info.value.count('class="dwnb-stitch-row"') == len(skirt.stitches)
    even = load_template("skirt_2_panels")  # every seam's sides of equal length
    view.update(even)
    assert "gather" not in view.info.value
    gathered = even.copy()
    name = gathered.panel_order[0]
    gathered.panels[name] = scale_panel(gathered.panels[name], width=1.3)
    view.update(gathered)
    assert "gather" in view.info.value and view.pattern is gathered


def test_pattern_view_rejects_what_is_not_a_pattern(skirt, skirt_garment):
    with pytest.raises(TypeError, match="pattern: expected a dwnb.Pattern, got Garment"):
        PatternView(skirt).update(skirt_garment)
    with pytest.raises(ValueError, match="highlight: no panel 'sleeve'"):
        PatternView(skirt, highlight="sleeve")
