"""Dataset generation: layout, splits by design, resume, retries, process pool and Ray."""
from __future__ import annotations

import json

import pytest

from dwnb.dataset import dataset_stats, generate, read_index, split_of
from dwnb.dataset.generate import finished_samples
from dwnb.dataset.layout import SampleSpec, sample_dir
from dwnb.dataset.torch_dataset import PatternDataset
from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template

FAST = {"max_edge": 6.0}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    report = generate(root, classes="all", n=1, seed=5, workers=2, worker="pattern", settings=FAST)
    return root, report


def test_every_class_once_and_every_file_complete(tiny):
    root, report = tiny
    assert report.made == 12 and report.skipped == 0 and not report.failed
    assert set(report.by_class) == set(TEMPLATE_CLASSES)
    rows = finished_samples(root)
    assert len(rows) == 12
    for row in rows:
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        for name in meta["files"]:
            assert (folder / name).is_file() and (folder / name).stat().st_size > 0, (row["sample_id"], name)
        assert meta["split"] == split_of(meta["class"], meta["index"], meta["seed"])
        assert set(meta["parameters"]) == set(load_template(meta["class"]).parameters)
    items = PatternDataset(root)
    assert len(items) == 12 and items[0]["pattern"].problems() == []
    manifest = json.loads((root / "manifest.json").read_text())
    assert manifest["runs"][0]["seed"] == 5 and manifest["generator_version"]


def test_resume_skips_what_is_done(tiny, tmp_path):
    root = tmp_path / "ds"
    generate(root, classes=["tee", "skirt_2_panels"], n=2, workers=2, worker="pattern", settings=FAST)
    done = {r["sample_id"] for r in read_index(root)}
    # break one sample: it has no DONE marker any more, so it is redone
    victim = sample_dir(root, SampleSpec("tee", 1, 0))
    (victim / "DONE").unlink()
    report = generate(root, classes=["tee", "skirt_2_panels"], n=3, workers=2, worker="pattern", settings=FAST)
    assert report.skipped == 3 and report.made == 3  # two new designs per class... and the broken one
    assert {r["sample_id"] for r in finished_samples(root)} == done | {"tee_0000_000002", "skirt_2_panels_0000_000002"}
    assert len(json.loads((root / "manifest.json").read_text())["runs"]) == 2


def test_splits_are_by_design_and_roughly_7_2_1():
    counts = {"train": 0, "val": 0, "test": 0}
    for k in range(3000):
        counts[split_of("tee", k, 0)] += 1
    assert abs(counts["train"] / 3000 - 0.7) < 0.03 and abs(counts["test"] / 3000 - 0.1) < 0.02
    assert split_of("tee", 7, 0) == split_of("tee", 7, 0)


def always_fails(spec, folder):
    """A worker that fails (imported by name in the spawned worker processes)."""
    raise RuntimeError("simulated solver blow-up")


def test_failures_are_retried_then_recorded(tmp_path):
    report = generate(tmp_path, classes=["tee"], n=1, workers=1, worker="test_dataset:always_fails", retries=2)
    assert report.made == 0 and report.retried == 2
    assert "simulated solver blow-up" in report.failed["tee_0000_000000"]
    stats = dataset_stats(tmp_path)
    assert stats["failures"][0]["sample_id"] == "tee_0000_000000"


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="unknown"):
        generate(tmp_path, classes=["poncho"])
    with pytest.raises(ValueError, match="worker"):
        generate(tmp_path, classes=["tee"], worker="nope")
    with pytest.raises(ValueError, match="not a dwnb dataset"):
        dataset_stats(tmp_path / "empty")


def test_stats(tiny):
    root, _ = tiny
    stats = dataset_stats(root)
    assert stats["samples"] == 12 and sum(stats["splits"].values()) == 12
    assert set(stats["classes"]) == set(TEMPLATE_CLASSES)


def test_ray_local_cluster_of_two_workers(tmp_path):
    pytest.importorskip("ray", reason="ray is not installed (make installs it)")
    report = generate(tmp_path, classes=["tee", "skirt_4_panels"], n=2, workers=2, pool="auto", worker="pattern",
                      settings=FAST)
    assert report.made == 4 and not report.failed
    assert len(finished_samples(tmp_path)) == 4
    again = generate(tmp_path, classes=["tee", "skirt_4_panels"], n=2, workers=2, pool="auto", worker="pattern")
    assert again.skipped == 4 and again.made == 0


def test_cli_generate_and_stats(tmp_path, capsys):
    from dwnb.cli import main

    assert main(["dataset", "generate", "--classes", "tee", "--n", "1", "--out", str(tmp_path), "--workers", "1",
                 "--max-edge", "6"]) == 0
    assert "made 1" in capsys.readouterr().out
    assert main(["dataset", "stats", str(tmp_path)]) == 0
    assert "1 samples" in capsys.readouterr().out
    assert main(["dataset", "stats", str(tmp_path / "nope")]) == 2
    assert "not a dwnb dataset" in capsys.readouterr().err
