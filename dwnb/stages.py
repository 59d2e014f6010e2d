"""The pipeline's contracts: every stage's input and output type, and a Protocol per stage.

A photo flows through the stages in this order (docs/architecture.md):

    pose          photo                       -> PoseEstimate     (dwnb.body.estimate)
    canonicalise  photo, PoseEstimate         -> CanonicalImage   (dwnb.canonicalise)
    segment       photo, PoseEstimate         -> Segmentation     (dwnb.segment)
    fit           PoseEstimate                -> BodyFit          (dwnb.body.fit)
    predict       PredictInput, Body          -> PatternPrediction (dwnb.predict), per garment
    drape         Pattern, Body               -> DrapeResult      (dwnb.drape), per garment
    texture       photo, camera, DrapeResult  -> GarmentTexture   (dwnb.texture), per garment

Every output is a frozen dataclass (never a dict); ``dwnb.pipeline.PipelineResult``
keeps them all, one ``GarmentResult`` per garment of the photo. PoseEstimate and
BodyFit are the body floor's own results, defined there and re-exported here.
Each stage is any callable that matches its Protocol, so a user can replace one
(a hosted canonicaliser, a trained segmenter) without touching the others.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Protocol, overload, runtime_checkable

import numpy as np

from dwnb.body.body import Body
from dwnb.body.estimate import PoseEstimate
from dwnb.body.fit import BodyFit
from dwnb.core.camera import Camera
from dwnb.errors import Cancelled, PipelineError
from dwnb.mesh.garment import Garment
from dwnb.pattern.pattern import Pattern

if TYPE_CHECKING:
    from dwnb.canonicalise.warp import CanonicalWarp

__all__ = ["BodyFit", "Cancelled", "CanonicalImage", "Canonicaliser", "DrapeReport", "DrapeResult", "Draper",
           "Fitter", "GarmentResult", "GarmentTexture", "LazyAlternatives", "PatternPrediction", "PipelineError", "PoseEstimate",
           "PoseEstimator", "PredictInput", "Predictor", "Progress", "Segmentation", "Segmenter", "Texturer"]

# progress(stage, k, total) before each stage (and within long ones); returning False cancels
Progress = Callable[[str, int, int], object]


# --- canonicalise ------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CanonicalImage:
    """The person of the photo re-drawn front-facing in a T-pose on a plain background.

    image             (S, S, 3) uint8 RGB
    method            which canonicaliser made it ('offline', 'gemini', 'openai', ...)
    prompt            the instruction sent to a generative model, if one was used
    warp              the offline canonicaliser's per-part warp of the photo into this image
                      (carries the photo's masks over: ``warp.warp_mask(mask)``); None for a
                      generated image, whose masks are segmented afresh
    target_landmarks  (33, 2) pixels: where the warp put each pose landmark (None without a warp)
    info              backend details worth keeping (model name, timings, retries), never secrets
    mask              (S, S) bool the person as the canonical image shows them: what the photo
                      saw; the rest is background, so a part a partial view does not show (the
                      head of a chin crop, the legs of a waist-up photo) stays empty (None
                      where the canonicaliser does not say)
    """

    image: np.ndarray
    method: str
    prompt: str | None = None
    warp: CanonicalWarp | None = None
    target_landmarks: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    mask: np.ndarray | None = None


@runtime_checkable
class Canonicaliser(Protocol):
    """Maps a photo (H, W, 3) uint8 and its pose estimate (which a canonicaliser may
    ignore, or estimate itself when None) to a CanonicalImage."""

    name: str

    def __call__(self, image: np.ndarray, pose: PoseEstimate | None = None) -> CanonicalImage: ...


# --- segment -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Segmentation:
    """Masks of one image, all (H, W) bool.

    person    the whole person;   garment   everything worn (person minus skin, head, feet)
    upper     the upper garment;  lower     the lower garment (both empty parts of one garment
              when ``split`` is False, e.g. a dress: then ``upper`` is the whole garment)
    method    which segmenter made them
    garments  one (class, mask) per garment found, outermost first, where the segmenter
              tells garments apart (the learned one: dwnb.segment.learned.LAYER_ORDER);
              empty for the GrabCut segmenter
    """

    person: np.ndarray
    garment: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    split: bool
    method: str = "grabcut+skin"
    info: dict = field(default_factory=dict)
    garments: tuple = ()

    def garment_masks(self) -> tuple[np.ndarray, ...]:
        """One (H, W) bool mask per garment to predict, outermost first: every garment
        of ``garments`` where the segmenter tells them apart; else one, the upper
        garment when the photo splits into two, or the whole garment."""
        if self.garments:
            return tuple(np.asarray(m, bool) for _, m in self.garments)
        return (self.upper if self.split else self.garment,)


@runtime_checkable
class Segmenter(Protocol):
    """Maps a photo and its pose estimate to a Segmentation."""

    def __call__(self, image: np.ndarray, pose: PoseEstimate) -> Segmentation: ...


# --- pose and fit ------------------------------------------------------------------
@runtime_checkable
class PoseEstimator(Protocol):
    """Maps a photo to a PoseEstimate (raises ValueError when nobody is found)."""

    def __call__(self, image: np.ndarray) -> PoseEstimate: ...


@runtime_checkable
class Fitter(Protocol):
    """Maps a PoseEstimate to a BodyFit (the body in the photo's pose and the camera)."""

    def __call__(self, estimate: PoseEstimate) -> BodyFit: ...


# --- predict -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PredictInput:
    """What the predictor reads for one garment: the canonical image and the photo, each
    with that garment's mask (H, W) bool and the 2D pose landmarks (33, 2) in its own
    pixels. Either image may be None (a predictor then uses the other). ``pose``: the
    photo's whole PoseEstimate (landmarks with their visibility), where the caller has it."""

    canonical: np.ndarray | None = None
    canonical_mask: np.ndarray | None = None
    canonical_landmarks: np.ndarray | None = None
    photo: np.ndarray | None = None
    photo_mask: np.ndarray | None = None
    photo_landmarks: np.ndarray | None = None
    pose: PoseEstimate | None = None


@dataclass(frozen=True, eq=False)
class PatternPrediction:
    """What the predict stage returns.

    pattern        the predicted sewing pattern (cm)
    garment_class  its class (one of dwnb.pattern.templates.TEMPLATE_CLASSES)
    method         which predictor made it, e.g. "retrieval baseline"
    neighbours     retrieval: the nearest reference samples, best first ({sample_id, class, distance})
    scale          the uniform scale applied to fit the body (1: none)
    info           predictor details (distance terms, timings, a note on what the method is)
    alternatives   the next-best predictions, best first (the transformer: the best pattern
                   of each runner-up class, as LazyAlternatives: made on first use); the
                   pipeline drapes them in turn when this one does not drape
    """

    pattern: Pattern
    garment_class: str
    method: str
    neighbours: tuple = ()
    scale: float = 1.0
    info: dict = field(default_factory=dict)
    alternatives: Sequence["PatternPrediction"] = ()

    @property
    def alternative_classes(self) -> list[str]:
        """The alternatives' classes, best first, without making the lazy ones."""
        classes = getattr(self.alternatives, "classes", None)
        return list(classes) if classes is not None else [a.garment_class for a in self.alternatives]


class LazyAlternatives(Sequence["PatternPrediction"]):
    """A prediction's alternatives made only when first asked for (most drapes never
    need them): ``classes`` are known up front; ``make()`` returns every prediction, in
    the same order, and is called at most once."""

    def __init__(self, classes: Sequence[str], make: Callable[[], Sequence["PatternPrediction"]]):
        self.classes = tuple(classes)
        self._make: Callable[[], Sequence[PatternPrediction]] | None = make
        self._made: tuple[PatternPrediction, ...] | None = None

    @property
    def made(self) -> bool:
        """Whether the predictions exist yet."""
        return self._made is not None

    def _all(self) -> tuple["PatternPrediction", ...]:
        if self._made is None:
            assert self._make is not None
            made = tuple(self._make())
            if [p.garment_class for p in made] != list(self.classes):
                raise RuntimeError(f"alternatives: made {[p.garment_class for p in made]}, announced "
                                   f"{list(self.classes)}")
            self._made, self._make = made, None
        return self._made

    def __len__(self) -> int:
        return len(self.classes)

    @overload
    def __getitem__(self, i: int) -> "PatternPrediction": ...

    @overload
    def __getitem__(self, i: slice) -> Sequence["PatternPrediction"]: ...

    def __getitem__(self, i: int | slice):
        return self._all()[i]

    def __repr__(self) -> str:
        return f"LazyAlternatives({list(self.classes)}, made={self.made})"


@runtime_checkable
class Predictor(Protocol):
    """Maps one garment's PredictInput and the fitted body (optional) to a PatternPrediction."""

    name: str

    def __call__(self, query: PredictInput, body: Body | None = None) -> PatternPrediction: ...


# --- drape -------------------------------------------------------------------------
@dataclass(frozen=True)
class DrapeReport:
    """What a drape did (times in s, distances in m). max_stitch_gap is the largest
    gap when the seams were welded (after that the seams are closed: welded vertices
    are one vertex of the solver's mesh)."""

    wall_time: float
    frames: int
    newton_iterations: int
    min_distance: float
    intersecting_pairs: int
    max_strain: float
    max_stitch_gap: float
    on_body: bool
    stage_seconds: dict
    garments: int
    vertices: int
    notes: tuple = ()

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True, eq=False)
class DrapeResult:
    """garments        the meshed garments (in their layer order, bottom first)
    vertices        #V by 3 final positions of all garments, concatenated in that order
    faces           #F by 3 faces of that concatenation
    offsets         vertex offset of each garment in ``vertices``
    body            the body in the target pose; ``design_body`` where sewing happened
    frames          (#frames, #V, 3) positions after every step when kept, else None
    report          DrapeReport
    rest_positions  (#F, 3, 2) rest shape the solver used (waist shrink included), for repose
    weld            (#V,) the vertex each vertex was welded to when the seams were closed
    """

    garments: tuple[Garment, ...]
    vertices: np.ndarray
    faces: np.ndarray
    offsets: tuple[int, ...]
    body: Body
    design_body: Body
    report: DrapeReport
    frames: np.ndarray | None = None
    rest_positions: np.ndarray | None = None
    weld: np.ndarray | None = None

    def garment_vertices(self, i: int = 0) -> np.ndarray:
        """(#V_i, 3) the draped positions of garment i."""
        start = self.offsets[i]
        return self.vertices[start:start + self.garments[i].num_vertices]


@runtime_checkable
class Draper(Protocol):
    """Drapes a pattern on a body, into the body's pose; progress(stage, k, n) may cancel."""

    def __call__(self, pattern: Pattern, body: Body, progress: Progress | None = None) -> DrapeResult: ...


# --- texture -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class GarmentTexture:
    """A garment's fabric in its pattern's own UV (the atlas of ``Garment.atlas_uv()``:
    the panels laid out flat, true to scale, in their own 2D frame).

    image          (N, N, 3) uint8 sRGB atlas (row 0 at v = 1, as glTF images)
    coverage       (N, N) bool texels seen in the photo (the rest of the panels is filled)
    texels_per_cm  resolution of the atlas (N / atlas_cm)
    method         which texture stage made it
    atlas_cm       the atlas side in cm
    inside         (N, N) bool texels inside a panel
    panels         panel name -> PanelImage (RGBA, alpha 0 outside the panel) in the panel's frame
    panel_seen     panel name -> (h, w) bool seen texels of that PanelImage
    fills          panel name -> how its unseen texels were filled
    stats          figures: texel counts, seam differences, seconds
    """

    image: np.ndarray
    coverage: np.ndarray
    texels_per_cm: float
    method: str
    atlas_cm: float = 0.0
    inside: np.ndarray | None = None
    panels: dict = field(default_factory=dict)
    panel_seen: dict = field(default_factory=dict)
    fills: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)

    @property
    def seen_share(self) -> float:
        """The share of the garment's texels that the photo shows."""
        inside = self.inside if self.inside is not None else np.ones(self.coverage.shape, bool)
        return float((self.coverage & inside).sum() / max(int(inside.sum()), 1))


@runtime_checkable
class Texturer(Protocol):
    """Paints garment ``index`` of ``drape`` (draped in the photo's pose) from ``image``
    seen through ``camera``; ``mask`` (H, W) bool is that garment in the photo and
    ``occluders`` ((vertices, faces) pairs) whatever else may hide it."""

    def __call__(self, image: np.ndarray, camera: Camera, drape: DrapeResult, index: int, mask: np.ndarray,
                 occluders: Sequence[tuple[np.ndarray, np.ndarray]] = ()) -> GarmentTexture: ...


# --- one garment of a photo ----------------------------------------------------------
@dataclass(frozen=True, eq=False)
class GarmentResult:
    """Everything the pipeline made for one garment of the photo.

    mask            (H, W) bool the garment in the photo
    canonical_mask  (S, S) bool the garment in the canonical image
    prediction      its predicted pattern
    drape           the drape on the fitted body, or None when draping was off or failed;
                    the garments of an outfit draped together share one
    texture         its texture, or None without a texture stage
    layer           0 for the innermost garment, counting outwards
    drape_index     which garment of ``drape`` this one is (``drape.garments[drape_index]``)
    """

    mask: np.ndarray
    canonical_mask: np.ndarray
    prediction: PatternPrediction
    drape: DrapeResult | None = None
    texture: GarmentTexture | None = None
    layer: int = 0
    drape_index: int = 0

    @property
    def pattern(self) -> Pattern:
        return self.prediction.pattern
