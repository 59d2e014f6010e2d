"""The training cache and `dwnb train` end to end on a tiny dataset: cache built and
resumed, a tiny model trained, resumed, saved as safetensors and loaded back."""
from __future__ import annotations

import json

import numpy as np
import pytest

@pytest.fixture(scope="module")
def data(tiny_dataset):
    return tiny_dataset  # tests/conftest.py: skirt design 0 in train, sleeveless tee design 0 in val


def test_cache_holds_one_example_per_view_and_garment_and_resumes(data, tmp_path):
    from dwnb.predict.cache import FEATURES, build_cache, load_cache

    first = build_cache(data, tmp_path / "cache", limit=1, shard_size=1)
    # one example per view where the garment shows (a small-in-frame view may show too few
    # pixels), and one augmented copy of each in the training split
    assert first["samples"] == 1 and 2 <= first["examples"] <= 4
    rest = build_cache(data, tmp_path / "cache", shard_size=1)
    assert rest["samples"] == 1  # the first sample was not redone
    arrays, rows = load_cache(tmp_path / "cache")
    n = first["examples"] + rest["examples"]
    assert len(rows) == n and {r["split"] for r in rows} == {"train", "val"}
    assert arrays["photo"].shape == (n, 49, FEATURES + 1) and arrays["pose"].shape == (n, 3, 99)
    cov = arrays["photo"][..., -1].astype(np.float32)
    assert (cov >= 0).all() and (cov <= 1).all() and cov.sum(1).min() > 0  # the mask coverage token
    from dwnb.predict.tokens import PatternTokenizer

    tok = PatternTokenizer()
    for r, seq in zip(rows, arrays["tokens"]):
        d = tok.decode(seq[seq != 0].tolist())
        assert d.garment_class == r["class"] and not d.repairs
    augmented = [i for i, r in enumerate(rows) if r["augmented"]]
    assert augmented and all(rows[i]["split"] == "train" for i in augmented)  # val and test as they are
    for i in augmented:  # a copy (flipped or not) keeps its garment's target, with other inputs
        original = next(k for k, r in enumerate(rows) if not r["augmented"] and r["sample_id"] ==
                        rows[i]["sample_id"] and r["view"] == rows[i]["view"] and r["label"] == rows[i]["label"])
        assert (arrays["tokens"][i] == arrays["tokens"][original]).all()
        assert not np.allclose(arrays["photo"][i], arrays["photo"][original])
    with pytest.raises(ValueError, match="not a training cache"):
        load_cache(tmp_path)


@pytest.fixture(scope="module")
def trained(data, tmp_path_factory):
    """A tiny model trained for 20 steps by `dwnb train`: (its folder, the train arguments)."""
    from dwnb.cli import main

    root = tmp_path_factory.mktemp("model")
    out = root / "model"
    args = ["train", "--data", str(data), "--cache", str(root / "c"), "--out", str(out), "--config", "tiny",
            "--steps", "20", "--val-every", "10", "--batch-size", "2"]
    assert main(args) == 0
    return out, args


def test_dwnb_train_trains_resumes_and_ships_safetensors(trained, tmp_path, capsys):
    from dwnb.cli import main
    from dwnb.predict.train import load_model

    out, args = trained
    lines = [json.loads(l) for l in (out / "metrics.jsonl").read_text().splitlines()]
    assert [m["step"] for m in lines] == [10, 20]
    assert {"panel_accuracy", "edge_accuracy", "shape_l2", "class_accuracy", "val_loss"} <= set(lines[-1])
    for name in ("model.safetensors", "config.json", "state.pt", "MODEL_CARD.md"):
        assert (out / name).is_file()
    # the card names every design the model was trained and validated on
    card = (out / "MODEL_CARD.md").read_text()
    cached = {json.loads(l)["sample_id"] for l in (out.parent / "c" / "index.jsonl").read_text().splitlines()}
    assert cached and "## The designs of the cache, by split" in card and all(f"`{i}`" in card for i in cached)
    assert main(args[:-6] + ["--steps", "30", "--val-every", "10", "--batch-size", "2", "--no-cache-update"]) == 0
    err = capsys.readouterr().err
    assert "resuming at step 20" in err
    assert [json.loads(l)["step"] for l in (out / "metrics.jsonl").read_text().splitlines()] == [10, 20, 30]
    model = load_model(out)
    assert not model.training and model.config.width == 32
    # resuming into a model of another make is refused with the reason
    assert main(args[:-6] + ["--steps", "40", "--ablation", "no_pose", "--no-cache-update"]) == 2
    assert "another model config (use_pose differ)" in capsys.readouterr().err
    with pytest.raises(ValueError, match="not a dwnb model"):
        load_model(tmp_path)


def test_dwnb_eval_scores_the_transformer_and_both_baselines(data, trained, tmp_path, capsys):
    from dwnb.cli import main

    out, _ = trained
    results = {}
    for name in ("transformer", "majority", "retrieval"):
        extra = ["--model", str(out)] if name == "transformer" else []
        assert main(["eval", "--data", str(data), "--split", "val", "--predictor", name, "--json",
                     str(tmp_path / f"{name}.json")] + extra) == 0
        results[name] = json.loads((tmp_path / f"{name}.json").read_text())
    printed = capsys.readouterr().out
    assert "| **all** |" in printed and "| tee_sleeveless |" in printed
    for name, r in results.items():
        overall = r["overall"]
        assert r["predictor"] == name and overall["examples"] >= 1 and overall["answered"] == 1.0
        assert {"panel_accuracy", "edge_accuracy", "shape_l2", "f_shape_l2", "stitch_precision", "stitch_recall",
                "class_accuracy"} <= set(overall)
        assert set(r["per_class"]) == {"tee_sleeveless"}  # the val split's one design
    # both baselines answer with the training split's one design (a skirt): wrong class, shapes off
    for name in ("majority", "retrieval"):
        assert results[name]["overall"]["class_accuracy"] == 0.0 and results[name]["overall"]["shape_l2"] > 1.0
    assert main(["eval", "--data", str(data), "--predictor", "majority", "--model", str(out)]) == 2
    assert "only the transformer" in capsys.readouterr().err
    # estimated inputs (mediapipe, the fit, the segmenter): a view refused on the way is counted, not fatal
    assert main(["eval", "--data", str(data), "--split", "val", "--predictor", "majority", "--inputs", "estimated",
                 "--views", "1", "--json", str(tmp_path / "est.json")]) == 0
    est = json.loads((tmp_path / "est.json").read_text())
    assert est["inputs"] == "estimated" and 0.0 <= est["overall"]["answered"] <= 1.0
    assert len(est["refusals"]) == round((1 - est["overall"]["answered"]) * est["overall"]["examples"])
    assert all(r["why"] for r in est["refusals"])


def test_transformer_predictor_gives_a_valid_pattern_with_its_confidence(data, trained):
    from dwnb.pipeline import _prediction_report
    from dwnb.predict.evaluate import examples
    from dwnb.predict.transformer import TransformerPredictor

    out, _ = trained
    predictor = TransformerPredictor(out, min_alternative=0.0)  # every runner-up class, however unlikely
    ex = next(examples(data, "val"))
    p = predictor(ex.query, ex.body)
    p.pattern.validate()  # decoded under the grammar: a valid pattern whatever the weights
    c = p.info["confidence"]
    assert 0 < c["min_token_probability"] <= c["mean_token_probability"] <= 1 and 0 < c["class_probability"] <= 1
    assert c["tokens"] >= 10 and p.method == "fusion transformer"
    report = _prediction_report(p)
    assert report["confidence"]["tokens"] == c["tokens"] and "repairs" in report
    assert not p.alternatives.made  # decoded only when asked for (the drape fallback)
    # the alternatives: the best pattern of each runner-up class, in order of the class's probability
    classes = [p.garment_class] + [a.garment_class for a in p.alternatives]
    assert len(p.alternatives) == 2 and len(set(classes)) == 3 and report["alternatives"] == classes[1:]
    probs = [a.info["confidence"]["class_probability"] for a in p.alternatives]
    assert probs == sorted(probs, reverse=True)
    assert [a.info["rank"] for a in p.alternatives] == list(range(2, 2 + len(p.alternatives)))
    for a in p.alternatives:
        a.pattern.validate()
    assert TransformerPredictor(out, candidates=1)(ex.query, ex.body).alternatives == ()
    with pytest.raises(ValueError, match="candidates: at least 1"):
        TransformerPredictor(out, candidates=0)
    # projection onto the class's design space: recorded either way; "always" gives a design of the class
    assert "applied" in p.info["projection"]
    with pytest.raises(ValueError, match="project: expected one of"):
        TransformerPredictor(out, project="sometimes")
    from dwnb.predict.project import needs_projection

    q = TransformerPredictor(out, candidates=1, project="always")(ex.query, ex.body)
    if q.info["projection"]["applied"]:
        assert needs_projection(q.pattern, q.garment_class) is None
    else:  # a barely trained model's pattern may match no design (edges merged by a repair): said why
        assert "not valid" in q.info["projection"]["why"] or "no panel" in q.info["projection"]["why"]
    with pytest.raises(ValueError, match="photo and its garment mask"):
        predictor(type(ex.query)(canonical=ex.query.canonical, canonical_mask=ex.query.canonical_mask), ex.body)
    with pytest.raises(ValueError, match="not a dwnb model"):
        TransformerPredictor(data)


def test_eval_examples_take_the_canonical_stream_from_the_chosen_source(data):
    """Truth inputs with the offline canonicaliser's image, none, or the sample's own
    canonical render (the upper bound of issue 18's canonicaliser measure)."""
    from dwnb.predict.evaluate import examples

    offline, none, true = (next(examples(data, "val", canonical=c)) for c in ("offline", "none", "true"))
    assert offline.query.canonical is not None and none.query.canonical is None
    assert none.query.photo_mask.sum() == offline.query.photo_mask.sum()
    assert true.query.canonical_mask.any() and true.query.canonical.shape[:2] == true.query.canonical_mask.shape
    assert not np.array_equal(true.query.canonical_mask, offline.query.canonical_mask)
    with pytest.raises(ValueError, match="canonical: expected one of"):
        next(examples(data, "val", canonical="vlm"))
