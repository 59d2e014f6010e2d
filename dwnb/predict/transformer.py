"""The predict stage's default: the fusion transformer (``dwnb.predict.model``) trained
by ``dwnb train`` and shipped under ``dwnb/data/models/transformer/``.

``TransformerPredictor()(query, body)`` builds the three streams exactly as the training
cache does (``dwnb.predict.cache``): the segmented garment of the photo and of the
canonical image through the frozen backbone and its fixed projection, with the mask's
coverage per cell (which garment to predict); the pose tokens from the photo's pose
estimate and the fitted body. It decodes greedily under the tokenizer's grammar, so the
pattern is valid by construction (the decoder's repairs, if any, are listed), and
reports its confidence: the geometric mean of the chosen tokens' probabilities, the
CLASS token's probability and the least likely token's.

A decoded pattern whose seams do not match as its class's do (or that lost a panel to a
repair) is projected onto the class's design space (``project="auto"``; ``"always"``,
``"never"``): the nearest template design with its parameters in range, scaled
(``dwnb.predict.project``), recorded in ``info["projection"]``.

It also names the next most probable classes (up to ``candidates - 1`` of them, those the
model gives at least ``min_alternative``): the prediction's ``alternatives``, best first,
which the pipeline drapes in turn when the best prediction does not drape. They are
decoded (the best pattern of each class), projected and sized only when first asked for
(``dwnb.stages.LazyAlternatives``), so a prediction that drapes costs one decode.
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from dwnb.body import Body
from dwnb.stages import LazyAlternatives, PatternPrediction, PredictInput

__all__ = ["TransformerPredictor", "SHIPPED_MODEL", "shipped_model_available", "PROJECT_MODES"]

#: when a prediction is projected onto its class's design space (dwnb.predict.project)
PROJECT_MODES = ("auto", "always", "never")

SHIPPED_MODEL = Path(__file__).resolve().parent.parent / "data" / "models" / "transformer"


def shipped_model_available() -> bool:
    """Whether the package holds the trained model (weights and config)."""
    return (SHIPPED_MODEL / "model.safetensors").is_file() and (SHIPPED_MODEL / "config.json").is_file()


class TransformerPredictor:
    """``predictor(query, body=None) -> PatternPrediction`` by the fusion transformer in
    ``model`` (a folder that ``dwnb train`` wrote; default the shipped one). ``query``
    needs the photo and its garment mask; the canonical image (with its mask), the
    photo's pose estimate (``query.pose``) and ``body`` are used where given, as the
    model was trained (a missing stream is zeros, as the training's stream dropout)."""

    name = "transformer"

    def __init__(self, model: str | Path | None = None, threads: int | None = None, candidates: int = 3,
                 min_alternative: float = 0.0, project: str = "auto"):
        import torch

        from dwnb.backbone import ImageEncoder
        from dwnb.predict.train import load_model

        folder = Path(model) if model is not None else SHIPPED_MODEL
        if model is None and not shipped_model_available():
            raise ValueError(f"{folder}: no shipped transformer in this install (train one with `dwnb train` "
                             "and pass its folder, or use the retrieval predictor)")
        if project not in PROJECT_MODES:
            raise ValueError(f"project: expected one of {', '.join(PROJECT_MODES)}, got {project!r}")
        self.project = project
        if candidates < 1:
            raise ValueError(f"candidates: at least 1 (the best prediction), got {candidates}")
        self.folder = folder
        self.candidates = int(candidates)
        self.min_alternative = float(min_alternative)
        self.model = load_model(folder)
        self.encoder = ImageEncoder(batch_size=2)
        if threads:
            torch.set_num_threads(int(threads))

    def __repr__(self) -> str:
        return f"TransformerPredictor({self.folder})"

    def inputs(self, query: PredictInput, body: Body | None = None):
        """The model's three input tensors (photo, canonical, pose), each with a batch of one."""
        import torch

        from dwnb.predict.cache import stream_features
        from dwnb.predict.inputs import canonical_garment_image, garment_image, pose_tokens

        if query.photo is None or query.photo_mask is None:
            raise ValueError("query: the transformer needs the photo and its garment mask (photo, photo_mask)")
        photo_img, photo_mask = garment_image(np.asarray(query.photo), np.asarray(query.photo_mask, bool))
        images, masks = [photo_img], [photo_mask]
        if query.canonical is not None and query.canonical_mask is not None:
            canon_img, canon_mask = canonical_garment_image(query.canonical, query.canonical_mask)
            images.append(canon_img)
            masks.append(canon_mask)
        streams = torch.from_numpy(stream_features(self.encoder, images, masks).astype(np.float32))  # as cached
        photo = streams[:1]
        # no canonical image at all: the stream zeroed, as the training's stream dropout
        canonical = streams[1:] if len(streams) > 1 else torch.zeros_like(photo)
        if query.pose is not None:
            pose = torch.from_numpy(pose_tokens(query.pose, body)[None])
        else:
            pose = torch.zeros((1, 3, self.model.config.pose_features))
        c = self.model.config
        return photo, canonical if c.use_canonical else None, pose if c.use_pose else None

    def __call__(self, query: PredictInput, body: Body | None = None) -> PatternPrediction:
        import torch

        t0 = time.perf_counter()
        photo, canonical, pose = self.inputs(query, body)
        t1 = time.perf_counter()
        with torch.no_grad():
            tokens, scores = self.model.generate_scored(photo, canonical, pose)
            runners_up = self._runner_up_classes(photo, canonical, pose, int(tokens[0, 1]))
        info = {"model": str(self.folder), "seconds_features": t1 - t0,
                "streams": {"canonical": canonical is not None and bool(canonical.abs().sum() > 0),
                            "pose": query.pose is not None}}
        best = self._prediction(tokens[0].tolist(), scores[0].numpy(), body, {**info, "rank": 1})
        best.info["seconds"] = time.perf_counter() - t0
        if not runners_up:
            return best

        def make() -> list[PatternPrediction]:  # decoded, projected and sized only where asked for
            k = len(runners_up)
            canonical_k = None if canonical is None else canonical.expand(k, *canonical.shape[1:])
            pose_k = None if pose is None else pose.expand(k, *pose.shape[1:])
            with torch.no_grad():
                alt_tokens, alt_scores = self.model.generate_scored(
                    photo.expand(k, *photo.shape[1:]), canonical_k, pose_k, forced=torch.tensor(runners_up)[:, None])
            return [self._prediction(alt_tokens[i].tolist(), alt_scores[i].numpy(), body, {**info, "rank": i + 2})
                    for i in range(k)]

        classes = [self.model.tokenizer.classes[c - self.model.tokenizer.CLASS0] for c in runners_up]
        return dataclasses.replace(best, alternatives=LazyAlternatives(classes, make))

    def _runner_up_classes(self, photo, canonical, pose, chosen: int) -> list[int]:
        """CLASS tokens of the next most probable classes after ``chosen`` (at most
        ``candidates - 1``, each with a probability of at least ``min_alternative``)."""
        if self.candidates <= 1:
            return []
        t = self.model.tokenizer
        probs = self.model.class_probabilities(photo, canonical, pose)[0].numpy()
        order = [int(i) for i in np.argsort(-probs) if t.CLASS0 + int(i) != chosen]
        return [t.CLASS0 + i for i in order[:self.candidates - 1] if probs[i] >= self.min_alternative]

    def _prediction(self, seq: list[int], lp: np.ndarray, body: Body | None, info: dict) -> PatternPrediction:
        """A decoded sequence and its token log-probabilities as a sized PatternPrediction."""
        lp = lp[np.isfinite(lp)]
        decoded = self.model.tokenizer.decode(seq, name="predicted")
        pattern = decoded.pattern
        garment_class = decoded.garment_class or "unknown"
        pattern.name = f"transformer_{garment_class}"
        pattern, projection = self._project(pattern, garment_class)
        pattern, sizing = _size(pattern, body)
        # the CLASS token follows BOS: its probability is the first score
        confidence = {"mean_token_probability": float(math.exp(lp.mean())) if len(lp) else 0.0,
                      "class_probability": float(math.exp(lp[0])) if len(lp) else 0.0,
                      "min_token_probability": float(math.exp(lp.min())) if len(lp) else 0.0,
                      "tokens": int(len(lp) + 1)}
        return PatternPrediction(
            pattern=pattern, garment_class=garment_class, method="fusion transformer",
            scale=float(sizing.get("scale", 1.0)),
            info={**info, "confidence": confidence, "sizing": sizing, "repairs": list(decoded.repairs),
                  "projection": projection})

    def _project(self, pattern, garment_class: str):
        """``pattern`` onto its class's design space (``dwnb.predict.project``): always, never,
        or (auto) where it is not sewable as its class intends; and the record of it."""
        from dwnb.pattern.templates import TEMPLATE_CLASSES
        from dwnb.predict.project import needs_projection, project_pattern

        if self.project == "never" or garment_class not in TEMPLATE_CLASSES:
            return pattern, {"applied": False, "why": "not asked" if self.project == "never" else "no template"}
        reason = needs_projection(pattern, garment_class)
        if self.project == "auto" and reason is None:
            return pattern, {"applied": False, "why": "the prediction is sewable as decoded"}
        projection = project_pattern(pattern, garment_class)
        record = projection.to_dict() | {"reason": reason or "always"}
        return (projection.pattern if projection.applied else pattern), record


def _size(pattern, body: Body | None):
    """The prediction sized to ``body`` as the dataset's garments were before their drape
    (``dwnb.drape.grading.size_to_body``: graded up uniformly where too small around,
    waistbands closed), so that it drapes; as predicted where there is no anny body or
    it would need more than the grading allows (said in the record)."""
    from dwnb.body import Shape, make_body
    from dwnb.drape.config import DrapeError
    from dwnb.drape.grading import size_to_body
    from dwnb.drape.placement import design_pose

    if body is None or not isinstance(body.shape, Shape):
        return pattern, {"scale": 1.0, "note": "not sized (no anny body)"}
    try:
        sized, record = size_to_body(pattern, make_body(body.shape, design_pose(pattern)))
    except (DrapeError, ValueError) as exc:
        return pattern, {"scale": 1.0, "note": f"not sized: {exc}"}
    sized.name = pattern.name
    return sized, record
