"""The pose motion's retry ladder (dwnb.drape.motion): half steps, then the smallest
step once more without friction, friction restored either way, the first failure
raised when nothing works. A scripted solver stands in for the cloth solver (the real
one is exercised by the drape tests; its friction setting by tests/core)."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dwnb.core.cloth import StepFailed
from dwnb.drape.config import DrapeConfig, DrapeError
from dwnb.drape.motion import follow_path


class ScriptedSolver:
    """Fails every step while friction is on (``sticky``) or always (``stuck``)."""

    def __init__(self, sticky: bool, stuck: bool = False) -> None:
        self.friction, self.sticky, self.stuck = 0.2, sticky, stuck
        self.positions = np.zeros((3, 3))
        self.tried: list[float] = []

    def step(self, obstacle_vertices=None, carry=None):
        self.tried.append(self.friction)
        if self.stuck or (self.sticky and self.friction > 0):
            raise StepFailed("obstacles could not reach their targets (scripted)")
        return SimpleNamespace(newton_iterations=1)


class Obstacle:
    def __init__(self) -> None:
        self.body, self.vertices = 0.0, np.zeros((1, 3))

    def move(self, body, cloth=None):
        self.body = body
        return None


def make_run(solver: ScriptedSolver, **config) -> SimpleNamespace:
    run = SimpleNamespace(solver=solver, obstacle=Obstacle(), config=DrapeConfig(**config), pose_splits=0,
                          frictionless_steps=0, notes=[], recorded=[], sewn=SimpleNamespace(expand=lambda x: x))
    run.record = lambda figures, x: run.recorded.append(figures)
    run.tick = lambda *a: None
    return run


PATH = SimpleNamespace(at=lambda t: t)  # the "body" at t is t itself


def test_a_step_friction_holds_is_taken_without_it_at_the_smallest_split():
    solver = ScriptedSolver(sticky=True)
    run = make_run(solver, max_pose_split=1)
    assert follow_path(run, PATH, 2, "pose", "the target pose")
    # each step: whole (fails), two halves each failing with friction then done without
    assert run.pose_splits == 2 and run.frictionless_steps == 4 and len(run.recorded) == 4
    assert solver.friction == 0.2                      # restored after every retry
    assert solver.tried[:4] == [0.2, 0.2, 0.0, 0.2]
    assert run.obstacle.body == 1.0                    # the body ends at the target


def test_no_retry_when_turned_off_or_when_friction_is_not_the_cause():
    for config, solver in (({"frictionless_retry": False}, ScriptedSolver(sticky=True)),
                           ({}, ScriptedSolver(sticky=False, stuck=True))):
        run = make_run(solver, max_pose_split=0, **config)
        with pytest.raises(DrapeError, match="could not take step 1/1.*scripted"):
            follow_path(run, PATH, 1, "pose", "the target pose")
        assert solver.friction == 0.2 and run.frictionless_steps == 0
        assert run.obstacle.body == 0.0                # the body is back where the solver is


def test_a_sewing_step_newton_cannot_finish_is_taken_once_more_without_friction():
    import importlib

    sew = importlib.import_module("dwnb.drape.sew")
    solver = ScriptedSolver(sticky=True)
    run = make_run(solver)
    assert sew._sew_step(run, solver).newton_iterations == 1
    assert solver.tried == [0.2, 0.0] and solver.friction == 0.2
    assert any("sewing step was taken without friction" in n for n in run.notes)
    # off, or failing without friction too: the first failure, friction restored
    solver = ScriptedSolver(sticky=True)
    with pytest.raises(StepFailed):
        sew._sew_step(make_run(solver, frictionless_retry=False), solver)
    assert solver.tried == [0.2]
    solver = ScriptedSolver(sticky=True, stuck=True)
    with pytest.raises(StepFailed, match="scripted"):
        sew._sew_step(make_run(solver), solver)
    assert solver.tried == [0.2, 0.0] and solver.friction == 0.2
