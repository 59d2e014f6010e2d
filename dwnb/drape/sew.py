"""Sewing: each layer's stitch springs close its seams, the seams are welded, and the
welded garment is the mesh the solver carries through the rest of the drape.

``sew_layers`` sews the layers of an outfit bottom first, each against the body and
the layers sewn before it: the solver's zero-rest-length springs pull every stitch
pair together until the largest gap is under ``sew_gap``, or until they stop closing
below ``weld_gap``; then the layer's seams are welded (``_weld_target``: every group
of stitched vertices to its mean, or else to its member furthest from the body, when
the solver's CCD allows the straight path and no triangle ends beyond the strain
limit). Where that is blocked the seams stay on their springs (within
``max_open_gap``) and ``weld_after_move`` tries again once the body has moved.
``start_sewn_solver`` builds the solver over the welded garment (``Welded``).
"""
from __future__ import annotations

from contextlib import contextmanager
from typing import TYPE_CHECKING

import numpy as np

from dwnb.core.cloth import ClothSolver, StepFailed
from dwnb.drape.config import DrapeError
from dwnb.drape.run import intersects
from dwnb.mesh.topology import weld_map

if TYPE_CHECKING:
    from dwnb.drape.run import DrapeRun

__all__ = ["Welded", "sew_layers", "start_sewn_solver", "weld_after_move"]


def sew_layers(run: DrapeRun) -> float:
    """Sews the run's outfit layer by layer, leaving the sewn positions in ``run.x`` and
    the weld map in ``run.weld``. Returns the largest stitch gap as sewn (before the
    last welds). Raises DrapeError when a layer cannot be sewn or the sewn garment
    intersects itself or the body."""
    config, outfit = run.config, run.outfit
    welded_pairs = [np.zeros((0, 2), dtype=np.int64)]
    with run.timed("sew"):
        done_layers: list[tuple[slice, np.ndarray]] = []
        for li, g in enumerate(outfit.garments):
            sl = outfit.vertex_slice(li)
            solver = _layer_solver(run, g, sl, [(run.x[s], F_local) for s, F_local in done_layers])
            _close_seams(run, solver, g, sl)
            if _weld_layer(solver, g, config, run.obstacle):
                welded_pairs.append(g.stitch_pairs + outfit.offsets[li])
            else:
                run.notes.append(f"{g.pattern.name}: seams held by the springs, not welded (welding path blocked; "
                                 f"largest gap {_stitch_gap(solver.positions, g.stitch_pairs) * 1000:.2f} mm)")
            run.x[sl] = solver.positions
            done_layers.append((sl, g.faces))
        gap = _stitch_gap(run.x, outfit.pairs)  # every layer's is under weld_gap (checked as it was sewn)
        if gap >= config.max_open_gap:
            raise DrapeError(f"sewing: the largest stitch gap is {gap * 1000:.1f} mm and welding it is blocked "
                             f"(max_open_gap {config.max_open_gap * 1000:.1f} mm)")
    welded = np.concatenate(welded_pairs)
    run.weld = weld_map(len(run.x), welded)
    if intersects(run.x, outfit.faces, outfit.pairs, *run.obstacle.skin):
        raise DrapeError(f"sewing: the sewn garment (largest gap {gap * 1000:.1f} mm) intersects itself or the body")
    if len(welded):
        run.notes.append("seams welded (collision-free) once the springs had closed them")
    return gap


def _layer_solver(run: DrapeRun, g, sl: slice, done_layers: list) -> ClothSolver:
    """The solver that sews one layer, the body and the layers sewn before it its obstacles."""
    config = run.config
    x = run.x[sl]
    stretch = _max_stretch(x, g.faces, g.rest_positions)
    if stretch >= config.material.strain_limit:
        raise DrapeError(f"pre-pass of {g.pattern.name!r}: freeing the garment from the body stretched it to "
                         f"{stretch:.3f}, beyond the strain limit {config.material.strain_limit:g} (the garment "
                         "is too small for the body where it is placed)")
    try:
        solver = ClothSolver(x, g.faces, g.rest_positions, springs=g.stitch_pairs,
                             obstacles=[run.obstacle.skin] + done_layers, material=config.material,
                             settings=config.settings)
        solver.newton_tolerance = config.intermediate_tolerance
        return solver
    except ValueError as exc:
        raise DrapeError(f"sewing {g.pattern.name!r}: the pre-passed garment cannot start the barrier solve "
                         f"({exc}): parts of it were pushed onto each other") from None


@contextmanager
def without_friction(solver: ClothSolver):
    """``solver.friction`` set to 0 inside the block, restored after it either way (the
    frictionless retries of sewing and pose steps)."""
    mu = solver.friction
    solver.friction = 0.0
    try:
        yield solver
    finally:
        solver.friction = mu


def _sew_step(run: DrapeRun, solver: ClothSolver):
    """One sewing step; where Newton cannot finish it (StepFailed: the solver is left as
    it was), with ``frictionless_retry`` the step once more without friction, friction
    restored either way (sewing is assembly: the panels pulled together need not rub on
    the body; measured 2026-12-22: GarmentCode's shirt x1.04 at 8 cm failed its first
    sewing step in 2 of 8 runs, Newton stalled at a contact 0.1 um above the thickness,
    the outcome varying from run to run with the order of the parallel sums). The
    first failure is raised when the retry fails too."""
    try:
        return solver.step()
    except StepFailed as first:
        if not (run.config.frictionless_retry and solver.friction > 0):
            raise
        try:
            with without_friction(solver):
                figures = solver.step()
        except StepFailed:
            raise first from None
        run.notes.append("a sewing step was taken without friction (Newton could not finish it with friction)")
        return figures


def _close_seams(run: DrapeRun, solver: ClothSolver, g, sl: slice) -> None:
    """Steps the layer's solver until its largest stitch gap is under ``sew_gap``, or the
    springs have stopped closing it (then it is welded, if under ``weld_gap``). Raises
    DrapeError when it is still ``weld_gap`` or more open."""
    config = run.config
    history = []
    for step in range(config.max_sew_steps):
        try:
            figures = _sew_step(run, solver)
        except StepFailed as exc:  # the solver is left as it was; the seams are not closed
            x = solver.positions
            raise DrapeError(f"sewing {g.pattern.name!r}: the solver could not take sewing step {step + 1} "
                             f"(largest stitch gap {_stitch_gap(x, g.stitch_pairs) * 1000:.1f} mm"
                             f"{_widest_seam(x, g)}): {exc}") from exc
        x = solver.positions
        run.record(figures, np.concatenate([run.x[:sl.start], x, run.x[sl.stop:]]))
        run.tick("sew", step + 1, config.max_sew_steps)
        history.append(_stitch_gap(x, g.stitch_pairs))
        if history[-1] < config.sew_gap:
            break
        if len(history) > 5 and history[-1] < config.weld_gap and history[-1] > 0.98 * min(history[-6:-1]):
            break  # the springs have stopped closing it: weld below
        if len(history) > 10 and history[-1] >= config.weld_gap and history[-1] > 0.98 * min(history[-11:-1]):
            break  # stuck open (less than 2% closer in 10 steps): the error below, without waiting
    if history and history[-1] >= config.weld_gap:
        raise DrapeError(f"sewing: the largest stitch gap is still {history[-1] * 1000:.1f} mm"
                         f"{_widest_seam(solver.positions, g)} after {len(history)} steps (weld_gap {config.weld_gap * 1000:.1f} mm"
                         + ("; it had stopped closing)" if len(history) < config.max_sew_steps else ")"))


def start_sewn_solver(run: DrapeRun, fall_back_to_springs: bool = False) -> None:
    """Builds ``run.solver`` over the sewn outfit (``run.x``, welded by ``run.weld``;
    ``run.sewn`` is that mesh), the body its obstacle. With ``fall_back_to_springs``,
    where the welded mesh cannot start the barrier solve the seams are given back to
    the springs (the notes say so); else that ValueError is raised."""
    outfit, config = run.outfit, run.config

    def build():
        run.sewn = Welded(run.x, outfit.faces, run.weld)
        run.solver = ClothSolver(run.sewn.vertices, run.sewn.faces, outfit.rest,
                                 springs=run.sewn.springs(outfit.pairs), obstacles=[run.obstacle.skin],
                                 material=config.material, settings=config.settings)
        # the pose steps are intermediate; settle() restores the strict tolerance
        run.solver.newton_tolerance = config.intermediate_tolerance

    try:
        build()
    except ValueError as exc:
        if not fall_back_to_springs:
            raise
        # Welding joins the layers' seams into shared vertices; where that leaves two parts
        # of the garment that are not neighbours in the welded mesh closer than the
        # thickness (a corner where four panels meet), the seams stay on their springs.
        run.notes.append(f"welded seams given back to the springs ({exc})")
        run.weld = np.arange(len(run.x))
        build()


def weld_after_move(run: DrapeRun) -> None:
    """After the move: seams still held by the springs are welded now if they are closed
    (every gap under max_open_gap) and ``_weld_target`` allows it, against the body where
    it ended. Sets ``run.x`` to the final positions of every vertex and ``run.weld``
    (changed only when it welded). The solver is left as it was: it is not stepped again."""
    solver, sewn, outfit = run.solver, run.sewn, run.outfit
    x = solver.positions
    springs = sewn.springs(outfit.pairs)
    if len(springs) and _stitch_gap(x, springs) < run.config.max_open_gap:
        group = weld_map(len(x), springs)
        target = _weld_target(solver, x, group, sewn.faces, outfit.rest, run.config, run.obstacle)
        if target is not None:
            run.notes.append(f"the seams left to the springs were welded after the move (largest gap "
                             f"{_stitch_gap(x, springs) * 1000:.2f} mm)")
            # solver vertex i -> its group's representative, in original vertex ids
            x, run.weld = target, sewn.keep[group[sewn.index]]
    run.x = sewn.expand(x)


def _widest_seam(x: np.ndarray, g) -> str:
    """Where the largest stitch gap of garment ``g`` at ``x`` is: " (panel:edge to
    panel:edge)", or "" when it has no stitch pairs."""
    pairs = np.asarray(g.stitch_pairs).reshape(-1, 2)
    if not len(pairs):
        return ""
    k = int(np.argmax(np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)))
    st = g.pattern.stitches[int(g.stitch_of_pair[k])]
    return f" ({st.a.panel}:{st.a.edge} to {st.b.panel}:{st.b.edge})"


def _stitch_gap(x: np.ndarray, pairs: np.ndarray) -> float:
    return float(np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1).max()) if len(pairs) else 0.0


def _weld_layer(solver, g, config, obstacle=None) -> bool:
    """Closes one layer's last seam gaps (all under max(2 x sew_gap, max_open_gap)) by
    welding (``_weld_target``). Returns False, leaving the seams to the springs, when
    that is blocked."""
    x = solver.positions
    if _stitch_gap(x, g.stitch_pairs) >= max(2 * config.sew_gap, config.max_open_gap):
        return False
    target = _weld_target(solver, x, weld_map(g.num_vertices, g.stitch_pairs), g.faces, g.rest_positions,
                          config, obstacle)
    if target is None:
        return False
    if np.abs(target - x).max() > 0:
        solver.set_state(target, np.zeros_like(target))
    return True


def _weld_target(solver, x, group, faces, rest, config, obstacle=None):
    """Where welding the groups of ``group`` (a weld map) moves the solver's vertices:
    every group to its mean, or else (cloth resting at the thickness on the body, where
    the mean is closer to it) to its member furthest from the body (``obstacle``, a
    BodyObstacle); the first whose straight path the solver's CCD allows (nothing
    passes through the body, another layer or the garment on the way) and that leaves
    no triangle beyond the strain limit. None when both are blocked."""
    targets = [lambda: _weld_positions(x, group)]
    if obstacle is not None:
        targets.append(lambda: _weld_outward(x, group, obstacle.signed_distance(x)))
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


def _weld_positions(X, weld) -> np.ndarray:
    """Every vertex of a welded group moved to the group's mean."""
    X = np.asarray(X, dtype=np.float64)
    acc = np.zeros_like(X)
    np.add.at(acc, weld, X)
    count = np.bincount(weld, minlength=len(X))[:, None]
    mean = acc / np.maximum(count, 1)
    return mean[weld]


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


class Welded:
    """The sewn garment as the solver sees it: each group of welded vertices one vertex."""

    def __init__(self, X: np.ndarray, F: np.ndarray, weld: np.ndarray) -> None:
        self.keep, self.index = np.unique(weld, return_inverse=True)
        self.vertices = np.asarray(X)[self.keep]
        self.faces = self.index[np.asarray(F)]

    def expand(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x)[self.index]

    def springs(self, pairs: np.ndarray) -> np.ndarray:
        """The stitch pairs that were not welded, in the welded mesh's vertex ids."""
        p = self.index[np.asarray(pairs, dtype=np.int64).reshape(-1, 2)]
        return p[p[:, 0] != p[:, 1]]
