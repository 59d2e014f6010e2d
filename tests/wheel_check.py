"""Install a built dwnb wheel with plain pip into a fresh venv outside the source tree
and run dwnb there: `dwnb pattern check`, `dwnb mesh`, a short `dwnb drape` and
`dwnb.Pipeline.default()` (`make wheel-test`; docs/packaging in the README).

    python tests/wheel_check.py dist/dwnb-*.whl [--venv DIR] [--keep]

Checks that dwnb and its extension are imported from the venv (not from the tree) and
that the extension's shared libraries resolve to the wheel's vendored copies
(``dwnb.libs``) and system libraries of the base platform, nothing from a build folder.
Exits non-zero with the failing step.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TREE = Path(__file__).resolve().parents[1]
NO_DEPS = ["mediapipe==0.10.14"]  # the Makefile's, and the README's second pip command


def step(name: str, cmd: list[str], cwd: Path, timeout: float = 1800) -> str:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    took = time.perf_counter() - t0
    if p.returncode != 0:
        sys.stderr.write(p.stdout[-4000:] + p.stderr[-4000:])
        raise SystemExit(f"wheel check: {name} failed (exit {p.returncode}): {' '.join(cmd)}")
    print(f"ok  {name} ({took:.1f} s)", flush=True)
    return p.stdout


PROBE = """
import json, pathlib, subprocess, dwnb, dwnb._core
so = pathlib.Path(dwnb._core.__file__)
ldd = subprocess.run(["ldd", str(so)], capture_output=True, text=True).stdout
print(json.dumps({"dwnb": dwnb.__file__, "core": str(so), "ldd": ldd,
                  "patterns": str(pathlib.Path(dwnb.__file__).parent / "data" / "patterns")}))
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("wheel", type=Path)
    ap.add_argument("--venv", type=Path, default=None, help="where to make the venv (default: a temporary folder)")
    ap.add_argument("--keep", action="store_true", help="keep the venv and the outputs")
    args = ap.parse_args(argv)
    wheel = args.wheel.resolve()
    if not wheel.is_file():
        raise SystemExit(f"wheel check: {wheel}: no such wheel (make wheel builds it)")
    work = Path(tempfile.mkdtemp(prefix="dwnb-wheel-"))
    venv = args.venv.resolve() if args.venv else work / "venv"
    py, dwnb = venv / "bin" / "python", venv / "bin" / "dwnb"
    try:
        step("venv", [sys.executable, "-m", "venv", str(venv)], work)
        pip = [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check"]
        step("pip install the wheel", pip + [str(wheel)], work)
        # mediapipe's own requirements pull jax and another OpenCV: installed without them
        # (dwnb lists what it needs of them), as the README says
        step("pip install --no-deps " + " ".join(NO_DEPS), pip + ["--no-deps"] + NO_DEPS, work)
        info = json.loads(step("import from the venv", [str(py), "-c", PROBE], work))
        for key in ("dwnb", "core"):
            if not info[key].startswith(str(venv)):
                raise SystemExit(f"wheel check: {key} imported from {info[key]}, not from the venv")
        bad = [line.strip() for line in info["ldd"].splitlines()
               if "not found" in line or str(TREE) in line]
        if bad:
            raise SystemExit("wheel check: the extension's libraries do not resolve inside the wheel: " + "; ".join(bad))
        vendored = [line.split()[0] for line in info["ldd"].splitlines() if "dwnb.libs" in line]
        print(f"    the extension links {len(vendored)} vendored libraries: {', '.join(vendored)}")
        spec = Path(info["patterns"]) / "neuraltailor" / "skirts" / "skirt_2_panels.json"
        step("dwnb pattern check", [str(dwnb), "pattern", "check", str(spec)], work)
        step("dwnb mesh", [str(dwnb), "mesh", str(spec), "--max-edge", "4", "--out", str(work / "skirt.obj")], work)
        step("a short dwnb drape", [str(dwnb), "drape", str(spec), "--max-edge", "10", "--pose", "a_pose",
                                    "--settle-steps", "2", "--out", str(work / "drape")], work)
        report = json.loads((work / "drape" / "report.json").read_text())
        if report.get("intersecting_pairs", 1) != 0:
            raise SystemExit(f"wheel check: the drape intersects: {report.get('intersecting_pairs')}")
        step("dwnb.Pipeline.default()", [str(py), "-c", "import dwnb; print(dwnb.Pipeline.default())"], work)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    print(f"wheel check: {wheel.name} installs with pip and runs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
