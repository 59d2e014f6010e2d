"""The long fuzz run (issue 20): pattern JSON and images from the generators of
tests/fuzz, each case in a worker subprocess with a wall-clock timeout and an
address-space limit.

    python benchmarks/fuzz.py --cases 100000 [--seed S] [--out DIR] [--workers N]
    python benchmarks/fuzz.py --replay SEED:INDEX      # one case, in this process

Case ``i`` of seed ``S`` is made from ``random.Random(f"{S}:{i}")``, so any case can
be replayed alone. About 70% of the cases are pattern files (Pattern.load with
validation; a loaded pattern then goes through a random subset of: JSON round
trip, NeuralTailor output, SVG, DXF, PNG, PDF, meshing at 4-8 cm), 30% images
(from_image_bytes, load_image on a file or an object). Each worker process runs
many cases, one at a time; when it dies (a crash, or the memory limit) or runs
past the timeout on a case, that case is counted as a crash or a hang and a new
worker takes over. Counts are printed and written to DIR/fuzz.json (updated as
the run goes; a run with the same seed and DIR resumes where it stopped).

Outcomes: clean (every step ok), rejected (PatternError or ValueError for at
least one step, the expected clear error), failure (the wrong result, or another
exception: a bug), memory (MemoryError under the limit), crash, hang.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import resource
import select
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "fuzz"))

IMAGE_SHARE = 0.3
OUTCOMES = ("clean", "rejected", "failure", "memory", "crash", "hang")


def run_case(seed: int, index: int, workdir: Path) -> dict:
    """Make and run case ``index`` of ``seed``: its kind, outcome and details."""
    from fuzz_cases import FuzzFailure, pick_ops, run_image_case, run_pattern_case
    from fuzz_images import image_case
    from fuzz_patterns import pattern_case

    rng = random.Random(f"{seed}:{index}")
    what = "?"
    try:
        if rng.random() < IMAGE_SHARE:
            case = image_case(rng)
            what = f"image {case.kind} {case.notes}"
            steps = run_image_case(case, workdir)
        else:
            what, text = pattern_case(rng)
            ops = pick_ops(rng)
            what += f" ops={','.join(ops)}"
            steps = run_pattern_case(text, workdir, ops=ops, max_edge=rng.choice([4.0, 6.0, 8.0]))
    except MemoryError:
        return {"outcome": "memory", "what": what}
    except Exception as exc:  # noqa: BLE001 - everything else is what the fuzzer looks for
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        return {"outcome": "failure", "what": what, "error": type(exc).__name__,
                "failure_kind": "wrong result" if isinstance(exc, FuzzFailure) else "exception",
                "message": str(exc)[:500], "at": f"{frame.filename}:{frame.lineno}"}
    bad = [v for v in steps.values() if v != "ok"]
    return {"outcome": "rejected" if bad else "clean", "what": what, "steps": steps}


def worker(seed: int, memory_gib: float) -> None:
    """Read case indices from stdin, one a line; write one JSON result a line."""
    limit = int(memory_gib * 2**30)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    import warnings

    warnings.simplefilter("ignore")
    import dwnb.mesh  # noqa: F401 - imported once, before the first case's clock starts
    import dwnb.pattern.export_pdf  # noqa: F401

    with tempfile.TemporaryDirectory(prefix="dwnb-fuzz-") as tmp:
        for line in sys.stdin:
            index = int(line)
            start = time.perf_counter()
            result = run_case(seed, index, Path(tmp))
            result.update(index=index, seconds=round(time.perf_counter() - start, 3))
            sys.stdout.write(json.dumps(result) + "\n")
            sys.stdout.flush()


class Worker:
    """One worker subprocess and the case it is running."""

    def __init__(self, seed: int, memory_gib: float):
        self.proc = subprocess.Popen(
            [sys.executable, __file__, "--worker", "--seed", str(seed), "--memory-gib", str(memory_gib)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1, cwd=ROOT)
        self.index: int | None = None
        self.started = 0.0

    def send(self, index: int) -> None:
        self.index, self.started = index, time.monotonic()
        assert self.proc.stdin is not None
        self.proc.stdin.write(f"{index}\n")
        self.proc.stdin.flush()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()


def _load_state(path: Path, seed: int) -> dict:
    if path.exists():
        state = json.loads(path.read_text())
        if state.get("seed") == seed:
            return state
    return {"seed": seed, "done": 0, "counts": {k: 0 for k in OUTCOMES}, "steps": {}, "kinds": {},
            "problems": [], "slowest": [], "seconds": 0.0}


def _kind(what: str) -> str:
    """'image valid', 'image damaged', ..., 'shipped mutated', 'random', 'random mutated'."""
    words = what.split(" ")
    if words[0] == "image":
        return " ".join(words[:2])
    return words[0] + (" mutated" if " + " in what else "")


def _record(state: dict, result: dict) -> None:
    outcome = result["outcome"]
    state["counts"][outcome] += 1
    kind = _kind(result.get("what", "?"))
    per_kind = state["kinds"].setdefault(kind, {})
    per_kind[outcome] = per_kind.get(outcome, 0) + 1
    for step, value in result.get("steps", {}).items():
        key = f"{step}:{value}"
        state["steps"][key] = state["steps"].get(key, 0) + 1
    if outcome not in ("clean", "rejected") and len(state["problems"]) < 200:
        state["problems"].append(result)
    slow = state["slowest"]
    slow.append({"index": result["index"], "seconds": result.get("seconds"), "what": result.get("what", "?")[:160]})
    slow.sort(key=lambda r: -(r["seconds"] or 0))
    del slow[10:]


def run(cases: int, seed: int, out: Path, workers: int, timeout: float, memory_gib: float,
        max_seconds: float | None = None) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "fuzz.json"
    state = _load_state(path, seed)
    state.update(cases=cases, timeout_s=timeout, memory_gib=memory_gib, workers=workers)
    started = time.monotonic() - state["seconds"]
    stop_at = None if max_seconds is None else time.monotonic() + max_seconds
    todo = (i for i in range(state["done"], cases) if stop_at is None or time.monotonic() < stop_at)
    pool = [Worker(seed, memory_gib) for _ in range(workers)]
    last_save = time.monotonic()
    for w in pool:
        nxt = next(todo, None)
        if nxt is not None:
            w.send(nxt)
    results: dict[int, dict] = {}
    while any(w.index is not None for w in pool):
        busy = [w for w in pool if w.index is not None]
        ready, _, _ = select.select([w.proc.stdout for w in busy], [], [], 1.0)
        for k, w in enumerate(pool):
            if w.index is None:
                continue
            result = None
            if w.proc.stdout in ready:
                line = w.proc.stdout.readline()
                if line:
                    result = json.loads(line)
                else:  # the worker died on this case
                    code = w.proc.wait()
                    result = {"outcome": "crash", "index": w.index, "returncode": code,
                              "seconds": round(time.monotonic() - w.started, 3)}
            elif time.monotonic() - w.started > timeout:
                result = {"outcome": "hang", "index": w.index, "seconds": round(time.monotonic() - w.started, 3)}
            if result is None:
                continue
            if result["outcome"] in ("crash", "hang", "memory"):
                result.setdefault("what", _describe(seed, result["index"]))
                w.stop()
                pool[k] = w = Worker(seed, memory_gib)
            results[result["index"]] = result
            nxt = next(todo, None)
            if nxt is None:
                w.index = None
            else:
                w.send(nxt)
        while state["done"] in results:  # record in index order, so a resumed run skips exactly these
            _record(state, results.pop(state["done"]))
            state["done"] += 1
        if time.monotonic() - last_save > 30:
            _save(state, path, started)
            last_save = time.monotonic()
            print(f"{state['done']:>7} cases  {_summary(state)}", flush=True)
    for w in pool:
        w.stop()
    _save(state, path, started)
    return state


def _describe(seed: int, index: int) -> str:
    """The case's description, remade here without running it."""
    from fuzz_images import image_case
    from fuzz_patterns import pattern_case

    rng = random.Random(f"{seed}:{index}")
    if rng.random() < IMAGE_SHARE:
        case = image_case(rng)
        return f"image {case.kind} {case.notes}"
    return pattern_case(rng)[0]


def _save(state: dict, path: Path, started: float) -> None:
    state["seconds"] = round(time.monotonic() - started, 1)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(state, indent=1, default=str))
    tmp.replace(path)


def _summary(state: dict) -> str:
    return "  ".join(f"{k} {state['counts'][k]}" for k in OUTCOMES)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "fuzz")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per case before it counts as a hang")
    ap.add_argument("--memory-gib", type=float, default=4.0, help="address-space limit of a worker (RLIMIT_AS)")
    ap.add_argument("--max-seconds", type=float, help="start no new case after this many seconds (resume later)")
    ap.add_argument("--replay", help="SEED:INDEX: run that one case here and print its result")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.seed, args.memory_gib)
        return 0
    if args.replay:
        seed, index = (int(v) for v in args.replay.split(":"))
        with tempfile.TemporaryDirectory() as tmp:
            print(json.dumps(run_case(seed, index, Path(tmp)), indent=1))
        return 0
    state = run(args.cases, args.seed, args.out, max(1, args.workers), args.timeout, args.memory_gib,
                args.max_seconds)
    print(f"{state['done']} cases in {state['seconds']:.0f} s: {_summary(state)}")
    print(f"written to {args.out / 'fuzz.json'}")
    bad = sum(state["counts"][k] for k in ("failure", "memory", "crash", "hang"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
