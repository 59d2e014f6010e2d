"""A random-drape campaign (issue 20, item 4): N drapes of random designs of the 12
garment classes on random anny bodies, each sewn in the T-pose and carried into a
random pose of the library, as the dataset generator makes them, and certified.

    python benchmarks/drape_campaign.py --out ~/dwnb-data/campaign [--cases 120] [--seed 0]
        [--max-edge 6] [--timeout 1800] [--threads N]
    python benchmarks/drape_campaign.py --out ~/dwnb-data/campaign --report

Case k of seed s is fixed by (s, k) alone (``sample_case``): its class (the 12 in
turn), its design (``sample_design`` from the template), its body (``random_shape``)
and its pose (one of ``SAMPLE_POSES``), so a rerun makes the same drapes. The sizing
is the dataset's (``dwnb.dataset.draped``): each design scaled by girth, its
waistbands fitted to the body, one size up at a time when it cannot be sewn on. A
design that cannot be put on its body (a neckline narrower than the neck, trouser legs
narrower than the calves or feet, a hem below the soles: ``dwnb.drape.openings``, a refusal the
dataset makes before any simulation) is drawn again from the case's design generator
(the report counts them): the campaign drapes random wearable designs.

Every case runs in a subprocess of its own (``--case K``): a crash (the process dies)
is told from a DrapeError, and a CPU-time limit (``--timeout``, RLIMIT_CPU: the
campaign runs at low priority beside other work, so wall time says little) is the
hang detector, with four times as long in wall-clock time as a back-stop: the drape's
own caps are all in iterations (Newton iterations per kinematic stage, kinematic
stages per step, sewing, pose-split and settle steps), so a drape that is within them
and still past the limit is a hang, not a slow drape. The outcome is appended to
OUT/results.jsonl and a case already there is skipped on a rerun (resumable).

Each finished drape writes OUT/case_K/garment.obj (the welded garment, metres) and
body.obj (the body in the target pose) and is certified on those files, read back:
by dwnb's exact test (CGAL predicates; open seams' stitch pairs counted as adjacent,
as the drape's own report does) and by ipctk 1.6.1 (``has_intersections`` on the
garment and the body as one mesh: garment against itself and against the body), and
for NaN. ``--report`` prints the counts by class and by reason in markdown.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import signal
import subprocess
import sys
import time
import traceback
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

# Campaign settings: the dataset worker's (dwnb.dataset.draped.DEFAULTS: iteration caps,
# tolerances, springs) at a coarser mesh so 100+ drapes fit in an evening on two cores.
SETTINGS: dict[str, Any] = {"max_edge": 6.0}

# DrapeError messages -> reason class (first match wins); the message itself is kept too
REASONS = (
    ("too small", r"too small for the body"),
    ("pre-pass", r"pre-pass"),
    ("placed garments intersect", r"placed garments intersect"),
    ("barrier cannot start", r"cannot start the barrier solve"),
    ("seams do not close", r"stitch gap is still"),
    ("weld blocked", r"welding it is blocked"),
    ("sewn garment intersects", r"sewn garment .*intersects"),
    ("posed garment intersects", r"the garment intersects \("),
    ("body crosses itself", r"body crosses itself"),
    ("pose blocked (kinematic stages)", r"could not reach their targets in \d+ CCD-safe stages"),
    ("solver step failed", r"the solver could not take"),
    ("Newton did not converge", r"Newton did not converge"),
)


@dataclass(frozen=True)
class Case:
    """One drape of the campaign: what ``sample_case`` draws for (seed, index)."""

    seed: int
    index: int
    garment_class: str
    design_seed: list[int]
    shape: dict[str, float]
    pose: str


def sample_case(seed: int, index: int) -> Case:
    """Case ``index`` of campaign ``seed``: the classes in turn (index mod 12), the
    design, body and pose each from their own generator seeded by (seed, index)."""
    from dwnb.dataset.draped import random_shape
    from dwnb.dataset.poses import SAMPLE_POSES
    from dwnb.pattern.templates import TEMPLATE_CLASSES

    classes = list(TEMPLATE_CLASSES)
    cls = classes[index % len(classes)]
    shape = random_shape(np.random.default_rng([seed, index, 1]))
    pose = str(np.random.default_rng([seed, index, 2]).choice(list(SAMPLE_POSES)))
    return Case(seed, index, cls, [seed, index, 0], {k: round(float(v), 6) for k, v in shape.to_dict().items()},
                pose)


def reason_of(exc: BaseException) -> str:
    """The reason class of a drape's failure: a DrapeError's by its message (REASONS),
    else "bug: <exception type>" (an exception a drape should not raise)."""
    from dwnb.drape import DrapeError

    if isinstance(exc, DrapeError):
        return _reason_of_message(str(exc))
    return f"bug: {type(exc).__name__}"


def _reason_of_message(msg: str) -> str:
    """The reason class of a DrapeError's message (REASONS), else "DrapeError (other)"."""
    return next((name for name, pattern in REASONS if re.search(pattern, msg)), "DrapeError (other)")


def _config(max_edge: float):
    from dwnb.dataset.draped import _drape_config

    return _drape_config({**SETTINGS, "max_edge": max_edge})


def _design(case: Case, shape=None, row: dict | None = None, max_redraws: int = 10):
    """The case's design: drawn from its template by the case's design generator; with
    ``shape``, drawn again (the same generator, so the case stays fixed by (seed, index))
    while it cannot be put on that body at its openings (``opening_problems`` of the
    pattern sized as ``_drape_sized`` sizes it first: a neckline narrower than the neck,
    trouser legs narrower than the calves, a hem below the soles). The refused draws go into ``row["redrawn"]``."""
    from dwnb.body import make_body, named_pose
    from dwnb.dataset.draped import _fit_scale
    from dwnb.drape import fit_waistbands
    from dwnb.drape.openings import wear_problems
    from dwnb.pattern.kinds import kind_of_class
    from dwnb.pattern.templates import load_template, sample_design

    template, rng = load_template(case.garment_class), np.random.default_rng(case.design_seed)
    t_body = make_body(shape, named_pose("t_pose")) if shape is not None else None
    for _ in range(max_redraws + 1):
        design = sample_design(template, rng)
        design.pattern.name = f"campaign_{case.seed}_{case.index}_{case.garment_class}"
        if t_body is None:
            return design
        q = design.pattern.scaled(_fit_scale(shape, kind_of_class(case.garment_class)))
        sized = fit_waistbands(q, t_body)[0]
        problems = wear_problems(sized, t_body)
        if not problems:
            return design
        if row is not None:
            row.setdefault("redrawn", []).append("; ".join(problems))
    return design  # drawn max_redraws times in vain: draped as it is (and it fails, with its reason)


def _drape_sized(pattern, shape, t_body, config, max_edge: float, row: dict, first: int = 0):
    """The dataset's sizing: the design scaled by girth, its waistbands fitted, one size
    up at a time (SIZE_UPS, from SIZE_UPS[first]) while the T-pose drape fails; the last
    failure is raised. Returns (the T-pose drape, the index of its size in SIZE_UPS)."""
    from dwnb.dataset.draped import SIZE_UPS, _fit_scale
    from dwnb.drape import DrapeError, drape, fit_waistbands
    from dwnb.mesh.garment import mesh_pattern
    from dwnb.pattern.kinds import kind_of_class

    base = _fit_scale(shape, kind_of_class(row["class"]))
    row["girth_scale"] = round(base, 5)
    row.setdefault("size_attempts", [])
    for i in range(first, len(SIZE_UPS)):
        up = SIZE_UPS[i]
        q = pattern.scaled(base * up) if abs(base * up - 1) > 1e-9 else pattern.copy()
        q.name = pattern.name
        q, band = fit_waistbands(q, t_body)
        q.name = pattern.name
        garment = mesh_pattern(q, max_edge=max_edge)
        row.update(size_up=up, waistband_factor=round(band, 5), vertices=garment.num_vertices)
        try:
            return drape(garment, body=t_body, pose=None, config=config, progress=_ProgressLog()), i
        except DrapeError as exc:
            row["size_attempts"].append(f"x{up:g}: {str(exc)[:300]}")
            if i == len(SIZE_UPS) - 1:
                raise
    raise AssertionError("unreachable")


def _drape_and_repose(pattern, shape, pose: str, config, max_edge: float, row: dict):
    """The T-pose drape (``_drape_sized``) carried into ``pose``; a design the body cannot
    carry into the pose (reason "pose blocked": held at its strain limit, too tight to
    move in) is draped one size up and tried again, as one that cannot be sewn on is.
    Returns (the T-pose drape, the posed drape); the last failure is raised."""
    from dwnb.body import make_body, named_pose
    from dwnb.dataset.draped import SIZE_UPS
    from dwnb.drape import DrapeError, repose

    t_body = make_body(shape, named_pose("t_pose"))
    first = 0
    while True:
        row["stage"] = "tpose"
        draped, i = _drape_sized(pattern, shape, t_body, config, max_edge, row, first)
        row["stage"] = "repose"
        try:
            return draped, repose(draped, pose, config=config, progress=_ProgressLog())
        except DrapeError as exc:
            if reason_of(exc) != "pose blocked (kinematic stages)" or i == len(SIZE_UPS) - 1:
                raise
            row.setdefault("pose_size_ups", []).append(f"x{SIZE_UPS[i]:g}: {str(exc)[:300]}")
            first = i + 1


def _write_obj(path: Path, V: np.ndarray, F: np.ndarray) -> None:
    with path.open("w") as f:
        f.write("".join(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in V))
        f.write("".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F))


def read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(V, F) of an OBJ of triangles as ``_write_obj`` writes it (vertex order kept)."""
    V, F = [], []
    for line in path.read_text().splitlines():
        if line.startswith("v "):
            V.append([float(t) for t in line.split()[1:4]])
        elif line.startswith("f "):
            F.append([int(t.split("/")[0]) - 1 for t in line.split()[1:4]])
    return np.array(V, dtype=np.float64).reshape(-1, 3), np.array(F, dtype=np.int64).reshape(-1, 3)


def write_meshes(folder: Path, result) -> None:
    """garment.obj (the garment with its welded seams merged: faces through ``weld``,
    every vertex kept, so indices are the drape's), body.obj and seams.npy (the stitch
    pairs the weld left open, for the exact test's adjacency)."""
    pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(result.garments, result.offsets)])
    weld = result.weld if result.weld is not None else np.arange(len(result.vertices))
    _write_obj(folder / "garment.obj", result.vertices, weld[result.faces])
    BV, BF = result.body.skin
    _write_obj(folder / "body.obj", BV, BF)
    wp = weld[pairs]
    np.save(folder / "seams.npy", wp[wp[:, 0] != wp[:, 1]])


def _sew_shut(V: np.ndarray, F: np.ndarray, seams: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The garment for ipctk with its open seams (stitch pairs the springs hold, not
    welded: at most ``max_open_gap`` apart) joined: each group of stitched vertices
    becomes one vertex at its mean, and faces left with a repeated vertex are dropped.
    ipctk has no notion of a seam: the two sides of an open seam lie within round-off
    of each other along it and would count as touching or crossing; dwnb's own test
    counts a stitch pair as adjacent, as the solver does."""
    if not len(seams):
        return V, F
    parent = np.arange(len(V))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = int(parent[i])
        return i

    for a, b in seams:
        ra, rb = root(int(a)), root(int(b))
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    rep = np.array([root(i) for i in range(len(V))])
    V = V.copy()
    sums = np.zeros_like(V)
    np.add.at(sums, rep, V)
    counts = np.bincount(rep, minlength=len(V))
    joined = counts > 1
    V[joined] = sums[joined] / counts[joined, None]
    V = V[rep]  # every vertex of a group at the group's mean, so unused ones stay consistent
    F = rep[F]
    keep = (F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])
    return V, F[keep]


def certify(folder: Path) -> dict:
    """The written meshes read back and tested: NaN, dwnb's exact test (garment against
    itself and the body, open seams' stitch pairs adjacent), ipctk's has_intersections
    and minimum distance (garment, its open seams joined (``_sew_shut``), and body as one
    collision mesh, vertices no face uses dropped, body-body pairs left out)."""
    from dwnb.core.cloth import has_intersections

    GV, GF = read_obj(folder / "garment.obj")
    BV, BF = read_obj(folder / "body.obj")
    seams = np.load(folder / "seams.npy")
    out: dict[str, Any] = {"nan": int((~np.isfinite(GV)).any(axis=1).sum())}
    if out["nan"]:
        return out
    out["dwnb_intersecting"] = bool(has_intersections(GV, GF, [(BV, BF)], seams=seams if len(seams) else None))
    try:
        import ipctk
    except ImportError:
        out["ipctk_intersecting"] = None
        return out
    GV, GF = _sew_shut(GV, GF, seams)
    used = np.unique(GF)
    remap = np.full(len(GV), -1, np.int64)
    remap[used] = np.arange(len(used))
    V = np.concatenate([GV[used], BV])
    F = np.concatenate([remap[GF], BF + len(used)])
    mesh = ipctk.CollisionMesh(V, ipctk.edges(F), F)
    n_garment = len(used)
    # the garment against itself and against the body, not the body against itself (a
    # posed body may touch or cross itself, armpits and hands on hips: not the drape's doing)
    mesh.can_collide = ipctk.make_static_obstacle_filter(n_garment)
    out["ipctk_intersecting"] = bool(ipctk.has_intersections(mesh, V))
    collisions = ipctk.NormalCollisions()
    collisions.build(mesh, V, 0.01)
    out["ipctk_min_distance"] = float(np.sqrt(collisions.compute_minimum_distance(mesh, V))) if len(collisions) \
        else None
    return out


class _ProgressLog:
    """A drape's progress callback that prints its stage and step to the case's log at
    most every ``every`` seconds (what a timed-out case was doing when it was stopped)."""

    def __init__(self, every: float = 10.0) -> None:
        self.every, self.last, self.start = every, 0.0, time.perf_counter()

    def __call__(self, stage: str, step: int, total: int) -> bool:
        now = time.perf_counter()
        if now - self.last >= self.every or step == total:
            self.last = now
            print(f"{now - self.start:8.1f} s  {stage} {step}/{total}", flush=True)
        return True


def run_case(case: Case, folder: Path, max_edge: float) -> dict:
    """One drape: the design sized and sewn in the T-pose, carried into the case's pose
    (``repose``), its meshes written and certified. Returns the results row; failures
    are caught into it (outcome "error" for a DrapeError, "bug" for anything else)."""
    from dwnb.body import Shape
    from dwnb.drape import DrapeError

    folder.mkdir(parents=True, exist_ok=True)
    row: dict[str, Any] = {"index": case.index, "seed": case.seed, "class": case.garment_class,
                           "design_seed": case.design_seed, "shape": case.shape, "pose": case.pose,
                           "max_edge": max_edge}
    t0 = time.perf_counter()
    stage = "design"
    try:
        shape = Shape(**case.shape)
        design = _design(case, shape, row)
        row["design_values"] = design.values
        config = _config(max_edge)
        stage = "drape"
        draped, posed = _drape_and_repose(design.pattern, shape, case.pose, config, max_edge, row)
        row["tpose"] = _report(draped.report)
        row["repose"] = _report(posed.report)
        row["newton_iterations"] = draped.report.newton_iterations + posed.report.newton_iterations
        row["min_distance"] = min(draped.report.min_distance, posed.report.min_distance)
        stage = "certify"
        row.pop("stage", None)
        write_meshes(folder, posed)
        row.update(certify(folder))
        row["outcome"] = "ok"
        if posed.report.intersecting_pairs:  # the drape's own report: a failure to flag, not a success
            row.update(outcome="error", reason="posed garment intersects",
                       error=f"the garment intersects ({posed.report.intersecting_pairs} pairs)")
    except Exception as exc:  # noqa: BLE001 - every failure is the campaign's data
        row.update(outcome="error" if isinstance(exc, DrapeError) else "bug", reason=reason_of(exc),
                   error=f"{type(exc).__name__}: {str(exc)[:500]}", stage=row.get("stage", stage))
        if not isinstance(exc, DrapeError):
            row["traceback"] = traceback.format_exc()[-2000:]
    row["seconds"] = round(time.perf_counter() - t0, 2)
    return row


def _report(r) -> dict:
    return {"frames": r.frames, "newton_iterations": r.newton_iterations, "min_distance": r.min_distance,
            "intersecting_pairs": r.intersecting_pairs, "max_strain": round(r.max_strain, 5),
            "max_stitch_gap": r.max_stitch_gap, "on_body": r.on_body, "vertices": r.vertices,
            "seconds": round(r.wall_time, 2), "notes": list(r.notes)}


def _child(args: argparse.Namespace) -> int:
    """--case K: run case K in this process and write its row to OUT/case_K/row.json."""
    if args.threads:
        from dwnb.core.threads import limit_threads

        limit_threads(args.threads)
    case = sample_case(args.seed, args.case)
    folder = args.out / f"case_{args.case:04d}"
    row = run_case(case, folder, args.max_edge)
    (folder / "row.json").write_text(json.dumps(row) + "\n")
    return 0


def _children_cpu() -> float:
    """CPU seconds of the waited-for child processes so far (one case runs at a time)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _spawn(args: argparse.Namespace, k: int) -> dict:
    """Case k in a subprocess of its own, within the timeout: its row, or a "hang"
    (timeout) or "crash" (the process died without a row) row."""
    folder = args.out / f"case_{k:04d}"
    (folder / "row.json").unlink(missing_ok=True)
    folder.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, __file__, "--out", str(args.out), "--seed", str(args.seed), "--max-edge",
           str(args.max_edge), "--case", str(k)] + (["--threads", str(args.threads)] if args.threads else [])
    t0, c0 = time.perf_counter(), _children_cpu()
    with (folder / "log.txt").open("w") as log:
        cpu = int(args.timeout)
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env={**os.environ, "PYTHONHASHSEED": "0"},
                             preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 30)))
        try:
            rc = p.wait(timeout=4 * args.timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            rc = None
    wall = round(time.perf_counter() - t0, 2)
    if (folder / "row.json").exists():
        row = json.loads((folder / "row.json").read_text())
    else:
        case = sample_case(args.seed, k)
        row = {"index": k, "seed": args.seed, "class": case.garment_class, "design_seed": case.design_seed,
               "shape": case.shape, "pose": case.pose, "max_edge": args.max_edge}
        if rc is None:
            row.update(outcome="hang", reason=f"wall-clock timeout ({4 * args.timeout:g} s)")
        elif rc in (-signal.SIGXCPU, -signal.SIGKILL):
            row.update(outcome="hang", reason=f"CPU-time limit ({args.timeout:g} s)")
        else:
            tail = (folder / "log.txt").read_text()[-500:]
            row.update(outcome="crash", reason=f"exit code {rc}", error=tail)
    row["process_seconds"] = wall
    row["cpu_seconds"] = round(_children_cpu() - c0, 2)
    row["commit"] = _commit()
    return row


def _commit() -> str:
    """The checkout's commit (with "+dirty" for uncommitted changes) a case ran at: a
    campaign resumed across commits says which code made each row."""
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def load_rows(out: Path) -> list[dict]:
    log = out / "results.jsonl"
    return [json.loads(line) for line in log.read_text().splitlines() if line.strip()] if log.exists() else []


def _certified_clean(r: dict) -> bool:
    return r.get("outcome") == "ok" and not r.get("nan") and r.get("dwnb_intersecting") is False \
        and r.get("ipctk_intersecting") is not True


def report(rows: list[dict]) -> str:
    """The campaign's tables in markdown: outcomes by class, failures by reason, the
    certification counts and the time per drape."""
    from dwnb.pattern.templates import TEMPLATE_CLASSES

    lines = ["| class | drapes | ok | DrapeError | bug | hang | crash |", "|---|---:|---:|---:|---:|---:|---:|"]
    by = {c: Counter(r["outcome"] for r in rows if r["class"] == c) for c in TEMPLATE_CLASSES}
    for c, n in by.items():
        lines.append(f"| {c} | {sum(n.values())} | {n['ok']} | {n['error']} | {n['bug']} | {n['hang']} | {n['crash']} |")
    tot = Counter(r["outcome"] for r in rows)
    lines.append(f"| **all** | {len(rows)} | {tot['ok']} | {tot['error']} | {tot['bug']} | {tot['hang']} | "
                 f"{tot['crash']} |")
    fails = [r for r in rows if r["outcome"] != "ok"]
    for r in fails:  # a row written before a reason class was added is classed again by its message
        if r["outcome"] == "error" and str(r.get("error", "")).startswith("DrapeError"):
            r["reason"] = _reason_of_message(r["error"])
    lines += ["", "| reason | count | classes | cases |", "|---|---:|---|---|"]
    for reason, n in Counter(r["reason"] for r in fails).most_common():
        rs = [r for r in fails if r["reason"] == reason]
        classes = ", ".join(f"{c} {m}" for c, m in Counter(r["class"] for r in rs).most_common())
        lines.append(f"| {reason} | {n} | {classes} | {', '.join(str(r['index']) for r in rs)} |")
    ok = [r for r in rows if r["outcome"] == "ok"]
    secs = np.array([r["seconds"] for r in rows]) if rows else np.zeros(1)
    its = [r["newton_iterations"] for r in ok]
    md = [r["ipctk_min_distance"] for r in ok if r.get("ipctk_min_distance") is not None]
    lines += ["",
              f"- drapes {len(rows)}, ok {len(ok)}, failures {len(fails)} "
              f"({100 * len(fails) / max(len(rows), 1):.1f}%), of them DrapeErrors {tot['error']}",
              f"- certified ok drapes: intersecting by dwnb's exact test "
              f"{sum(bool(r.get('dwnb_intersecting')) for r in ok)}, by ipctk "
              f"{sum(bool(r.get('ipctk_intersecting')) for r in ok)}, with NaN {sum(bool(r.get('nan')) for r in ok)}; "
              f"clean {sum(_certified_clean(r) for r in ok)} of {len(ok)}",
              f"- hangs (past the timeout) {tot['hang']}, crashes {tot['crash']}, other exceptions (bugs) {tot['bug']}",
              f"- designs drawn again before the drape, as they could not be put on their body: "
              f"{sum(len(r.get('redrawn', [])) for r in rows)} (cases "
              f"{', '.join(str(r['index']) for r in rows if r.get('redrawn')) or 'none'})",
              f"- seconds per drape: median {np.median(secs):.1f}, mean {secs.mean():.1f}, max {secs.max():.1f}",
              ]
    if ok:
        lines += [f"- vertices per garment: median {int(np.median([r['vertices'] for r in ok]))}, "
                  f"range {min(r['vertices'] for r in ok)}-{max(r['vertices'] for r in ok)}",
                  f"- Newton iterations per drape: median {int(np.median(its))}, max {max(its)}",
                  f"- min distance over the drape (solver): smallest {1000 * min(r['min_distance'] for r in ok):.3f} mm"
                  + (f"; final garment-body/self min distance (ipctk): smallest {1000 * min(md):.3f} mm" if md else "")]
    return "\n".join(lines)


def _recertify(out: Path) -> int:
    """Every finished drape's written meshes certified again (after a change to
    ``certify``), its row updated in results.jsonl."""
    rows = load_rows(out)
    for r in rows:
        folder = out / f"case_{r['index']:04d}"
        if r.get("outcome") == "ok" and (folder / "garment.obj").exists():
            r.update(certify(folder))
    (out / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    print(report(rows))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path.home() / "dwnb-data/campaign")
    ap.add_argument("--cases", type=int, default=120)
    ap.add_argument("--start", type=int, default=0, help="first case index")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-edge", type=float, default=SETTINGS["max_edge"], help="cm")
    ap.add_argument("--timeout", type=float, default=1800.0, help="CPU seconds per drape: past them, a hang")
    ap.add_argument("--threads", type=int, default=0,
                    help="threads per drape (TBB and torch; 0: all cores). One leaves a core to other work, "
                         "and the drape is the same (bit-identical on any thread count)")
    ap.add_argument("--case", type=int, default=None, help=argparse.SUPPRESS)  # the child process
    ap.add_argument("--report", action="store_true", help="print the tables of the results so far")
    ap.add_argument("--recertify", action="store_true", help="certify the finished drapes' meshes again")
    args = ap.parse_args(argv)
    args.out = args.out.expanduser().resolve()
    if args.case is not None:
        return _child(args)
    if args.report:
        print(report(load_rows(args.out)))
        return 0
    if args.recertify:
        return _recertify(args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    done = {(r["seed"], r["index"], r["max_edge"]) for r in load_rows(args.out)}
    for k in range(args.start, args.start + args.cases):
        if (args.seed, k, args.max_edge) in done:
            continue
        row = _spawn(args, k)
        with (args.out / "results.jsonl").open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"case {k:4d} {row['class']:20s} {row['pose']:16s} {row['outcome']:5s} "
              f"{row.get('seconds', row['process_seconds']):7.1f} s  {row.get('vertices', '')} v  "
              f"{row.get('reason', '')} {'' if row['outcome'] != 'ok' else _certified_clean(row)}", flush=True)
    print(report(load_rows(args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
