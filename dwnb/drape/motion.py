"""Moving the body and settling: the drape's last solver phases, and all of repose.

``move_body`` slerps the body's joint rotations from its pose to the target pose
over ``pose_seconds``, the skin a kinematic obstacle of the solver: each step moves
the run's ``BodyObstacle`` to the next pose (its scene refitted, not built again)
and hands the solver the cloth's skin carry with it. A step the solver cannot take
(``_solver_could_not_step``) is taken as two half steps, down to ``max_pose_split``
levels. ``settle`` then steps until the fastest vertex is slower than
``settle_speed``. With ``allow_partial_pose`` a step that cannot be taken ends the
motion where it got (the notes say how far) instead of raising.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from dwnb.body import Body, Pose, Shape
from dwnb.body.smplx_model import SmplxShape
from dwnb.core.cloth import StepFailed

if TYPE_CHECKING:
    from dwnb.drape.run import DrapeRun

__all__ = ["move_body", "settle"]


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
        path = _PosePath(shape, start.pose, start.pose if target_pose is None else target_pose)
        for k in range(1, n_pose + 1):
            try:
                _advance(run, path, (k - 1) / n_pose, k / n_pose, 0)
            except Exception as exc:
                if not (config.allow_partial_pose and _solver_could_not_step(exc)):
                    raise
                # the state after the last completed step goes with that step's body
                run.notes.append(f"stopped {k - 1}/{n_pose} of the way to the target pose: {exc}")
                return False
            run.tick("pose", k, n_pose)
        if run.pose_splits:
            run.notes.append(f"{run.pose_splits} pose steps were taken as two half steps")
    return True


class _PosePath:
    """The bodies between two poses of one shape (joint rotations slerped)."""

    def __init__(self, shape: Shape | SmplxShape | None, start_pose: Pose, target_pose: Pose) -> None:
        self.shape, self.start_pose, self.target_pose = shape, start_pose, target_pose

    def at(self, t: float) -> Body:
        from dwnb.body import interpolate_poses, make_body

        return make_body(self.shape, interpolate_poses(self.start_pose, self.target_pose, t))


def _advance(run: DrapeRun, path: _PosePath, t_from: float, t_to: float, depth: int) -> None:
    """One solver step from the pose at fraction t_from to t_to; a step the solver
    cannot take (the solver is left as it was) is taken as two half steps instead, down
    to config.max_pose_split levels."""
    body_to = path.at(t_to)
    body_from = run.obstacle.body
    # the garment carried along with the skin it lies on, tried where the body's own
    # motion is cut short by CCD (cloth pressed between the body and its inertia)
    carry = run.obstacle.move(body_to, cloth=run.solver.positions)
    try:
        figures = run.solver.step(obstacle_vertices=run.obstacle.vertices, carry=carry)
    except Exception as exc:
        run.obstacle.move(body_from)
        if not _solver_could_not_step(exc) or depth >= run.config.max_pose_split:
            raise
        run.pose_splits += 1
        mid = 0.5 * (t_from + t_to)
        _advance(run, path, t_from, mid, depth + 1)
        _advance(run, path, mid, t_to, depth + 1)
        return
    run.record(figures, run.sewn.expand(run.solver.positions))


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
                if not (config.allow_partial_pose and _solver_could_not_step(exc)):
                    raise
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
