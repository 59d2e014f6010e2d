"""The learned garment segmenter: ``LearnedSegmenter()(photo, pose) -> Segmentation``.

The network (``dwnb.segment.model``, trained by ``dwnb train-segmenter``, shipped under
``dwnb/data/models/segmenter/``) labels every pixel with one of SEG_CLASSES:
background, person (skin, hair, shoes), upper, lower, one-piece and outer garment.
The photo is letterboxed to the network's square input, and the logits are mapped
back to the photo's pixels before the arg-max. Each garment class with at least
``min_pixels`` pixels and ``min_share`` of the person's is one garment of the photo (an
outfit of a jacket over a tee over trousers has three), listed outermost first in
``Segmentation.garments``; smaller specks of a class are left out of the garments.

The ``Segmentation`` keeps the fields the GrabCut segmenter fills: ``person``,
``garment`` (every garment pixel), ``upper`` / ``lower`` (the garments above and
below the waist: outer, upper and one-piece / lower) and ``split`` (both present).
The pose estimate is not needed (accepted for the Segmenter protocol).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from dwnb.segment.model import SEG_CLASSES
from dwnb.stages import PoseEstimate, Segmentation

__all__ = ["LearnedSegmenter", "SHIPPED_SEGMENTER", "WithFallback", "shipped_segmenter_available", "LAYER_ORDER"]

SHIPPED_SEGMENTER = Path(__file__).resolve().parent.parent / "data" / "models" / "segmenter"
#: garment classes outermost first (the order of Segmentation.garments)
LAYER_ORDER = ("outer", "one_piece", "upper", "lower")


def shipped_segmenter_available() -> bool:
    """Whether the package holds the trained segmenter (weights and config)."""
    return (SHIPPED_SEGMENTER / "model.safetensors").is_file() and (SHIPPED_SEGMENTER / "config.json").is_file()


class LearnedSegmenter:
    """``segmenter(image, pose=None) -> Segmentation`` by the network in ``model`` (a
    folder ``dwnb train-segmenter`` wrote; default the shipped one)."""

    name = "learned"

    def __init__(self, model: str | Path | None = None, min_pixels: int = 150, min_share: float = 0.04,
                 threads: int | None = None):
        import torch

        from dwnb.segment.train import load_segmenter

        folder = Path(model) if model is not None else SHIPPED_SEGMENTER
        if model is None and not shipped_segmenter_available():
            raise ValueError(f"{folder}: no shipped segmenter in this install (train one with "
                             "`dwnb train-segmenter` and pass its folder, or use dwnb.segment.segment)")
        self.folder = folder
        self.net = load_segmenter(folder)
        self.size = int(self.net.config.size)
        self.min_pixels = int(min_pixels)
        self.min_share = float(min_share)
        if threads:
            torch.set_num_threads(int(threads))

    def __repr__(self) -> str:
        return f"LearnedSegmenter({self.folder})"

    def classes(self, image: np.ndarray) -> np.ndarray:
        """(H, W) uint8 SEG_CLASSES index of every pixel of ``image`` (H, W, 3) uint8."""
        import cv2
        import torch

        from dwnb.segment.train import letterbox_pair

        img = np.ascontiguousarray(image)
        if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
            raise ValueError(f"image: expected (H, W, 3) uint8, got {img.shape} {img.dtype}")
        h, w = img.shape[:2]
        square, _, M = letterbox_pair(img, None, self.size)
        x = torch.from_numpy(square).permute(2, 0, 1)[None].float() / 255.0
        with torch.no_grad():
            logits = self.net(x)[0].numpy()                                   # (C, S, S)
        back = np.stack([cv2.warpAffine(c, M, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                        borderMode=cv2.BORDER_REPLICATE) for c in logits])
        return back.argmax(0).astype(np.uint8)

    def __call__(self, image: np.ndarray, pose: PoseEstimate | None = None) -> Segmentation:
        cls = self.classes(image)
        masks = {c: cls == SEG_CLASSES.index(c) for c in LAYER_ORDER}
        least = max(self.min_pixels, self.min_share * float((cls >= SEG_CLASSES.index("person")).sum()))
        garments = tuple((c, masks[c]) for c in LAYER_ORDER if masks[c].sum() >= least)
        garment = cls >= SEG_CLASSES.index("upper")
        upper = masks["outer"] | masks["one_piece"] | masks["upper"]
        lower = masks["lower"]
        split = bool(upper.sum() >= self.min_pixels and lower.sum() >= self.min_pixels)
        if not split:  # one garment: the whole of it, as the GrabCut segmenter gives it
            upper, lower = garment.copy(), np.zeros_like(garment)
        return Segmentation(cls >= SEG_CLASSES.index("person"), garment, upper, lower, split, method="learned",
                            info={"classes": cls, "garment_classes": [c for c, _ in garments]},
                            garments=garments)


class WithFallback:
    """``segmenter`` (the learned one), else the GrabCut segmenter where it finds no
    garment in the photo (its info says so)."""

    def __init__(self, segmenter: LearnedSegmenter, min_pixels: int = 150):
        self.segmenter = segmenter
        self.min_pixels = int(min_pixels)
        self.name = f"{segmenter.name}, GrabCut fallback"

    def __repr__(self) -> str:
        return f"WithFallback({self.segmenter!r})"

    def __call__(self, image: np.ndarray, pose: PoseEstimate) -> Segmentation:
        from dwnb.segment.offline import segment

        seg = self.segmenter(image, pose)
        if seg.garment.sum() >= self.min_pixels:
            return seg
        fallback = segment(image, pose)
        return dataclasses.replace(fallback, info={**fallback.info, "fallback": "the learned segmenter found no "
                                                   f"garment ({int(seg.garment.sum())} pixels)"})
