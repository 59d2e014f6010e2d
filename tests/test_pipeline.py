"""The whole pipeline on the bundled demo photo, stage replacement, progress and bad images."""
from __future__ import annotations

import json

import numpy as np
import pytest

from dwnb.predict.retrieval import DEFAULT_INDEX
from dwnb.predict.transformer import shipped_model_available

DEMO = DEFAULT_INDEX.parent.parent / "demo" / "person.png"
# the default predict stage: the shipped transformer, the retrieval baseline without one
DEFAULT_METHOD = "fusion transformer" if shipped_model_available() else "retrieval baseline"


@pytest.fixture(scope="module")
def result():
    from dwnb import DrapeConfig, Pipeline

    seen = []
    res = Pipeline(drape_config=DrapeConfig(max_edge=8.0, max_settle_steps=10, settle_speed=0.05,
                                            allow_partial_pose=True)).run(
        DEMO, progress=lambda stage, k, n: seen.append(stage))
    _SEEN[:] = seen
    return res


_SEEN: list = []


def test_run_keeps_every_stage(result):
    from dwnb.stages import CanonicalImage, PatternPrediction

    assert isinstance(result.canonical, CanonicalImage) and result.canonical.method == "offline"
    assert result.canonical.image.shape[2] == 3
    assert result.segmentation.garment.any() and result.canonical_mask.any()
    assert isinstance(result.prediction, PatternPrediction)
    assert result.prediction.method == DEFAULT_METHOD
    if DEFAULT_METHOD == "fusion transformer":
        assert 0 < result.prediction.info["confidence"]["mean_token_probability"] <= 1
    else:
        assert "baseline" in result.prediction.info["note"]
    result.pattern.validate()
    assert set(result.seconds) == {"load", "pose", "canonicalise", "segment", "fit", "predict", "drape", "texture"}
    assert all(v >= 0 for v in result.seconds.values())
    assert "drape" not in result.errors, result.errors.get("drape")
    r = result.drape.report
    assert r.intersecting_pairs == 0 and r.on_body
    # the texture stage painted the draped garment from the photo
    assert "texture" not in result.errors, result.errors.get("texture")
    tex = result.garments[0].texture
    assert tex is not None and tex.image.shape[:2] == tex.coverage.shape
    assert 0 < tex.seen_share < 1 and set(tex.panels) == set(result.drape.garments[0].panel_names)


def test_progress_reports_stages_in_order(result):
    stages = [s for s in _SEEN if not s.startswith("drape:")]
    # the drape stage is reported once per candidate it tries (the drape fallback)
    once = [s for k, s in enumerate(stages) if k == 0 or s != stages[k - 1]]
    assert once == ["load", "pose", "canonicalise", "segment", "fit", "predict", "drape", "texture"]
    assert any(s.startswith("drape:") for s in _SEEN)


def test_save_writes_every_output(result, tmp_path):
    files = result.save(tmp_path)
    for name in ("pattern.json", "pattern.svg", "pattern.dxf", "garment.glb", "garment.obj", "body.obj",
                 "canonical.png", "masks.png", "canonical_mask.png", "pose.png", "report.json"):
        assert (tmp_path / name).is_file() and name in files, name
    report = json.loads((tmp_path / "report.json").read_text())
    assert set(report["seconds"]) == set(result.seconds)
    assert report["prediction"]["method"] == DEFAULT_METHOD
    if DEFAULT_METHOD == "fusion transformer":
        assert set(report["prediction"]["confidence"]) >= {"mean_token_probability", "class_probability"}
    assert report["drape"]["intersecting_pairs"] == 0
    import trimesh

    glb = trimesh.load(tmp_path / "garment.glb", force="mesh")
    assert len(glb.vertices) > 0 and glb.visual.uv is not None
    # the textured outputs: GLB with the draped garment and its flat pattern, panel PNGs, printable pattern
    for name in ("garment_textured.glb", "texture/texture.png", "texture/texture_seen.png", "pattern_textured.pdf",
                 "pattern_textured.svg"):
        assert (tmp_path / name).is_file() and name in files, name
    scene = trimesh.load(tmp_path / "garment_textured.glb")
    assert {"garment_0", "pattern_0"} <= set(scene.geometry)
    image = scene.geometry["garment_0"].visual.material.baseColorTexture
    assert image.size == result.garments[0].texture.image.shape[:2][::-1]
    assert report["garments"][0]["texture"]["seen_share"] > 0
    for panel in result.drape.garments[0].panel_names:
        assert (tmp_path / "texture" / f"panel_{panel}.png").is_file()


def test_any_stage_can_be_replaced():
    from dwnb import Pipeline
    from dwnb.stages import CanonicalImage

    calls = []

    class Mirror:
        """A canonicaliser that only flips the photo (a real, if poor, canonicaliser)."""

        name = "mirror"

        def __call__(self, image, pose=None):
            calls.append(image.shape)
            return CanonicalImage(np.ascontiguousarray(image[:, ::-1]), self.name)

    res = Pipeline(canonicaliser=Mirror(), drape=False).run(DEMO)
    assert calls and res.canonical.method == "mirror" and res.drape is None
    assert res.canonical_mask.shape == res.canonical.image.shape[:2]
    assert "drape" not in res.seconds


def test_cancel_stops_the_run():
    from dwnb import Pipeline, PipelineError

    with pytest.raises(PipelineError, match="segment: cancelled"):
        Pipeline(drape=False).run(DEMO, progress=lambda stage, k, n: stage != "segment")


def test_bad_images_give_clear_errors(tmp_path):
    from dwnb import Pipeline, PipelineError

    pipe = Pipeline(drape=False)
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    with pytest.raises(PipelineError, match="load: "):
        pipe.run(bad)
    with pytest.raises(PipelineError, match="load: .*small"):
        pipe.run(np.zeros((20, 20, 3), np.uint8))
    with pytest.raises(PipelineError, match="pose: "):
        pipe.run(np.full((300, 240, 3), 128, np.uint8))


def test_cli_run_and_its_errors(tmp_path, capsys):
    from dwnb.cli import main

    assert main(["run", str(DEMO), "--out", str(tmp_path / "out"), "--no-drape"]) == 0
    out = capsys.readouterr().out
    assert DEFAULT_METHOD in out and (tmp_path / "out" / "pattern.json").is_file()
    assert main(["run", str(DEMO), "--out", str(tmp_path / "r"), "--no-drape", "--predictor", "retrieval"]) == 0
    assert "retrieval baseline" in capsys.readouterr().out
    assert main(["run", str(DEMO), "--out", str(tmp_path / "r"), "--predictor", "retrieval", "--model", "x"]) == 2
    assert "only the transformer" in capsys.readouterr().err
    bad = tmp_path / "bad.jpg"
    bad.write_bytes(b"\xff\xd8 broken")
    assert main(["run", str(bad), "--out", str(tmp_path / "o2")]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1].startswith("dwnb run: error: load:") and "Traceback" not in err
    assert main(["run", str(tmp_path / "missing.png"), "--out", str(tmp_path / "o3")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_a_prediction_that_does_not_drape_falls_back_to_its_alternatives():
    """The drape stage drapes the best prediction, else its alternatives in turn; the
    report says which did not drape and why."""
    from dwnb.errors import PipelineError
    from dwnb.pattern.templates import load_template
    from dwnb.pipeline import _prediction_report, _Run
    from dwnb.stages import PatternPrediction

    def pred(k, rank, alternatives=()):
        return PatternPrediction(load_template(k), k, "test", info={"rank": rank}, alternatives=alternatives)

    best = pred("tee", 1, (pred("skirt_2_panels", 2), pred("wb_pants_straight", 3)))
    tried = []

    def draper(pattern, body, progress=None):
        tried.append(pattern.name)
        if pattern.name != "wb_pants_straight":
            raise PipelineError("drape", f"{pattern.name} does not fit")
        return "draped"

    run = _Run(None)
    chosen, draped = run.drape_prediction(draper, best, None)
    assert tried == ["tee", "skirt_2_panels", "wb_pants_straight"] and draped == "draped"
    assert chosen.garment_class == "wb_pants_straight" and "drape" not in run.errors
    report = _prediction_report(chosen)
    assert report["rank"] == 3 and [f["class"] for f in report["drape_fallback"]] == ["tee", "skirt_2_panels"]
    assert "tee does not fit" in report["drape_fallback"][0]["error"]
    # none drapes: the best prediction stands, every error is kept
    run = _Run(None)
    chosen, draped = run.drape_prediction(draper, pred("tee", 1, (pred("skirt_2_panels", 2),)), None)
    assert draped is None and chosen.garment_class == "tee"
    assert "tee does not fit" in run.errors["drape"] and "skirt_2_panels: " in run.errors["drape"]
    # an earlier garment's drape error survives a later garment's fallback
    run = _Run(None)
    run.errors["drape"] = "the first garment's error"
    run.drape_prediction(draper, best, None)
    assert run.errors["drape"] == "the first garment's error"


def test_lazy_alternatives_are_made_once_and_only_when_the_fallback_needs_them():
    """The transformer's alternatives are decoded only when the best does not drape; the
    report lists their classes without making them; they are made at most once."""
    from dwnb.errors import PipelineError
    from dwnb.pattern.templates import load_template
    from dwnb.pipeline import _prediction_report, _Run
    from dwnb.stages import LazyAlternatives, PatternPrediction

    calls = []

    def make():
        calls.append(1)
        return [PatternPrediction(load_template(k), k, "test", info={"rank": r})
                for r, k in ((2, "skirt_2_panels"), (3, "wb_pants_straight"))]

    def best():
        return PatternPrediction(load_template("tee"), "tee", "test",
                                 alternatives=LazyAlternatives(["skirt_2_panels", "wb_pants_straight"], make))

    p = best()
    assert _prediction_report(p)["alternatives"] == ["skirt_2_panels", "wb_pants_straight"] and not calls
    assert len(p.alternatives) == 2 and not p.alternatives.made
    chosen, draped = _Run(None).drape_prediction(lambda pattern, body, progress=None: "draped", p, None)
    assert draped == "draped" and chosen is p and not calls  # the best draped: nothing else decoded

    def draper(pattern, body, progress=None):
        if pattern.name == "tee":
            raise PipelineError("drape", "tee does not fit")
        return "draped"

    p = best()
    chosen, draped = _Run(None).drape_prediction(draper, p, None)
    assert chosen.garment_class == "skirt_2_panels" and calls == [1]
    assert [a.garment_class for a in p.alternatives] == p.alternative_classes and calls == [1]  # made once
    bad = LazyAlternatives(["tee"], make)  # a maker that does not keep its announcement is an error
    with pytest.raises(RuntimeError, match="announced"):
        bad[0]


def _two_garment_segmenter(image, pose):
    """The demo photo's garment split at the hips into two garments (a top over a bottom)."""
    import dataclasses

    from dwnb.segment.offline import segment

    seg = segment(image, pose)
    hip = int(0.5 * (pose.landmarks[23, 1] + pose.landmarks[24, 1]))
    top, bottom = seg.garment.copy(), seg.garment.copy()
    top[hip:], bottom[:hip] = False, False
    return dataclasses.replace(seg, garments=(("upper", top), ("lower", bottom)), method="split at the hips")


class _ByPosition:
    """A predictor answering a tee for a garment above the hips, a skirt below."""

    name = "by position"

    def __call__(self, query, body=None):
        from dwnb.pattern.templates import load_template
        from dwnb.stages import PatternPrediction

        rows = np.nonzero(query.photo_mask.any(axis=1))[0]
        hip = 0.5 * (query.photo_landmarks[23, 1] + query.photo_landmarks[24, 1])
        k = "tee" if rows.mean() < hip else "skirt_2_panels"
        return PatternPrediction(load_template(k), k, "test")


def test_every_garment_of_an_outfit_gets_its_own_prediction_and_pattern_files(tmp_path):
    from dwnb import Pipeline

    res = Pipeline(segmenter=_two_garment_segmenter, predictor=_ByPosition(), drape=False).run(DEMO)
    assert [g.prediction.garment_class for g in res.garments] == ["tee", "skirt_2_panels"]
    assert [g.layer for g in res.garments] == [1, 0]  # outermost first; the skirt is the inner layer
    assert not (res.garments[0].mask & res.garments[1].mask).any()
    files = res.save(tmp_path)
    for name in ("pattern.json", "pattern.svg", "garment_1_pattern.json", "garment_1_pattern.dxf"):
        assert name in files and (tmp_path / name).is_file()
    report = json.loads((tmp_path / "report.json").read_text())
    assert [g["prediction"]["class"] for g in report["garments"]] == ["tee", "skirt_2_panels"]
    assert [g["segment_class"] for g in report["garments"]] == ["upper", "lower"]
    # the notebook view: one pattern tab per garment
    import ipywidgets as widgets

    import dwnb

    view = dwnb.show(res)
    tabs = [w for w in _widgets(view) if isinstance(w, widgets.Tab)]
    assert any(len(t.children) == 2 and t.get_title(1).startswith("1: skirt_2_panels") for t in tabs)
    assert len(view.pattern_views) == 2


def _widgets(widget):
    out = [widget]
    for child in getattr(widget, "children", ()):
        out += _widgets(child)
    return out


def test_an_outfit_is_draped_together_bottom_up_else_garment_by_garment():
    from types import SimpleNamespace

    from dwnb.errors import PipelineError
    from dwnb.pattern.templates import load_template
    from dwnb.pipeline import _Run
    from dwnb.stages import PatternPrediction

    preds = [PatternPrediction(load_template(k), k, "test") for k in ("jacket", "tee", "skirt_2_panels")]
    masks = [np.zeros((4, 4), bool)] * 3
    calls = []

    def draper(pattern, body, progress=None):
        calls.append([p.name for p in pattern] if isinstance(pattern, list) else pattern.name)
        if isinstance(pattern, list):
            # the drape orders the layers by its own test: here the reverse of what it was given
            return SimpleNamespace(garments=[SimpleNamespace(pattern=p) for p in reversed(pattern)])
        return SimpleNamespace(garments=[SimpleNamespace(pattern=pattern)])

    run = _Run(None)
    out = run.drape_garments(draper, masks, masks, preds, None)
    assert calls == [["skirt_2_panels@0", "tee@1", "jacket@2"]]  # innermost first
    assert len({id(g.drape) for g in out}) == 1 and "outfit" not in run.errors
    for g in out:  # each garment finds itself in the shared drape
        assert g.drape.garments[g.drape_index].pattern.name.startswith(g.prediction.garment_class + "@")
    assert [g.layer for g in out] == [2, 1, 0]

    def no_outfits(pattern, body, progress=None):
        if isinstance(pattern, list):
            raise PipelineError("drape", "the layers intersect")
        return draper(pattern, body)

    calls.clear()
    run = _Run(None)
    out = run.drape_garments(no_outfits, masks, masks, preds, None)
    assert "the layers intersect" in run.errors["outfit"] and "drape" not in run.errors
    assert [g.drape.garments[0].pattern.name for g in out] == ["jacket", "tee", "skirt_2_panels"]
    assert _Run(None).drape_garments(None, masks, masks, preds, None)[0].drape is None


def test_every_draped_garment_of_an_outfit_gets_its_own_texture():
    import dataclasses
    from types import SimpleNamespace

    from dwnb.pipeline import _Run
    from dwnb.stages import GarmentResult, GarmentTexture, PatternPrediction

    def drape_of(n):
        gs = [SimpleNamespace(faces=np.zeros((1, 3), int), name=f"g{k}") for k in range(n)]
        return SimpleNamespace(garments=gs, garment_vertices=lambda i: np.full((3, 3), float(i)))

    calls = []

    def texturer(image, camera, drape, index, mask, occluders=()):
        calls.append((index, len(occluders), int(mask.sum())))
        if int(mask.sum()) == 3:
            raise ValueError("nothing of the garment is seen in the photo")
        return GarmentTexture(np.zeros((2, 2, 3), np.uint8), np.zeros((2, 2), bool), 1.0, "test")

    pred = PatternPrediction(None, "tee", "test")  # type: ignore[arg-type]
    masks = [np.zeros((4, 4), bool) for _ in range(3)]
    for k, m in enumerate(masks):
        m.flat[:k + 1] = True
    together = drape_of(3)
    garments = [GarmentResult(m, m, pred, together, layer=2 - k, drape_index=2 - k) for k, m in enumerate(masks)]
    run = _Run(None)
    out = run.texture_garments(texturer, np.zeros((4, 4, 3), np.uint8), None, garments)
    # one call per garment, each with its own index in the shared drape and no extra occluders
    assert calls == [(2, 0, 1), (1, 0, 2), (0, 0, 3)]
    assert out[0].texture is not None and out[1].texture is not None and out[2].texture is None
    assert "garment 2" in run.errors["texture"] and "nothing of the garment" in run.errors["texture"]
    # draped one by one: the others are occluders; an undraped garment is left as it is
    calls.clear()
    apart = [dataclasses.replace(g, drape=drape_of(1), drape_index=0) for g in garments[:2]]
    apart.append(dataclasses.replace(garments[2], drape=None))
    out = _Run(None).texture_garments(texturer, np.zeros((4, 4, 3), np.uint8), None, apart)
    assert calls == [(0, 1, 1), (0, 1, 2)] and out[2].texture is None
