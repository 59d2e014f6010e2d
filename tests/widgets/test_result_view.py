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
