"""Connectivity of meshes and seams (vertex components), shared by every module that
needs it: one vectorised implementation on scipy's sparse graph routines."""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["component_labels", "weld_map", "face_edges"]


def face_edges(faces: np.ndarray) -> np.ndarray:
    """(3#F, 2) the directed edges of every face, in face order."""
    faces = np.asarray(faces)
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def component_labels(n: int, pairs: ArrayLike) -> np.ndarray:
    """(n,) label of the connected component of each of ``n`` vertices joined by
    ``pairs`` (m, 2); labels are 0..k-1 in order of each component's smallest vertex."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    first = np.full(labels.max() + 1 if n else 0, n, dtype=np.int64)
    np.minimum.at(first, labels, np.arange(n))
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[labels]


def weld_map(n: int, pairs: ArrayLike) -> np.ndarray:
    """(n,) for each vertex the smallest vertex id it is joined to by ``pairs``
    (apply to faces to weld sewn vertices: ``weld_map(n, stitch_pairs)[faces]``)."""
    labels = component_labels(n, pairs)
    first = np.full(labels.max() + 1 if n else 0, n, dtype=np.int64)
    np.minimum.at(first, labels, np.arange(n))
    return first[labels]
