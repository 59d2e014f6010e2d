"""``dwnb.Pipeline``: one photo in, a sewing pattern and a draped garment out.

The stages, each a plain callable with typed input and output (dwnb.stages):

    pose          photo -> PoseEstimate              (mediapipe, offline)
    canonicalise  photo -> CanonicalImage            (OfflineCanonicaliser; or a VLM backend)
    segment       photo, pose -> Segmentation        (mediapipe mask + GrabCut + skin model)
                  and the canonical image's garment mask (warped with the photo for the
                  offline canonicaliser; segmented afresh for a generated image)
    fit           pose -> BodyFit                    (anny body and camera fitted to the landmarks)
    predict       Query, body -> PatternPrediction   (the retrieval baseline)
    drape         pattern, body -> DrapeResult       (the CIPC-style solver, T-pose to the fitted pose)

``Pipeline.default()`` assembles the offline defaults; any stage can be replaced
(``Pipeline(canonicaliser=GeminiCanonicaliser(), ...)``). ``run`` keeps every
stage's output and time in a ``PipelineResult``; a failed drape is kept as an
error in the result (the pattern is still there), other failures raise.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = ["Pipeline", "PipelineResult", "PipelineError", "STAGES"]

STAGES = ("load", "pose", "canonicalise", "segment", "fit", "predict", "drape")


class PipelineError(RuntimeError):
    """A stage could not run on this image (the message says which and why)."""

    def __init__(self, stage: str, message: str):
        super().__init__(f"{stage}: {message}")
        self.stage = stage


@dataclass(frozen=True, eq=False)
class PipelineResult:
    """Everything a run made, stage by stage.

    image          (H, W, 3) uint8 the photo as the pipeline saw it (converted, downscaled)
    pose           PoseEstimate of the photo
    canonical      CanonicalImage
    segmentation   Segmentation of the photo
    canonical_mask (S, S) bool the garment in the canonical image
    fit            BodyFit (body, camera)
    prediction     PatternPrediction
    drape          DrapeResult, or None when draping was off or failed (see errors)
    seconds        {stage: wall seconds}
    errors         {stage: message} of stages that failed without stopping the run
    """

    image: np.ndarray
    pose: object
    canonical: object
    segmentation: object
    canonical_mask: np.ndarray
    fit: object
    prediction: object
    drape: object = None
    seconds: dict = field(default_factory=dict)
    errors: dict = field(default_factory=dict)

    @property
    def pattern(self):
        return self.prediction.pattern

    @property
    def body(self):
        return self.fit.body

    @property
    def total_seconds(self) -> float:
        return float(sum(self.seconds.values()))

    def report(self) -> dict:
        """A JSON-ready summary: per-stage times, what each stage did, the drape report."""
        p = self.prediction
        out = {
            "seconds": {k: round(v, 3) for k, v in self.seconds.items()},
            "total_seconds": round(self.total_seconds, 3),
            "image_size": [int(self.image.shape[1]), int(self.image.shape[0])],
            "canonicaliser": self.canonical.method,
            "segmentation": {"method": self.segmentation.method, "split": bool(self.segmentation.split),
                             "garment_pixels": int(self.segmentation.garment.sum())},
            "prediction": {"method": p.method, "class": p.garment_class, "scale": round(float(p.scale), 4),
                           "pattern": p.pattern.name, "neighbours": list(p.neighbours),
                           "note": p.info.get("note", "")},
            "body": {"model": self.body.model, "height_m": round(float(self.body.height), 4),
                     "fit_seconds": round(float(self.fit.seconds), 3)},
            "drape": None if self.drape is None else _jsonable(self.drape.report.to_dict()),
            "errors": dict(self.errors),
        }
        return out

    def save(self, out) -> dict:
        """Writes every output into the folder ``out`` and returns {file: what it is}."""
        from PIL import Image

        from .pattern.exports import export_pattern
        from .pose import draw_landmarks

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        files = {}

        def put(name, what):
            files[name] = what

        Image.fromarray(self.image).save(out / "input.png")
        put("input.png", "the photo as the pipeline saw it")
        Image.fromarray(self.canonical.image).save(out / "canonical.png")
        put("canonical.png", f"canonical image ({self.canonical.method})")
        seg = self.segmentation
        mask = np.zeros(seg.person.shape, np.uint8)
        mask[seg.person] = 64
        mask[seg.lower] = 128
        mask[seg.upper] = 192
        mask[seg.garment & ~seg.upper & ~seg.lower] = 255
        Image.fromarray(mask, "L").save(out / "masks.png")
        put("masks.png", "photo masks: 64 person, 192 upper garment, 128 lower garment, 255 other garment")
        Image.fromarray((self.canonical_mask * 255).astype(np.uint8), "L").save(out / "canonical_mask.png")
        put("canonical_mask.png", "garment mask of the canonical image")
        Image.fromarray(draw_landmarks(self.image, self.pose)).save(out / "pose.png")
        put("pose.png", "pose landmarks over the photo")
        pat = self.pattern
        pat.save(out / "pattern.json")
        put("pattern.json", f"the predicted sewing pattern, GarmentCode JSON in cm ({self.prediction.method})")
        for fmt in ("svg", "dxf"):
            path = out / f"pattern.{fmt}"
            export_pattern(pat, path)
            put(path.name, f"its true-to-scale drawing ({fmt.upper()})")
        self.body.save(out / "body.obj")
        put("body.obj", "the fitted body (metres, y up)")
        if self.drape is not None:
            _save_drape(self.drape, out)
            put("garment.glb", "the draped garment with UVs (metres, y up)")
            put("garment.obj", "the same, OBJ")
        (out / "report.json").write_text(json.dumps(self.report(), indent=2) + "\n")
        put("report.json", "per-stage times, the prediction and the drape report")
        return files


def _jsonable(d):
    return json.loads(json.dumps(d, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def _save_drape(result, out: Path) -> None:
    import dataclasses

    import trimesh

    meshes = []
    for i, g in enumerate(result.garments):
        draped = dataclasses.replace(g, vertices=result.garment_vertices(i))
        meshes.append(draped)
    if len(meshes) == 1:
        meshes[0].export(out / "garment.glb")
        meshes[0].export(out / "garment.obj")
    else:
        scene = trimesh.util.concatenate([m.to_trimesh() for m in meshes])
        scene.export(out / "garment.glb")
        scene.export(out / "garment.obj")


def _default_segmenter(image, pose):
    from .segment import segment

    return segment(image, pose)


class Pipeline:
    """The stages of a run; every argument is optional and replaces that stage.

    canonicaliser  photo -> CanonicalImage (default OfflineCanonicaliser(size=canonical_size))
    segmenter      (photo, PoseEstimate) -> Segmentation (default dwnb.segment.segment)
    predictor      (Query, body) -> PatternPrediction (default RetrievalPredictor on the shipped index)
    pose_estimator photo -> PoseEstimate (default dwnb.pose.estimate_pose)
    fitter         PoseEstimate -> BodyFit (default dwnb.fit.fit_body)
    drape_config   DrapeConfig for the drape stage; drape=False skips draping
    max_side       photos larger than this (pixels) are downscaled first
    """

    def __init__(self, canonicaliser=None, segmenter=None, predictor=None, pose_estimator=None, fitter=None,
                 drape_config=None, drape: bool = True, max_side: int = 1024, canonical_size: int = 384):
        from .canonical import OfflineCanonicaliser

        self.canonicaliser = canonicaliser or OfflineCanonicaliser(size=canonical_size)
        self.segmenter = segmenter or _default_segmenter
        self._predictor = predictor
        self.pose_estimator = pose_estimator
        self.fitter = fitter
        self.drape_config = drape_config
        self.drape = bool(drape)
        self.max_side = int(max_side)

    @classmethod
    def default(cls, **overrides) -> "Pipeline":
        """The offline defaults (see the class docstring); keywords replace stages."""
        return cls(**overrides)

    @property
    def predictor(self):
        if self._predictor is None:
            from .model.retrieval import RetrievalPredictor

            self._predictor = RetrievalPredictor()
        return self._predictor

    def __repr__(self) -> str:
        name = lambda s: getattr(s, "name", None) or getattr(s, "__name__", type(s).__name__)
        return (f"Pipeline(canonicaliser={name(self.canonicaliser)}, segmenter={name(self.segmenter)}, "
                f"predictor={name(self._predictor) if self._predictor else 'retrieval'}, drape={self.drape})")

    def run(self, image, progress: Callable[[str, int, int], object] | None = None) -> PipelineResult:
        """Runs every stage on ``image`` (a path, PIL image or (H, W, 3) array).
        progress(stage, k, total) is called before each stage (and by the drape as it
        steps); returning False cancels (PipelineError)."""
        from .drape import DrapeConfig, DrapeError, drape
        from .fit import fit_body
        from .image import load_image
        from .model.retrieval import Query
        from .pose import estimate_pose

        seconds: dict[str, float] = {}
        errors: dict[str, str] = {}
        total = len(STAGES)

        def stage(name, fn, *args, **kwargs):
            if progress is not None and progress(name, STAGES.index(name) + 1, total) is False:
                raise PipelineError(name, "cancelled")
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            except PipelineError:
                raise
            except (ValueError, RuntimeError, OSError) as exc:
                raise PipelineError(name, str(exc)) from exc
            finally:
                seconds[name] = seconds.get(name, 0.0) + time.perf_counter() - t0

        photo = stage("load", load_image, image, max_side=self.max_side)
        pose = stage("pose", self.pose_estimator or estimate_pose, photo)

        def canonicalise():
            from .canonical import OfflineCanonicaliser

            if isinstance(self.canonicaliser, OfflineCanonicaliser):
                return self.canonicaliser(photo, pose=pose)
            return self.canonicaliser(photo)

        canonical = stage("canonicalise", canonicalise)

        def segment_both():
            seg = self.segmenter(photo, pose)
            warp = canonical.info.get("warp") if isinstance(canonical.info, dict) else None
            if warp is not None:
                from .canonical import warp_mask

                garment = seg.upper if seg.split else seg.garment
                cmask = warp_mask(garment, warp)
                clm = canonical.info["target_landmarks"]
            else:  # a generated image: segment it on its own
                cpose = estimate_pose(canonical.image)
                cseg = self.segmenter(canonical.image, cpose)
                cmask = cseg.upper if cseg.split else cseg.garment
                clm = cpose.landmarks
            return seg, cmask, clm

        seg, cmask, clm = stage("segment", segment_both)
        if not seg.garment.any():
            raise PipelineError("segment", "no garment found on the person in this photo")
        fit = stage("fit", self.fitter or fit_body, pose)

        def predict():
            garment = seg.upper if seg.split else seg.garment
            q = Query(canonical=canonical.image, canonical_mask=cmask, canonical_landmarks=clm, photo=photo,
                      photo_mask=garment, photo_landmarks=pose.landmarks)
            return self.predictor(q, body=fit.body)

        prediction = stage("predict", predict)
        draped = None
        if self.drape:
            # where the solver cannot carry the garment all the way into the fitted pose, the
            # run keeps it as far as it got (the drape report's notes say how far)
            config = self.drape_config or DrapeConfig(max_edge=6.0, max_settle_steps=15, allow_partial_pose=True)

            def drape_progress(name, k, n):
                if progress is not None:
                    return progress(f"drape:{name}", k, n)
                return None

            try:
                draped = stage("drape", drape, prediction.pattern, body=fit.body, pose=fit.body.pose, config=config,
                               progress=drape_progress)
            except PipelineError as exc:
                if "cancelled" in str(exc) and isinstance(exc.__cause__, DrapeError) and \
                        str(exc.__cause__).startswith("cancelled"):
                    raise
                errors["drape"] = str(exc)
        return PipelineResult(photo, pose, canonical, seg, np.asarray(cmask, bool), fit, prediction, draped, seconds,
                              errors)
