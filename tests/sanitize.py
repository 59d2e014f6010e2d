"""`make sanitize`: the C++-facing tests against dwnb._core built with AddressSanitizer and
UndefinedBehaviorSanitizer (docs/reliability.md, Sanitizers).

    python tests/sanitize.py BUILD_DIR [PYTEST_ARGS...]

BUILD_DIR is a CMake build of this tree with -DDWNB_SANITIZE=ON (the Makefile's
build-sanitize/). The editable install is left alone: a shadow package,
BUILD_DIR/shadow/dwnb/, links every entry of dwnb/ but the extension, whose place the
sanitized module takes; pytest then runs with the shadow first on PYTHONPATH, libasan
preloaded (Python is not instrumented, and the ASan run-time must come first), and this
file loaded as a plugin (`-p sanitize`) that takes the editable install's import
redirect out of the way and fails the run unless dwnb._core is the sanitized module.

Only the pytest process itself imports the sanitized module: a child Python process
would get the editable install's. The tests run here start none.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Python and the libraries it loads (NumPy, torch, TBB, Embree, CHOLMOD) are not
# instrumented; the options are the fewest that let it run under ASan:
ASAN_OPTIONS = ":".join([
    "detect_leaks=0",  # CPython, NumPy and torch keep their allocations until exit by design
    "strict_string_checks=1",
    "detect_stack_use_after_return=1",
    "check_initialization_order=1",
])
# a report ends the process at once (exit status 1, the report on stderr): pytest cannot
# swallow it, and an error is never buried under later ones
UBSAN_OPTIONS = "print_stacktrace=1:halt_on_error=1"


def _cache_value(build: Path, name: str) -> str:
    """The value of NAME in BUILD/CMakeCache.txt, whose lines read NAME:TYPE=VALUE."""
    cache = build / "CMakeCache.txt"
    if not cache.is_file():
        raise SystemExit(f"{build} is not a CMake build folder: configure it first (make sanitize)")
    for line in cache.read_text().splitlines():
        if line.startswith(name + ":") and "=" in line:
            return line.split("=", 1)[1]
    raise SystemExit(f"{cache} has no {name}: configure it with -DDWNB_SANITIZE=ON (make sanitize)")


def _shadow(build: Path) -> Path:
    """BUILD/shadow/dwnb: links to dwnb/'s entries, the sanitized extension for _core."""
    modules = sorted((build / "dwnb").glob("_core.*.so"))
    if len(modules) != 1:
        raise SystemExit(f"expected one sanitized _core module in {build}/dwnb, found {modules}")
    shadow = build / "shadow"
    package = shadow / "dwnb"
    package.mkdir(parents=True, exist_ok=True)
    for old in package.iterdir():
        if old.is_symlink():
            old.unlink()
    for entry in (ROOT / "dwnb").iterdir():
        # the editable build's stubs (dwnb/_core/), any extension built in place, bytecode
        if entry.name in ("_core", "__pycache__") or entry.name.startswith("_core."):
            continue
        (package / entry.name).symlink_to(entry)
    (package / modules[0].name).symlink_to(modules[0].resolve())
    return shadow


def main(argv: list[str]) -> int:
    if not argv:
        raise SystemExit(__doc__)
    build = Path(argv[0]).resolve()
    if _cache_value(build, "DWNB_SANITIZE") != "ON":
        raise SystemExit(f"{build} is not configured with -DDWNB_SANITIZE=ON")
    cxx = _cache_value(build, "CMAKE_CXX_COMPILER")
    libasan = subprocess.run([cxx, "-print-file-name=libasan.so"], check=True, capture_output=True,
                             text=True).stdout.strip()
    # libstdc++ preloaded too, after libasan: ASan finds the real __cxa_throw (which it
    # intercepts) only in the libraries loaded when it starts, and Python is C, so without
    # it the first C++ throw ends the process ("CHECK failed: ... real___cxa_throw").
    libstdcxx = subprocess.run([cxx, "-print-file-name=libstdc++.so"], check=True, capture_output=True,
                               text=True).stdout.strip()
    for library in (libasan, libstdcxx):
        if not Path(library).is_file():
            raise SystemExit(f"{cxx} has no {Path(library).name} ({library})")
    preload = " ".join(str(Path(library).resolve()) for library in (libasan, libstdcxx))
    shadow = _shadow(build)
    env = dict(os.environ)
    env.update({
        "LD_PRELOAD": preload,
        "ASAN_OPTIONS": ASAN_OPTIONS,
        "UBSAN_OPTIONS": UBSAN_OPTIONS,
        "PYTHONPATH": os.pathsep.join([str(shadow), str(ROOT / "tests")]),
        "PYTHONPYCACHEPREFIX": str(build / "pycache"),  # no bytecode written into the tree
        "DWNB_SANITIZED_CORE": str(build / "dwnb"),
    })
    # Reports go to stderr, and pytest captures only Python's sys.stderr (--capture=sys),
    # not file descriptor 2: its default fd capture would swallow a report that ends the
    # process. (UBSan's log_path is ignored when it runs inside ASan: a report written
    # to a file was tried first, and UBSan's went nowhere.)
    pytest_args = list(argv[1:])
    if not any(a == "-s" or a.startswith("--capture") for a in pytest_args):
        pytest_args.insert(0, "--capture=sys")
    cmd = [sys.executable, "-m", "pytest", "-p", "sanitize", "-p", "no:cacheprovider", *pytest_args]
    print("LD_PRELOAD=" + preload, "ASAN_OPTIONS=" + ASAN_OPTIONS, "UBSAN_OPTIONS=" + UBSAN_OPTIONS, flush=True)
    status = subprocess.run(cmd, cwd=ROOT, env=env).returncode
    if status < 0:
        print(f"pytest was killed by signal {-status}", file=sys.stderr)
    elif status == 1:
        print("pytest failed: a test failed, or a sanitizer report (above, 'runtime error' or "
              "'ERROR: AddressSanitizer') ended it", file=sys.stderr)
    return status


# ---- the pytest plugin (-p sanitize), in the sanitized process ----

def _drop_editable_redirect() -> None:
    """The editable install puts a finder first on sys.meta_path that sends `dwnb.*` to the
    tree and to its own build of _core, and the tree itself on sys.path (its .pth file), as
    does `python -m` (the working directory, the tree, first): without them `dwnb` comes
    from the shadow. (In the tree, dwnb/_core/ holds only the stubs: imported from there,
    dwnb._core would be an empty namespace package.)"""
    sys.meta_path[:] = [f for f in sys.meta_path if type(f).__name__ != "ScikitBuildRedirectingFinder"]
    sys.path[:] = [p for p in sys.path if Path(p or os.curdir).resolve() != ROOT]
    for name in [m for m in sys.modules if m == "dwnb" or m.startswith("dwnb.")]:
        del sys.modules[name]


# Imported by pytest before any conftest (which may import dwnb) is.
if __name__ != "__main__" and os.environ.get("DWNB_SANITIZED_CORE"):
    _drop_editable_redirect()


def pytest_configure(config) -> None:
    expected = os.environ.get("DWNB_SANITIZED_CORE")
    if expected is None:
        return  # imported some other way: not a sanitized run
    import dwnb._core

    core = Path(dwnb._core.__file__).resolve()
    if core.parent != Path(expected):
        raise RuntimeError(f"dwnb._core is {core}, not the sanitized build in {expected}")
    config._dwnb_sanitized_core = core


def pytest_report_header(config) -> str | None:
    core = getattr(config, "_dwnb_sanitized_core", None)
    return None if core is None else f"dwnb._core (ASan + UBSan): {core}"


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
