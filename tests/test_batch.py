"""`dwnb run FOLDER`: every photo through the pipeline, a bad one recorded and skipped
past, finished ones skipped on a rerun, locally, in local processes and on Ray."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from dwnb.batch import BatchOptions, list_photos, output_names, run_folder
from dwnb.predict.retrieval import DEFAULT_INDEX

DEMO = DEFAULT_INDEX.parent.parent / "demo"
# the pattern stages only, with the retrieval baseline (no transformer to load in every
# worker): the drape, texture and predictors are dwnb run's own tests' business
FAST = BatchOptions(drape=False, texture=False, predictor="retrieval")


@pytest.fixture(autouse=True)
def no_cached_pipelines():
    """Each test starts with no pipeline built in this process (``built_pipeline`` counts)."""
    import dwnb.batch

    dwnb.batch._PIPELINES.clear()


@pytest.fixture
def photos(tmp_path) -> Path:
    """Three photos, one of them broken (a JPEG cut off after 3 kB), and a text file."""
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "a.png").write_bytes((DEMO / "person.png").read_bytes())
    (folder / "b.JPG").write_bytes((DEMO / "outfit.jpg").read_bytes())
    (folder / "broken.jpg").write_bytes((DEMO / "outfit.jpg").read_bytes()[:3000])
    (folder / "notes.txt").write_text("not a photo")
    return folder


def _check(summary, out: Path) -> None:
    rows = {r["photo"]: r for r in summary.rows}
    assert list(rows) == ["a.png", "b.JPG", "broken.jpg"]  # the folder's order, the text file left out
    assert summary.ok == 2 and summary.failed == 1
    for name in ("a.png", "b.JPG"):
        r = rows[name]
        assert r["status"] == "ok" and r["garments"] == len(r["classes"]) >= 1, r
        assert {"pose", "segment", "predict"} <= set(r["stage_seconds"]) and r["seconds"] > 0
        assert r["cpu_seconds"] > 0 and r["peak_rss_mb"] > 50
        assert (out / r["folder"] / "pattern.json").is_file() and (out / r["folder"] / "run.json").is_file()
    assert rows["broken.jpg"]["status"] == "error" and "not a readable image" in rows["broken.jpg"]["error"]
    data = json.loads((out / "summary.json").read_text())
    assert data["photos"] == 3 and data["ok"] == 2 and data["failed"] == 1 and len(data["rows"]) == 3
    with (out / "summary.csv").open() as f:
        table = list(csv.DictReader(f))
    assert [t["photo"] for t in table] == ["a.png", "b.JPG", "broken.jpg"]
    assert [t["status"] for t in table] == ["ok", "ok", "error"]
    assert float(table[0]["seconds_predict"]) > 0 and table[1]["classes"] == ";".join(rows["b.JPG"]["classes"])


def test_a_folder_runs_to_a_summary_past_a_broken_photo_and_resumes(photos, tmp_path):
    out = tmp_path / "out"
    seen = []
    summary = run_folder(photos, out, FAST, progress=lambda k, n, row: seen.append((k, n, row["photo"])))
    _check(summary, out)
    assert seen == [(1, 3, "a.png"), (2, 3, "b.JPG"), (3, 3, "broken.jpg")]
    assert summary.ran == 3 and summary.skipped == 0
    # one process: the pipeline built for the first photo and kept
    assert [r.get("built_pipeline") for r in summary.rows[:2]] == [True, False]
    done = (out / "a" / "pattern.json").stat().st_mtime_ns
    again = run_folder(photos, out, FAST)  # the finished photos are skipped, the broken one tried again
    assert again.ran == 1 and again.skipped == 2
    _check(again, out)
    assert (out / "a" / "pattern.json").stat().st_mtime_ns == done


def test_local_processes_each_load_the_models_once(photos, tmp_path):
    out = tmp_path / "out"
    summary = run_folder(photos, out, FAST, workers=2)
    _check(summary, out)
    by_worker: dict[int, list[bool]] = {}
    for r in summary.rows:
        if "built_pipeline" in r:
            by_worker.setdefault(r["worker_pid"], []).append(r["built_pipeline"])
    assert all(built.count(True) == 1 for built in by_worker.values()), by_worker


def test_a_local_ray_cluster_of_two_workers(photos, tmp_path):
    pytest.importorskip("ray", reason="ray is not installed (make installs it)")
    out = tmp_path / "out"
    summary = run_folder(photos, out, FAST, workers=2, ray="auto")
    _check(summary, out)
    pids = {r["worker_pid"] for r in summary.rows}
    assert len(pids) <= 2
    built = [r["worker_pid"] for r in summary.rows if r.get("built_pipeline")]
    assert len(built) == len(set(built))  # a Ray worker builds its pipeline once


def test_names_and_clear_errors(tmp_path, capsys):
    from dwnb.cli import main

    assert output_names([Path("x/a.png"), Path("x/a.jpg"), Path("x/b.png")]) == ["a_png", "a_jpg", "b"]
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "readme.md").write_text("no photos")
    assert list_photos(empty) == []
    with pytest.raises(ValueError, match="no photos in it"):
        run_folder(empty, tmp_path / "o", FAST)
    with pytest.raises(ValueError, match="not a folder"):
        list_photos(tmp_path / "missing")
    with pytest.raises(ValueError, match="workers: must be at least 1"):
        run_folder(empty, tmp_path / "o", FAST, workers=0)
    assert main(["run", str(DEMO / "person.png"), "--out", str(tmp_path / "o"), "--workers", "2"]) == 2
    assert "for a folder of photos" in capsys.readouterr().err
    assert main(["run", str(empty), "--out", str(tmp_path / "o")]) == 2
    assert "no photos in it" in capsys.readouterr().err


def test_cli_runs_a_folder_and_exits_1_when_a_photo_failed(photos, tmp_path, capsys):
    from dwnb.cli import main

    out = tmp_path / "out"
    assert main(["run", str(photos), "--out", str(out), "--no-drape", "--no-texture", "--predictor", "retrieval"]) == 1
    captured = capsys.readouterr()
    assert "[3/3] broken.jpg: failed" in captured.err
    assert "3 photos: 2 done, 1 failed" in captured.out and "summary.csv" in captured.out
    (photos / "broken.jpg").unlink()
    assert main(["run", str(photos), "--out", str(out), "--no-drape", "--no-texture", "--predictor", "retrieval"]) == 0
    assert "2 photos: 2 done, 0 failed (2 done before, skipped)" in capsys.readouterr().out
