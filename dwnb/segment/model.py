"""The learned garment segmenter's network: EfficientNet-Lite0 (ImageNet weights from
its wheel) as the encoder, a small feature-pyramid decoder, per-pixel classes.

The encoder's features are taken where its resolution halves (strides 4, 8, 16 and
32: 24, 40, 112 and 320 channels); each goes through a 1x1 projection to the decoder
width, the coarser ones are upsampled and added top-down, and a 3x3 convolution head
gives the class logits at stride 4, upsampled bilinearly to the input. The stem and
the first ``frozen_blocks`` blocks keep their ImageNet weights (they see colours and
edges, which the renders teach badly); the rest is trained.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F

__all__ = ["SEG_CLASSES", "SegConfig", "SegmenterNet"]

#: the per-pixel classes, in label order
SEG_CLASSES = ("background", "person", "upper", "lower", "one_piece", "outer")
_TAPS = (2, 4, 10, 15)           # encoder blocks after which the resolution halves next
_TAP_CHANNELS = (24, 40, 112, 320)
_MEAN = (0.485, 0.456, 0.406)
_STD = (0.229, 0.224, 0.225)


@dataclass(frozen=True)
class SegConfig:
    """size: the square input side (px); width: the decoder's channels; frozen_blocks:
    encoder blocks kept at their ImageNet weights (after the stem)."""

    size: int = 256
    width: int = 64
    frozen_blocks: int = 5
    classes: int = len(SEG_CLASSES)

    def to_dict(self) -> dict:
        return asdict(self)


class SegmenterNet(nn.Module):
    """(B, 3, S, S) RGB in [0, 1] -> (B, classes, S, S) logits."""

    def __init__(self, config: SegConfig = SegConfig(), pretrained: bool = True):
        super().__init__()
        from dwnb.backbone import load_trunk

        self.config = config
        trunk = load_trunk(pretrained)
        self.stem = nn.Sequential(trunk._conv_stem, trunk._bn0, trunk._swish)
        self.blocks = nn.ModuleList(trunk._blocks[:_TAPS[-1] + 1])
        w = config.width
        self.lateral = nn.ModuleList(nn.Conv2d(c, w, 1) for c in _TAP_CHANNELS)
        self.smooth = nn.ModuleList(nn.Sequential(nn.Conv2d(w, w, 3, padding=1, bias=False), nn.BatchNorm2d(w),
                                                  nn.ReLU(inplace=True)) for _ in _TAP_CHANNELS[:-1])
        self.head = nn.Sequential(nn.Conv2d(w, w, 3, padding=1, bias=False), nn.BatchNorm2d(w), nn.ReLU(inplace=True),
                                  nn.Conv2d(w, config.classes, 1))
        self.mean: torch.Tensor
        self.std: torch.Tensor
        self.register_buffer("mean", torch.tensor(_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(_STD).view(1, 3, 1, 1), persistent=False)
        for p in self.stem.parameters():
            p.requires_grad_(False)
        for b in self.blocks[:config.frozen_blocks]:
            for p in b.parameters():
                p.requires_grad_(False)

    def train(self, mode: bool = True):
        super().train(mode)
        # the frozen layers' batch statistics stay ImageNet's
        self.stem.eval()
        for b in self.blocks[:self.config.frozen_blocks]:
            b.eval()
        return self

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        size = x.shape[-2:]
        h = self.stem((x - self.mean) / self.std)
        feats = []
        for i, block in enumerate(self.blocks):
            h = block(h)
            if i in _TAPS:
                feats.append(h)
        top = self.lateral[-1](feats[-1])
        for k in range(len(feats) - 2, -1, -1):
            lat = self.lateral[k](feats[k])
            top = self.smooth[k](lat + F.interpolate(top, size=lat.shape[-2:], mode="bilinear", align_corners=False))
        return F.interpolate(self.head(top), size=size, mode="bilinear", align_corners=False)
