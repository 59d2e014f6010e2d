"""The typed outputs of the pipeline's stages (frozen dataclasses, never dicts).

Each stage is a plain callable: canonicalise(image) -> CanonicalImage, and so on.
Later stages (segment, predict, drape, texture) add their result types here as
they land, so a widget can step through a run's results.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["CanonicalImage", "Canonicaliser", "PatternPrediction", "Predictor"]


@dataclass(frozen=True, eq=False)
class CanonicalImage:
    """The person of the photo re-drawn front-facing in a T-pose on a plain background.

    image    (H, W, 3) uint8 RGB
    method   which canonicaliser made it ('offline', 'gemini', 'openai', ...)
    prompt   the instruction sent to a generative model, if one was used
    info     backend details worth keeping (model name, timings, retries), never secrets
    """

    image: np.ndarray
    method: str
    prompt: str | None = None
    info: dict = field(default_factory=dict)


@runtime_checkable
class Canonicaliser(Protocol):
    """Anything that maps a photo (H, W, 3) uint8 to a CanonicalImage."""

    name: str

    def __call__(self, image: np.ndarray) -> CanonicalImage: ...


@dataclass(frozen=True, eq=False)
class PatternPrediction:
    """What the predict stage returns.

    pattern        the predicted sewing pattern (dwnb Pattern, cm)
    garment_class  its class (one of dwnb.templates.TEMPLATE_CLASSES for the baselines)
    method         which predictor made it, e.g. "retrieval baseline"
    neighbours     retrieval: the nearest reference samples, best first ({sample_id, class, distance})
    scale          the uniform scale applied to fit the body (1: none)
    info           predictor details (distance terms, timings, a note on what the method is)
    """

    pattern: object
    garment_class: str
    method: str
    neighbours: tuple = ()
    scale: float = 1.0
    info: dict = field(default_factory=dict)


@runtime_checkable
class Predictor(Protocol):
    """Anything that maps a query (dwnb.model.retrieval.Query: the canonical image and
    the photo with their garment masks and landmarks) and an optional fitted body to
    a PatternPrediction."""

    name: str

    def __call__(self, query, body=None) -> PatternPrediction: ...
