"""Training the garment segmenter (``dwnb train-segmenter``) on a generated dataset.

Every photo of a layout-2 dataset (``dwnb dataset generate --worker draped``) has a
label map (0 background, 1 the person: skin, hair and shoes, 2 + i garment i) and its
garments' classes in meta.json; ``class_map`` turns it into SEG_CLASSES: a tee or a
sleeveless tee is ``upper``, trousers and skirts ``lower``, dresses and jumpsuits
``one_piece``, jackets (hooded or not) ``outer``. Photos are letterboxed to the
network's square input (the padding ignored by the loss).

Training: AdamW on the cross-entropy over the training split's photos, each drawn
with a random zoom and shift, a horizontal flip (the classes have no left or right)
and a colour jitter; validation IoU per class on the val split every ``val_every``
steps; resumable (``state.pt``), reproducible from the seed, the weights saved as
safetensors with ``config.json`` and a ``MODEL_CARD.md``.
"""
from __future__ import annotations

import json
import math
import platform
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from dwnb.segment.model import SEG_CLASSES, SegConfig

__all__ = ["SegTrainConfig", "class_map", "dataset_photos", "letterbox_pair", "train_segmenter",
           "load_segmenter", "iou_per_class"]

IGNORE = 255
_OUTER = ("jacket", "jacket_hood")


def class_of_garment(garment_class: str) -> int:
    """The SEG_CLASSES index of a garment of one of the 12 classes."""
    from dwnb.pattern.kinds import FULL, LOWER, kind_of_class

    if garment_class in _OUTER:
        return SEG_CLASSES.index("outer")
    kind = kind_of_class(garment_class)
    return SEG_CLASSES.index("lower" if kind == LOWER else "one_piece" if kind == FULL else "upper")


def class_map(labels: np.ndarray, garments: list[dict]) -> np.ndarray:
    """(H, W) uint8 SEG_CLASSES of a dataset label map and its sample's garments
    (meta.json's ``garments``: each with ``label`` and ``class``)."""
    out = np.zeros(labels.shape, np.uint8)
    out[labels == 1] = SEG_CLASSES.index("person")
    for g in garments:
        out[labels == int(g["label"])] = class_of_garment(g["class"])
    return out


def dataset_photos(dataset: str | Path, split: str, limit: int | None = None):
    """Yields (sample_id, view index, photo (H, W, 3) uint8, class map (H, W) uint8)
    for every photo of ``split``'s finished samples."""
    from PIL import Image

    from dwnb.dataset.generate import finished_samples

    root = Path(dataset)
    n = 0
    for row in finished_samples(root):
        if row["split"] != split:
            continue
        folder = root / row["path"]
        meta = json.loads((folder / "meta.json").read_text())
        for j, view in enumerate(meta.get("views", [])):
            img = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
            labels = np.asarray(Image.open(folder / view["labels"]))
            yield row["sample_id"], j, img, class_map(labels, meta["garments"])
            n += 1
            if limit is not None and n >= limit:
                return


def letterbox_pair(image: np.ndarray, classes: np.ndarray | None, size: int, zoom: float = 1.0,
                   shift: tuple[float, float] = (0.0, 0.0), fill: int = 128):
    """``image`` (and its class map) scaled by ``zoom`` to fit a ``size`` square and
    shifted by ``shift`` (fractions of the side); returns (image, classes or None, the
    2x3 affine from the photo to the square). Padding is ``fill`` / IGNORE."""
    import cv2

    h, w = image.shape[:2]
    s = zoom * size / max(h, w)
    tx = (size - s * w) / 2 + shift[0] * size
    ty = (size - s * h) / 2 + shift[1] * size
    M = np.array([[s, 0, tx], [0, s, ty]], np.float64)
    img = cv2.warpAffine(image, M, (size, size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=(fill, fill, fill))
    cls = None
    if classes is not None:
        cls = cv2.warpAffine(classes, M, (size, size), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                             borderValue=IGNORE)
    return img, cls, M


@dataclass(frozen=True)
class SegTrainConfig:
    steps: int = 1500
    batch_size: int = 8
    lr: float = 1e-3
    encoder_lr: float = 2e-4
    weight_decay: float = 1e-4
    warmup: int = 100
    val_every: int = 250
    val_photos: int = 200
    seed: int = 0
    threads: int = 2
    model: SegConfig = field(default_factory=SegConfig)


def _jitter(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    x = img.astype(np.float32) / 255.0
    grey = x.mean(axis=2, keepdims=True)
    x = grey + (x - grey) * rng.uniform(0.6, 1.4)                       # saturation
    x = (x - 0.5) * rng.uniform(0.7, 1.3) + 0.5 + rng.uniform(-0.12, 0.12)  # contrast, brightness
    x = x * rng.uniform(0.9, 1.1, size=3)                               # white balance
    return (np.clip(x, 0, 1) * 255).astype(np.uint8)


def _batch(photos: list, idx: np.ndarray, size: int, rng: np.random.Generator | None):
    import torch

    imgs, maps = [], []
    for i in idx:
        img, cls = photos[i]
        if rng is None:
            a, b, _ = letterbox_pair(img, cls, size)
        else:
            zoom = float(np.exp(rng.uniform(math.log(0.75), math.log(1.5))))
            a, b, _ = letterbox_pair(img, cls, size, zoom, tuple(rng.uniform(-0.15, 0.15, 2)))
            if rng.random() < 0.5:
                a, b = a[:, ::-1], b[:, ::-1]
            a = _jitter(a, rng)
        imgs.append(np.ascontiguousarray(a))
        maps.append(np.ascontiguousarray(b))
    x = torch.from_numpy(np.stack(imgs)).permute(0, 3, 1, 2).float() / 255.0
    return x, torch.from_numpy(np.stack(maps).astype(np.int64))


def iou_per_class(pred: np.ndarray, truth: np.ndarray, classes: int = len(SEG_CLASSES)) -> dict:
    """{class name: (intersection, union)} pixel counts of two class maps (IGNORE in
    ``truth`` not counted)."""
    keep = truth != IGNORE
    out = {}
    for c in range(classes):
        p, t = (pred == c) & keep, (truth == c) & keep
        out[SEG_CLASSES[c]] = (int((p & t).sum()), int((p | t).sum()))
    return out


def _validate(net, photos: list, size: int) -> dict:
    import torch

    net.eval()
    totals = {c: [0, 0] for c in SEG_CLASSES}
    with torch.no_grad():
        for k in range(0, len(photos), 8):
            x, y = _batch(photos, np.arange(k, min(k + 8, len(photos))), size, None)
            pred = net(x).argmax(1).numpy()
            for p, t in zip(pred, y.numpy()):
                for c, (i, u) in iou_per_class(p, t).items():
                    totals[c][0] += i
                    totals[c][1] += u
    net.train()
    ious = {c: (i / u if u else float("nan")) for c, (i, u) in totals.items()}
    garments = [v for c, v in ious.items() if c not in ("background", "person") and not math.isnan(v)]
    return {"iou": ious, "mean_garment_iou": float(np.mean(garments)) if garments else float("nan")}


def train_segmenter(dataset: str | Path, out: str | Path, tc: SegTrainConfig = SegTrainConfig(),
                    progress: Callable[[str], object] | None = print) -> dict:
    """Trains (or resumes) the segmenter on ``dataset``'s train split (module doc);
    returns the last validation metrics."""
    import torch

    from dwnb.segment.model import SegmenterNet

    torch.set_num_threads(tc.threads)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    train_photos = [(img, cls) for _, _, img, cls in dataset_photos(dataset, "train")]
    val_photos = [(img, cls) for _, _, img, cls in dataset_photos(dataset, "val", limit=tc.val_photos)]
    if not train_photos or not val_photos:
        raise ValueError(f"{dataset}: needs photos in the train and val splits (has {len(train_photos)} and "
                         f"{len(val_photos)}); make them with `dwnb dataset generate --worker draped`")
    torch.manual_seed(tc.seed)
    net = SegmenterNet(tc.model)
    enc = [p for n, p in net.named_parameters() if p.requires_grad and n.startswith("blocks.")]
    dec = [p for n, p in net.named_parameters() if p.requires_grad and not n.startswith("blocks.")]
    opt = torch.optim.AdamW([{"params": enc, "lr": tc.encoder_lr}, {"params": dec, "lr": tc.lr}],
                            weight_decay=tc.weight_decay)
    base = [tc.encoder_lr, tc.lr]
    rng = np.random.default_rng(tc.seed)
    step, spent = 0, 0.0
    if (out / "state.pt").is_file():
        state = torch.load(out / "state.pt", weights_only=False)
        if state.get("model_config") != tc.model.to_dict():
            raise ValueError(f"{out}: trained with another model config; train into a new folder")
        net.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        step, spent = state["step"], state["seconds"]
        rng.bit_generator.state = state["numpy_rng"]
        torch.set_rng_state(state["torch_rng"])
        if progress:
            progress(f"resuming at step {step}")
    net.train()
    loss_fn = torch.nn.CrossEntropyLoss(ignore_index=IGNORE)
    t0, losses, metrics = time.perf_counter(), [], {}
    while step < tc.steps:
        scale = min(1.0, (step + 1) / tc.warmup) * 0.5 * (1 + math.cos(math.pi * step / tc.steps))
        for g, lr in zip(opt.param_groups, base):
            g["lr"] = lr * scale
        x, y = _batch(train_photos, rng.choice(len(train_photos), tc.batch_size), tc.model.size, rng)
        loss = loss_fn(net(x), y)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        step += 1
        losses.append(loss.item())
        if progress and (step % 50 == 0 or step == tc.steps):
            progress(f"step {step}/{tc.steps}  loss {np.mean(losses[-50:]):.4f}  "
                     f"{(time.perf_counter() - t0 + spent) / 60:.1f} min")
        if step % tc.val_every == 0 or step == tc.steps:
            seconds = spent + time.perf_counter() - t0
            metrics = {"step": step, "train_loss": float(np.mean(losses[-100:])), **_validate(net, val_photos,
                                                                                             tc.model.size),
                       "seconds": round(seconds, 1)}
            with open(out / "metrics.jsonl", "a") as fh:
                fh.write(json.dumps(metrics) + "\n")
            _save(net, out, tc, metrics, len(train_photos), len(val_photos), dataset)
            torch.save({"model": net.state_dict(), "optimizer": opt.state_dict(), "step": step, "seconds": seconds,
                        "numpy_rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(),
                        "model_config": tc.model.to_dict()}, out / "state.tmp")
            (out / "state.tmp").replace(out / "state.pt")
            if progress:
                progress(f"val mean garment IoU {metrics['mean_garment_iou']:.3f}  " + "  ".join(
                    f"{c} {v:.3f}" for c, v in metrics["iou"].items()))
    return metrics


def _save(net, out: Path, tc: SegTrainConfig, metrics: dict, n_train: int, n_val: int, dataset) -> None:
    import os

    from safetensors.torch import save_file

    state = {k: v.detach().contiguous() for k, v in net.state_dict().items()}
    save_file(state, str(out / "model.safetensors"))
    cfg = asdict(tc)
    (out / "config.json").write_text(json.dumps({"model": tc.model.to_dict(), "train": cfg, "classes": SEG_CLASSES},
                                                indent=1))
    lines = ["# dwnb garment segmenter", "",
             f"Trained by `dwnb train-segmenter --data {dataset} --out {out} --steps {tc.steps} --seed {tc.seed} "
             f"--threads {tc.threads}` (dwnb.segment.train).", "",
             f"- data: {n_train} training photos and {n_val} validation photos of {dataset} (splits by design)",
             f"- model: EfficientNet-Lite0 encoder (ImageNet weights; stem and {tc.model.frozen_blocks} blocks "
             f"frozen), feature-pyramid decoder width {tc.model.width}, {tc.model.size} px input, classes "
             f"{', '.join(SEG_CLASSES)}",
             f"- training: {metrics.get('step')} of {tc.steps} steps, batch {tc.batch_size}, AdamW lr {tc.lr} "
             f"(encoder {tc.encoder_lr}), {metrics.get('seconds', 0) / 3600:.2f} h on "
             f"{platform.processor() or platform.machine()} ({tc.threads} threads of {os.cpu_count()} CPUs, no GPU)",
             "", "| class | validation IoU |", "| --- | --- |"]
    lines += [f"| {c} | {v:.3f} |" for c, v in metrics.get("iou", {}).items()]
    lines += [f"| mean over garment classes | {metrics.get('mean_garment_iou', float('nan')):.3f} |"]
    (out / "MODEL_CARD.md").write_text("\n".join(lines) + "\n")


def load_segmenter(folder: str | Path):
    """The SegmenterNet saved in ``folder`` (by train_segmenter), in eval mode."""
    from safetensors.torch import load_file

    from dwnb.segment.model import SegmenterNet

    folder = Path(folder)
    if not (folder / "model.safetensors").is_file() or not (folder / "config.json").is_file():
        raise ValueError(f"{folder}: not a dwnb segmenter (no model.safetensors and config.json)")
    cfg = json.loads((folder / "config.json").read_text())
    net = SegmenterNet(SegConfig(**cfg["model"]), pretrained=False)
    net.load_state_dict({k: v.float() for k, v in load_file(str(folder / "model.safetensors")).items()})
    return net.eval()
