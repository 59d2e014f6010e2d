"""dwnb's additive CCD against exact arithmetic and against ipctk on degenerate stencils
(issue 20, item 1): the nine families of tests/core/exact_stencils.py (generic, coplanar,
parallel, collinear, coincident, touching, zero motion, zero-length edges, zero-area
triangles), both stencil kinds, sizes 1e-8..1e4 m, offsets up to 1e4 m from the origin.

    python benchmarks/ccd_degenerate.py [--per-family 400] [--seed 0]

For each stencil, dmin is a factor (0, 0.5, 0.9, 1.5, 2, 3) of its sampled closest
approach (floored at four times the round-off of a double-precision distance), and the
time of impact over [0, 1] is asked of dwnb (``_core.cloth.additive_ccd``, eta 0.9),
ipctk 1.6.1's ``AdditiveCCD`` (conservative rescaling 0.9) and its ``TightInclusionCCD``
(tolerance 1e-6, at most 1e5 iterations: past them it answers conservatively). Each answer is judged in exact rational arithmetic, up to the round-off
(exact_stencils.check_toi): NaN; unsafe (the stencil within dmin at or before the
answer); a witness (the exact trajectory within dmin at the closest approach t*, or at
the start) and a false negative (a witness, yet no impact by t*). A false positive is an
impact reported on a stencil that is no witness and that TightInclusionCCD, an
independent method, also finds clear; as for every conservative CCD, it costs a shorter
step, never safety. Prints a markdown table (docs/benchmarks.md keeps the last run).
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "core"))
from exact_stencils import FAMILIES, check_toi, dmin_for, family_cases  # noqa: E402

FACTORS = (0.0, 0.5, 0.9, 1.5, 2.0, 3.0)
OFFSETS = (0.0, 1.0, 1e4)
METHODS = ("dwnb", "ipctk ACCD", "ipctk TI")


def _ipctk_toi(ccd, kind: str, x: np.ndarray, dx: np.ndarray, dmin: float) -> float:
    """The time of impact of an ipctk narrow phase in dwnb's convention (inf: none by 1)."""
    x1 = x + dx
    cols = [p.reshape(3, 1) for p in x] + [p.reshape(3, 1) for p in x1]
    fn = ccd.point_triangle_ccd if kind == "face_vertex" else ccd.edge_edge_ccd
    try:
        hit, toi = fn(*cols, min_distance=dmin, tmax=1.0)
    except (MemoryError, RuntimeError):  # TightInclusionCCD on some huge degenerate stencils: std::bad_alloc
        return float("nan")
    return float(toi) if hit else float("inf")


def run(per_family: int, seed: int) -> dict:
    import ipctk

    from dwnb import _core

    ipctk.set_logger_level(ipctk.LoggerLevel.off)  # "initial distance <= d_min" on every start within dmin

    methods = {
        "dwnb": lambda kind, x, dx, dmin: _core.cloth.additive_ccd(kind, x, dx, dmin, 1.0, 0.9),
        "ipctk ACCD": (lambda ccd: lambda kind, x, dx, dmin: _ipctk_toi(ccd, kind, x, dx, dmin))(
            ipctk.AdditiveCCD(conservative_rescaling=0.9)),
        "ipctk TI": (lambda ccd: lambda kind, x, dx, dmin: _ipctk_toi(ccd, kind, x, dx, dmin))(
            ipctk.TightInclusionCCD(tolerance=1e-6, max_iterations=100_000)),
    }
    rows: dict[tuple[str, str], Counter] = {}
    seconds = Counter()
    for kind in ("face_vertex", "edge_edge"):
        for family in FAMILIES:
            n = Counter()
            rng = np.random.default_rng([seed, 7])
            for i, (x, dx, _) in enumerate(family_cases(kind, family, per_family, seed)):
                direction = rng.normal(size=3)
                x = x + OFFSETS[i % len(OFFSETS)] * direction / np.linalg.norm(direction)
                dmin, t_star = dmin_for(kind, x, dx, FACTORS[i % len(FACTORS)])
                tois = {}
                for name, fn in methods.items():
                    t0 = time.perf_counter()
                    tois[name] = fn(kind, x, dx, dmin)
                    seconds[name] += time.perf_counter() - t0
                n["cases"] += 1
                judged = {name: check_toi(kind, x, dx, dmin, toi, t_star) for name, toi in tois.items()}
                witness = judged["dwnb"]["witness"]
                n["witnesses"] += witness
                clear = not witness and not tois["ipctk TI"] <= 1.0
                n["clear"] += clear
                for name, r in judged.items():
                    n[f"{name} nan"] += r["nan"]
                    n[f"{name} unsafe"] += r["unsafe"]
                    n[f"{name} fn"] += r["false_negative"]
                    n[f"{name} fp"] += clear and tois[name] <= 1.0
            rows[(kind, family)] = n
    return {"rows": rows, "seconds": seconds}


def table(result: dict) -> str:
    rows = result["rows"]
    head = ("| stencils | family | cases | within dmin | NaN d/A/T | unsafe d/A/T | false neg. d/A/T | "
            "clear | false pos. dwnb | ACCD | TI |")
    lines = [head, "|---|---|---:|---:|---|---|---|---:|---:|---:|---:|"]
    total = Counter()
    for (kind, family), n in rows.items():
        total.update(n)
        lines.append(_row(kind, family, n))
    lines.append(_row("**all**", "", total))
    s = result["seconds"]
    calls = total["cases"]
    lines += ["", "time per call: " + ", ".join(f"{m} {1e6 * s[m] / calls:.1f} us" for m in METHODS)]
    return "\n".join(lines)


def _row(kind: str, family: str, n: Counter) -> str:
    trio = lambda what: "/".join(str(n[f"{m} {what}"]) for m in METHODS)  # noqa: E731
    fp = lambda m: f"{n[f'{m} fp']} ({100 * n[f'{m} fp'] / max(n['clear'], 1):.1f}%)"  # noqa: E731
    return (f"| {kind} | {family} | {n['cases']} | {n['witnesses']} | {trio('nan')} | {trio('unsafe')} | "
            f"{trio('fn')} | {n['clear']} | {fp('dwnb')} | {fp('ipctk ACCD')} | {fp('ipctk TI')} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per-family", type=int, default=400, help="stencils per family and kind")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--memory-gib", type=float, default=8.0,
                    help="address-space limit: TightInclusionCCD's interval queue grew past 10 GB on one run")
    args = ap.parse_args(argv)
    limit = int(args.memory_gib * 2**30)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    t0 = time.perf_counter()
    result = run(args.per_family, args.seed)
    print(table(result))
    print(f"\n{sum(n['cases'] for n in result['rows'].values())} stencils in {time.perf_counter() - t0:.0f} s "
          f"(d: dwnb, A: ipctk AdditiveCCD, T: ipctk TightInclusionCCD)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
