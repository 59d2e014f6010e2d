"""Evaluating predictors on a generated dataset (``dwnb eval``).

Every (view, garment seen in it) of the chosen split is one example, as in the
training cache. Its ``PredictInput`` is built the way the run-time pipeline builds it:

- ``inputs="truth"``: the view's ground-truth pose (the body's keypoints seen by its
  camera, with landmark noise as an estimate has: ``pose_from_body``), its body and the
  garment's true mask; the canonical image by the offline canonicaliser from that pose.
- ``inputs="estimated"``: mediapipe's pose estimate of the photo, the fitted body, and
  the segmenter's garment mask that overlaps the true one most (IoU); a view the pose
  estimator or the canonicaliser refuses, or where no segmented garment overlaps the
  garment (IoU < 0.1), is counted as *refused*.

Metrics are METRICS.md's (``dwnb.predict.metrics.evaluate_patterns``, panels matched by
name where the prediction has the truth's panel names, otherwise by the Hungarian
assignment on shape L2) plus the class accuracy, over the answered examples, overall
and per class, with the share answered. The Chamfer distance drapes the prediction on
the design's body in its design pose and compares it with the sample's own drape
(``garment_<k>_tpose.obj``), on one view per design, for at most ``chamfer_designs``
designs (draping takes minutes each: 0 leaves it out).
"""
from __future__ import annotations

import dataclasses
import json
import time
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dwnb.body import Body
from dwnb.pattern import Pattern
from dwnb.stages import PatternPrediction, PredictInput, Predictor

__all__ = ["EvalExample", "examples", "evaluate", "MajorityPredictor", "make_predictor", "PREDICTORS"]

PREDICTORS = ("transformer", "retrieval", "majority")
_MIN_IOU = 0.1


@dataclass
class EvalExample:
    """One garment in one view: where it comes from, its input, body and true pattern;
    ``refused`` says why no input could be made (estimated inputs only)."""

    sample_id: str
    split: str
    garment_class: str
    view: int
    label: int
    framing: str
    folder: Path
    garment: dict
    truth: Pattern
    query: PredictInput | None
    body: Body | None
    refused: str | None = None


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 0.0


def _estimated(img: np.ndarray, mask: np.ndarray, canon, segment) -> tuple[PredictInput | None, Body | None,
                                                                          str | None]:
    from dwnb.body.estimate import estimate_pose
    from dwnb.body.fit import fit_body

    try:
        pose = estimate_pose(img)
        fit = fit_body(pose)
        canonical = canon(img, pose=pose)
    except ValueError as exc:
        return None, None, str(exc)
    masks = [np.asarray(m, bool) for m in segment(img, pose).garment_masks()]  # one per garment found
    ious = [_iou(m, mask) for m in masks]
    if not ious or max(ious) < _MIN_IOU:
        return None, None, f"no segmented garment overlaps it (best IoU {max(ious, default=0.0):.2f})"
    best = masks[int(np.argmax(ious))]
    return _query(img, best, pose, canonical), fit.body, None


def _query(img, mask, pose, canonical) -> PredictInput:
    cmask = canonical.warp.warp_mask(mask) if canonical.warp is not None else np.zeros(canonical.image.shape[:2], bool)
    return PredictInput(canonical=canonical.image, canonical_mask=np.asarray(cmask, bool),
                        canonical_landmarks=canonical.target_landmarks, photo=img, photo_mask=mask,
                        photo_landmarks=pose.landmarks, pose=pose)


def examples(dataset: str | Path, split: str = "test", inputs: str = "truth", views: int | None = None,
             designs: int | None = None, noise: float = 0.02, seed: int = 0,
             segmenter: Callable | None = None, canonical: str = "offline") -> Iterator[EvalExample]:
    """The examples of ``split`` (``"all"``: every split) of the finished layout-2
    samples of ``dataset``: at most ``views`` views per design (evenly spread) and
    ``designs`` designs (first in index order); see the module doc for ``inputs``
    (``segmenter``: the estimated inputs' segment stage, default the pipeline's).
    ``canonical`` (truth inputs): the canonical stream from the ``"offline"``
    canonicaliser (as the pipeline), ``"none"`` (no canonical image: the stream is
    zeros) or the sample's ``"true"`` canonical render of the garment alone in the
    T-pose (canonical_<i>.png and its mask, as the generator rendered it)."""
    from PIL import Image

    from dwnb.body import Shape, make_body
    from dwnb.canonicalise.offline import OfflineCanonicaliser
    from dwnb.dataset.generate import finished_samples
    from dwnb.dataset.layout import camera_of, view_pose
    from dwnb.predict.cache import MIN_PIXELS
    from dwnb.predict.inputs import pose_from_body

    if inputs not in ("truth", "estimated"):
        raise ValueError(f"inputs: expected 'truth' or 'estimated', got {inputs!r}")
    if canonical not in CANONICAL_SOURCES:
        raise ValueError(f"canonical: expected one of {', '.join(CANONICAL_SOURCES)}, got {canonical!r}")
    root = Path(dataset)
    rows = [r for r in finished_samples(root) if split == "all" or r["split"] == split]
    if not rows:
        raise ValueError(f"{root}: no finished samples in the {split!r} split")
    canon = OfflineCanonicaliser(size=256)
    if inputs == "estimated" and segmenter is None:
        from dwnb.segment import default_segmenter

        segmenter = default_segmenter()
    for n, row in enumerate(rows[:designs] if designs is not None else rows):
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        if meta.get("layout") != 2:
            continue
        rng = np.random.default_rng([seed, n])
        truths = {g["label"]: (g, Pattern.load(folder / g["pattern"])) for g in meta["garments"]}
        shape = Shape(**meta["body"]["shape"])
        bodies: dict = {}  # one body a pose (its views share it)
        picks: list[int] = list(range(len(meta["views"])))
        if views is not None and views < len(meta["views"]):
            picks = sorted({int(round(x)) for x in np.linspace(0, len(meta["views"]) - 1, views)})
        for j in picks:
            view = meta["views"][j]
            img = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
            labels = np.asarray(Image.open(folder / view["labels"]))
            if view["pose"] not in bodies:
                bodies[view["pose"]] = make_body(shape, view_pose(meta, view))
            truth_body = bodies[view["pose"]]
            shared: dict = {}
            for label, (g, truth) in truths.items():
                mask = labels == label
                if mask.sum() < MIN_PIXELS:
                    continue
                base = dict(sample_id=row["sample_id"], split=row["split"], garment_class=g["class"], view=j,
                            label=int(label), framing=view["framing"]["framing"], folder=folder, garment=g,
                            truth=truth)
                if inputs == "estimated":
                    query, body, refused = _estimated(img, mask, canon, segmenter)
                    yield EvalExample(**base, query=query, body=body, refused=refused)
                    continue
                if "canonical" not in shared:
                    pose = pose_from_body(truth_body, camera_of(view["camera"]), labels, noise=noise, rng=rng)
                    try:
                        shared["canonical"], shared["pose"] = canon(img, pose=pose), pose
                    except ValueError as exc:
                        shared["canonical"], shared["refused"] = None, str(exc)
                if shared["canonical"] is None:
                    yield EvalExample(**base, query=None, body=None, refused=shared["refused"])
                    continue
                query = _query(img, mask, shared["pose"], shared["canonical"])
                if canonical == "none":
                    query = dataclasses.replace(query, canonical=None, canonical_mask=None)
                elif canonical == "true":
                    query = dataclasses.replace(query, **_true_canonical(folder, g))
                yield EvalExample(**base, query=query, body=truth_body)


#: where the truth inputs' canonical stream comes from (``examples(canonical=...)``)
CANONICAL_SOURCES = ("offline", "none", "true")


def _true_canonical(folder: Path, garment: dict) -> dict:
    """The sample's own canonical render of ``garment`` alone in the T-pose and its mask."""
    from PIL import Image

    c = garment["canonical"]
    return {"canonical": np.asarray(Image.open(folder / c["image"]).convert("RGB")),
            "canonical_mask": np.asarray(Image.open(folder / c["mask"])) > 127}


class MajorityPredictor:
    """The trivial baseline: whatever the input, the training split's most common garment
    class, with that class's medoid design (the one with the least mean shape L2 to the
    others, over at most 40 of them)."""

    name = "majority"

    def __init__(self, pattern: Pattern, garment_class: str, counts: dict):
        self.pattern, self.garment_class, self.counts = pattern, garment_class, dict(counts)

    @classmethod
    def from_dataset(cls, dataset: str | Path, split: str = "train") -> "MajorityPredictor":
        from dwnb.dataset.generate import finished_samples
        from dwnb.predict.metrics import evaluate_patterns

        root = Path(dataset)
        found: dict[str, list[Path]] = {}
        for row in finished_samples(root):
            if row["split"] != split:
                continue
            meta = json.loads((root / row["path"] / "meta.json").read_text())
            for g in meta.get("garments", []):
                found.setdefault(g["class"], []).append(root / row["path"] / g["pattern"])
        if not found:
            raise ValueError(f"{root}: no finished {split!r} samples to count classes in")
        counts = Counter({k: len(v) for k, v in found.items()})
        top = sorted(counts, key=lambda k: (-counts[k], k))[0]
        designs = [Pattern.load(p) for p in found[top][:40]]
        if len(designs) == 1:
            return cls(designs[0], top, counts)
        cost = [evaluate_patterns([d] * (len(designs) - 1), [e for e in designs if e is not d]).shape_l2
                for d in designs]
        return cls(designs[int(np.argmin(cost))], top, counts)

    def __call__(self, query: PredictInput, body: Body | None = None) -> PatternPrediction:
        return PatternPrediction(pattern=self.pattern.copy(), garment_class=self.garment_class,
                                 method="majority baseline", info={"class_counts": self.counts})


def make_predictor(name: str, dataset: str | Path | None = None, model: str | Path | None = None,
                   project: str = "auto") -> Predictor:
    """A predictor by name: ``transformer`` (``model`` or the shipped one; ``project`` as
    TransformerPredictor's), ``retrieval``
    (an index of ``dataset``'s training split, or the shipped index without one),
    ``majority`` (from ``dataset``'s training split)."""
    if name == "transformer":
        from dwnb.predict.transformer import TransformerPredictor

        return TransformerPredictor(model, candidates=1, project=project)  # the best prediction is scored
    if name == "retrieval":
        from dwnb.predict.retrieval import RetrievalPredictor, build_index

        return RetrievalPredictor(build_index(dataset) if dataset is not None else None)
    if name == "majority":
        if dataset is None:
            raise ValueError("majority: needs a dataset (its training split's classes)")
        return MajorityPredictor.from_dataset(dataset)
    raise ValueError(f"predictor: expected one of {', '.join(PREDICTORS)}, got {name!r}")


def _summary(preds: list[Pattern], truths: list[Pattern], right: list[bool], n_all: int) -> dict:
    from dwnb.predict.metrics import evaluate_patterns

    out = {"examples": n_all, "answered": len(preds) / n_all if n_all else float("nan")}
    if preds:
        out |= evaluate_patterns(preds, truths, match="auto").as_dict()
        out["class_accuracy"] = float(np.mean(right))
    return out


def _chamfer(example: EvalExample, pattern: Pattern) -> float:
    import trimesh

    from dwnb.body import Shape, make_body
    from dwnb.drape import DrapeConfig, drape
    from dwnb.drape.placement import design_pose
    from dwnb.predict.metrics import chamfer_distance

    meta = json.loads((example.folder / "meta.json").read_text())
    truth = trimesh.load(example.folder / example.garment["tpose_obj"], process=False, force="mesh")
    assert isinstance(truth, trimesh.Trimesh)
    # the sample's own drape is of its garment alone in the design pose; so is this one
    body = make_body(Shape(**meta["body"]["shape"]), design_pose(example.truth))
    result = drape(pattern, body=body, pose=None,
                   config=DrapeConfig(max_edge=float(meta["drape"].get("max_edge_cm", 6.0))))
    return chamfer_distance(result.garment_vertices(0), result.garments[0].faces, truth.vertices, truth.faces)


def evaluate(dataset: str | Path, predictor: Predictor, split: str = "test", inputs: str = "truth",
             views: int | None = None, designs: int | None = None, chamfer_designs: int = 0,
             progress: Callable[[int, str], object] | None = None,
             prepared: list[EvalExample] | None = None) -> dict:
    """METRICS.md's metrics of ``predictor`` on ``dataset``'s ``split`` (module doc):
    {"overall": {...}, "per_class": {class: {...}}, "chamfer": {...}, "refusals": [...],
    "seconds_per_prediction": s, ...}. ``prepared``: the examples already made by
    ``examples`` (to score several predictors on the same inputs)."""
    t0 = time.perf_counter()
    by_class: dict[str, list] = {}
    refusals: list[dict] = []
    chamfers: dict[str, float] = {}
    seconds = []
    n = 0
    source = prepared if prepared is not None else examples(dataset, split, inputs, views, designs)
    for n, ex in enumerate(source, 1):
        entry = by_class.setdefault(ex.garment_class, [])
        if ex.query is None:
            refusals.append({"sample_id": ex.sample_id, "view": ex.view, "label": ex.label, "why": ex.refused})
            entry.append(None)
            continue
        t = time.perf_counter()
        p = predictor(ex.query, ex.body)
        seconds.append(time.perf_counter() - t)
        entry.append((p.pattern, ex.truth, p.garment_class == ex.garment_class))
        key = f"{ex.sample_id}/{ex.label}"
        if len(chamfers) < chamfer_designs and key not in chamfers:
            try:
                chamfers[key] = _chamfer(ex, p.pattern)
            except Exception as exc:  # a prediction that does not drape: said, not averaged
                chamfers[key] = float("nan")
                refusals.append({"sample_id": ex.sample_id, "view": ex.view, "label": ex.label,
                                 "why": f"chamfer drape failed: {exc}"})
        if progress:
            progress(n, ex.sample_id)

    def summary(items: list) -> dict:
        ok = [x for x in items if x is not None]
        return _summary([x[0] for x in ok], [x[1] for x in ok], [x[2] for x in ok], len(items))

    every = [x for items in by_class.values() for x in items]
    if not every:
        raise ValueError(f"{dataset}: no example in the {split!r} split (no garment shows in any view)")
    done = [v for v in chamfers.values() if np.isfinite(v)]
    return {"predictor": getattr(predictor, "name", type(predictor).__name__), "split": split, "inputs": inputs,
            "overall": summary(every), "per_class": {k: summary(v) for k, v in sorted(by_class.items())},
            "chamfer": {"designs": len(chamfers), "draped": len(done),
                        "chamfer_distance": float(np.mean(done)) if done else float("nan")},
            "refusals": refusals, "seconds_per_prediction": float(np.mean(seconds)) if seconds else float("nan"),
            "seconds": round(time.perf_counter() - t0, 1)}
