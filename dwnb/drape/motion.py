"""Moving the body and settling: the drape's last solver phases, and all of repose.

``move_body`` slerps the body's joint rotations from its pose to the target pose
over ``pose_seconds``, the skin a kinematic obstacle of the solver: each step moves
the run's ``BodyObstacle`` to the next pose (its scene refitted, not built again)
and hands the solver the cloth's skin carry with it. A step the solver cannot take
(``_solver_could_not_step``) is taken as two half steps, down to ``max_pose_split``
levels. ``settle`` then steps until the fastest vertex is slower than
``settle_speed``. With ``allow_partial_pose`` a step that cannot be taken ends the
motion where it got (the notes say how far) instead of raising.

Both the move and ``dwnb.drape.animate`` (a gait cycle) step the solver along a
``PosePath`` (keyframe poses, slerped between) with ``follow_path``.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from dwnb.body import Body, Pose, Shape
from dwnb.body.smplx_model import SmplxShape
from dwnb.core.cloth import StepFailed
from dwnb.drape.config import DrapeError

if TYPE_CHECKING:
    from dwnb.drape.run import DrapeRun

__all__ = ["PosePath", "follow_path", "move_body", "settle"]


def _solver_could_not_step(exc: BaseException) -> bool:
    """Whether ``exc`` is the solver giving up on a step (StepFailed: Newton or the
    kinematic stages hit their iteration caps; the solver is left as it was), which
    splitting the step or stopping the motion answers, rather than an error of the drape
    itself (DrapeError, a cancel) or of its input."""
    return isinstance(exc, StepFailed)


def move_body(run: DrapeRun, shape: Shape | SmplxShape | None, target_pose: Pose | None) -> bool:
    """Moves the run's body (``run.obstacle``, with ``shape``) from its pose to
    ``target_pose`` over config.pose_seconds, stepping ``run.solver`` with it (no
    motion when they are the same pose). Returns False when, with
    config.allow_partial_pose, a step the solver could not take ended the motion short
    of the target (the obstacle is then the body of the last step taken)."""
    config = run.config
    with run.timed("pose"):
        start = run.obstacle.body
        moves = target_pose is not None and not np.allclose(target_pose.rotvecs, start.pose.rotvecs)
        n_pose = max(1, math.ceil(config.pose_seconds / config.settings.dt)) if moves else 0
        # (the path is used only when it moves)
        path = PosePath(shape, [start.pose, start.pose if target_pose is None else target_pose])
        if not follow_path(run, path, n_pose, "pose", "the target pose"):
            return False
        if run.pose_splits:
            run.notes.append(f"{run.pose_splits} pose steps were taken as two half steps")
        if run.frictionless_steps:
            run.notes.append(f"{run.frictionless_steps} pose steps were taken without friction (the garment held "
                             "at its strain limit against the moving body)")
    return True


def follow_path(run: DrapeRun, path: PosePath, n_steps: int, stage: str, goal: str,
                on_step: Callable[[int], object] | None = None) -> bool:
    """Steps ``run.solver`` with the body moving along ``path`` from t = 0 to 1 in
    ``n_steps`` solver steps of config.settings.dt (each taken as half steps where the
    solver cannot take it whole, ``_advance``), ticking progress as ``stage``; after
    step k (1..n_steps) calls ``on_step(k)``. Returns False when, with
    config.allow_partial_pose, a step the solver could not take ended the motion (the
    notes say how far of the way to ``goal`` it got); other errors are raised."""
    for k in range(1, n_steps + 1):
        try:
            _advance(run, path, (k - 1) / n_steps, k / n_steps, 0)
        except Exception as exc:
            if not _solver_could_not_step(exc):
                raise
            if not run.config.allow_partial_pose:
                raise DrapeError(f"{stage}: the solver could not take step {k}/{n_steps} toward {goal}, not even as "
                                 f"{2 ** run.config.max_pose_split} parts (max_pose_split): {exc}") from exc
            # the state after the last completed step goes with that step's body
            run.notes.append(f"stopped {k - 1}/{n_steps} of the way to {goal}: {exc}")
            return False
        if on_step is not None:
            on_step(k)
        run.tick(stage, k, n_steps)
    return True


class PosePath:
    """The bodies of one shape along a sequence of keyframe poses: between two
    consecutive keyframes every joint's rotation is slerped (``interpolate_poses``).

    shape      the body's shape (None: the default body)
    poses      two or more keyframe poses, the first at t = 0 and the last at t = 1
    times      their t, increasing from 0 to 1 (default: evenly spaced)
    """

    def __init__(self, shape: Shape | SmplxShape | None, poses: Sequence[Pose],
                 times: Sequence[float] | None = None) -> None:
        if len(poses) < 2:
            raise ValueError(f"PosePath: needs two or more keyframe poses, got {len(poses)}")
        t = np.linspace(0.0, 1.0, len(poses)) if times is None else np.asarray(times, dtype=np.float64)
        if t.shape != (len(poses),) or t[0] != 0.0 or t[-1] != 1.0 or np.any(np.diff(t) <= 0):
            raise ValueError(f"PosePath.times: expected {len(poses)} increasing times from 0 to 1, got {t.tolist()}")
        self.shape, self.poses, self.times = shape, list(poses), t

    def pose_at(self, t: float) -> Pose:
        """The pose at ``t`` in [0, 1]."""
        from dwnb.body import interpolate_poses

        i = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.poses) - 2))
        u = (t - self.times[i]) / (self.times[i + 1] - self.times[i])
        return interpolate_poses(self.poses[i], self.poses[i + 1], float(np.clip(u, 0.0, 1.0)))

    def at(self, t: float) -> Body:
        """The body at ``t`` in [0, 1]."""
        from dwnb.body import make_body

        return make_body(self.shape, self.pose_at(t))


def _advance(run: DrapeRun, path: PosePath, t_from: float, t_to: float, depth: int) -> None:
    """One solver step from the pose at fraction t_from to t_to; a step the solver
    cannot take (the solver is left as it was) is taken as two half steps instead, down
    to config.max_pose_split levels, and there, with config.frictionless_retry, once
    more without friction (``_step_frictionless``)."""
    body_to = path.at(t_to)
    body_from = run.obstacle.body
    try:
        figures = _step_to(run, body_to)
    except Exception as exc:
        run.obstacle.move(body_from)
        if not _solver_could_not_step(exc):
            raise
        if depth < run.config.max_pose_split:
            run.pose_splits += 1
            mid = 0.5 * (t_from + t_to)
            _advance(run, path, t_from, mid, depth + 1)
            _advance(run, path, mid, t_to, depth + 1)
            return
        if not (run.config.frictionless_retry and run.solver.friction > 0):
            raise
        figures = _step_frictionless(run, body_to, body_from, exc)
    run.record(figures, run.sewn.expand(run.solver.positions))


def _step_to(run: DrapeRun, body_to: Body):
    """One solver step with the run's body moved to ``body_to``, the garment's skin
    carry with it (tried where the body's own motion is cut short by CCD: cloth pressed
    between the body and its inertia)."""
    carry = run.obstacle.move(body_to, cloth=run.solver.positions)
    return run.solver.step(obstacle_vertices=run.obstacle.vertices, carry=carry)


def _step_frictionless(run: DrapeRun, body_to: Body, body_from: Body, first: BaseException):
    """The step to ``body_to`` once more with friction off, then back on. Lagged friction
    pulls the garment with the skin by up to mu times the contact force at the step's
    start, and a garment held at its strain limit (a tight waist, a narrow hem over a
    striding leg) presses on the body with a force that grows without bound there, so the
    body cannot move under it; without friction it slides. Raises ``first`` (the failure
    with friction) when this fails too; the solver is left as it was."""
    from dwnb.drape.sew import without_friction

    try:
        with without_friction(run.solver):
            figures = _step_to(run, body_to)
    except Exception as exc:
        run.obstacle.move(body_from)
        if _solver_could_not_step(exc):
            raise first from None
        raise
    run.frictionless_steps += 1
    return figures


def settle(run: DrapeRun) -> None:
    """Steps ``run.solver`` until the fastest vertex is slower than config.settle_speed,
    at most config.max_settle_steps steps (the notes say when it did not settle)."""
    config = run.config
    run.solver.newton_tolerance = config.settings.newton_tolerance  # the final state: the strict tolerance
    with run.timed("settle"):
        settled = False
        figures = None
        for k in range(1, config.max_settle_steps + 1):
            try:
                figures = run.solver.step()
            except Exception as exc:
                if not _solver_could_not_step(exc):
                    raise
                if not config.allow_partial_pose:
                    raise DrapeError(f"settling: the solver could not take settle step {k}: {exc}") from exc
                run.notes.append(f"settling stopped after {k - 1} steps: {exc}")
                figures = None
                break
            run.record(figures, run.sewn.expand(run.solver.positions))
            run.tick("settle", k, config.max_settle_steps)
            if figures.max_speed < config.settle_speed:
                settled = True
                break
        if not settled and figures is not None:
            run.notes.append(f"not settled after {config.max_settle_steps} steps "
                             f"(last max speed {figures.max_speed:.3f} m/s)")
