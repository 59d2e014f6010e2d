"""One drape as it runs: the state its phases share and the record they leave.

``drape`` and ``repose`` (``dwnb.drape.drape``) each make one ``DrapeRun`` and hand it
through their phases (``outfit.place_and_prepass``, ``sew.sew_layers``,
``waist.shrink_waists``, ``sew.start_sewn_solver``, ``motion.move_body``,
``motion.settle``, ``sew.weld_after_move``); the run's ``result`` is the report.
The run holds the body obstacle, the garments and their positions, the solver, and
what every solver step leaves: the counters and figures of the report, the frames
(``keep_frames``), the seconds of each stage and the notes. ``tick`` calls the
progress callback, and cancels the drape when it returns False.
"""
from __future__ import annotations

import math
import time
from collections.abc import Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING, Callable

import numpy as np

from dwnb.body import Body
from dwnb.core.cloth import ClothSolver, StepFigures, has_intersections
from dwnb.drape.config import DrapeCancelled, DrapeConfig
from dwnb.drape.obstacle import BodyObstacle
from dwnb.drape.outfit import Outfit
from dwnb.mesh.garment import Garment
from dwnb.stages import DrapeReport, DrapeResult

if TYPE_CHECKING:
    from dwnb.drape.sew import Welded

__all__ = ["DrapeRun", "intersects", "on_body"]


class DrapeRun:
    """The state of one drape (or repose) and its record.

    config, progress  the drape's settings and progress callback
    obstacle          the body (``BodyObstacle``), moved with it from pose to pose
    outfit, x         the garments (``Outfit``) and their (#V, 3) positions, as placed,
                      sewn and finally draped
    weld              (#V,) the vertex each vertex is welded to (``mesh.topology.weld_map``)
    sewn, solver      the welded mesh the solver steps (``sew.Welded``) and the solver
    notes, seconds    what the report says and the seconds each stage took
    steps, newton_iterations, min_distance, max_strain, frames, pose_splits
                      what the solver steps did (``record``); frictionless_steps: pose
                      steps taken without friction (``motion._step_frictionless``)
    figures           every solver step's StepFigures, in order
    """

    # set by the phases: outfit and x by place_and_prepass (or repose), weld by sew_layers,
    # sewn and solver by start_sewn_solver
    outfit: Outfit
    x: np.ndarray
    weld: np.ndarray
    sewn: Welded
    solver: ClothSolver

    def __init__(self, obstacle: BodyObstacle, config: DrapeConfig,
                 progress: Callable[[str, int, int], object] | None = None, start: float | None = None):
        self.start = time.perf_counter() if start is None else start
        self.obstacle = obstacle
        self.config = config
        self.progress = progress
        self.notes: list[str] = []
        self.seconds: dict[str, float] = {}
        self.steps = 0
        self.newton_iterations = 0
        self.min_distance = math.inf
        self.max_strain = 0.0
        self.pose_splits = 0
        self.frictionless_steps = 0
        self.frames: list[np.ndarray] = []
        self.figures: list[StepFigures] = []

    def record(self, figures: StepFigures, x: np.ndarray) -> None:
        """One solver step taken: its figures counted, and ``x`` (the outfit's positions
        after it) kept as a frame with ``config.keep_frames``."""
        self.steps += 1
        self.figures.append(figures)
        self.newton_iterations += figures.newton_iterations
        self.min_distance = min(self.min_distance, figures.min_distance)
        self.max_strain = max(self.max_strain, figures.max_strain)
        if self.config.keep_frames:
            self.frames.append(x.copy())

    def tick(self, stage: str, step: int, total_steps: int) -> None:
        """Tells the progress callback; raises DrapeCancelled when it returns False."""
        if self.progress is not None and self.progress(stage, step, total_steps) is False:
            raise DrapeCancelled(f"cancelled during {stage}")

    @contextmanager
    def timed(self, stage: str):
        """Adds the seconds the block takes to ``seconds[stage]`` (unless it raises)."""
        t0 = time.perf_counter()
        yield
        self.seconds[stage] = self.seconds.get(stage, 0.0) + time.perf_counter() - t0

    def result(self, design_body: Body, max_stitch_gap: float) -> DrapeResult:
        """The report phase: the exact intersection test and the on-body check on the
        final positions ``x`` with the body where it ended, and the DrapeResult."""
        o = self.outfit
        X = self.x
        EV, EF = self.obstacle.skin
        report = DrapeReport(
            wall_time=time.perf_counter() - self.start, frames=self.steps,
            newton_iterations=self.newton_iterations, min_distance=float(self.min_distance),
            intersecting_pairs=int(intersects(X, o.faces, o.pairs, EV, EF)),
            max_strain=float(self.max_strain), max_stitch_gap=float(max_stitch_gap),
            on_body=on_body(X, o.garments, o.offsets, self.obstacle),
            stage_seconds={k: round(v, 3) for k, v in self.seconds.items()}, garments=len(o.garments),
            vertices=len(X), notes=tuple(self.notes))
        frames = np.stack(self.frames) if self.config.keep_frames and self.frames else None
        return DrapeResult(tuple(o.garments), X, o.faces, tuple(o.offsets), self.obstacle.body, design_body, report,
                           frames, o.rest, self.weld)


def intersects(X: np.ndarray, F: np.ndarray, pairs: np.ndarray, BV: np.ndarray, BF: np.ndarray) -> bool:
    """The exact test on the sewn garment, against itself and the body: faces on the two
    sides of a seam count as adjacent (welded seams share their vertices outright)."""
    return has_intersections(X, F, [(BV, BF)], seams=pairs)


def on_body(X: np.ndarray, garments: Sequence[Garment], offsets: Sequence[int], obstacle: BodyObstacle,
            tolerance: float = 0.04) -> bool:
    """Whether every garment's top (its highest 2 cm: a lower garment's waist line, an
    upper one's shoulders) is within ``tolerance`` of the skin, in the median."""
    for g, o in zip(garments, offsets):
        x = X[o:o + g.num_vertices]
        top = x[:, 1] > x[:, 1].max() - 0.02
        d = np.abs(obstacle.signed_distance(x[top]))
        if np.median(d) > tolerance:
            return False
    return True
