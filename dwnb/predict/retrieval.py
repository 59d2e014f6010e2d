"""The retrieval baseline of the predict stage: the nearest reference garment.

This is a **baseline**, not the paper's fusion transformer (a later issue). It
embeds a query, the segmented photo and its canonical image, and returns the
sewing pattern of the nearest sample of a reference set made by the dataset
generator (training split only), scaled to the fitted body.

What is compared (docs/predict.md):

- appearance: EfficientNet-Lite0 embeddings (ImageNet weights, frozen) of the
  garment cut out of the canonical image and of the photo, each on a grey ground
  and cropped to the garment;
- silhouette: the same embeddings of the garment mask alone (white on black), which
  do not see colour or print, only the cut;
- garment-on-skeleton ("pose") features: where the garment mask lies relative to
  the 2D skeleton (its top and bottom in torso lengths below the shoulders, how much
  of each limb bone and of the midline between the legs it covers, its width at
  hip and hem), so that sleeve and leg lengths and skirt-vs-trousers count directly.

The distance is a weighted sum of cosine distances (photo terms take the nearest of
a sample's views) and the Euclidean distance of the standardised skeleton features.
The index is a safetensors file (arrays) with a JSON sidecar (ids, classes,
patterns, body measurements), built by ``dwnb index build``.
"""
from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dwnb.body import Body
from dwnb.stages import PatternPrediction, PredictInput

if TYPE_CHECKING:
    from dwnb.core.camera import Camera

__all__ = ["RetrievalIndex", "RetrievalPredictor", "skeleton_features", "garment_crop", "silhouette",
           "landmarks_from_body", "build_index", "DEFAULT_INDEX", "SKELETON_FEATURES"]

DEFAULT_INDEX = Path(__file__).resolve().parent.parent / "data" / "retrieval" / "index.safetensors"

# mediapipe landmark ids used by the skeleton features
_LS, _RS, _LE, _RE, _LW, _RW, _LH, _RH, _LK, _RK, _LA, _RA = 11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28
SKELETON_FEATURES = ("top", "bottom", "upper_arm", "forearm", "thigh", "shin", "between_thighs", "between_shins",
                     "width_hip", "width_hem", "area")
# default weights of the distance terms (chosen on the validation split: docs/predict.md)
WEIGHTS = {"canonical_rgb": 1.0, "canonical_mask": 1.0, "photo_rgb": 0.5, "photo_mask": 0.5, "skeleton": 0.35}


def _covered(mask: np.ndarray, a, b, n: int = 12) -> float:
    """Fraction of n points along segment a-b (pixels) inside the mask (outside the image counts as not)."""
    h, w = mask.shape
    t = (np.arange(n) + 0.5) / n
    p = np.asarray(a)[None] + t[:, None] * (np.asarray(b) - np.asarray(a))[None]
    u, v = np.floor(p[:, 0]).astype(int), np.floor(p[:, 1]).astype(int)
    inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
    hit = np.zeros(n, bool)
    hit[inside] = mask[v[inside], u[inside]]
    return float(hit.mean())


def skeleton_features(mask: np.ndarray, landmarks: np.ndarray) -> np.ndarray:
    """(len(SKELETON_FEATURES),) float: the garment mask (H, W) bool against the 2D
    skeleton (33, 2) mediapipe landmarks in the same image's pixels (see the module
    docstring). Lengths are in torso lengths (mid-shoulder to mid-hip)."""
    m = np.asarray(mask, bool)
    L = np.asarray(landmarks, np.float64)
    sh, hip = 0.5 * (L[_LS] + L[_RS]), 0.5 * (L[_LH] + L[_RH])
    torso = max(float(np.linalg.norm(hip - sh)), 1.0)
    out = np.zeros(len(SKELETON_FEATURES))
    if not m.any():
        return out
    down = (hip - sh) / torso                      # the body's down direction in the image
    vv, uu = np.nonzero(m)
    pts = np.stack([uu + 0.5, vv + 0.5], axis=1)
    along = (pts - sh) @ down / torso
    across = (pts - sh) @ np.array([-down[1], down[0]]) / torso
    out[0], out[1] = np.percentile(along, 1), np.percentile(along, 99)

    def both(f):
        return 0.5 * (f("l") + f("r"))

    J = {"ls": L[_LS], "rs": L[_RS], "le": L[_LE], "re": L[_RE], "lw": L[_LW], "rw": L[_RW], "lh": L[_LH],
         "rh": L[_RH], "lk": L[_LK], "rk": L[_RK], "la": L[_LA], "ra": L[_RA]}
    out[2] = both(lambda s: _covered(m, J[s + "s"], J[s + "e"]))
    out[3] = both(lambda s: _covered(m, J[s + "e"], J[s + "w"]))
    out[4] = both(lambda s: _covered(m, J[s + "h"], J[s + "k"]))
    out[5] = both(lambda s: _covered(m, J[s + "k"], J[s + "a"]))
    knee, ankle = 0.5 * (J["lk"] + J["rk"]), 0.5 * (J["la"] + J["ra"])
    crotch = hip + 0.25 * (knee - hip)
    out[6] = _covered(m, crotch, knee)
    out[7] = _covered(m, knee, ankle)

    def width_at(level):
        sel = np.abs(along - level) < 0.05
        return float(np.ptp(across[sel])) if sel.sum() > 2 else 0.0

    out[8] = width_at(1.0)
    out[9] = width_at(out[1] - 0.05)
    out[10] = m.sum() / torso ** 2
    return out


def garment_crop(image: np.ndarray, mask: np.ndarray, margin: float = 0.08, fill: int = 128) -> np.ndarray:
    """The garment pixels of ``image`` on a grey ground, cropped to the mask's box (plus a margin)."""
    m = np.asarray(mask, bool)
    img = np.where(m[..., None], np.asarray(image, np.uint8), np.uint8(fill))
    return _crop(img, m, margin)


def silhouette(mask: np.ndarray, margin: float = 0.08) -> np.ndarray:
    """The mask as a white-on-black RGB image cropped like garment_crop."""
    m = np.asarray(mask, bool)
    img = np.repeat((m * 255).astype(np.uint8)[..., None], 3, axis=2)
    return _crop(img, m, margin)


def _crop(img, m, margin):
    if not m.any():
        return img
    vv, uu = np.nonzero(m)
    h, w = m.shape
    pad = int(round(margin * max(np.ptp(vv) + 1, np.ptp(uu) + 1)))
    return img[max(vv.min() - pad, 0):min(vv.max() + pad + 1, h), max(uu.min() - pad, 0):min(uu.max() + pad + 1, w)]


def landmarks_from_body(body: Body, camera: Camera) -> np.ndarray:
    """(33, 2) mediapipe-ordered pixel landmarks of a body seen through a camera, from
    the body's COCO keypoints (landmarks anny has no keypoint for stay at the nearest
    one it has: inner and outer eye corners at the eye, mouth at the nose, hand points
    at the wrist)."""
    from dwnb.body.estimate import COCO_FROM_MEDIAPIPE

    uv, _ = camera.project(body.keypoints)
    by_index = {COCO_FROM_MEDIAPIPE[n]: uv[k] for k, n in enumerate(body.keypoint_names) if n in COCO_FROM_MEDIAPIPE}
    out = np.zeros((33, 2))
    fallback = {1: 2, 3: 2, 4: 5, 6: 5, 9: 0, 10: 0, 17: 15, 19: 15, 21: 15, 18: 16, 20: 16, 22: 16}
    for i in range(33):
        out[i] = by_index[i] if i in by_index else by_index[fallback[i]]
    return out


@dataclass(frozen=True, eq=False)
class RetrievalIndex:
    """Reference samples: per sample its canonical image's embeddings (rgb, mask) and
    skeleton features, and per sample its photo views' embeddings (views_rgb,
    views_mask: (#samples, #views, D), missing views zero with view_valid False)."""

    sample_ids: tuple
    classes: tuple
    patterns: tuple            # GarmentCode JSON dicts (cm)
    heights_cm: np.ndarray     # reference body heights
    girths_cm: np.ndarray      # mean of bust, waist and hips
    canonical_rgb: np.ndarray
    canonical_mask: np.ndarray
    canonical_skeleton: np.ndarray
    views_rgb: np.ndarray
    views_mask: np.ndarray
    views_skeleton: np.ndarray
    view_valid: np.ndarray
    info: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.sample_ids)

    # --- storage ------------------------------------------------------------------
    _ARRAYS = ("heights_cm", "girths_cm", "canonical_rgb", "canonical_mask", "canonical_skeleton", "views_rgb",
               "views_mask", "views_skeleton", "view_valid")

    def save(self, path: str | Path) -> Path:
        from safetensors.numpy import save_file

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {}
        for name in self._ARRAYS:
            a = np.ascontiguousarray(getattr(self, name))
            arrays[name] = a.astype(np.float16) if a.dtype == np.float32 and a.ndim >= 2 and a.shape[-1] > 64 else a
        arrays["view_valid"] = arrays["view_valid"].astype(np.uint8)
        save_file(arrays, str(path))
        sidecar = {"sample_ids": list(self.sample_ids), "classes": list(self.classes), "patterns": list(self.patterns),
                   "info": self.info}
        path.with_suffix(".json").write_text(json.dumps(sidecar) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path | None = None) -> "RetrievalIndex":
        from safetensors.numpy import load_file

        path = Path(path or DEFAULT_INDEX)
        side = path.with_suffix(".json")
        if not path.is_file() or not side.is_file():
            raise FileNotFoundError(f"retrieval index: {path} (and its {side.name}) not found; build one with "
                                    "`dwnb index build DATASET_DIR --out PATH`")
        arrays = load_file(str(path))
        meta = json.loads(side.read_text())
        kw = {n: arrays[n].astype(np.float32) if arrays[n].dtype == np.float16 else arrays[n] for n in cls._ARRAYS}
        kw["view_valid"] = kw["view_valid"].astype(bool)
        n = len(meta["sample_ids"])
        if any(len(kw[k]) != n for k in cls._ARRAYS) or len(meta["patterns"]) != n:
            raise ValueError(f"retrieval index {path}: arrays and sidecar disagree on the number of samples")
        return cls(tuple(meta["sample_ids"]), tuple(meta["classes"]), tuple(meta["patterns"]), info=meta["info"],
                   **kw)

    def subset(self, keep: ArrayLike) -> "RetrievalIndex":
        keep = np.asarray(keep)
        pick = lambda t: tuple(t[i] for i in np.flatnonzero(keep)) if keep.dtype == bool else tuple(t[i] for i in keep)
        return RetrievalIndex(pick(self.sample_ids), pick(self.classes), pick(self.patterns),
                              info=dict(self.info), **{n: getattr(self, n)[keep] for n in self._ARRAYS})


class _Embedder:
    def __init__(self):
        from dwnb.backbone import ImageEncoder

        self.encoder = ImageEncoder()

    def pair(self, image, mask) -> tuple[np.ndarray, np.ndarray]:
        e = self.encoder.embed([garment_crop(image, mask), silhouette(mask)])
        return e[0], e[1]


def build_index(dataset_dir: str | Path, split: str = "train", progress: Callable[[int, int], object] | None = None,
                max_views: int = 4) -> RetrievalIndex:
    """An index over the finished samples of ``split`` in a dataset made by the ``draped`` worker."""
    from PIL import Image

    from dwnb.body import Shape, make_body, measure, named_pose
    from dwnb.dataset.generate import finished_samples
    from dwnb.dataset.layout import camera_of, view_garment_mask, view_pose

    root = Path(dataset_dir)
    rows = [r for r in finished_samples(root) if r.get("split") == split]
    emb = _Embedder()
    ids, classes, patterns, heights, girths = [], [], [], [], []
    c_rgb, c_mask, c_sk, v_rgb, v_mask, v_sk, v_ok = [], [], [], [], [], [], []
    for k, row in enumerate(rows):
        folder = root / row["path"] if "path" in row else None
        if folder is None or not (folder / "meta.json").is_file():
            continue
        meta = json.loads((folder / "meta.json").read_text())
        if "canonical" not in meta:
            continue  # a pattern-only sample
        shape = Shape(**meta["body"]["shape"])
        m = measure(shape)
        canon = np.asarray(Image.open(folder / meta["canonical"]["image"]).convert("RGB"))
        cmask = np.asarray(Image.open(folder / meta["canonical"]["mask"])) == 255
        t_body = make_body(shape, named_pose("t_pose"))
        cam = camera_of(meta["canonical"]["camera"])
        a, b = emb.pair(canon, cmask)
        c_rgb.append(a)
        c_mask.append(b)
        c_sk.append(skeleton_features(cmask, landmarks_from_body(t_body, cam)))
        vr, vm, vs, ok = [], [], [], []
        for view in meta.get("views", [])[:max_views]:
            posed = make_body(shape, view_pose(meta, view))
            img = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
            vmask = view_garment_mask(folder, meta, view)
            a, b = emb.pair(img, vmask)
            vr.append(a)
            vm.append(b)
            vs.append(skeleton_features(vmask, landmarks_from_body(posed, camera_of(view["camera"]))))
            ok.append(True)
        while len(vr) < max_views:
            vr.append(np.zeros_like(c_rgb[-1]))
            vm.append(np.zeros_like(c_rgb[-1]))
            vs.append(np.zeros(len(SKELETON_FEATURES)))
            ok.append(False)
        v_rgb.append(vr)
        v_mask.append(vm)
        v_sk.append(vs)
        v_ok.append(ok)
        ids.append(meta.get("sample_id", folder.name))
        classes.append(meta.get("class", row.get("class")))
        patterns.append(json.loads((folder / "pattern.json").read_text()))
        heights.append(m.height)
        girths.append((m.bust + m.waist + m.hips) / 3)
        if progress is not None:
            progress(k + 1, len(rows))
    if not ids:
        raise ValueError(f"{root}: no finished '{split}' samples with renders (made by the 'draped' worker)")
    manifest = json.loads((root / "manifest.json").read_text()) if (root / "manifest.json").is_file() else {}
    info = {"dataset": str(root.name), "split": split, "samples": len(ids), "weights": WEIGHTS,
            "generator": f"{manifest.get('generator')} {manifest.get('generator_version')}",
            "seeds": sorted({r.get("seed") for r in manifest.get("runs", [])} - {None}),
            "runs": [{k: r.get(k) for k in ("seed", "n", "views", "worker", "settings")} for r in manifest.get("runs", [])],
            "built": time.strftime("%Y-%m-%d"), "backbone": "EfficientNet-Lite0 (ImageNet), frozen"}
    return RetrievalIndex(tuple(ids), tuple(classes), tuple(patterns), np.array(heights), np.array(girths),
                          np.stack(c_rgb).astype(np.float32), np.stack(c_mask).astype(np.float32), np.stack(c_sk),
                          np.array(v_rgb, np.float32), np.array(v_mask, np.float32), np.array(v_sk),
                          np.array(v_ok, bool), info)


class RetrievalPredictor:
    """The predict stage's baseline: ``predictor(query, body=None) -> PatternPrediction``
    with the nearest reference sample's pattern, scaled to ``body`` when given; the next
    ``alternatives`` neighbours' patterns are its alternatives (draped in turn by the
    pipeline where the best does not drape)."""

    name = "retrieval"

    def __init__(self, index: RetrievalIndex | str | Path | None = None, weights: dict | None = None, k: int = 5,
                 alternatives: int = 2):
        self.index = index if isinstance(index, RetrievalIndex) else RetrievalIndex.load(index)
        self.weights = dict(WEIGHTS, **(weights or {}))
        self.k = int(k)
        self.alternatives = max(0, min(int(alternatives), self.k - 1))
        sk = np.concatenate([self.index.canonical_skeleton, self.index.views_skeleton[self.index.view_valid]])
        self._mu, self._sd = sk.mean(0), sk.std(0) + 1e-6
        self._emb: _Embedder | None = None

    def _embed(self, image, mask):
        if self._emb is None:
            self._emb = _Embedder()
        return self._emb.pair(image, mask)

    def distances(self, query: PredictInput) -> tuple[np.ndarray, dict]:
        """(#samples,) distances to every reference sample, and each term's array."""
        ix, w = self.index, self.weights
        terms = {}
        sk_terms = []
        if query.canonical is not None:
            if query.canonical_mask is None:
                raise ValueError("query: the canonical image needs its garment mask (canonical_mask)")
            a, b = self._embed(query.canonical, query.canonical_mask)
            terms["canonical_rgb"] = 1 - ix.canonical_rgb @ a
            terms["canonical_mask"] = 1 - ix.canonical_mask @ b
            if query.canonical_landmarks is not None:
                f = (skeleton_features(query.canonical_mask, query.canonical_landmarks) - self._mu) / self._sd
                sk_terms.append(np.linalg.norm((ix.canonical_skeleton - self._mu) / self._sd - f, axis=1))
        if query.photo is not None:
            if query.photo_mask is None:
                raise ValueError("query: the photo needs its garment mask (photo_mask)")
            a, b = self._embed(query.photo, query.photo_mask)
            big = np.where(ix.view_valid, 0.0, np.inf)
            terms["photo_rgb"] = (1 - ix.views_rgb @ a + big).min(1)
            terms["photo_mask"] = (1 - ix.views_mask @ b + big).min(1)
            if query.photo_landmarks is not None:
                f = (skeleton_features(query.photo_mask, query.photo_landmarks) - self._mu) / self._sd
                d = np.linalg.norm((ix.views_skeleton - self._mu) / self._sd - f, axis=2) + big
                sk_terms.append(d.min(1))
        if sk_terms:
            terms["skeleton"] = np.mean(sk_terms, axis=0)
        if not terms:
            raise ValueError("query: give a canonical image or a photo (with its garment mask)")
        total = np.sum([w[k] * v for k, v in terms.items()], axis=0)
        return total, terms

    def __call__(self, query: PredictInput, body: Body | None = None) -> PatternPrediction:
        t0 = time.perf_counter()
        d, terms = self.distances(query)
        order = np.argsort(d, kind="stable")[: self.k]
        neighbours = tuple({"sample_id": self.index.sample_ids[i], "class": self.index.classes[i],
                            "distance": float(d[i])} for i in order)
        # the alternatives (draped in turn where the best does not drape): the next neighbours
        alternatives = tuple(self._prediction(int(i), body, terms, neighbours, rank + 2)
                             for rank, i in enumerate(order[1:self.alternatives + 1]))
        best = self._prediction(int(order[0]), body, terms, neighbours, 1)
        best.info["seconds"] = time.perf_counter() - t0
        return dataclasses.replace(best, alternatives=alternatives)

    def _prediction(self, i: int, body: Body | None, terms: dict, neighbours: tuple, rank: int) -> PatternPrediction:
        """Sample ``i``'s pattern scaled to ``body`` (height and girths, within x0.8-1.25)."""
        from dwnb.pattern import pattern_from_dict

        pattern = pattern_from_dict(self.index.patterns[i], name=self.index.sample_ids[i])
        factor = 1.0
        if body is not None:
            from dwnb.body import Shape, measure

            if not isinstance(body.shape, Shape):
                raise ValueError(f"body: scaling to the body needs an anny body (a Shape), got a {body.model!r} body")
            m = measure(body.shape)
            ratio_h = m.height / float(self.index.heights_cm[i])
            ratio_g = (m.bust + m.waist + m.hips) / 3 / float(self.index.girths_cm[i])
            factor = float(np.clip(np.sqrt(ratio_h * ratio_g), 0.8, 1.25))
            pattern = pattern.scaled(factor)
        pattern.name = f"retrieved_{self.index.sample_ids[i]}"
        return PatternPrediction(
            pattern=pattern, garment_class=self.index.classes[i], method="retrieval baseline",
            neighbours=neighbours, scale=factor,
            info={"terms": {k: float(v[i]) for k, v in terms.items()}, "index_samples": len(self.index), "rank": rank,
                  "note": "retrieval baseline: the nearest training-split sample's pattern, not a learned prediction"})
