"""``dwnb.Pipeline``: one photo in, a sewing pattern and a draped garment out.

The stages, each a callable with typed input and output (their Protocols and
dataclasses are in dwnb.stages):

    pose          photo -> PoseEstimate                      (mediapipe, offline)
    canonicalise  photo, PoseEstimate -> CanonicalImage      (OfflineCanonicaliser; or a hosted backend)
    segment       photo, PoseEstimate -> Segmentation        (mediapipe mask + GrabCut + skin model)
                  and each garment's mask in the canonical image (carried over by the
                  canonical image's warp; segmented afresh for a generated image)
    fit           PoseEstimate -> BodyFit                    (anny body and camera fitted to the landmarks)
    predict       PredictInput, Body -> PatternPrediction    (per garment; the fusion transformer where
                                                              installed, else the retrieval baseline)
    drape         Pattern, Body -> DrapeResult               (per garment; the CIPC-style solver, T-pose
                                                              to the fitted pose; where the prediction
                                                              does not drape, its alternatives in turn)
    texture       photo, camera, DrapeResult -> GarmentTexture (per draped garment: the photo baked into
                                                              the pattern's UV, the unseen parts filled)

``Pipeline.default()`` assembles the offline defaults; any stage can be replaced
(``Pipeline(canonicaliser=GeminiCanonicaliser(), ...)``). ``run`` keeps every
stage's output and time in a ``PipelineResult``, one ``GarmentResult`` per garment;
a failed drape is kept as an error in the result (the pattern is still there),
other failures raise PipelineError naming the stage; a progress callback that
returns False raises Cancelled.
"""
from __future__ import annotations

import dataclasses
import itertools
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, TypeVar

import numpy as np

from dwnb.body.estimate import draw_landmarks, estimate_pose
from dwnb.body.fit import fit_body
from dwnb.canonicalise import OfflineCanonicaliser
from dwnb.drape import DrapeConfig, PoseDraper
from dwnb.errors import Cancelled, PipelineError
from dwnb.image import load_image
from dwnb.pattern import Pattern
from dwnb.pattern.exports import export_pattern
from dwnb.segment import default_segmenter
from dwnb.stages import (BodyFit, CanonicalImage, Canonicaliser, DrapeResult, Draper, Fitter, GarmentResult,
                         PatternPrediction, PoseEstimate, PoseEstimator, PredictInput, Predictor, Progress,
                         Segmentation, Segmenter, Texturer)
from dwnb.texture import PhotoTexturer

__all__ = ["Cancelled", "Pipeline", "PipelineError", "PipelineResult", "STAGES"]

STAGES = ("load", "pose", "canonicalise", "segment", "fit", "predict", "drape", "texture")
T = TypeVar("T")


@dataclass(frozen=True, eq=False)
class PipelineResult:
    """Everything a run made, stage by stage.

    image          (H, W, 3) uint8 the photo as the pipeline saw it (converted, downscaled)
    pose           the photo's PoseEstimate
    canonical      its CanonicalImage
    segmentation   its Segmentation
    fit            the BodyFit (body, camera)
    garments       one GarmentResult per garment (mask, canonical mask, prediction, drape, texture)
    seconds        {stage: wall seconds}
    errors         {stage: message} of stages that failed without stopping the run
    """

    image: np.ndarray
    pose: PoseEstimate
    canonical: CanonicalImage
    segmentation: Segmentation
    fit: BodyFit
    garments: tuple[GarmentResult, ...]
    seconds: dict[str, float] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)

    # the first garment's results, for a photo of one garment
    @property
    def prediction(self) -> PatternPrediction:
        return self.garments[0].prediction

    @property
    def pattern(self) -> Pattern:
        return self.garments[0].prediction.pattern

    @property
    def drape(self) -> DrapeResult | None:
        return self.garments[0].drape

    @property
    def canonical_mask(self) -> np.ndarray:
        return self.garments[0].canonical_mask

    @property
    def body(self):
        return self.fit.body

    @property
    def total_seconds(self) -> float:
        return float(sum(self.seconds.values()))

    def report(self) -> dict:
        """A JSON-ready summary: per-stage times, what each stage did, the drape report."""
        p = self.prediction
        return {
            "seconds": {k: round(v, 3) for k, v in self.seconds.items()},
            "total_seconds": round(self.total_seconds, 3),
            "image_size": [int(self.image.shape[1]), int(self.image.shape[0])],
            "canonicaliser": self.canonical.method,
            "segmentation": {"method": self.segmentation.method, "split": bool(self.segmentation.split),
                             "garment_pixels": int(self.segmentation.garment.sum())},
            "prediction": _prediction_report(p),
            "garments": [{"layer": g.layer, "mask_pixels": int(g.mask.sum()), "prediction": _prediction_report(
                g.prediction), "draped": g.drape is not None,
                "draped_with_the_others": g.drape is not None and len(g.drape.garments) > 1,
                "segment_class": self.segmentation.garments[k][0] if k < len(self.segmentation.garments) else None,
                "texture": _texture_report(g.texture)}
                for k, g in enumerate(self.garments)],
            "pose": {"detector": self.pose.detector, "parts_in_frame": self.pose.parts_in_frame()},
            "body": {"model": self.body.model, "height_m": round(float(self.body.height), 4),
                     "fit_seconds": round(float(self.fit.seconds), 3)},
            "drape": None if self.drape is None else _jsonable(self.drape.report.to_dict()),
            "errors": dict(self.errors),
        }

    def save(self, out: str | Path) -> dict[str, str]:
        """Writes every output into the folder ``out`` and returns {file: what it is}."""
        from PIL import Image

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        files: dict[str, str] = {}
        Image.fromarray(self.image).save(out / "input.png")
        files["input.png"] = "the photo as the pipeline saw it"
        Image.fromarray(self.canonical.image).save(out / "canonical.png")
        files["canonical.png"] = f"canonical image ({self.canonical.method})"
        Image.fromarray(_mask_image(self.segmentation), "L").save(out / "masks.png")
        files["masks.png"] = "photo masks: 64 person, 192 upper garment, 128 lower garment, 255 other garment"
        Image.fromarray((self.canonical_mask * 255).astype(np.uint8), "L").save(out / "canonical_mask.png")
        files["canonical_mask.png"] = "garment mask of the canonical image"
        Image.fromarray(draw_landmarks(self.image, self.pose)).save(out / "pose.png")
        files["pose.png"] = "pose landmarks over the photo"
        # the first (outermost) garment as pattern.* and garment.*; with several garments
        # each also as garment_<k>_pattern.*, and the outfit's drape in garment.glb
        for k, g in enumerate(self.garments):
            stem = "pattern" if k == 0 else f"garment_{k}_pattern"
            g.pattern.save(out / f"{stem}.json")
            files[f"{stem}.json"] = (f"garment {k}'s predicted sewing pattern ({g.prediction.garment_class}), "
                                     f"GarmentCode JSON in cm ({g.prediction.method})")
            for fmt in ("svg", "dxf"):
                export_pattern(g.pattern, out / f"{stem}.{fmt}")
                files[f"{stem}.{fmt}"] = f"its true-to-scale drawing ({fmt.upper()})"
        self.body.save(out / "body.obj")
        files["body.obj"] = "the fitted body (metres, y up)"
        drapes = [g.drape for g in self.garments]
        if drapes[0] is not None:
            _save_drape(drapes[0], out)
            together = len(drapes[0].garments) > 1
            files["garment.glb"] = ("the outfit draped together" if together else "the draped garment") + \
                " with UVs (metres, y up)"
            files["garment.obj"] = "the same, OBJ"
        for k, d in enumerate(drapes[1:], 1):  # garments draped one by one (the outfit did not drape)
            if d is not None and d is not drapes[0]:
                _save_drape(d, out, f"garment_{k}")
                files[f"garment_{k}.glb"] = f"garment {k} draped alone (metres, y up)"
        files.update(self._save_textures(out))
        (out / "report.json").write_text(json.dumps(self.report(), indent=2) + "\n")
        files["report.json"] = "per-stage times, the prediction and the drape report"
        return files


    def _save_textures(self, out: Path) -> dict[str, str]:
        """The textured outputs: ``garment_textured.glb`` (every textured garment draped and
        its flat pattern beside it), per garment a ``texture/`` folder (``texture_<k>/``) of
        atlas and panel PNGs, and the printable ``pattern_textured.pdf``/``.svg``."""
        from dwnb.texture.export import save_panel_images, save_printable, save_textured_glb

        textured = [(k, g) for k, g in enumerate(self.garments) if g.texture is not None and g.drape is not None]
        if not textured:
            return {}
        files: dict[str, str] = {}
        items = []
        for k, g in textured:
            assert g.drape is not None and g.texture is not None
            items.append((g.drape.garments[g.drape_index], g.drape.garment_vertices(g.drape_index), g.texture))
            folder = "texture" if k == 0 else f"texture_{k}"
            for name, what in save_panel_images(out / folder, g.texture).items():
                files[f"{folder}/{name}"] = what
            stem = "pattern_textured" if k == 0 else f"garment_{k}_pattern_textured"
            files.update(save_printable(g.pattern, g.texture, out, stem))
        save_textured_glb(out / "garment_textured.glb", items, flat=True)
        files["garment_textured.glb"] = ("the draped garment(s) with the photo's fabric (glTF base colour), and "
                                         "the flat pattern(s) textured beside them (metres, y up)")
        return files


def _texture_report(t: Any) -> dict | None:
    if t is None:
        return None
    return {"method": t.method, "texels_per_cm": round(float(t.texels_per_cm), 3), "seen_share": round(t.seen_share, 4),
            "fills": dict(t.fills), "stats": _jsonable(t.stats)}


def _prediction_report(p: PatternPrediction) -> dict:
    out = {"method": p.method, "class": p.garment_class, "scale": round(float(p.scale), 4),
           "pattern": p.pattern.name, "neighbours": list(p.neighbours), "note": p.info.get("note", "")}
    if "confidence" in p.info:  # the transformer's token probabilities
        out["confidence"] = {k: round(v, 4) if isinstance(v, float) else v for k, v in p.info["confidence"].items()}
        out["repairs"] = list(p.info.get("repairs", []))
    if "seconds" in p.info:
        out["seconds"] = round(float(p.info["seconds"]), 3)
    if p.alternatives:
        out["alternatives"] = p.alternative_classes
    if "drape_fallback" in p.info:  # the best prediction did not drape; this one did
        out["rank"] = p.info.get("rank")
        out["drape_fallback"] = list(p.info["drape_fallback"])
    return out


def _mask_image(seg: Segmentation) -> np.ndarray:
    mask = np.zeros(seg.person.shape, np.uint8)
    mask[seg.person] = 64
    mask[seg.lower] = 128
    mask[seg.upper] = 192
    mask[seg.garment & ~seg.upper & ~seg.lower] = 255
    return mask


def _jsonable(d: dict) -> dict:
    return json.loads(json.dumps(d, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def _save_drape(result: DrapeResult, out: Path, stem: str = "garment") -> None:
    import trimesh

    meshes = [dataclasses.replace(g, vertices=result.garment_vertices(i)) for i, g in enumerate(result.garments)]
    if len(meshes) == 1:
        meshes[0].export(out / f"{stem}.glb")
        meshes[0].export(out / f"{stem}.obj")
    else:
        scene = trimesh.util.concatenate([m.to_trimesh() for m in meshes])
        scene.export(out / f"{stem}.glb")
        scene.export(out / f"{stem}.obj")


class Pipeline:
    """The stages of a run; every argument is optional and replaces that stage.

    canonicaliser  Canonicaliser: (photo, PoseEstimate) -> CanonicalImage (default OfflineCanonicaliser)
    segmenter      Segmenter: (photo, PoseEstimate) -> Segmentation (default dwnb.segment.default_segmenter():
                   the shipped learned segmenter, GrabCut where it finds nothing or is not installed)
    predictor      Predictor: (PredictInput, Body) -> PatternPrediction (default the shipped fusion
                   transformer, dwnb.predict.transformer; RetrievalPredictor where none is installed)
    pose_estimator PoseEstimator: photo -> PoseEstimate (default dwnb.body.estimate.estimate_pose)
    fitter         Fitter: PoseEstimate -> BodyFit (default dwnb.body.fit.fit_body)
    draper         Draper: (Pattern, Body, progress) -> DrapeResult (default PoseDraper(drape_config))
    drape_config   DrapeConfig of the default draper; drape=False skips draping
    texturer       Texturer: (photo, camera, DrapeResult, index, mask) -> GarmentTexture (default
                   dwnb.texture.PhotoTexturer()); texture=False skips texturing
    max_side       photos larger than this (pixels) are downscaled first
    """

    def __init__(self, canonicaliser: Canonicaliser | None = None, segmenter: Segmenter | None = None,
                 predictor: Predictor | None = None, pose_estimator: PoseEstimator | None = None,
                 fitter: Fitter | None = None, draper: Draper | None = None, drape_config: DrapeConfig | None = None,
                 drape: bool = True, max_side: int = 1024, canonical_size: int = 384,
                 texturer: Texturer | None = None, texture: bool = True):
        self.canonicaliser: Canonicaliser = canonicaliser or OfflineCanonicaliser(size=canonical_size)
        self.segmenter: Segmenter = segmenter or default_segmenter()
        self._predictor = predictor
        self.pose_estimator: PoseEstimator = pose_estimator or estimate_pose
        self.fitter: Fitter = fitter or _fit
        # where the solver cannot carry the garment all the way into the fitted pose, the
        # run keeps it as far as it got (the drape report's notes say how far)
        self.draper: Draper = draper or PoseDraper(
            drape_config or DrapeConfig(max_edge=6.0, max_settle_steps=15, allow_partial_pose=True))
        self.drape = bool(drape)
        self.texturer: Texturer = texturer or PhotoTexturer()
        self.texture = bool(texture)
        self.max_side = int(max_side)

    @classmethod
    def default(cls, **overrides: Any) -> "Pipeline":
        """The offline defaults (see the class docstring); keywords replace stages."""
        return cls(**overrides)

    @property
    def predictor(self) -> Predictor:
        if self._predictor is None:  # loads the model and the image backbone: on first use
            from dwnb.predict.transformer import TransformerPredictor, shipped_model_available

            if shipped_model_available():
                self._predictor = TransformerPredictor()
            else:  # an install without the trained model (a source tree before `dwnb train`)
                from dwnb.predict.retrieval import RetrievalPredictor

                self._predictor = RetrievalPredictor()
        return self._predictor

    def __repr__(self) -> str:
        def name(s: object) -> str:
            return str(getattr(s, "name", None) or getattr(s, "__name__", type(s).__name__))

        return (f"Pipeline(canonicaliser={name(self.canonicaliser)}, segmenter={name(self.segmenter)}, "
                f"predictor={name(self._predictor) if self._predictor else 'default'}, drape={self.drape})")

    def run(self, image: Any, progress: Progress | None = None) -> PipelineResult:
        """Runs every stage on ``image`` (a path, PIL image or (H, W, 3) array).
        progress(stage, k, total) is called before each stage (and by the drape as it
        steps, with stage "drape:<phase>"); returning False raises Cancelled."""
        run = _Run(progress)
        photo = run.stage("load", load_image, image, max_side=self.max_side)
        pose = run.stage("pose", self.pose_estimator, photo)
        canonical = run.stage("canonicalise", self.canonicaliser, photo, pose)
        seg, canonical_masks, canonical_landmarks = run.stage("segment", self._segment, photo, pose, canonical)
        masks = seg.garment_masks()
        if not any(m.any() for m in masks):
            raise PipelineError("segment", "no garment found on the person in this photo")
        fit = run.stage("fit", self.fitter, pose)
        predictions = [run.stage("predict", self.predictor, PredictInput(
            canonical=canonical.image, canonical_mask=cmask, canonical_landmarks=canonical_landmarks, photo=photo,
            photo_mask=mask, photo_landmarks=pose.landmarks, pose=pose), fit.body)
            for mask, cmask in zip(masks, canonical_masks)]
        garments = run.drape_garments(self.draper if self.drape else None, list(masks), list(canonical_masks),
                                      predictions, fit.body)
        if self.texture:
            garments = run.texture_garments(self.texturer, photo, fit.camera, garments)
        return PipelineResult(photo, pose, canonical, seg, fit, tuple(garments), run.seconds, run.errors)

    def _segment(self, photo: np.ndarray, pose: PoseEstimate, canonical: CanonicalImage):
        """The photo's Segmentation, each garment's mask in the canonical image and the
        canonical image's landmarks: carried over by the canonicaliser's warp when it has
        one, else (a generated image) segmented afresh."""
        seg = self.segmenter(photo, pose)
        if canonical.warp is not None:
            assert canonical.target_landmarks is not None
            return seg, [canonical.warp.warp_mask(m) for m in seg.garment_masks()], canonical.target_landmarks
        cpose = self.pose_estimator(canonical.image)
        cmasks = list(self.segmenter(canonical.image, cpose).garment_masks())
        if len(cmasks) != len(seg.garment_masks()):  # the generated image segments otherwise: by overlap order
            empty = np.zeros(canonical.image.shape[:2], bool)
            cmasks = (cmasks + [empty] * len(seg.garment_masks()))[:len(seg.garment_masks())]
        return seg, cmasks, cpose.landmarks


def _fit(estimate: PoseEstimate) -> BodyFit:
    """The default fit stage: dwnb.body.fit.fit_body on the estimate, default settings."""
    return fit_body(estimate)


class _Run:
    """One run's bookkeeping: progress, per-stage times, errors kept without stopping."""

    def __init__(self, progress: Progress | None):
        self.progress = progress
        self.seconds: dict[str, float] = {}
        self.errors: dict[str, str] = {}

    def stage(self, name: str, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        if self.progress is not None and self.progress(name, STAGES.index(name) + 1, len(STAGES)) is False:
            raise Cancelled(name)
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        except PipelineError:
            raise
        except (ValueError, RuntimeError, OSError) as exc:
            raise PipelineError(name, str(exc)) from exc
        finally:
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - t0

    def texture_garments(self, texturer: Texturer, photo: np.ndarray, camera, garments: list[GarmentResult]
                         ) -> list[GarmentResult]:
        """Each draped garment textured from the photo (the others, where draped apart,
        as occluders); a failure is kept in ``errors["texture"]`` and the garment stays
        untextured."""
        out = []
        for k, g in enumerate(garments):
            if g.drape is None:
                out.append(g)
                continue
            occluders = [(o.drape.garment_vertices(o.drape_index), o.drape.garments[o.drape_index].faces)
                         for j, o in enumerate(garments) if j != k and o.drape is not None and o.drape is not g.drape]
            try:
                tex = self.stage("texture", texturer, photo, camera, g.drape, g.drape_index, g.mask, occluders)
            except Cancelled:
                raise
            except PipelineError as exc:
                previous = self.errors.get("texture")
                self.errors["texture"] = (previous + "; " if previous else "") + f"garment {k}: {exc}"
                out.append(g)
                continue
            out.append(dataclasses.replace(g, texture=tex))
        return out

    def drape(self, draper: Draper, pattern: Pattern, body) -> DrapeResult | None:
        """The drape stage: a failure is kept in ``errors`` (the pattern stands), a
        cancellation stops the run."""
        def drape_progress(phase: str, k: int, n: int) -> object:
            return None if self.progress is None else self.progress(f"drape:{phase}", k, n)

        try:
            return self.stage("drape", draper, pattern, body, drape_progress)
        except Cancelled:
            raise
        except PipelineError as exc:
            self.errors["drape"] = str(exc)
            return None

    def drape_garments(self, draper: Draper | None, masks: list, canonical_masks: list,
                       predictions: list[PatternPrediction], body) -> list[GarmentResult]:
        """The GarmentResults of the photo's garments (``masks`` outermost first), draped
        by ``draper`` (None: not draped). Several garments are draped together as one
        outfit, bottom layer first and each over the ones below (dwnb.drape's layering,
        intersection-free between them); where the outfit does not drape, each garment
        is draped alone, with its fallbacks (``errors["outfit"]`` says why)."""
        n = len(predictions)
        layers = [n - 1 - k for k in range(n)]  # outermost first: the last is layer 0
        out = [GarmentResult(m, np.asarray(c, bool), p, None, layer=layer)
               for m, c, p, layer in zip(masks, canonical_masks, predictions, layers)]
        if draper is None:
            return out
        if n > 1:
            outfit = self.drape_outfit(draper, predictions, body)
            if outfit is not None:
                result, indices = outfit
                return [dataclasses.replace(g, drape=result, drape_index=index) for g, index in zip(out, indices)]
        for k, g in enumerate(out):
            prediction, alone = self.drape_prediction(draper, g.prediction, body)
            out[k] = dataclasses.replace(g, prediction=prediction, drape=alone)
        return out

    def drape_outfit(self, draper: Draper, predictions: list[PatternPrediction],
                     body) -> tuple[DrapeResult, list[int]] | None:
        """All garments draped together, innermost first; the drape and, per prediction,
        its garment's index in it; None (and ``errors["outfit"]``) where it fails."""
        patterns = []
        for k, p in enumerate(reversed(predictions)):  # innermost first
            pattern = p.pattern.copy()
            pattern.name = f"{p.pattern.name}@{k}"  # unique, to find each garment in the drape
            patterns.append(pattern)
        before = self.errors.get("drape")
        draped = self.drape(draper, patterns, body)  # type: ignore[arg-type]
        if draped is None:
            self.errors["outfit"] = (f"the {len(patterns)} garments did not drape together ("
                                     f"{self.errors.get('drape', '')}); each was draped alone")
            if before is None:
                self.errors.pop("drape", None)
            else:
                self.errors["drape"] = before
            return None
        names = [g.pattern.name for g in draped.garments]
        n = len(predictions)
        return draped, [names.index(f"{p.pattern.name}@{n - 1 - k}") for k, p in enumerate(predictions)]

    def drape_prediction(self, draper: Draper, prediction: PatternPrediction,
                         body) -> tuple[PatternPrediction, DrapeResult | None]:
        """Drapes ``prediction``, else its alternatives in turn (the next-best predictions),
        and returns the one that draped (its ``info["drape_fallback"]`` lists those that
        did not, with their errors) with its drape; the prediction and None where none
        drapes (every error in ``errors["drape"]``)."""
        before = self.errors.get("drape")
        failed: list[dict] = []
        # the alternatives are iterated only once the best has failed: lazy ones are made then
        for candidate in itertools.chain((prediction,), prediction.alternatives):
            draped = self.drape(draper, candidate.pattern, body)
            if draped is not None:
                if failed:
                    candidate = dataclasses.replace(candidate, info={**candidate.info, "drape_fallback": failed})
                    if before is None:
                        self.errors.pop("drape", None)
                    else:
                        self.errors["drape"] = before
                return candidate, draped
            failed.append({"class": candidate.garment_class, "pattern": candidate.pattern.name,
                           "error": self.errors.get("drape", "")})
        if len(failed) > 1:
            self.errors["drape"] = failed[0]["error"] + "; the alternatives did not drape either: " + "; ".join(
                f"{f['class']}: {f['error']}" for f in failed[1:])
        return prediction, None
