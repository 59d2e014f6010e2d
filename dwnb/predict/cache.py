"""The training cache: a dataset's views turned into the fusion transformer's inputs
once, with the frozen backbone, so that training only runs the transformer.

One example per (view, garment seen in it): the segmented garment photo and the
canonical image (the run-time offline canonicaliser, driven by the view's ground-truth
pose with landmark noise as an estimate would have: ``inputs.pose_from_body``), each as
49 backbone tokens projected to FEATURES numbers plus the garment's coverage of each
cell; the pose tokens; the garment's pattern as tokens. Written in shards
(``shard_<k>.npz``) with ``index.jsonl`` (one line per example: sample, split, view,
garment, class, whether it is an augmented copy) and ``cache.json`` (what made it).
Resumable: a sample already in the index is skipped.

Augmentation, as a fixed number of copies (the backbone is frozen, so the features are
computed once): each training view gives one more example, flipped left to right on a
coin toss (landmarks, joints and panels relabelled left <-> right: ``dwnb.predict.flip``),
colours jittered and cropped with another margin and offset. On top of it, training
adds feature noise and stream dropout per step (``dwnb.predict.train``).

    photo      (N, 49, FEATURES + 1) float16   canonical (N, 49, FEATURES + 1) float16
    pose       (N, 3, 99) float32              tokens, types, panels (N, L) int16 (PAD 0)
"""
from __future__ import annotations

import json
import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from dwnb.backbone import ImageEncoder

__all__ = ["build_cache", "load_cache", "FEATURES", "project", "stream_features", "MIN_PIXELS"]

FEATURES = 256        # the backbone's 1280 channels through a fixed random projection
MIN_PIXELS = 150      # a garment showing fewer pixels in a view is not an example
_PROJECTION_SEED = 20261218


def project(tokens: np.ndarray) -> np.ndarray:
    """(..., 1280) backbone features -> (..., FEATURES): a fixed orthonormal projection
    (seeded, the same at training and at run time), scaled to keep the features' norm."""
    q = _projection(tokens.shape[-1])
    return (tokens @ q * np.sqrt(tokens.shape[-1] / FEATURES)).astype(np.float32)


@lru_cache(maxsize=2)
def _projection(width: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(_PROJECTION_SEED).normal(size=(width, FEATURES)))
    return q


def _colour_jitter(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A photo's colours varied as cameras and light do: per-channel gain, brightness,
    contrast about the mean and a gamma."""
    x = img.astype(np.float32) / 255.0
    x = x * rng.uniform(0.85, 1.15, 3) * rng.uniform(0.8, 1.2)
    x = (x - x.mean()) * rng.uniform(0.8, 1.2) + x.mean()
    x = np.clip(x, 0.0, 1.0) ** rng.uniform(0.8, 1.25)
    return (x * 255.0 + 0.5).astype(np.uint8)


def _variants(img, labels, pose, body, augment: bool, rng):
    """(image, labels, PoseEstimate, joint rotations, flipped, crop) per copy of a view:
    the view itself, then with ``augment`` one augmented copy: flipped left to right (a
    coin toss), colours jittered, a random crop margin and offset."""
    from dwnb.body import mirror_pose
    from dwnb.predict.flip import flip_pose_estimate

    out = [(img, labels, pose, body.pose.rotvecs, False, (0.1, (0.0, 0.0)))]
    if augment:
        flip = bool(rng.random() < 0.5)
        a_img, a_labels = (img[:, ::-1], labels[:, ::-1]) if flip else (img, labels)
        a_pose = flip_pose_estimate(pose) if flip else pose
        a_rot = mirror_pose(body.pose).rotvecs if flip else body.pose.rotvecs
        crop = (float(rng.uniform(0.02, 0.25)), (float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))))
        out.append((_colour_jitter(np.ascontiguousarray(a_img), rng), np.ascontiguousarray(a_labels), a_pose,
                    a_rot, flip, crop))
    return out


def _examples(folder: Path, meta: dict, tok, canon, noise: float, rng, augment: bool = False) -> list[dict]:
    """The examples of one sample: inputs as images (not yet through the backbone). With
    ``augment``, each view also gives an augmented copy (``_variants``); a flipped copy
    only for garments whose pattern is mirror-symmetric (``dwnb.predict.flip``), which
    keep their target tokens."""
    from PIL import Image

    from dwnb.body import Shape, make_body
    from dwnb.canonicalise.warp import warp_mask
    from dwnb.dataset.layout import camera_of, view_pose
    from dwnb.pattern import Pattern
    from dwnb.predict.flip import is_mirror_symmetric
    from dwnb.predict.inputs import canonical_garment_image, garment_image, pose_from_body, pose_tokens

    targets = {}
    for g in meta["garments"]:
        pattern = Pattern.load(folder / g["pattern"])
        targets[g["label"]] = (g, tok.encode(pattern, g["class"]), is_mirror_symmetric(pattern))
    shape = Shape(**meta["body"]["shape"])
    out = []
    bodies: dict = {}
    for j, view in enumerate(meta["views"]):
        if view["pose"] not in bodies:
            bodies[view["pose"]] = make_body(shape, view_pose(meta, view))
        body = bodies[view["pose"]]
        img = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
        labels = np.asarray(Image.open(folder / view["labels"]))
        pose = pose_from_body(body, camera_of(view["camera"]), labels, noise=noise, rng=rng)
        copies = _variants(img, labels, pose, body, augment, rng)
        for copy, (v_img, v_labels, v_pose, rotvecs, flipped, (margin, shift)) in enumerate(copies):
            canonical = None
            for label, (g, seq, symmetric) in targets.items():
                mask = v_labels == label
                if mask.sum() < MIN_PIXELS or (flipped and not symmetric):
                    continue
                if canonical is None:
                    try:
                        canonical = canon(v_img, pose=v_pose)
                    except ValueError:  # a view the canonicaliser refuses (too small, no body in frame)
                        break
                photo_img, photo_mask = garment_image(v_img, mask, margin=margin, shift=shift)
                canon_img, canon_mask = canonical_garment_image(canonical.image, warp_mask(mask, canonical))
                out.append({"view": j, "label": int(label), "class": g["class"], "primary": bool(g["primary"]),
                            "framing": view["framing"]["framing"], "photo": photo_img, "photo_mask": photo_mask,
                            "canonical": canon_img, "canonical_mask": canon_mask,
                            "pose": pose_tokens(v_pose, body, rotvecs), "seq": seq,
                            "augmented": copy > 0, "flipped": flipped})
    return out


def stream_features(encoder: ImageEncoder, images: list[np.ndarray], masks: list[np.ndarray]) -> np.ndarray:
    """(n, 49, FEATURES + 1) float16: an image stream as the model reads it, the
    backbone's tokens of ``images`` through the fixed projection, each with its ``masks``'
    coverage of the cell (the cache stores it, the run-time predictor computes it)."""
    from dwnb.predict.inputs import mask_coverage

    f = project(encoder.tokens(images))                                            # (n, 49, FEATURES)
    cov = np.stack([mask_coverage(m) for m in masks])[..., None]                   # (n, 49, 1)
    return np.concatenate([f, cov], axis=2).astype(np.float16)


def _write_shard(root: Path, k: int, batch: list[dict], encoder, max_len: int) -> None:
    photo = stream_features(encoder, [e["photo"] for e in batch], [e["photo_mask"] for e in batch])
    canonical = stream_features(encoder, [e["canonical"] for e in batch], [e["canonical_mask"] for e in batch])
    L = max_len
    arrays: dict[str, Any] = {"photo": photo, "canonical": canonical, "pose": np.stack([e["pose"] for e in batch])}
    for i, name in enumerate(("tokens", "types", "panels")):
        a = np.zeros((len(batch), L), np.int16)
        for r, e in enumerate(batch):
            s = e["seq"][i]
            a[r, :len(s)] = s
        arrays[name] = a
    tmp = root / f"shard_{k:05d}.tmp.npz"
    np.savez(tmp, **arrays)
    tmp.replace(root / f"shard_{k:05d}.npz")


def build_cache(dataset: str | Path, out: str | Path, splits: tuple[str, ...] = ("train", "val", "test"),
                noise: float = 0.02, shard_size: int = 256, max_len: int = 320, seed: int = 0,
                limit: int | None = None, augment: bool = True,
                progress: Callable[[int, int, str], object] | None = None) -> dict:
    """Turns the finished layout-2 samples of ``dataset`` in ``splits`` into the cache at
    ``out`` (see the module doc); ``augment``: each training-split view also gives one
    augmented copy (a flip with left/right relabelling, colour, crop; validation and
    test views stay as they are). Returns counts {samples, examples, skipped, seconds}."""
    from dwnb.canonicalise.offline import OfflineCanonicaliser
    from dwnb.dataset.generate import finished_samples
    from dwnb.backbone import ImageEncoder
    from dwnb.predict.tokens import PatternTokenizer

    root, out = Path(dataset), Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {json.loads(l)["sample_id"] for l in (out / "index.jsonl").read_text().splitlines() if l.strip()} \
        if (out / "index.jsonl").is_file() else set()
    rows = [r for r in finished_samples(root) if r["split"] in splits and r["sample_id"] not in done]
    rows = rows[:limit] if limit is not None else rows
    (out / "cache.json").write_text(json.dumps({"dataset": str(root), "splits": list(splits), "noise": noise,
                                                "features": FEATURES, "projection_seed": _PROJECTION_SEED,
                                                "backbone": "efficientnet-lite0", "max_len": max_len,
                                                "augment": augment}, indent=1))
    tok, canon, encoder = PatternTokenizer(), OfflineCanonicaliser(size=256), ImageEncoder(batch_size=32)
    shard = len(list(out.glob("shard_*.npz")))
    pending: list[dict] = []
    pending_index: list[dict] = []
    made = skipped = 0
    start = time.perf_counter()

    def flush():
        nonlocal shard, pending, pending_index
        if not pending:
            return
        _write_shard(out, shard, pending, encoder, max_len)
        with open(out / "index.jsonl", "a") as fh:  # after the shard: an index line always has its data
            for i, line in enumerate(pending_index):
                fh.write(json.dumps(dict(line, shard=shard, row=i)) + "\n")
        shard += 1
        pending, pending_index = [], []

    for n, row in enumerate(rows, 1):
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        if meta.get("layout") != 2:
            skipped += 1
            continue
        rng = np.random.default_rng([seed, n])
        try:
            examples = _examples(folder, meta, tok, canon, noise, rng, augment=augment and row["split"] == "train")
        except ValueError as exc:  # a pattern the vocabulary cannot hold
            skipped += 1
            print(f"cache: {row['sample_id']} skipped ({exc})")
            continue
        for e in examples:
            pending.append(e)
            pending_index.append({"sample_id": row["sample_id"], "split": row["split"], "view": e["view"],
                                  "label": e["label"], "class": e["class"], "primary": e["primary"],
                                  "framing": e["framing"], "length": int(len(e["seq"][0])),
                                  "augmented": e["augmented"], "flipped": e["flipped"]})
            if len(pending) >= shard_size:
                flush()
        made += len(examples)
        if progress:
            progress(n, len(rows), row["sample_id"])
    flush()
    return {"samples": len(rows) - skipped, "examples": made, "skipped": skipped,
            "seconds": round(time.perf_counter() - start, 1)}


def load_cache(root: str | Path, split: str | None = None) -> tuple[dict, list[dict]]:
    """(arrays, index rows) of the cache at ``root``, only ``split``'s examples when given:
    arrays as in the module doc, stacked over the shards in index order."""
    root = Path(root)
    rows = [json.loads(l) for l in (root / "index.jsonl").read_text().splitlines() if l.strip()] \
        if (root / "index.jsonl").is_file() else []
    if not rows:
        raise ValueError(f"{root}: not a training cache (no index.jsonl with examples)")
    rows = [r for r in rows if split is None or r["split"] == split]
    shards: dict[int, dict] = {}
    parts: dict[str, list] = {k: [] for k in ("photo", "canonical", "pose", "tokens", "types", "panels")}
    for r in rows:
        if r["shard"] not in shards:
            with np.load(root / f"shard_{r['shard']:05d}.npz") as z:
                shards[r["shard"]] = {k: z[k] for k in parts}
        for k in parts:
            parts[k].append(shards[r["shard"]][k][r["row"]])
    arrays = {k: np.stack(v) if v else np.zeros((0,)) for k, v in parts.items()}
    return arrays, rows
