"""anny's model cache: built once per machine, only the part dwnb needs kept.

The first `anny.Anny()` builds about 800 MB of intermediate data from the
MakeHuman sources (two to four minutes on two cores). Everything after that
loads from one 51 MB file, `v<N>/build_compact_model_data_<hash>.safetensors`.
dwnb builds into `cache_dir()` under a lock, deletes the intermediates, and
points anny at that folder from then on.

`dwnb cache` builds it (a no-op when present); `make` runs it.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["cache_dir", "anny_cache_dir", "anny_cache_present", "clear_anny_cache", "ensure_anny_cache", "import_anny",
           "ANNY_CONFIG", "ANNY_VERSION"]

ANNY_VERSION = "0.6.2"
# The file anny loads after its first build; everything else in its cache is an intermediate.
_KEEP_PATTERN = "v*/build_compact_model_data_*.safetensors"
# Arguments of anny.Anny; part of anny's cache key except skinning_method. Dense
# linear blend skinning in torch: no warp kernels compiled (and cached) at run time.
ANNY_CONFIG = dict(skinning_method="lbs")


def import_anny():
    try:
        import anny  # noqa: F401
        import anny.paths  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        raise RuntimeError(f"the body model needs anny and torch: pip install anny=={ANNY_VERSION} torch==2.13.0 "
                           f"({exc})") from exc
    import anny

    return anny


def cache_dir() -> Path:
    """dwnb's cache folder: $DWNB_CACHE_DIR, else $XDG_CACHE_HOME/dwnb, else ~/.cache/dwnb."""
    if os.environ.get("DWNB_CACHE_DIR"):
        return Path(os.environ["DWNB_CACHE_DIR"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser() / "dwnb"


def anny_cache_dir() -> Path:
    """Where anny's compact model data lives: cache_dir() / "anny-<version>"."""
    return cache_dir() / f"anny-{ANNY_VERSION}"


def anny_cache_present() -> bool:
    """True when the compact model data file exists (loading then takes seconds, not minutes)."""
    return any(anny_cache_dir().glob(_KEEP_PATTERN))


@contextlib.contextmanager
def _locked(folder: Path):
    """An exclusive lock on `folder`/.lock, so two processes never build at once."""
    import fcntl

    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _prune(folder: Path) -> None:
    """Deletes anny's intermediate files, keeping the compact model data."""
    keep = set(folder.glob(_KEEP_PATTERN))
    for path in folder.glob("v*/*"):
        if path not in keep and path.is_file():
            path.unlink()


def _check_anny_version() -> None:
    try:
        from importlib.metadata import version

        found = version("anny")
    except Exception as exc:  # PackageNotFoundError
        raise RuntimeError(f"the body model needs anny=={ANNY_VERSION}: pip install anny=={ANNY_VERSION}") from exc
    if found != ANNY_VERSION:
        raise RuntimeError(f"dwnb's body model is built for anny=={ANNY_VERSION}, found anny {found}: "
                           f"pip install anny=={ANNY_VERSION}")


def ensure_anny_cache(progress: Callable[[str], object] | None = None) -> Path:
    """Builds anny's compact model data into anny_cache_dir() if it is missing and
    returns that folder. `progress(message)` receives the messages (default: stderr).
    Safe to call from several processes at once: the others wait for the first."""
    _check_anny_version()
    folder = anny_cache_dir()
    if anny_cache_present():
        return folder
    say = progress or (lambda message: print(message, file=sys.stderr, flush=True))
    with _locked(folder):
        if anny_cache_present():  # another process built it while this one waited
            return folder
        say(f"dwnb: building the anny body model cache in {folder} "
            "(once per machine; takes 2-4 minutes and needs about 1 GB of free disk)...")
        start = time.perf_counter()
        _build(folder)
        _prune(folder)
        if not anny_cache_present():
            raise RuntimeError(f"anny's cache build finished but left no compact model data in {folder}")
        size = sum(p.stat().st_size for p in folder.glob(_KEEP_PATTERN)) / 1e6
        say(f"dwnb: anny cache ready ({size:.0f} MB kept) after {time.perf_counter() - start:.0f} s")
    return folder


def _build(folder: Path) -> None:
    anny = import_anny()
    previous = anny.paths.get_anny_cache_path()
    anny.paths.set_anny_cache_path(folder)
    try:
        anny.Anny(**ANNY_CONFIG)
    finally:
        anny.paths.set_anny_cache_path(previous)


def clear_anny_cache() -> None:
    """Deletes anny_cache_dir() (the next body build takes minutes again)."""
    shutil.rmtree(anny_cache_dir(), ignore_errors=True)
