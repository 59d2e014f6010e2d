"""The views of a pipeline run, a body and a drape (widget state, no browser)."""
from __future__ import annotations

import ipywidgets as widgets
import numpy as np
import pytest

import dwnb
from dwnb.predict.retrieval import DEFAULT_INDEX
from dwnb.widgets import BodyView, DrapeView, MeshView, PipelineView, show

DEMO = DEFAULT_INDEX.parent.parent / "demo" / "person.png"


@pytest.fixture(scope="module")
def run():
    return dwnb.Pipeline(drape=False).run(DEMO)


@pytest.fixture(scope="module")
def draped():
    from pathlib import Path

    skirt = dwnb.load_pattern(Path(dwnb.__file__).parent / "data/patterns/neuraltailor/skirts/skirt_2_panels.json")
    return dwnb.drape(skirt, pose=None, config=dwnb.DrapeConfig(max_edge=12.0, max_settle_steps=2,
                                                                 settle_speed=0.5))


def _all(widget):
    out = [widget]
    for child in getattr(widget, "children", ()):
        out += _all(child)
    return out


def test_pipeline_view_has_a_page_per_stage(run):
    view = show(run)
    assert isinstance(view, PipelineView)
    assert view.titles == ["Photo", "Canonical", "Masks", "Pose", "Pattern", "3D", "Edit"]
    assert "total" in view.times.value and "predict" in view.times.value
    # the pattern page says which predictor made the pattern (the shipped transformer, with
    # its confidence, or the retrieval baseline where none is installed)
    method = run.prediction.method
    note = [w for w in _all(view) if isinstance(w, widgets.HTML) and "dwnb-prediction" in w.value]
    assert note and method in note[0].value and run.prediction.garment_class in note[0].value
    if "confidence" in run.prediction.info:
        assert "confidence" in note[0].value
    # not draped: the 3D page shows the fitted body and says why there is no garment
    meshes = [w for w in _all(view) if isinstance(w, MeshView)]
    assert any(m.meshes and m.meshes[0].name == "body" for m in meshes)
    assert any(isinstance(w, widgets.HTML) and "not draped" in w.value for w in _all(view))


def test_body_and_drape_views(draped):
    body_view = show(draped.body)
    assert isinstance(body_view, BodyView) and len(body_view.meshes[0].vertices) == len(draped.body.skin[0])
    view = show(draped)
    assert isinstance(view, DrapeView)
    names = [m.name for m in view.view.meshes]
    assert names[-1] == "body" and len(names) == len(draped.garments) + 1
    colours = view.view.meshes[0].colours
    assert len(np.unique(np.round(colours, 3), axis=0)) == len(draped.garments[0].panel_names)  # tinted by panel
    assert "intersecting pairs" in view.report.value


def test_views_reject_the_wrong_type():
    with pytest.raises(TypeError, match="PipelineResult"):
        PipelineView("not a result")
    with pytest.raises(TypeError, match="DrapeResult"):
        DrapeView(object())
    with pytest.raises(TypeError, match="Body"):
        BodyView(3)


# --- textured garments -------------------------------------------------------------------
def _texture(n=64):
    """A GarmentTexture as the texture stage makes one: an atlas whose rows differ (so the
    flip for three.js shows), its left half seen in the photo, every texel inside a panel."""
    from dwnb.stages import GarmentTexture

    image = np.zeros((n, n, 3), np.uint8)
    image[..., 0] = np.arange(n)[:, None] * 255 // (n - 1)
    image[..., 1] = 90
    coverage = np.zeros((n, n), bool)
    coverage[:, : n // 2] = True
    return GarmentTexture(image=image, coverage=coverage, texels_per_cm=1.0, method="test",
                          inside=np.ones((n, n), bool))


@pytest.fixture(scope="module")
def textured(run, draped):
    """The run with the skirt's drape and a texture on its first garment."""
    from dataclasses import replace

    first = replace(run.garments[0], drape=draped, drape_index=0, texture=_texture())
    return replace(run, garments=(first,) + tuple(run.garments[1:]))


def _drape_views(view):
    return [w for w in _all(view) if isinstance(w, DrapeView)]


def test_the_3d_page_shows_the_garment_textured(textured, draped):
    import pythreejs as three

    view = show(textured)
    drape_view = _drape_views(view)[0]
    garment = draped.garments[0]
    mesh = drape_view.view.meshes[0]
    np.testing.assert_allclose(mesh.uv, garment.atlas_uv())
    obj = drape_view.view._content.children[0]
    uv = obj.geometry.attributes["uv"].array
    assert uv.shape == (garment.num_vertices, 2) and uv.dtype == np.float32
    texture = obj.material.map
    assert isinstance(texture, three.DataTexture)
    np.testing.assert_array_equal(np.asarray(texture.data)[..., :3], textured.garments[0].texture.image[::-1])
    # the body stays flat; the checkbox is shown, on, and turns the texture off
    assert drape_view.view._content.children[-1].material.map is None
    toggle = drape_view.view.show_texture
    assert toggle.value and toggle.layout.display is None
    toggle.value = False
    assert obj.material.map is None and obj.material.vertexColors == "VertexColors"


def test_the_pattern_page_shows_the_atlas_and_marks_the_filled_texels(textured):
    from dwnb.widgets import TextureView
    from dwnb.widgets.texture_view import coverage_overlay

    view = show(textured)
    assert view.texture_views[0] is not None and view.texture_views[0] in _all(view)
    atlas = view.texture_views[0]
    assert isinstance(show(textured.garments[0].texture), TextureView)
    assert "test" in atlas.image.caption.value and "50% of the garment seen" in atlas.image.caption.value
    plain = atlas.image.image.value
    atlas.show_filled.value = True
    assert atlas.image.image.value != plain
    marked = coverage_overlay(textured.garments[0].texture)
    image = textured.garments[0].texture.image
    np.testing.assert_array_equal(marked[:, :32], image[:, :32])      # seen: as it is
    assert np.all(marked[:, 32:, 2] > image[:, 32:, 2] + 80)          # filled: tinted magenta
    atlas.show_filled.value = False
    assert atlas.image.image.value == plain


def test_without_a_texture_the_checkbox_is_hidden(run, draped):
    assert show(draped).view.show_texture.layout.display == "none"
    assert show(run).texture_views == [None] * len(run.garments)


def test_textures_follow_the_garments_order_in_a_shared_drape(run, draped):
    from dataclasses import replace

    from dwnb.widgets.result_view import drape_meshes, drape_textures

    g = draped.garments[0]
    n = g.num_vertices
    outfit = replace(draped, garments=(g, g), vertices=np.concatenate([draped.vertices[:n]] * 2), offsets=(0, n))
    texture = _texture()
    # outermost first in the result, innermost first in the drape
    garments = (replace(run.garments[0], drape=outfit, drape_index=1, texture=texture),
                replace(run.garments[0], drape=outfit, drape_index=0, texture=None))
    result = replace(run, garments=garments)
    assert drape_textures(result, outfit) == [None, texture]
    meshes = drape_meshes(outfit, drape_textures(result, outfit))
    assert meshes[0].texture is None and meshes[1].texture is texture.image
    with pytest.raises(ValueError, match=r"textures: expected one per garment of the drape \(2\), got 1"):
        drape_meshes(outfit, [texture])
    with pytest.raises(TypeError, match=r"textures\[0\]: expected a GarmentTexture or None, got ndarray"):
        drape_meshes(outfit, [texture.image, None])
