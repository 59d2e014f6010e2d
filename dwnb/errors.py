"""The errors every floor may raise: a stage that cannot run on its input, and a run
stopped by its progress callback. Pattern and solver errors live with their floors
(dwnb.pattern.PatternError, dwnb.core.cloth.SolverError)."""
from __future__ import annotations

__all__ = ["Cancelled", "PipelineError"]


class PipelineError(RuntimeError):
    """A stage could not run on this input (the message says which and why)."""

    def __init__(self, stage: str, message: str):
        super().__init__(f"{stage}: {message}")
        self.stage = stage


class Cancelled(PipelineError):
    """A progress callback returned False: the stage named stopped where the message says."""

    def __init__(self, stage: str, message: str = "cancelled"):
        super().__init__(stage, message)
