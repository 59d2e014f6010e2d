"""PatternEditor without a browser: its tree, parameters and panel edits, meshing, export."""
from __future__ import annotations

import numpy as np
import pytest

import dwnb
from dwnb.pattern.templates import apply_parameters
from dwnb.widgets import GarmentView, PatternEditor

from conftest import PACKAGE_PATTERNS

from .helpers import SVG, panel_groups, svg_root


@pytest.fixture
def editor(skirt):
    return PatternEditor(skirt, max_edge=4.0)


def test_editor_tree_has_controls_drawing_and_3d_view(editor, skirt):
    controls, drawing, right = editor.children
    assert drawing.children == (editor.drawing,)
    assert right.children == (editor.view3d,) and isinstance(editor.view3d, GarmentView)
    assert editor.parameters in controls.children[0].children
    assert editor.mesh_button in controls.children[1].children
    assert {editor.progress, editor.folder, editor.export_button, editor.status} <= set(controls.children)
    assert list(editor.panels.panel.options) == skirt.panel_order
    assert set(editor.parameters.sliders) == set(skirt.parameters)
    assert editor.garment is not None and not editor.stale  # meshed at the start


def test_a_parameter_slider_changes_the_pattern_and_the_drawing(editor, skirt):
    before = editor.drawing.svg.value
    editor.parameters.sliders["length"][0].value = 1.3
    assert editor.drawing.svg.value != before
    assert editor.pattern.isclose(apply_parameters(skirt, {**editor.parameters.values}))
    assert editor.stale and "press Mesh" in editor.status.value
    editor.parameters.reset()
    assert editor.pattern.isclose(apply_parameters(skirt, {}))  # neutral values, constraints applied


def test_panel_edits_apply_on_top_of_the_parameters(editor, skirt):
    name = editor.panels.panel.value
    editor.parameters.sliders["length"][0].value = 1.2
    base = editor.pattern.panels[name].vertices
    editor.panels.width.value = 1.5
    lo, hi = base.min(0), base.max(0)
    got = editor.pattern.panels[name].vertices
    np.testing.assert_allclose(got.max(0) - got.min(0), (hi - lo) * [1.5, 1.0])
    # the highlighted panel in the drawing is the one selected
    other = skirt.panel_order[1]
    editor.panels.panel.value = other
    assert editor.panels.width.value == 1.0  # its own (empty) edit
    groups = panel_groups(svg_root(editor.drawing.svg.value))
    assert float(groups[other].find(SVG + "path").get("fill-opacity")) > \
        float(groups[name].find(SVG + "path").get("fill-opacity"))
    editor.panels.panel.value = name
    assert editor.panels.width.value == 1.5
    editor.panels.reset_panel()
    assert editor.pattern.isclose(apply_parameters(skirt, editor.parameters.values))


def test_moving_a_vertex_through_the_fields(editor):
    name = editor.panels.panel.value
    editor.panels.vertex.value = 1
    before = editor.pattern.panels[name].vertices[1].copy()
    editor.panels.dx.value = 4.0
    editor.panels.dy.value = -1.0
    np.testing.assert_allclose(editor.pattern.panels[name].vertices[1], before + [4.0, -1.0])


def test_meshing_at_a_smaller_max_edge_gives_more_vertices(editor):
    coarse = editor.garment
    positions = editor.view3d._content.children[0].geometry.attributes["position"].array
    old_mesh = editor.view3d._content.children[0]
    editor.max_edge.value = 2.0
    editor.mesh_button.click()
    fine = editor.garment
    assert fine is not coarse and fine.num_vertices > 2 * coarse.num_vertices
    assert old_mesh.comm is None and old_mesh.geometry.comm is None  # the replaced geometry is closed
    new_positions = editor.view3d._content.children[0].geometry.attributes["position"].array
    assert new_positions.shape == (fine.num_vertices, 3) != positions.shape
    assert "vertices" in editor.progress.label.value and editor.progress.bar.bar_style == "success"


def test_an_invalid_edit_is_reported_and_blocks_meshing(editor):
    name = editor.panels.panel.value
    panel = editor.pattern.panels[name]
    editor.panels.vertex.value = 0
    far = panel.vertices[2] - panel.vertices[0] + np.array([30.0, 30.0])  # across the panel: self-intersecting
    editor.panels.dx.value, editor.panels.dy.value = float(far[0]), float(far[1])
    assert editor.mesh_button.disabled
    assert "not valid" in editor.status.value and name in editor.status.value
    editor.panels.reset_panel()
    assert not editor.mesh_button.disabled


def test_export_writes_the_current_design(editor, tmp_path):
    import trimesh

    editor.parameters.sliders["length"][0].value = 1.1
    editor.folder.value = str(tmp_path / "made")
    editor.export_button.click()  # meshes first: the mesh was out of date
    written = sorted((tmp_path / "made").iterdir())
    assert not editor.stale
    assert sorted(p.suffix for p in written) == [".dxf", ".json", ".obj", ".svg"]
    assert all(p.exists() and p.stat().st_size > 0 for p in written)
    assert dwnb.load_pattern(tmp_path / "made" / "skirt_4_panels.json").isclose(editor.pattern, atol=1e-6)
    obj = trimesh.load(tmp_path / "made" / "skirt_4_panels.obj", process=False)
    assert len(obj.vertices) == editor.garment.num_vertices
    assert "wrote" in editor.status.value


def test_editor_offers_sliders_only_for_templates(skirt):
    plain = PatternEditor(dwnb.load_pattern(PACKAGE_PATTERNS / "garmentcode" / "shirt_mean_specification.json"),
                          mesh=False)
    assert not plain.parameters.available and "no design parameters" in plain.parameters.children[0].value
    assert plain.garment is None and plain.view3d is None
    applied = PatternEditor(apply_parameters(skirt, {"length": 1.2}), mesh=False)
    assert not applied.parameters.available and "already applied" in applied.parameters.children[0].value


def test_editor_rejects_what_is_not_a_pattern(skirt_garment):
    with pytest.raises(TypeError, match="pattern: expected a dwnb.Pattern, got Garment"):
        PatternEditor(skirt_garment)
