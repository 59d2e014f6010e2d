"""``dwnb.drape``: sew a pattern around a body and drape it as the body moves.

The stages, as DressWild describes them (after Dress-1-to-3):

1. mesh the pattern (if a Pattern is given) and place its garment on the body in
   the pattern's design pose (``placement``);
2. push it out of the body with position-based dynamics (``prepass``);
3. sew: the solver's zero-rest-length springs pull every stitch pair together
   until the largest gap is under ``sew_gap`` (1 mm), intersection-free throughout;
   several garments are fitted one after another from the bottom layer up, each
   against the body and the layers already fitted;
4. shrink the rest shape of lower garments' waist triangles (``waist``);
5. move the body from the design pose to the target pose over ``pose_seconds``
   (joint rotations slerped), the body a kinematic obstacle, then settle until the
   fastest vertex is slower than ``settle_speed``.

Everything is in metres; the result's report says whether it stayed intersection
free (an exact test), how close the cloth got to the body, the largest strain
and stitch gap, and whether the garment is still on the body.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from dwnb.core.cloth import ClothMaterial, ClothSolver, SolverSettings, has_intersections, skin_carry
from dwnb.mesh.garment import Garment, mesh_pattern
from dwnb.pattern import Pattern
from dwnb.mesh.topology import weld_map
from dwnb.drape.placement import design_pose, garment_kind, placement_offset
from dwnb.pattern.kinds import LOWER
from dwnb.units import CM
from dwnb.drape.prepass import free_faces, push_out_of_body, separate_panels
from dwnb.drape.waist import shrink_rest_shape, waist_triangles
from dwnb.errors import Cancelled
from dwnb.stages import DrapeReport, DrapeResult

__all__ = ["DrapeCancelled", "DrapeConfig", "DrapeReport", "DrapeResult", "DrapeError", "drape", "repose"]


class DrapeError(RuntimeError):
    """Draping could not be done as asked (the message says which stage and why)."""


class DrapeCancelled(DrapeError, Cancelled):
    """A drape's progress callback returned False (a Cancelled of stage "drape")."""

    def __init__(self, message: str):
        Cancelled.__init__(self, "drape", message)


@dataclass(frozen=True)
class DrapeConfig:
    """Settings of a drape, with the reasons for their defaults.

    max_edge       cm, meshing resolution when a Pattern is given (2 cm: ~2-5k vertices a garment)
    clearance      m, gap the pre-pass leaves between cloth and body (above the barrier's reach)
    sew_gap        m, a seam counts as sewn when every stitch pair is closer than this
    max_sew_steps  sewing steps before giving up (each step is dt long)
    weld_gap       m, when the springs stop closing the seams (no 2% progress in 5 steps) and
                   every gap is below this, the stitch pairs are welded (merged at their
                   mean) if that leaves the garment intersection-free and within the
                   strain limit; coarse corners where four panels meet (armpits, crotch)
                   otherwise stay a few mm open against the strain limit
    max_open_gap   m, the largest gap seams left to the springs (welding blocked) may keep
    allow_partial_pose  keep the garment where it got when the solver cannot carry it all
                   the way to the target pose (the notes say how far), instead of an error
    max_pose_split a pose step the solver cannot take is taken as two half steps, each of
                   them likewise, down to this many levels (2: quarter steps)
    pose_seconds   s, how long the body takes from the design pose to the target pose
    settle_speed   m/s, the drape is at rest when no vertex moves faster
    max_settle_steps
    waist_band     m, lower garments: triangles this far below the waist line grip
    waist_factor   rest-shape scale of those triangles (0.95: 5% tighter, inside the strain limit)
    keep_frames    keep every step's positions in the result
    """

    max_edge: float = 2.0
    clearance: float = 0.004
    sew_gap: float = 1e-3
    max_sew_steps: int = 60
    weld_gap: float = 0.01
    max_open_gap: float = 2e-3
    allow_partial_pose: bool = False
    max_pose_split: int = 2
    pose_seconds: float = 1.0
    settle_speed: float = 0.01
    max_settle_steps: int = 50
    waist_band: float = 0.04
    waist_factor: float = 0.95
    keep_frames: bool = False
    material: ClothMaterial = field(default_factory=ClothMaterial)
    # Stitch springs 20x Codim-IPC's 1000 N/m: at 1 N/mm the corners where three or four
    # panels meet (armpits, shoulder points) stayed 5-9 mm open against the strain limit
    # on a tee meshed at 8 cm; at 20 N/mm they close to under 2 mm and are then welded.
    settings: SolverSettings = field(default_factory=lambda: SolverSettings(spring_stiffness=2e4))


def _as_garments(item, max_edge) -> list[Garment]:
    items = list(item) if isinstance(item, (list, tuple)) else [item]
    if not items:
        raise ValueError("pattern_or_garment: nothing to drape")
    out = []
    for it in items:
        if isinstance(it, Pattern):
            out.append(mesh_pattern(it, max_edge=max_edge))
        elif isinstance(it, Garment):
            out.append(it)
        else:
            raise TypeError(f"pattern_or_garment: expected a Pattern or a Garment, got {type(it).__name__}")
    return out


def _stitch_gap(x: np.ndarray, pairs: np.ndarray) -> float:
    return float(np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1).max()) if len(pairs) else 0.0


def drape(pattern_or_garment, body=None, pose="walking", config: DrapeConfig = DrapeConfig(),
          progress: Callable[[str, int, int], object] | None = None) -> DrapeResult:
    """Sew and drape one garment (a Pattern or a Garment) or several (a list, fitted
    bottom layer first) on ``body`` (default: dwnb's default body), moving it from
    the garments' design pose to ``pose`` (a name, a Pose, or None to stay).

    progress(stage, step, total) is called as it goes ('sew', 'pose', 'settle');
    returning False cancels (DrapeError). Raises ValueError/TypeError for bad
    input and DrapeError when a stage cannot finish.
    """
    from dwnb.body import make_body, named_pose

    start = time.perf_counter()
    seconds: dict[str, float] = {}
    garments = _as_garments(pattern_or_garment, config.max_edge)
    shape = None if body is None else body.shape
    source = garments[0].pattern
    design = design_pose(source)
    design_body = make_body(shape, design)
    if pose is None:
        target_pose = design_body.pose if body is None else body.pose
    else:
        target_pose = named_pose(pose) if isinstance(pose, str) else pose

    # 1-2. place each garment and free it from the body
    t0 = time.perf_counter()
    placed = []
    kinds = []
    BV, BF = design_body.skin
    for g in garments:
        offset, kind = placement_offset(g.pattern, g.vertices, design_body)
        try:
            x = separate_panels(g.vertices + offset, g.faces, g.face_panel)
            x, _ = push_out_of_body(x, g.faces, BV, BF, clearance=config.clearance)
            x = free_faces(x, g.faces, BV, BF, clearance=config.clearance)
        except RuntimeError as exc:
            raise DrapeError(f"pre-pass of {g.pattern.name!r}: {exc}") from None
        placed.append(x)
        kinds.append(kind)
    seconds["place_and_prepass"] = time.perf_counter() - t0

    # layer order: lowest garment first
    order = sorted(range(len(garments)), key=lambda i: float(placed[i][:, 1].min()))
    garments = [garments[i] for i in order]
    placed = [placed[i] for i in order]
    kinds = [kinds[i] for i in order]
    offsets, face_offsets, total, total_faces = [], [], 0, 0
    for g in garments:
        offsets.append(total)
        face_offsets.append(total_faces)
        total += g.num_vertices
        total_faces += len(g.faces)
    X = np.concatenate(placed)
    F = np.concatenate([g.faces + o for g, o in zip(garments, offsets)])
    pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(garments, offsets)])
    rest = np.concatenate([g.rest_positions for g in garments])
    if has_intersections(X, F, [(BV, BF)]):
        raise DrapeError("the placed garments intersect each other or the body after the pre-pass")

    frames: list[np.ndarray] = []
    steps = 0
    iterations = 0
    min_dist = math.inf
    max_strain = 0.0

    def record(figures, x):
        nonlocal steps, iterations, min_dist, max_strain
        steps += 1
        iterations += figures.newton_iterations
        min_dist = min(min_dist, figures.min_distance)
        max_strain = max(max_strain, figures.max_strain)
        if config.keep_frames:
            frames.append(x.copy())

    def tick(stage, step, total_steps):
        if progress is not None and progress(stage, step, total_steps) is False:
            raise DrapeCancelled(f"cancelled during {stage}")

    # 3. sew, layer by layer: earlier (lower) layers are fitted first and then held
    t0 = time.perf_counter()
    done_layers = []
    welded_pairs = [np.zeros((0, 2), dtype=np.int64)]
    notes = []
    for li, (g, o) in enumerate(zip(garments, offsets)):
        sl = slice(o, o + g.num_vertices)
        obstacles = [(BV, BF)] + [(X[s], F_local) for s, F_local in done_layers]
        stretch = _max_stretch(X[sl], g.faces, g.rest_positions)
        if stretch >= config.material.strain_limit:
            raise DrapeError(f"pre-pass of {g.pattern.name!r}: freeing the garment from the body stretched it to "
                             f"{stretch:.3f}, beyond the strain limit {config.material.strain_limit:g} (the garment "
                             "is too small for the body where it is placed)")
        try:
            solver = ClothSolver(X[sl], g.faces, g.rest_positions, springs=g.stitch_pairs, obstacles=obstacles,
                                 material=config.material, settings=config.settings)
        except ValueError as exc:
            raise DrapeError(f"sewing {g.pattern.name!r}: the pre-passed garment cannot start the barrier solve "
                             f"({exc}): parts of it were pushed onto each other") from None
        history = []
        for step in range(config.max_sew_steps):
            figures = solver.step()
            x = solver.positions
            record(figures, np.concatenate([X[:o], x, X[o + g.num_vertices:]]))
            tick("sew", step + 1, config.max_sew_steps)
            history.append(_stitch_gap(x, g.stitch_pairs))
            if history[-1] < config.sew_gap:
                break
            if len(history) > 5 and history[-1] < config.weld_gap and history[-1] > 0.98 * min(history[-6:-1]):
                break  # the springs have stopped closing it: weld below
            if len(history) > 10 and history[-1] >= config.weld_gap and history[-1] > 0.98 * min(history[-11:-1]):
                break  # stuck open (less than 2% closer in 10 steps): the error below, without waiting
        if history and history[-1] >= config.weld_gap:
            raise DrapeError(f"sewing: the largest stitch gap is still {history[-1] * 1000:.1f} mm after "
                             f"{len(history)} steps (weld_gap {config.weld_gap * 1000:.1f} mm"
                             + ("; it had stopped closing)" if len(history) < config.max_sew_steps else ")"))
        if _weld_layer(solver, g, config, design_body):
            welded_pairs.append(g.stitch_pairs + o)
        else:
            notes.append(f"{g.pattern.name}: seams held by the springs, not welded (welding path blocked; largest "
                         f"gap {_stitch_gap(solver.positions, g.stitch_pairs) * 1000:.2f} mm)")
        X[sl] = solver.positions
        done_layers.append((sl, g.faces))
    gap = _stitch_gap(X, pairs)  # every layer's is under weld_gap (checked as it was sewn)
    if gap >= config.max_open_gap:
        raise DrapeError(f"sewing: the largest stitch gap is {gap * 1000:.1f} mm and welding it is blocked "
                         f"(max_open_gap {config.max_open_gap * 1000:.1f} mm)")
    seconds["sew"] = time.perf_counter() - t0
    weld = weld_map(len(X), np.concatenate(welded_pairs))
    if _intersects(X, F, pairs, BV, BF):
        raise DrapeError(f"sewing: the sewn garment (largest gap {gap * 1000:.1f} mm) intersects itself or the body")
    if len(np.concatenate(welded_pairs)):
        notes.append("seams welded (collision-free) once the springs had closed them")

    # 4. lower garments' waists grip
    for g, o, kind in zip(garments, offsets, kinds):
        if kind == LOWER and config.waist_factor < 1:
            sl = slice(o, o + g.num_vertices)
            welded = weld_map(g.num_vertices, g.stitch_pairs)[g.faces]
            ids = waist_triangles(X[sl], g.faces, band=config.waist_band, welded_faces=welded)
            fs = slice(face_offsets[garments.index(g)], face_offsets[garments.index(g)] + len(g.faces))
            rest[fs] = shrink_rest_shape(rest[fs], ids, config.waist_factor, X[sl], g.faces,
                                         config.material.strain_limit)
            notes.append(f"{g.pattern.name}: {len(ids)} waist triangles shrunk to {config.waist_factor:g}")

    # 5. move the body, then settle (all layers together, self-collision on), on the welded garment
    def sewn_solver(sewn):
        return ClothSolver(sewn.vertices, sewn.faces, rest, springs=sewn.springs(pairs), obstacles=[(BV, BF)],
                           material=config.material, settings=config.settings)

    sewn = _Welded(X, F, weld)
    try:
        solver = sewn_solver(sewn)
    except ValueError as exc:
        # Welding joins the layers' seams into shared vertices; where that leaves two parts
        # of the garment that are not neighbours in the welded mesh closer than the
        # thickness (a corner where four panels meet), the seams stay on their springs.
        notes.append(f"welded seams given back to the springs ({exc})")
        weld = np.arange(len(X))
        sewn = _Welded(X, F, weld)
        solver = sewn_solver(sewn)
    end_body, x_end = _move_and_settle(solver, shape, design_body, target_pose, config, record, tick, seconds,
                                       notes, sewn.expand)
    x_end, weld = _final_weld(solver, sewn, pairs, rest, config, end_body, weld, x_end, notes)

    X = sewn.expand(x_end)
    EV, EF = end_body.skin
    crossing = _intersects(X, F, pairs, EV, EF)
    on_body = _on_body(X, garments, offsets, kinds, end_body)
    report = DrapeReport(
        wall_time=time.perf_counter() - start, frames=steps,
        newton_iterations=iterations, min_distance=float(min_dist), intersecting_pairs=int(crossing),
        max_strain=float(max_strain), max_stitch_gap=float(gap), on_body=on_body,
        stage_seconds={k: round(v, 3) for k, v in seconds.items()}, garments=len(garments), vertices=len(X),
        notes=tuple(notes))
    return DrapeResult(tuple(garments), X, F, tuple(offsets), end_body, design_body, report,
                       np.stack(frames) if config.keep_frames and frames else None, rest, weld)


def _weld_layer(solver, g, config, body=None) -> bool:
    """Closes one layer's last seam gaps (all under max(2 x sew_gap, max_open_gap)) by
    welding (``_weld_target``). Returns False, leaving the seams to the springs, when
    that is blocked."""
    x = solver.positions
    if _stitch_gap(x, g.stitch_pairs) >= max(2 * config.sew_gap, config.max_open_gap):
        return False
    target = _weld_target(solver, x, weld_map(g.num_vertices, g.stitch_pairs), g.faces, g.rest_positions,
                          config, body)
    if target is None:
        return False
    if np.abs(target - x).max() > 0:
        solver.set_state(target, np.zeros_like(target))
    return True


def _weld_target(solver, x, group, faces, rest, config, body=None):
    """Where welding the groups of ``group`` (a weld map) moves the solver's vertices:
    every group to its mean, or else (cloth resting at the thickness on the body, where
    the mean is closer to it) to its member furthest from ``body``; the first whose
    straight path the solver's CCD allows (nothing passes through the body, another
    layer or the garment on the way) and that leaves no triangle beyond the strain
    limit. None when both are blocked."""
    targets = [lambda: _weld_positions(x, group)]
    if body is not None:
        targets.append(lambda: _weld_outward(x, group, body.signed_distance(x)))
    for make in targets:
        target = make()
        if not np.abs(target - x).max() > 0:
            return target
        if _max_stretch(target, faces, rest) >= config.material.strain_limit:
            continue
        if solver.collision_free_step(target - x) < 1.0:
            continue
        return target
    return None


def _final_weld(solver, sewn, pairs, rest, config, body, weld, x, notes):
    """After the move: seams still held by the springs are welded now if they are closed
    (every gap under max_open_gap) and ``_weld_target`` allows it. Returns the
    solver-mesh positions and the weld map (original vertex ids), changed only when it
    welded. The solver is left as it was: it is not stepped again."""
    springs = sewn.springs(pairs)
    if not len(springs) or _stitch_gap(x, springs) >= config.max_open_gap:
        return x, weld
    group = weld_map(len(x), springs)
    target = _weld_target(solver, x, group, sewn.faces, rest, config, body)
    if target is None:
        return x, weld
    notes.append(f"the seams left to the springs were welded after the move (largest gap "
                 f"{_stitch_gap(x, springs) * 1000:.2f} mm)")
    # solver vertex i -> its group's representative, in original vertex ids
    return target, sewn.keep[group[sewn.index]]


def _weld_outward(X, weld, sd) -> np.ndarray:
    """Every vertex of a welded group moved to the group member with the largest signed
    distance ``sd`` to the body."""
    X = np.asarray(X, dtype=np.float64)
    order = np.lexsort((sd, weld))  # by group, then by distance: each group's last is its furthest
    last = np.ones(len(order), bool)
    last[:-1] = weld[order][1:] != weld[order][:-1]
    choice = np.arange(len(X))
    choice[weld[order][last]] = order[last]
    return X[choice[weld]]


def _max_stretch(x, F, rest) -> float:
    """Largest principal stretch over the triangles (deformation of the 2D rest shape)."""
    x = np.asarray(x)[np.asarray(F)]
    ds = np.stack([x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]], axis=2)            # (#F, 3, 2)
    dm = np.stack([rest[:, 1] - rest[:, 0], rest[:, 2] - rest[:, 0]], axis=2)  # (#F, 2, 2)
    Fd = ds @ np.linalg.inv(dm)
    return float(np.sqrt(np.linalg.eigvalsh(np.swapaxes(Fd, 1, 2) @ Fd)[:, -1].max()))


class _Welded:
    """The sewn garment as the solver sees it: each group of welded vertices one vertex."""

    def __init__(self, X, F, weld):
        self.keep, self.index = np.unique(weld, return_inverse=True)
        self.vertices = np.asarray(X)[self.keep]
        self.faces = self.index[np.asarray(F)]

    def expand(self, x):
        return np.asarray(x)[self.index]

    def springs(self, pairs) -> np.ndarray:
        """The stitch pairs that were not welded, in the welded mesh's vertex ids."""
        p = self.index[np.asarray(pairs, dtype=np.int64).reshape(-1, 2)]
        return p[p[:, 0] != p[:, 1]]


def _weld_positions(X, weld) -> np.ndarray:
    """Every vertex of a welded group moved to the group's mean."""
    X = np.asarray(X, dtype=np.float64)
    acc = np.zeros_like(X)
    np.add.at(acc, weld, X)
    count = np.bincount(weld, minlength=len(X))[:, None]
    mean = acc / np.maximum(count, 1)
    return mean[weld]


def _move_and_settle(solver, shape, start_body, target_pose, config, record, tick, seconds, notes,
                     expand=lambda x: x):
    """Moves the body (a kinematic obstacle) from start_body's pose to target_pose over
    config.pose_seconds (no motion when they are the same pose), then steps until the
    fastest vertex is slower than config.settle_speed. Returns the final body and the
    cloth positions that go with it (with config.allow_partial_pose, a step the solver
    cannot take ends the motion there, and the notes say so)."""
    from dwnb.body import interpolate_poses, make_body

    t0 = time.perf_counter()
    dt = config.settings.dt
    moves = target_pose is not None and not np.allclose(target_pose.rotvecs, start_body.pose.rotvecs)
    n_pose = max(1, math.ceil(config.pose_seconds / dt)) if moves else 0
    state = {"body": start_body, "split": 0}

    def advance(t_from, t_to, depth):
        """One solver step from the pose at fraction t_from to t_to; a step the solver
        cannot take (Newton or the kinematic stages give up; the solver is left as it
        was) is taken as two half steps instead, down to config.max_pose_split levels."""
        body_to = make_body(shape, interpolate_poses(start_body.pose, target_pose, t_to))
        # the garment carried along with the skin it lies on, tried where the body's own
        # motion is cut short by CCD (cloth pressed between the body and its inertia)
        body_from = state["body"]
        carry = skin_carry(solver.positions, body_from.skin[0], body_from.skin[1], body_to.skin[0])
        try:
            figures = solver.step(obstacle_vertices=body_to.skin[0], carry=carry)
        except RuntimeError:
            if depth >= config.max_pose_split:
                raise
            state["split"] += 1
            mid = 0.5 * (t_from + t_to)
            advance(t_from, mid, depth + 1)
            advance(mid, t_to, depth + 1)
            return
        state["body"] = body_to
        record(figures, expand(solver.positions))

    last = solver.positions
    for k in range(1, n_pose + 1):
        try:
            advance((k - 1) / n_pose, k / n_pose, 0)
        except RuntimeError as exc:
            if not config.allow_partial_pose:
                raise
            # the state after the last completed step goes with that step's body
            notes.append(f"stopped {k - 1}/{n_pose} of the way to the target pose: {exc}")
            seconds["pose"] = seconds.get("pose", 0.0) + time.perf_counter() - t0
            return state["body"], solver.positions
        last = solver.positions
        tick("pose", k, n_pose)
    end_body = state["body"]
    if state["split"]:
        notes.append(f"{state['split']} pose steps were taken as two half steps")
    seconds["pose"] = seconds.get("pose", 0.0) + time.perf_counter() - t0
    t0 = time.perf_counter()
    settled = False
    figures = None
    for k in range(1, config.max_settle_steps + 1):
        try:
            figures = solver.step()
        except RuntimeError as exc:
            if not config.allow_partial_pose:
                raise
            notes.append(f"settling stopped after {k - 1} steps: {exc}")
            figures = None
            break
        last = solver.positions
        record(figures, expand(last))
        tick("settle", k, config.max_settle_steps)
        if figures.max_speed < config.settle_speed:
            settled = True
            break
    if not settled and figures is not None:
        notes.append(f"not settled after {config.max_settle_steps} steps (last max speed {figures.max_speed:.3f} m/s)")
    seconds["settle"] = seconds.get("settle", 0.0) + time.perf_counter() - t0
    return end_body, last


def repose(result: DrapeResult, pose, config: DrapeConfig = DrapeConfig(),
           progress: Callable[[str, int, int], object] | None = None) -> DrapeResult:
    """Continues a drape: moves ``result``'s body from its pose to ``pose`` (a name or
    a Pose) with the garment on it, by simulation (the body a kinematic obstacle, as in
    drape's stage 5), then settles. Cheaper than draping again: nothing is placed,
    pre-passed or sewn. The report counts only this continuation's work."""
    if result.rest_positions is None:
        raise ValueError("repose: the result carries no rest shape (made by an older dwnb)")
    target_pose = named_pose_of(pose)
    start = time.perf_counter()
    seconds: dict[str, float] = {}
    notes: list[str] = []
    stats = {"steps": 0, "iterations": 0, "min_dist": math.inf, "max_strain": 0.0}
    frames: list[np.ndarray] = []

    def record(figures, x):
        stats["steps"] += 1
        stats["iterations"] += figures.newton_iterations
        stats["min_dist"] = min(stats["min_dist"], figures.min_distance)
        stats["max_strain"] = max(stats["max_strain"], figures.max_strain)
        if config.keep_frames:
            frames.append(x.copy())

    def tick(stage, step, total_steps):
        if progress is not None and progress(stage, step, total_steps) is False:
            raise DrapeCancelled(f"cancelled during {stage}")

    pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(result.garments, result.offsets)])
    BV, BF = result.body.skin
    weld = result.weld if result.weld is not None else weld_map(len(result.vertices), pairs)
    sewn = _Welded(result.vertices, result.faces, weld)
    solver = ClothSolver(sewn.vertices, sewn.faces, result.rest_positions, springs=sewn.springs(pairs),
                         obstacles=[(BV, BF)],
                         material=config.material, settings=config.settings)
    end_body, x_end = _move_and_settle(solver, result.body.shape, result.body, target_pose, config, record, tick,
                                       seconds, notes, sewn.expand)
    x_end, weld = _final_weld(solver, sewn, pairs, result.rest_positions, config, end_body, weld, x_end, notes)
    X = sewn.expand(x_end)
    EV, EF = end_body.skin
    kinds = [garment_kind(g.pattern, float(g.vertices[:, 1].max()) / CM) for g in result.garments]
    report = DrapeReport(
        wall_time=time.perf_counter() - start, frames=stats["steps"], newton_iterations=stats["iterations"],
        min_distance=float(stats["min_dist"]), intersecting_pairs=int(_intersects(X, result.faces, pairs, EV, EF)),
        max_strain=float(stats["max_strain"]), max_stitch_gap=result.report.max_stitch_gap,
        on_body=_on_body(X, result.garments, result.offsets, kinds, end_body),
        stage_seconds={k: round(v, 3) for k, v in seconds.items()}, garments=len(result.garments), vertices=len(X),
        notes=tuple(notes))
    return DrapeResult(result.garments, X, result.faces, result.offsets, end_body, result.design_body, report,
                       np.stack(frames) if config.keep_frames and frames else None, result.rest_positions, weld)


def named_pose_of(pose):
    from dwnb.body import named_pose

    return named_pose(pose) if isinstance(pose, str) else pose


def _intersects(X, F, pairs, BV, BF) -> bool:
    """The exact test on the sewn garment, against itself and the body: faces on the two
    sides of a seam count as adjacent (welded seams share their vertices outright)."""
    return has_intersections(X, F, [(BV, BF)], seams=pairs)


def _on_body(X, garments, offsets, kinds, body, tolerance: float = 0.04) -> bool:
    """Lower garments: their waist line within ``tolerance`` of the skin; upper: their
    top (shoulders) within it."""
    for g, o, kind in zip(garments, offsets, kinds):
        x = X[o:o + g.num_vertices]
        top = x[:, 1] > x[:, 1].max() - 0.02
        d = np.abs(body.signed_distance(x[top]))
        if np.median(d) > tolerance:
            return False
    return True
