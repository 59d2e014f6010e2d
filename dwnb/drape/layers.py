"""Layers: which pieces of an outfit are separate garments, bottom to top.

Panels sewn together (directly or through other panels) form one garment; the
garments are ordered by the height of their lowest point, so trousers come
before a long shirt over them and a skirt before the top tucked over it.
DressWild fits them one after another from the bottom layer up.
"""
from __future__ import annotations

import numpy as np

from dwnb.mesh.topology import component_labels

__all__ = ["garment_layers"]


def garment_layers(vertices: np.ndarray, faces: np.ndarray, stitch_pairs: np.ndarray) -> list[np.ndarray]:
    """Vertex-id arrays, one per garment (stitch- and face-connected component),
    sorted from the lowest garment (smallest minimum y) to the highest."""
    links = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], np.asarray(stitch_pairs).reshape(-1, 2)])
    labels = component_labels(len(vertices), links)
    groups = [np.nonzero(labels == k)[0] for k in range(labels.max() + 1)]
    return sorted(groups, key=lambda g: (float(vertices[g, 1].min()), float(vertices[g, 1].mean())))
