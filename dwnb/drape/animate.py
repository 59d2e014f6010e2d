"""A garment on a body walking one gait cycle, simulated frame by frame (``animate_gait``).

The cycle's keyframes come from the pose library: "walking" (left leg behind, right
leg ahead), "walking_passing" (the left leg swinging past the right), their mirror
images (``dwnb.body.poses.mirror_pose``) and "walking" again; every joint's rotation
is slerped between consecutive keyframes, which are evenly spaced over ``seconds``.
Frames are the solver's steps (``settings.dt``, 40 ms: 50 frames for a 2 s cycle).

1. The body of every frame is built first and checked against itself with the exact
   test (``first_intersection`` on the skin; faces sharing a vertex are adjacent): a
   garment cannot be simulated between body parts that pass through each other, so a
   crossing frame is an error (DrapeError naming the frame and the two faces), raised
   before anything is simulated.
2. The garment is draped as ``dwnb.drape.drape`` does: sewn in its design pose, moved
   into the first keyframe and settled.
3. A run continues from that drape (``drape.continue_run``, as ``repose``) and the
   solver is stepped with the body moving along the cycle (``motion.follow_path``, the
   same steps, skin carry and half steps as the move into the pose). Each frame's
   positions, seconds, Newton iterations and the solver's smallest distance are kept;
   at the end the exact test (``run.intersects``) is run on the garment and the body.

``GaitAnimation.write_glb`` writes the frames as an animated GLB (``glb``), and
``GaitAnimation.report`` the figures for ``report.json``.
"""
from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from dwnb.body import Body, Pose, Shape, named_pose
from dwnb.body.poses import mirror_pose
from dwnb.body.smplx_model import SmplxShape
from dwnb.core.cloth import first_intersection
from dwnb.drape.config import DrapeCancelled, DrapeConfig, DrapeError
from dwnb.drape.drape import continue_run, drape
from dwnb.drape.glb import AnimatedMesh, write_animated_glb
from dwnb.drape.motion import PosePath, follow_path
from dwnb.drape.run import DrapeRun, intersects
from dwnb.mesh.garment import Garment
from dwnb.pattern import Pattern
from dwnb.stages import DrapeResult

__all__ = ["BodyCheck", "GaitAnimation", "animate_gait", "check_body_frames", "gait_keyframes"]

GARMENT_COLOUR = (0.16, 0.32, 0.72, 1.0)
SKIN_COLOUR = (0.87, 0.68, 0.56, 1.0)


def gait_keyframes() -> list[Pose]:
    """The keyframes of one gait cycle, the return to the first left out: walking, the
    passing pose, mirrored walking, mirrored passing."""
    walking, passing = named_pose("walking"), named_pose("walking_passing")
    return [walking, passing, mirror_pose(walking), mirror_pose(passing)]


@dataclass(frozen=True)
class BodyCheck:
    """The body's self-intersection check over the frames of a motion.

    frames        how many bodies were checked
    intersecting  (frame, face, face) for every frame whose skin crosses itself: the
                  first pair the exact test found (skin face ids)
    seconds       time the tests took (the bodies' construction not counted)
    """

    frames: int
    intersecting: tuple[tuple[int, int, int], ...]
    seconds: float

    @property
    def ok(self) -> bool:
        return not self.intersecting

    def to_dict(self) -> dict:
        return {"frames_checked": self.frames, "intersecting_frames": [list(x) for x in self.intersecting],
                "ok": self.ok, "seconds": round(self.seconds, 3)}


def check_body_frames(bodies: Sequence[Body]) -> BodyCheck:
    """Checks each body's skin against itself (``first_intersection``, faces sharing a
    vertex count as adjacent): one BodyCheck over all of them."""
    t0 = time.perf_counter()
    found = []
    for k, body in enumerate(bodies):
        V, F = body.skin
        a, b = first_intersection(V, F)
        if b >= 0:
            found.append((k, a, b))
    return BodyCheck(len(bodies), tuple(found), time.perf_counter() - t0)


@dataclass(frozen=True, eq=False)
class GaitAnimation:
    """One simulated gait cycle (times in s, distances in m).

    times              (#frames,) when each frame is shown: frame 0 is the drape in the
                       first keyframe, frame k the state after k solver frames of dt
    garment_frames     (#frames, #V, 3) the garment's positions (the solver's welded mesh)
    garment_faces      (#F, 3) its faces
    body_frames        (#frames, #B, 3) the skin's positions; body_faces (#G, 3)
    step_seconds       (#frames - 1,) wall time of each simulated frame
    newton_iterations  (#frames - 1,) Newton iterations of each (over its half steps)
    solver_steps       (#frames - 1,) solver steps of each (more than 1: taken as half steps)
    min_distance       (#frames - 1,) the solver's smallest cloth-body or cloth-cloth distance
    intersecting_pairs the exact test at the end (0 or 1: the first pair found)
    body_check         the body's self-intersection check of every frame
    drape              the drape into the first keyframe (its report: sewing and the move)
    completed          whether every frame was simulated (False only with
                       config.allow_partial_pose, where a step the solver could not take
                       ended the cycle: the notes say where)
    notes, wall_time   what the run noted; seconds from the start of the drape to the end
    """

    times: np.ndarray
    garment_frames: np.ndarray
    garment_faces: np.ndarray
    body_frames: np.ndarray
    body_faces: np.ndarray
    step_seconds: np.ndarray
    newton_iterations: np.ndarray
    solver_steps: np.ndarray
    min_distance: np.ndarray
    intersecting_pairs: int
    body_check: BodyCheck
    drape: DrapeResult
    completed: bool
    notes: tuple[str, ...]
    wall_time: float

    @property
    def num_frames(self) -> int:
        return len(self.times)

    def write_glb(self, path: str | Path) -> int:
        """Writes the animation (garment and skin, one node per frame) as a GLB; returns its size in bytes."""
        meshes = [AnimatedMesh("garment", self.garment_faces, self.garment_frames, GARMENT_COLOUR, double_sided=True),
                  AnimatedMesh("body", self.body_faces, self.body_frames, SKIN_COLOUR)]
        return write_animated_glb(path, meshes, self.times)

    def report(self) -> dict:
        """The figures as plain values, for report.json."""
        s = self.step_seconds
        return {
            "frames": self.num_frames, "simulated_frames": len(s), "completed": self.completed,
            "dt": float(self.times[1] - self.times[0]) if self.num_frames > 1 else None,
            "cycle_seconds": float(self.times[-1]),
            "seconds_per_frame": [round(float(x), 3) for x in s],
            "mean_seconds_per_frame": round(float(s.mean()), 3) if len(s) else None,
            "newton_iterations_per_frame": [int(x) for x in self.newton_iterations],
            "solver_steps_per_frame": [int(x) for x in self.solver_steps],
            "min_distance_per_frame": [float(x) for x in self.min_distance],
            "min_distance": float(self.min_distance.min()) if len(s) else None,
            "intersecting_pairs": self.intersecting_pairs,
            "body_self_intersection": self.body_check.to_dict(),
            "garment_vertices": int(self.garment_frames.shape[1]), "body_vertices": int(self.body_frames.shape[1]),
            "wall_time": round(self.wall_time, 3), "notes": list(self.notes),
            "drape": self.drape.report.to_dict(),
        }


class _FramePath(PosePath):
    """A PosePath whose bodies at the frames' t (k / n) are built once, up front (they
    are checked before the simulation and then used by it); others (half steps) are
    built when asked."""

    def __init__(self, shape: Shape | SmplxShape | None, poses: Sequence[Pose], n_frames: int) -> None:
        super().__init__(shape, poses)
        self.bodies = {k / n_frames: PosePath.at(self, k / n_frames) for k in range(n_frames + 1)}

    def at(self, t: float) -> Body:
        body = self.bodies.get(t)
        return super().at(t) if body is None else body


def animate_gait(pattern_or_garment: Pattern | Garment | list[Pattern | Garment] | tuple[Pattern | Garment, ...],
                 body: Body | None = None, seconds: float = 2.0,
                 config: DrapeConfig = DrapeConfig(), keyframes: Sequence[Pose] | None = None,
                 progress: Callable[[str, int, int], object] | None = None,
                 on_frame: Callable[[int, float, int, float], object] | None = None) -> GaitAnimation:
    """Drapes a garment (a Pattern or a Garment; several in a list, as ``drape``) on
    ``body``'s shape (default: dwnb's default body) and simulates it through one gait
    cycle of ``seconds``: ``keyframes`` (default ``gait_keyframes()``) and back to the
    first, evenly spaced, frames at config.settings.dt (the keyframes need not fall on
    frames: with 50 frames the passing poses lie halfway between two).

    progress(stage, step, total) is called as it goes ('body check', the drape's 'sew',
    'pose', 'settle', then 'gait' once a frame); returning False cancels (DrapeCancelled).
    on_frame(k, seconds, newton_iterations, min_distance) is called after each simulated
    frame k (1..#frames - 1) with its figures, as ``GaitAnimation`` keeps them.
    Raises DrapeError when a frame's body crosses itself (before simulating) or a stage
    cannot finish, ValueError for bad input."""
    start = time.perf_counter()
    if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"animate_gait: seconds must be a positive number, got {seconds!r}")
    poses = list(gait_keyframes() if keyframes is None else keyframes)
    if not poses or not all(isinstance(p, Pose) for p in poses):
        raise ValueError("animate_gait: keyframes must be one or more Pose objects")
    shape = None if body is None else body.shape
    n = max(1, math.ceil(seconds / config.settings.dt - 1e-9))
    path = _FramePath(shape, poses + [poses[0]], n)
    check = check_body_frames([path.bodies[k / n] for k in range(n + 1)])
    if progress is not None and progress("body check", n + 1, n + 1) is False:
        raise DrapeCancelled("cancelled during body check")
    if not check.ok:
        k, a, b = check.intersecting[0]
        raise DrapeError(f"the body crosses itself at frame {k} of {n} (t = {k * config.settings.dt:.2f} s): "
                         f"skin faces {a} and {b} intersect ({len(check.intersecting)} frames cross)")

    draped = drape(pattern_or_garment, body=body, pose=poses[0], config=config, progress=progress)
    run = continue_run(draped, config, progress, "animate_gait")
    return _simulate_cycle(run, path, n, check, draped, start, on_frame)


def _simulate_cycle(run: DrapeRun, path: _FramePath, n: int, check: BodyCheck, draped: DrapeResult,
                    start: float, on_frame: Callable[[int, float, int, float], object] | None) -> GaitAnimation:
    """Steps ``run`` along ``path`` in ``n`` frames, keeping each frame, and makes the GaitAnimation."""
    garment = [run.solver.positions.copy()]
    skin = [run.obstacle.vertices.copy()]
    seconds: list[float] = []
    figures_at = [len(run.figures)]
    clock = [time.perf_counter()]

    def on_step(k: int) -> None:
        now = time.perf_counter()
        seconds.append(now - clock[0])
        clock[0] = now
        figures_at.append(len(run.figures))
        garment.append(run.solver.positions.copy())
        skin.append(run.obstacle.vertices.copy())
        if on_frame is not None:
            fs = run.figures[figures_at[-2]:figures_at[-1]]
            on_frame(k, seconds[-1], sum(f.newton_iterations for f in fs), min(f.min_distance for f in fs))

    completed = follow_path(run, path, n, "gait", "the end of the gait cycle", on_step)
    if run.pose_splits:
        run.notes.append(f"{run.pose_splits} gait steps were taken as two half steps")
    if run.frictionless_steps:
        run.notes.append(f"{run.frictionless_steps} gait steps were taken without friction")
    per_frame = [run.figures[a:b] for a, b in zip(figures_at[:-1], figures_at[1:])]
    X = run.sewn.expand(run.solver.positions)
    o = run.outfit
    pairs = int(intersects(X, o.faces, o.pairs, *run.obstacle.skin))
    dt = run.config.settings.dt
    return GaitAnimation(
        times=np.arange(len(garment)) * dt, garment_frames=np.stack(garment), garment_faces=run.sewn.faces.copy(),
        body_frames=np.stack(skin), body_faces=run.obstacle.faces.copy(), step_seconds=np.array(seconds),
        newton_iterations=np.array([sum(f.newton_iterations for f in fs) for fs in per_frame], dtype=np.int64),
        solver_steps=np.array([len(fs) for fs in per_frame], dtype=np.int64),
        min_distance=np.array([min(f.min_distance for f in fs) for fs in per_frame]),
        intersecting_pairs=pairs, body_check=check, drape=draped, completed=completed,
        notes=tuple(draped.report.notes) + tuple(run.notes), wall_time=time.perf_counter() - start)
