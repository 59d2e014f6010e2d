"""Folders of photos: every photo through the pipeline, one output folder each.

``run_folder(photos, out)`` runs every image file of the folder ``photos`` (sorted by
name; ``IMAGE_SUFFIXES``) through ``Pipeline`` as ``dwnb run`` does, into
``out/<name>/`` (the file's stem; where two photos share a stem, its suffix too), and
writes ``out/summary.json`` and ``out/summary.csv``: per photo its status, garments and
classes, seconds per stage, CPU seconds and memory.

- One bad photo never stops the run: its error goes into its row (and its folder's
  ``run.json``), and the next photo starts.
- It resumes: a photo whose folder has a ``run.json`` with status ``ok`` is skipped (its
  row is read back, so the summary always covers the whole folder); failed photos are
  tried again.
- ``workers`` > 1 runs the photos in that many local processes; ``ray`` ("auto" for a
  local cluster of ``workers`` CPUs, or a cluster's address) makes each photo a Ray task.
  Either way a worker builds its pipeline (and loads the models) once and keeps it for
  every photo it runs (``_pipeline``).

A row says which process ran the photo (``worker_pid``) and whether that process built
its pipeline for it (``built_pipeline``: once per worker). Memory: ``peak_rss_mb`` is
the worker process's peak resident memory when the photo is done (``getrusage``): for
the first photo a worker runs, that photo's peak; later, the largest of the photos that
worker has run.
"""
from __future__ import annotations

import csv
import json
import os
import resource
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

__all__ = ["IMAGE_SUFFIXES", "BatchOptions", "BatchSummary", "build_pipeline", "list_photos", "output_names",
           "run_photo", "run_folder", "print_progress"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".webp", ".bmp", ".tif", ".tiff")
CANONICALISERS = ("offline", "gemini", "openai")
RUN_FILE = "run.json"


@dataclass(frozen=True)
class BatchOptions:
    """The pipeline's options as ``dwnb run`` takes them (picklable: sent to the workers).

    canonicaliser  "offline", "gemini" or "openai"
    predictor      "transformer", "retrieval" or None (the pipeline's default)
    model, index   the transformer's folder, the retrieval index (None: the shipped ones)
    """

    canonicaliser: str = "offline"
    max_edge: float = 6.0
    drape: bool = True
    texture: bool = True
    texels_per_cm: float = 5.0
    predictor: str | None = None
    model: str | None = None
    index: str | None = None


@dataclass
class BatchSummary:
    """What ``run_folder`` did: every photo's row (``rows``, in the folder's order) and counts."""

    rows: list[dict]
    ran: int
    skipped: int
    seconds: float

    @property
    def ok(self) -> int:
        return sum(r["status"] == "ok" for r in self.rows)

    @property
    def failed(self) -> int:
        return len(self.rows) - self.ok

    def to_dict(self) -> dict:
        minutes = self.seconds / 60
        return {"photos": len(self.rows), "ok": self.ok, "failed": self.failed, "ran": self.ran,
                "skipped": self.skipped, "seconds": round(self.seconds, 2),
                "photos_per_minute": round(self.ran / minutes, 3) if self.ran and minutes > 0 else None,
                "rows": self.rows}


def list_photos(folder: str | Path) -> list[Path]:
    """The image files directly in ``folder`` (by suffix, any case), sorted by name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder")
    return sorted((p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES),
                  key=lambda p: p.name)


def output_names(photos: list[Path]) -> list[str]:
    """A folder name per photo: its stem, or stem_suffix where stems repeat."""
    stems = [p.stem for p in photos]
    return [p.stem if stems.count(p.stem) == 1 else f"{p.stem}_{p.suffix.lstrip('.').lower()}" for p in photos]


# one pipeline per (worker) process and options: the models load once per worker
_PIPELINES: dict[BatchOptions, Any] = {}


def build_pipeline(options: BatchOptions):
    """The ``Pipeline`` that ``options`` name (what ``dwnb run`` runs)."""
    from dwnb.drape import DrapeConfig
    from dwnb.pipeline import Pipeline
    from dwnb.texture import PhotoTexturer

    return Pipeline(canonicaliser=_canonicaliser(options.canonicaliser), predictor=_predictor(options),
                    drape_config=DrapeConfig(max_edge=options.max_edge, max_settle_steps=15, allow_partial_pose=True),
                    drape=options.drape, texture=options.texture,
                    texturer=PhotoTexturer(texels_per_cm=options.texels_per_cm))


def _canonicaliser(name: str):
    if name not in CANONICALISERS:
        raise ValueError(f"canonicaliser: one of {', '.join(CANONICALISERS)}, got {name!r}")
    if name == "offline":
        return None
    from dwnb.canonicalise import GeminiCanonicaliser, OpenAICanonicaliser

    return GeminiCanonicaliser() if name == "gemini" else OpenAICanonicaliser()


def _predictor(options: BatchOptions):
    """The predict stage the options name (None: the pipeline's default)."""
    name = options.predictor or ("retrieval" if options.index else "transformer" if options.model else None)
    if options.index and name == "transformer":
        raise ValueError("--index: only the retrieval predictor takes an index")
    if options.model and name == "retrieval":
        raise ValueError("--model: only the transformer predictor takes a model folder")
    if name == "retrieval":
        from dwnb.predict.retrieval import RetrievalPredictor

        return RetrievalPredictor(options.index)
    if name == "transformer":
        from dwnb.predict.transformer import TransformerPredictor

        return TransformerPredictor(options.model)
    return None


def _pipeline(options: BatchOptions) -> tuple[Any, bool]:
    """This process's pipeline for ``options`` and whether this call built it."""
    if options in _PIPELINES:
        return _PIPELINES[options], False
    _PIPELINES[options] = build_pipeline(options)
    return _PIPELINES[options], True


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str) + "\n")
    os.replace(tmp, path)  # a run stopped half way never leaves half a file


def run_photo(photo: str | Path, out: str | Path, options: BatchOptions = BatchOptions()) -> dict:
    """One photo into the folder ``out``: its summary row (also written to ``out/run.json``).
    Never raises for the photo's own failures: they are the row's ``error``."""
    photo, out = Path(photo), Path(out)
    t0, c0 = time.perf_counter(), time.process_time()
    row: dict[str, Any] = {"photo": photo.name, "folder": out.name}
    try:
        pipe, row["built_pipeline"] = _pipeline(options)
        result = pipe.run(photo)
        out.mkdir(parents=True, exist_ok=True)
        result.save(out)
        row.update(status="ok", garments=len(result.garments),
                   classes=[g.prediction.garment_class for g in result.garments],
                   stage_seconds={k: round(v, 3) for k, v in result.seconds.items()},
                   warnings={k: str(v) for k, v in result.errors.items()})
    except Exception as exc:  # one bad photo must not stop the folder
        row.update(status="error", error=f"{type(exc).__name__}: {exc}", garments=0, classes=[])
    row["seconds"] = round(time.perf_counter() - t0, 3)
    row["cpu_seconds"] = round(time.process_time() - c0, 3)
    row["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    row["worker_pid"] = os.getpid()
    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / RUN_FILE, row)
    return row


def _done_row(folder: Path) -> dict | None:
    """The row of a photo finished before (status ok), else None."""
    try:
        row = json.loads((folder / RUN_FILE).read_text())
    except (OSError, ValueError):
        return None
    return row if isinstance(row, dict) and row.get("status") == "ok" else None


def run_folder(photos: str | Path, out: str | Path, options: BatchOptions = BatchOptions(), workers: int = 1,
               ray: str | None = None, progress: Callable[[int, int, dict], None] | None = None) -> BatchSummary:
    """Every photo of the folder ``photos`` into ``out`` (see the module docstring);
    ``progress(done, total, row)`` after each photo. Returns the summary, also written to
    ``out/summary.json`` and ``out/summary.csv``."""
    if workers < 1:
        raise ValueError(f"workers: must be at least 1, got {workers}")
    files = list_photos(photos)
    if not files:
        raise ValueError(f"{photos}: no photos in it (files ending {', '.join(IMAGE_SUFFIXES)})")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    folders = [out / n for n in output_names(files)]
    rows: list[dict | None] = [_done_row(f) for f in folders]
    todo = [i for i, r in enumerate(rows) if r is None]
    skipped = len(files) - len(todo)
    start = time.perf_counter()
    done = skipped

    def finished(i: int, row: dict) -> None:
        nonlocal done
        rows[i] = row
        done += 1
        if progress is not None:
            progress(done, len(files), row)

    jobs = [(i, str(files[i]), str(folders[i])) for i in todo]
    if ray is not None:
        _run_ray(jobs, options, workers, ray, finished)
    elif workers > 1 and len(jobs) > 1:
        _run_processes(jobs, options, workers, finished)
    else:
        for i, photo, folder in jobs:
            finished(i, run_photo(photo, folder, options))
    summary = BatchSummary([r for r in rows if r is not None], len(todo), skipped, time.perf_counter() - start)
    _write_summary(out, summary)
    return summary


def _failed_row(photo: str, folder: str, exc: BaseException) -> dict:
    """The row of a photo whose worker died (a crash the photo's own try could not catch)."""
    return {"photo": Path(photo).name, "folder": Path(folder).name, "status": "error", "garments": 0, "classes": [],
            "error": f"the worker running it died: {type(exc).__name__}: {exc}"}


def _run_processes(jobs, options: BatchOptions, workers: int, finished) -> None:
    # spawn, not fork: the parent may hold TBB, OpenBLAS and torch threads (see
    # dwnb.dataset.generate); a worker keeps its pipeline for every photo it runs
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from dwnb.core.threads import limit_threads, threads_per_worker

    count = min(workers, len(jobs))
    with ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("spawn"),
                             initializer=limit_threads, initargs=(threads_per_worker(count),)) as ex:
        futures = {ex.submit(run_photo, photo, folder, options): (i, photo, folder) for i, photo, folder in jobs}
        for fut in as_completed(futures):
            i, photo, folder = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # BrokenProcessPool: a worker died
                row = _failed_row(photo, folder, exc)
            finished(i, row)


def _run_photo_one_thread(photo: str | Path, out: str | Path, options: BatchOptions) -> dict:
    """A Ray task holds one CPU: the core and torch use one thread in it."""
    from dwnb.core.threads import limit_threads

    limit_threads(1)
    return run_photo(photo, out, options)


def _run_ray(jobs, options: BatchOptions, workers: int, address: str, finished) -> None:
    from dwnb.dataset.generate import ray_session

    with ray_session(address, workers) as ray:
        task = ray.remote(num_cpus=1, max_retries=0)(_run_photo_one_thread)
        pending = {task.remote(photo, folder, options): (i, photo, folder) for i, photo, folder in jobs}
        while pending:
            ref = ray.wait(list(pending), num_returns=1)[0][0]
            i, photo, folder = pending.pop(ref)
            try:
                row = ray.get(ref)
            except Exception as exc:  # the worker process died
                row = _failed_row(photo, folder, exc)
            finished(i, row)


CSV_FIELDS = ("photo", "folder", "status", "garments", "classes", "seconds", "cpu_seconds", "peak_rss_mb", "error")


def _write_summary(out: Path, summary: BatchSummary) -> None:
    _write_json(out / "summary.json", summary.to_dict())
    stages = sorted({k for r in summary.rows for k in r.get("stage_seconds", {})})
    tmp = out / "summary.csv.tmp"
    with tmp.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(list(CSV_FIELDS) + [f"seconds_{s}" for s in stages])
        for r in summary.rows:
            cells = [";".join(r.get(k, [])) if k == "classes" else r.get(k, "") for k in CSV_FIELDS]
            w.writerow(cells + [r.get("stage_seconds", {}).get(s, "") for s in stages])
    os.replace(tmp, out / "summary.csv")


def print_progress(done: int, total: int, row: dict) -> None:
    """A ``progress`` for ``run_folder`` that prints one line per photo to stderr."""
    what = (f"ok, {row['garments']} garment{'s' * (row['garments'] != 1)} ({', '.join(row['classes'])})"
            if row["status"] == "ok" else f"failed: {row.get('error', '')}")
    print(f"[{done}/{total}] {row['photo']}: {what}; {row.get('seconds', 0):.1f} s", file=sys.stderr, flush=True)
