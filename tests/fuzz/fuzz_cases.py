"""Running one fuzz case through dwnb and checking its result, shared by the
hypothesis tests and benchmarks/fuzz.py.

A pattern case must either load (``Pattern.load``, which validates) or raise
PatternError; a loaded pattern must survive the operations asked for (a JSON round
trip that gives back the same pattern, NeuralTailor output, SVG, DXF, PNG and PDF
exports, meshing) with a clean result or PatternError. An image case must decode to
an (H, W, 3) uint8 array of the right size (and colour, where known) or raise a
ValueError whose message starts with what was being read. Anything else is raised
as :class:`FuzzFailure` (or is the unexpected exception itself).
"""
from __future__ import annotations

import contextlib
import json
import random
import signal
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from dwnb.image import MAX_SIDE, MIN_SIDE, from_image_bytes, load_image
from dwnb.pattern import Pattern, PatternError, export_pattern
from dwnb.pattern.formats import parse_pattern_text

from fuzz_images import ImageCase  # tests/fuzz is on sys.path (pytest's rootdir import, benchmarks/fuzz.py)

__all__ = ["FuzzFailure", "PATTERN_OPS", "run_pattern_case", "run_image_case", "pick_ops", "time_limit"]

PATTERN_OPS = ("roundtrip", "neuraltailor", "svg", "dxf", "png", "pdf", "mesh")
# How often a loaded pattern goes through each operation when they are drawn
# (pick_ops): PDF is the slowest (matplotlib, one page per A4 tile), meshing next.
_OP_WEIGHTS = {"roundtrip": 1.0, "neuraltailor": 0.5, "svg": 0.5, "dxf": 0.4, "png": 0.3, "pdf": 0.05, "mesh": 0.4}


class FuzzFailure(AssertionError):
    """A result that is neither clean nor the expected clear error."""


def pick_ops(rng: random.Random) -> list[str]:
    """The operations to run on a loaded pattern, each drawn by its weight."""
    return [op for op in PATTERN_OPS if rng.random() < _OP_WEIGHTS[op]]


def _write(text: str, path: Path) -> Path:
    path.write_bytes(text.encode("utf-8", "surrogatepass"))  # a lone surrogate: invalid UTF-8 on disk
    return path


def _roundtrip(pattern: Pattern, workdir: Path) -> None:
    path = pattern.save(workdir / "roundtrip.json")
    if not Pattern.load(path).isclose(pattern, atol=1e-6):
        raise FuzzFailure("a loaded pattern saved and loaded again is not the same pattern")


def _neuraltailor(pattern: Pattern, workdir: Path) -> None:
    data = pattern.to_dict("neuraltailor")
    Pattern.from_dict(json.loads(json.dumps(data)), name=pattern.name)  # must parse; validity may change


def _mesh(pattern: Pattern, max_edge: float) -> None:
    from dwnb.mesh import mesh_pattern

    garment = mesh_pattern(pattern, max_edge=max_edge)
    if not (np.isfinite(garment.vertices).all() and len(garment.faces) and garment.faces.max() < garment.num_vertices):
        raise FuzzFailure(f"meshing gave a broken mesh: {garment.num_vertices} vertices, {len(garment.faces)} faces")


def run_pattern_case(text: str, workdir: Path, ops: Sequence[str] = PATTERN_OPS, max_edge: float = 6.0,
                     from_text: bool = False) -> dict[str, str]:
    """Load ``text`` (written to ``workdir``, or parsed directly with ``from_text``)
    and run ``ops`` on the pattern if it loads. Returns the outcome of each step:
    "ok" or "PatternError"; raises FuzzFailure or whatever unexpected exception."""
    outcome: dict[str, str] = {}
    try:
        if from_text:
            pattern = Pattern.from_dict(parse_pattern_text(text, "fuzz")).validate()
        else:
            pattern = Pattern.load(_write(text, workdir / "case.json"))
    except PatternError as exc:
        _check_message(exc)
        outcome["load"] = "PatternError"
        return outcome
    outcome["load"] = "ok"
    for op in ops:
        try:
            if op == "roundtrip":
                _roundtrip(pattern, workdir)
            elif op == "neuraltailor":
                _neuraltailor(pattern, workdir)
            elif op in ("svg", "dxf", "png", "pdf"):
                path = export_pattern(pattern, workdir / f"case.{op}", seam_allowance=1.0 if op != "pdf" else None)
                if not path.stat().st_size:
                    raise FuzzFailure(f"the {op} export wrote an empty file")
            elif op == "mesh":
                _mesh(pattern, max_edge)
            else:
                raise ValueError(f"op: unknown operation {op!r} (one of {PATTERN_OPS})")
        except PatternError as exc:
            _check_message(exc)
            outcome[op] = "PatternError"
        else:
            outcome[op] = "ok"
    return outcome


def _check_message(exc: BaseException) -> None:
    text = str(exc)
    if not text.strip():
        raise FuzzFailure(f"{type(exc).__name__} with an empty message")
    if len(text) > 2000:
        raise FuzzFailure(f"{type(exc).__name__} with a {len(text)}-character message (it quotes the input?)")


# --------------------------------------------------------------------------- images
def _check_array(arr: np.ndarray, case: ImageCase, how: str) -> None:
    if not (isinstance(arr, np.ndarray) and arr.dtype == np.uint8 and arr.ndim == 3 and arr.shape[2] == 3):
        raise FuzzFailure(f"{case.kind}: decoded to {type(arr).__name__} {getattr(arr, 'shape', '')} "
                          f"{getattr(arr, 'dtype', '')}, not (H, W, 3) uint8")
    h, w = arr.shape[:2]
    resized = how != "bytes"  # from_image_bytes decodes as it is; load_image checks the size and downscales
    if min(h, w) < (MIN_SIDE if resized else 1) or (resized and max(h, w) > MAX_SIDE):
        raise FuzzFailure(f"{case.kind} {case.notes} ({how}): decoded to {w}x{h}, outside the sizes allowed")
    if case.size is not None:
        cw, ch = case.size
        scale = min(1.0, MAX_SIDE / max(cw, ch)) if resized else 1.0
        want = (max(1, round(cw * scale)), max(1, round(ch * scale)))
        if abs(w - want[0]) > 1 or abs(h - want[1]) > 1:
            raise FuzzFailure(f"{case.kind} {case.notes} ({how}): decoded to {w}x{h}, expected {want[0]}x{want[1]}")
    if case.colour is not None:
        mean = arr.reshape(-1, 3).mean(0)
        if np.abs(mean - np.array(case.colour)).max() > 3:
            raise FuzzFailure(f"{case.kind} {case.notes} ({how}): decoded to mean colour {mean.round(1).tolist()}, "
                              f"expected {case.colour}")


def _too_small(size: tuple[int, int]) -> bool:
    scale = min(1.0, MAX_SIDE / max(size))
    return min(size) < MIN_SIDE or min(max(1, round(s * scale)) for s in size) < MIN_SIDE


def _read(case: ImageCase, how: str, workdir: Path) -> np.ndarray:
    if how == "bytes":
        return from_image_bytes(case.data, "fuzz image")  # type: ignore[arg-type]
    if how == "file":
        path = workdir / "case.img"
        path.write_bytes(case.data)  # type: ignore[arg-type]
        return load_image(path)
    return load_image(case.data)  # type: ignore[arg-type]


def run_image_case(case: ImageCase, workdir: Path) -> dict[str, str]:
    """Read the case every way it can be read (bytes, a file; or the object itself):
    "ok" or "ValueError" for each; raises FuzzFailure for a wrong result or message."""
    outcome: dict[str, str] = {}
    ways = ["object"] if case.source == "object" else ["bytes", "file"]
    prefix = {"bytes": "fuzz image: ", "file": "image: ", "object": "image"}
    for how in ways:
        expect = case.expect
        if how != "bytes" and expect == "ok" and case.size is not None and _too_small(case.size):
            expect = "error"  # load_image refuses images under MIN_SIDE px, before or after downscaling
        try:
            arr = _read(case, how, workdir)
        except ValueError as exc:
            if not str(exc).startswith(prefix[how]):
                raise FuzzFailure(f"{case.kind} {case.notes} ({how}): a ValueError that does not say what it read: "
                                  f"{exc}") from exc
            _check_message(exc)
            if expect == "ok":
                raise FuzzFailure(f"{case.kind} {case.notes} ({how}): should decode, got ValueError: {exc}") from exc
            outcome[how] = "ValueError"
            continue
        if expect == "error":
            raise FuzzFailure(f"{case.kind} {case.notes} ({how}): should fail, decoded to {arr.shape}")
        _check_array(arr, case, how)
        outcome[how] = "ok"
    return outcome


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise FuzzFailure when the body runs longer than ``seconds`` (a hang in Python
    code; C++ code is only stopped by benchmarks/fuzz.py's subprocess timeout)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def expired(signum, frame):
        raise FuzzFailure(f"the case ran for more than {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
