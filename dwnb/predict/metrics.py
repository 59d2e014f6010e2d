"""How sewing-pattern prediction is measured (NeuralTailor / SewFormer metrics).

Definitions follow ``../shared/METRICS.md``; all lengths in cm.

- panel accuracy: fraction of patterns whose predicted panel count equals the truth's;
- edge accuracy: over predicted panels matched to true panels, the fraction with the
  true edge count, averaged over patterns;
- shape L2: per true panel, its outline as 2N+1 points (start vertex, then per edge
  its control point and end point), both point sets centred on their mean, the mean
  Euclidean distance; averaged over panels. A true panel with no predicted match is
  compared with an outline collapsed to its centre (the zero padding of the
  reference code), and when edge counts differ the shorter list is padded with its
  centre likewise;
- F-shape L2: the same over patterns whose panel count is right;
- rotation / translation L2: mean per matched panel of the quaternion distance
  (min over q and -q) and of the translation distance (cm);
- stitch precision / recall: a predicted stitch is right when its pair of
  (panel, edge) matches a true stitch in either order, per pattern;
- Chamfer distance (dwnb's definition, none of the reference codebases has one): on
  draped garments, the symmetric mean squared nearest-neighbour distance between
  10,000 surface samples of each mesh, in m^2.

Panels are matched by name (the template's semantic slot) when the two patterns
share their panel names, otherwise by optimal assignment on shape L2 (Hungarian);
``PatternMetrics.matching`` says which was used.

The "control point" of an edge is that of the quadratic Bezier through its ends and
its midpoint, ``2 B(1/2) - (start + end) / 2``: exactly the control point of a
quadratic edge, the midpoint of a straight one, and a faithful single point for
cubic and circle edges.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from dwnb.pattern import Panel, Pattern

__all__ = ["outline_points", "panel_shape_l2", "match_panels", "evaluate_patterns", "PatternMetrics",
           "chamfer_distance", "rotation_quaternion"]


def outline_points(panel: Panel) -> np.ndarray:
    """(2N + 1, 2) cm: start vertex, then per edge its control point and end point."""
    pts = [panel.vertices[panel.edges[0].start]]
    for i, e in enumerate(panel.edges):
        p0, p1 = panel.endpoints(i)
        mid = e.curve.point(p0, p1, np.array([0.5]))[0]
        pts.append(2 * mid - (p0 + p1) / 2)
        pts.append(p1)
    return np.asarray(pts, dtype=float)


def _centred(points: np.ndarray) -> np.ndarray:
    return points - points.mean(axis=0)


def panel_shape_l2(true_panel: Panel, predicted_panel: Panel | None = None) -> float:
    """Mean distance (cm) between the centred 2N+1 outline points of two panels."""
    t = _centred(outline_points(true_panel))
    p = np.zeros((0, 2)) if predicted_panel is None else _centred(outline_points(predicted_panel))
    n = max(len(t), len(p))
    t = np.vstack([t, np.zeros((n - len(t), 2))])
    p = np.vstack([p, np.zeros((n - len(p), 2))])
    return float(np.linalg.norm(t - p, axis=1).mean())


def match_panels(truth: Pattern, prediction: Pattern, method: str = "auto") -> tuple[dict[str, str], str]:
    """True panel name -> predicted panel name, and the method used ('name' or 'hungarian')."""
    if method not in ("auto", "name", "hungarian"):
        raise ValueError(f"method: must be 'auto', 'name' or 'hungarian', got {method!r}")
    shared = set(truth.panels) & set(prediction.panels)
    if method == "name" or (method == "auto" and shared and
                            (shared == set(truth.panels) or shared == set(prediction.panels))):
        return {n: n for n in truth.panel_order if n in prediction.panels}, "name"
    from scipy.optimize import linear_sum_assignment

    tn, pn = truth.panel_order, prediction.panel_order
    cost = np.array([[panel_shape_l2(truth.panels[a], prediction.panels[b]) for b in pn] for a in tn])
    rows, cols = linear_sum_assignment(cost) if cost.size else ([], [])
    return {tn[r]: pn[c] for r, c in zip(rows, cols)}, "hungarian"


def rotation_quaternion(degrees: Iterable[float]) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of XYZ Euler angles in degrees (R = Rz Ry Rx)."""
    x, y, z = (math.radians(a) / 2 for a in degrees)
    qx = np.array([math.cos(x), math.sin(x), 0, 0])
    qy = np.array([math.cos(y), 0, math.sin(y), 0])
    qz = np.array([math.cos(z), 0, 0, math.sin(z)])

    def mul(a, b):
        w1, x1, y1, z1 = a
        w2, x2, y2, z2 = b
        return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])

    return mul(mul(qz, qy), qx)


@dataclass(frozen=True)
class PatternMetrics:
    """Aggregates over a test set (see the module doc); NaN where undefined."""

    panel_accuracy: float
    edge_accuracy: float
    shape_l2: float
    f_shape_l2: float
    rotation_l2: float
    translation_l2: float
    stitch_precision: float
    stitch_recall: float
    num_patterns: int
    matching: str
    per_pattern: list = field(default_factory=list, repr=False)

    def as_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "per_pattern"}


def _one(truth: Pattern, prediction: Pattern, method: str) -> dict:
    mapping, used = match_panels(truth, prediction, method)
    shapes = [panel_shape_l2(truth.panels[t], prediction.panels.get(mapping[t])) if t in mapping
              else panel_shape_l2(truth.panels[t]) for t in truth.panel_order]
    edges_ok = [len(truth.panels[t].edges) == len(prediction.panels[p].edges) for t, p in mapping.items()]
    rot, trans = [], []
    for t, p in mapping.items():
        qt, qp = rotation_quaternion(truth.panels[t].rotation), rotation_quaternion(prediction.panels[p].rotation)
        rot.append(min(np.linalg.norm(qt - qp), np.linalg.norm(qt + qp)))
        trans.append(float(np.linalg.norm(truth.panels[t].translation - prediction.panels[p].translation)))
    back = {p: t for t, p in mapping.items()}
    true_stitches = {frozenset([(s.a.panel, s.a.edge), (s.b.panel, s.b.edge)]) for s in truth.stitches}
    hits = 0
    for s in prediction.stitches:
        a = (back.get(s.a.panel), s.a.edge)
        b = (back.get(s.b.panel), s.b.edge)
        if None not in (a[0], b[0]) and frozenset([a, b]) in true_stitches:
            hits += 1
    return {
        "panels_right": len(truth.panels) == len(prediction.panels),
        "edge_accuracy": float(np.mean(edges_ok)) if edges_ok else 0.0,
        "shape_l2": shapes,
        "rotation_l2": rot,
        "translation_l2": trans,
        "stitch_precision": hits / len(prediction.stitches) if prediction.stitches else float("nan"),
        "stitch_recall": hits / len(truth.stitches) if truth.stitches else float("nan"),
        "matching": used,
    }


def _mean(values) -> float:
    values = [v for v in values if not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(values)) if values else float("nan")


def evaluate_patterns(predictions: Iterable[Pattern], truths: Iterable[Pattern], match: str = "auto") -> PatternMetrics:
    """Metrics of predicted patterns against true ones (two equally long sequences)."""
    predictions, truths = list(predictions), list(truths)
    if len(predictions) != len(truths):
        raise ValueError(f"predictions: {len(predictions)} patterns for {len(truths)} true ones")
    if not truths:
        raise ValueError("truths: no patterns to evaluate")
    rows = [_one(t, p, match) for t, p in zip(truths, predictions)]
    all_shapes = [s for r in rows for s in r["shape_l2"]]
    f_shapes = [s for r in rows if r["panels_right"] for s in r["shape_l2"]]
    methods = sorted({r["matching"] for r in rows})
    return PatternMetrics(
        panel_accuracy=float(np.mean([r["panels_right"] for r in rows])),
        edge_accuracy=float(np.mean([r["edge_accuracy"] for r in rows])),
        shape_l2=_mean(all_shapes),
        f_shape_l2=_mean(f_shapes),
        rotation_l2=_mean([v for r in rows for v in r["rotation_l2"]]),
        translation_l2=_mean([v for r in rows for v in r["translation_l2"]]),
        stitch_precision=_mean([r["stitch_precision"] for r in rows]),
        stitch_recall=_mean([r["stitch_recall"] for r in rows]),
        num_patterns=len(rows),
        matching="+".join(methods),
        per_pattern=rows,
    )


def chamfer_distance(vertices_a: ArrayLike, faces_a: ArrayLike, vertices_b: ArrayLike, faces_b: ArrayLike,
                     samples: int = 10_000, seed: int = 0) -> float:
    """Symmetric mean squared nearest-neighbour distance (m^2) between ``samples``
    area-uniform surface samples of two meshes (metres)."""
    import trimesh
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)

    def sample(v, f):
        mesh = trimesh.Trimesh(np.asarray(v, float), np.asarray(f), process=False)
        areas = mesh.area_faces
        if not areas.sum() > 0:
            raise ValueError("chamfer_distance: a mesh has no area")
        face = rng.choice(len(areas), size=samples, p=areas / areas.sum())
        r1, r2 = rng.random(samples), rng.random(samples)
        s = np.sqrt(r1)
        w = np.stack([1 - s, s * (1 - r2), s * r2], axis=1)
        return (mesh.vertices[mesh.faces[face]] * w[:, :, None]).sum(1)

    a, b = sample(vertices_a, faces_a), sample(vertices_b, faces_b)
    da, _ = cKDTree(b).query(a)
    db, _ = cKDTree(a).query(b)
    return float((da**2).mean() + (db**2).mean()) / 2
