"""The pipeline's drape stage: a pattern on the fitted body, from the design pose into the body's own."""
from __future__ import annotations

from dwnb.body import Body
from dwnb.drape.drape import DrapeConfig, drape
from dwnb.pattern import Pattern
from dwnb.stages import DrapeResult, Progress

__all__ = ["PoseDraper"]


class PoseDraper:
    """A Draper (dwnb.stages): ``draper(pattern, body, progress)`` sews the pattern on
    ``body``'s shape in the design pose and carries it into ``body.pose`` (dwnb.drape)."""

    name = "drape"

    def __init__(self, config: DrapeConfig | None = None):
        self.config = config or DrapeConfig()

    def __repr__(self) -> str:
        return f"PoseDraper(max_edge={self.config.max_edge}, allow_partial_pose={self.config.allow_partial_pose})"

    def __call__(self, pattern: Pattern, body: Body, progress: Progress | None = None) -> DrapeResult:
        return drape(pattern, body=body, pose=body.pose, config=self.config, progress=progress)
