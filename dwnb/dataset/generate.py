"""Generating a dataset: many samples, in parallel, resumable, on a process pool or Ray.

Every sample is independent (its randomness comes from (seed, class, index)), so
the work is a map over SampleSpecs. One process, this one, writes the manifest
and index; workers only write inside their own sample folder, DONE last. A
failed sample is retried (``retries`` times) and then recorded in failures.jsonl;
finished samples are skipped on the next run (resume).

``pool``: ``None`` for a local process pool of ``workers`` processes, ``"auto"``
to start a local Ray cluster of ``workers`` CPUs, or the address of an existing
Ray cluster (``ray://host:10001`` or ``host:6379``).
"""
from __future__ import annotations

import contextlib

import json
import os
import time
import traceback
from collections import Counter
from collections.abc import Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from dwnb._version import __version__
from dwnb.pattern.templates import TEMPLATE_CLASSES
from dwnb.dataset.layout import LAYOUT_VERSION, SampleSpec, read_index, sample_dir, write_json
from dwnb.dataset.draped import draped_worker
from dwnb.dataset.workers import pattern_worker

# the sample makers `--worker` names: patterns only, or patterns draped and rendered
WORKERS = {"pattern": pattern_worker, "draped": draped_worker}

__all__ = ["generate", "GenerateReport", "run_spec"]


@dataclass(frozen=True)
class GenerateReport:
    """made: samples made this run; skipped: already done; failed: sample id -> last error."""

    made: int
    skipped: int
    failed: dict = field(default_factory=dict)
    retried: int = 0
    seconds: float = 0.0
    by_class: Counter = field(default_factory=Counter)


def resolve_worker(worker: str):
    """A worker by name (WORKERS) or as 'module:function' (any importable function
    taking (SampleSpec, folder) and returning the sample's metadata)."""
    if worker in WORKERS:
        return WORKERS[worker]
    if ":" in worker:
        import importlib

        module, _, name = worker.partition(":")
        return getattr(importlib.import_module(module), name)
    raise ValueError(f"worker: must be one of {sorted(WORKERS)} or 'module:function', got {worker!r}")


def run_spec(spec: dict, root: str, worker: str) -> dict:
    """Make one sample (in a worker process). Returns its index row or {'error': ...}."""
    spec_obj = SampleSpec(**spec)
    folder = sample_dir(Path(root), spec_obj)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "DONE").unlink(missing_ok=True)
    start = time.perf_counter()
    try:
        meta = resolve_worker(worker)(spec_obj, folder)
    except Exception as exc:  # a sample failing must not stop the others
        return {"sample_id": spec_obj.sample_id, "error": f"{type(exc).__name__}: {exc}",
                "trace": traceback.format_exc(limit=5)}
    meta.update({"sample_id": spec_obj.sample_id, "class": spec_obj.garment_class, "index": spec_obj.index,
                 "seed": spec_obj.seed, "split": spec_obj.split, "worker": worker,
                 "seconds": round(time.perf_counter() - start, 3)})
    write_json(folder / "meta.json", meta)
    (folder / "DONE").write_text("ok\n")
    return {k: meta[k] for k in ("sample_id", "class", "index", "seed", "split", "worker", "seconds")} | {
        "path": str(folder.relative_to(root))}


def _manifest(root: Path, classes, n, views, seed, worker, settings) -> None:
    path = root / "manifest.json"
    runs = []
    if path.is_file():
        old = json.loads(path.read_text())
        if old.get("layout_version") != LAYOUT_VERSION:
            raise ValueError(f"{root}: made with dataset layout {old.get('layout_version')}, this is {LAYOUT_VERSION}")
        runs = old.get("runs", [])
    runs.append({"generator_version": __version__, "seed": seed, "classes": classes, "n": n, "views": views,
                 "worker": worker, "settings": settings, "started": time.strftime("%Y-%m-%dT%H:%M:%S")})
    write_json(path, {"layout_version": LAYOUT_VERSION, "generator": "dwnb", "generator_version": __version__,
                      "splits": {"train": 0.7, "val": 0.2, "test": 0.1}, "runs": runs})


def generate(out: str | Path, classes: str | Iterable[str] = "all", n: int = 1, views: int = 1, seed: int = 0,
             workers: int | None = None, pool: str | None = None, retries: int = 2, worker: str = "pattern",
             settings: dict | None = None, progress: Callable[[int, int, str], None] | None = None,
             retry_failed: bool = False) -> GenerateReport:
    """Make ``n`` designs of each class in ``out`` (see the module doc)."""
    root = Path(out)
    classes = list(TEMPLATE_CLASSES) if classes in ("all", ["all"]) else list(classes)
    unknown = [c for c in classes if c not in TEMPLATE_CLASSES]
    if unknown:
        raise ValueError(f"classes: unknown {unknown} (classes: {', '.join(TEMPLATE_CLASSES)})")
    if worker not in WORKERS and ":" not in worker:
        raise ValueError(f"worker: must be one of {sorted(WORKERS)} or 'module:function', got {worker!r}")
    if n < 1 or views < 1 or retries < 0:
        raise ValueError(f"n, views must be >= 1 and retries >= 0 (got n={n}, views={views}, retries={retries})")
    workers = max(1, workers or os.cpu_count() or 1)
    settings = dict(settings or {})
    root.mkdir(parents=True, exist_ok=True)
    _manifest(root, classes, n, views, seed, worker, settings)

    # design by design across the classes, so that a run stopped early covers every class
    specs = [SampleSpec(c, k, seed, views, settings) for k in range(n) for c in classes]
    todo = [s for s in specs if not (sample_dir(root, s) / "DONE").is_file()]
    if not retry_failed and (root / "failures.jsonl").is_file():
        # samples that failed every retry in an earlier run fail the same way again
        # (generation is deterministic): skip them unless asked to retry
        failed_before = {json.loads(line)["sample_id"] for line in (root / "failures.jsonl").read_text().splitlines()
                         if line.strip()}
        todo = [s for s in todo if s.sample_id not in failed_before]
    skipped = len(specs) - len(todo)
    start = time.perf_counter()
    runner = _run_ray if pool else _run_local

    def record(row: dict) -> None:
        # appended as each sample finishes, so that a run stopped at any point keeps its index
        name = "failures.jsonl" if "error" in row else "index.jsonl"
        line = {"sample_id": row["sample_id"], "error": row["error"]} if "error" in row else row
        with open(root / name, "a") as fh:
            fh.write(json.dumps(line) + "\n")

    rows, failed, retried = runner(todo, root, worker, workers, retries, pool, _Progress(progress, record))
    by_class = Counter(r["class"] for r in rows)
    return GenerateReport(len(rows), skipped, failed, retried, time.perf_counter() - start, by_class)


class _Progress:
    """The caller's progress callback plus the per-sample recorder."""

    def __init__(self, callback, record):
        self.callback, self.record = callback, record

    def __bool__(self) -> bool:
        return self.callback is not None

    def __call__(self, done, total, sample_id):
        self.callback(done, total, sample_id)


def _collect(todo, submit, next_done, retries, progress):
    """Run every spec through ``submit(spec) -> handle``; ``next_done(handles)`` returns
    one finished (handle, row) pair. Failed samples are resubmitted up to ``retries``
    times, then recorded. Returns (rows, failed, retries used)."""
    rows: list[dict] = []
    failed: dict[str, str] = {}
    attempts: Counter[str] = Counter()
    pending = {submit(s): s for s in todo}
    done = 0
    while pending:
        handle, row = next_done(pending)
        spec = pending.pop(handle)
        if "error" in row and attempts[spec.sample_id] < retries:
            attempts[spec.sample_id] += 1
            pending[submit(spec)] = spec
            continue
        done += 1
        if "error" in row:
            failed[spec.sample_id] = row["error"]
        else:
            rows.append(row)
        if isinstance(progress, _Progress):
            progress.record(dict(row, sample_id=spec.sample_id))
        if progress:
            progress(done, len(todo), spec.sample_id)
    return rows, failed, sum(attempts.values())


def _result(get, handle, spec) -> dict:
    try:
        return get(handle)
    except Exception as exc:  # the worker process died (past the executor's own retries)
        return {"sample_id": spec.sample_id, "error": f"{type(exc).__name__}: {exc}"}


def _run_local(todo, root, worker, workers, retries, pool, progress):
    # spawn, not fork: the parent may hold TBB, OpenBLAS and torch threads, and a child
    # forked while one of them holds a lock waits on it forever (seen in the test suite)
    import multiprocessing

    # a fresh process per sample: a long run survives its own memory growth, and one begun
    # before the code was edited never mixes modules imported before and after the edit
    from dwnb.core.threads import limit_threads, threads_per_worker

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                             max_tasks_per_child=1, initializer=limit_threads,
                             initargs=(threads_per_worker(workers),)) as ex:
        def next_done(pending):
            fut = next(iter(wait(pending, return_when=FIRST_COMPLETED)[0]))
            return fut, _result(lambda f: f.result(), fut, pending[fut])

        return _collect(todo, lambda s: ex.submit(run_spec, s.to_dict(), str(root), worker), next_done, retries,
                        progress)


@contextlib.contextmanager
def ray_session(address: str, workers: int):
    """Ray, started for the block ("auto": a local cluster of ``workers`` CPUs, else the
    cluster at ``address``) unless it already runs, and shut down after it if started
    here; yields the ``ray`` module. RuntimeError, with what to install, without Ray."""
    try:
        import ray
    except ImportError:
        raise RuntimeError("--ray needs Ray: pip install 'ray[default]' (or run without --ray for local "
                           "processes)") from None
    started_here = False
    if not ray.is_initialized():
        if address == "auto":
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, configure_logging=False)
        else:
            ray.init(address=address, log_to_driver=False, configure_logging=False)
        started_here = True
    try:
        yield ray
    finally:
        if started_here:
            ray.shutdown()


def _run_spec_one_thread(spec: dict, root: str, worker: str) -> dict:
    """A Ray task holds one CPU: the core and torch use one thread in it."""
    from dwnb.core.threads import limit_threads

    limit_threads(1)
    return run_spec(spec, root, worker)


def _run_ray(todo, root, worker, workers, retries, pool, progress):
    with ray_session(pool, workers) as ray:
        task = ray.remote(num_cpus=1, max_retries=retries)(_run_spec_one_thread)

        def next_done(pending):
            ref = ray.wait(list(pending), num_returns=1)[0][0]
            return ref, _result(ray.get, ref, pending[ref])

        return _collect(todo, lambda s: task.remote(s.to_dict(), str(root), worker), next_done, retries, progress)


def finished_samples(root: str | Path) -> list[dict]:
    """Index rows of the samples whose folder is complete (DONE present)."""
    return [r for r in read_index(root) if (Path(root) / r["path"] / "DONE").is_file()]
