"""Body measurements a user knows (height, bust, waist, hips, in cm) and the shape that has them.

Measured on the unposed body, the way a tape measure would:
  - height: top of the head to the soles;
  - waist: anny's own waist loop (a fixed ring of vertices, summed edge lengths);
  - bust: the convex hull of a horizontal band of torso vertices at the level of
    the most forward chest point (a tape bridges the hollow between the breasts);
  - hips: the same at the level, between the hip joints and the waist, where that
    hull is longest.
The bands are vertex sets chosen once on the average body, so on another shape
they stay on the same anatomy and each measurement is a smooth function of the
phenotypes; `shape_from_measurements` solves for the phenotypes with torch.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dwnb.body.body import PHENOTYPES, Shape, ShapeLike

if TYPE_CHECKING:
    from dwnb.body.anny_model import AnnyModel

__all__ = ["MEASUREMENTS", "Measurements", "ShapeFit", "measure", "shape_for_height", "shape_from_measurements"]

MEASUREMENTS = ("height", "bust", "waist", "hips")
_ARM_BONES = ("shoulder01", "upperarm", "lowerarm", "wrist", "finger", "metacarpal")
# anny.anthropometry's waist loop, as indices into anny's base mesh.
_BAND_HALF_WIDTH = 0.006  # metres either side of a band's level


@dataclass(frozen=True)
class Measurements:
    """Circumferences and height in centimetres."""

    height: float
    bust: float
    waist: float
    hips: float

    def to_dict(self) -> dict:
        return {n: getattr(self, n) for n in MEASUREMENTS}


@dataclass(frozen=True)
class ShapeFit:
    """What shape_from_measurements found: the shape, its measurements, the targets
    (None where not given) and the residual measured - target in cm (0 where not given)."""

    shape: Shape
    measured: Measurements
    target: dict
    residual: dict

    @property
    def max_abs_residual(self) -> float:
        return max(abs(v) for v in self.residual.values())


def _hull_indices(points: np.ndarray) -> np.ndarray:
    """Indices of the 2D convex hull of `points` (n, 2), counter-clockwise (monotone chain)."""
    order = np.lexsort((points[:, 1], points[:, 0]))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[int] = []
    upper: list[int] = []
    for i in order:
        while len(lower) >= 2 and cross(points[lower[-2]], points[lower[-1]], points[i]) <= 0:
            lower.pop()
        lower.append(i)
    for i in order[::-1]:
        while len(upper) >= 2 and cross(points[upper[-2]], points[upper[-1]], points[i]) <= 0:
            upper.pop()
        upper.append(i)
    return np.array(lower[:-1] + upper[:-1], dtype=np.int64)


def _hull_perimeter_np(points: np.ndarray) -> float:
    h = points[_hull_indices(points)]
    return float(np.linalg.norm(h - np.roll(h, 1, axis=0), axis=1).sum())


class _Tape:
    """The vertex sets each measurement reads, chosen on the average body of a model."""

    def __init__(self, model):
        import torch

        anny = model.anny
        with torch.no_grad():
            rest = model.rest_vertices(model.phenotypes(Shape()))[0].numpy()
        # dwnb axes: x left, y up, z forward (heights relative to anny's origin do not matter here)
        V = rest @ np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]).T
        labels = model.bone_names
        arm_bones = [i for i, b in enumerate(labels) if b.startswith(_ARM_BONES)]
        dense = anny.dense_vertex_bone_weights.numpy()
        torso = dense[:, arm_bones].sum(1) < 0.5
        # Body skin only (not the eyes and mouth) for the torso bands.
        skin = np.zeros(len(V), bool)
        skin[np.unique(model.faces[model.face_parts == 0])] = True
        torso &= skin

        from anny.anthropometry import BASE_MESH_WAIST_VERTICES

        base = anny.base_mesh_vertex_indices.numpy().tolist()
        self.waist = np.array([base.index(i) for i in BASE_MESH_WAIST_VERTICES], dtype=np.int64)
        waist_y = V[self.waist, 1].mean()
        heads = model.anny()["rest_bone_heads"][0].numpy() @ np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]).T
        idx = {b: i for i, b in enumerate(labels)}
        shoulder_y = heads[idx["upperarm01.L"], 1]
        hip_y = heads[idx["upperleg01.L"], 1]

        chest = torso & (V[:, 1] > waist_y + 0.05) & (V[:, 1] < shoulder_y - 0.04) & (np.abs(V[:, 0]) < 0.15)
        bust_y = V[chest][np.argmax(V[chest, 2]), 1]
        self.bust = np.nonzero(torso & (np.abs(V[:, 1] - bust_y) < _BAND_HALF_WIDTH))[0]

        best: tuple[float, np.ndarray | None] = (-1.0, None)
        for level in np.arange(hip_y - 0.10, waist_y - 0.04, 0.005):
            band = np.nonzero(torso & (np.abs(V[:, 1] - level) < _BAND_HALF_WIDTH))[0]
            if len(band) >= 8:
                p = _hull_perimeter_np(V[band][:, [0, 2]])
                if p > best[0]:
                    best = (p, band)
        self.hips = best[1]
        height = V[:, 1].max() - V[:, 1].min()
        self.top = np.nonzero(V[:, 1] > V[:, 1].max() - 0.03 * height)[0]
        self.bottom = np.nonzero(V[:, 1] < V[:, 1].min() + 0.03 * height)[0]
        self.subset = np.unique(np.concatenate([self.waist, self.bust, self.hips, self.top, self.bottom]))
        where = {v: i for i, v in enumerate(self.subset)}
        self.local = {name: np.array([where[v] for v in getattr(self, name)])
                      for name in ("waist", "bust", "hips", "top", "bottom")}
        self.template = anny.template_vertices[self.subset]                          # (S, 3) anny frame
        self.blendshapes = anny.blendshapes[:, self.subset]                            # (N, S, 3)

    def measure(self, model, phenotypes) -> dict:
        """{name: (B,) tensor in cm} for (B, 6) phenotypes; differentiable."""
        import torch

        coeffs = model._coefficients(phenotypes)
        x = self.template[None] + torch.einsum("bn,nsd->bsd", coeffs, self.blendshapes)   # anny: z up, -y forward
        up, fwd, left = x[..., 2], -x[..., 1], x[..., 0]
        out = {"height": 100 * (up[:, self.local["top"]].max(1).values - up[:, self.local["bottom"]].min(1).values)}
        ring = torch.stack([left, fwd], -1)[:, self.local["waist"]]
        out["waist"] = 100 * (ring - torch.roll(ring, 1, dims=1)).norm(dim=-1).sum(1)
        for name in ("bust", "hips"):
            band = torch.stack([left, fwd], -1)[:, self.local[name]]                 # (B, n, 2)
            perimeters = []
            for b in range(band.shape[0]):
                hull = band[b, torch.as_tensor(_hull_indices(band[b].detach().numpy()))]
                perimeters.append((hull - torch.roll(hull, 1, dims=0)).norm(dim=-1).sum())
            out[name] = 100 * torch.stack(perimeters)
        return out


def _tape(model) -> _Tape:
    if getattr(model, "_tape", None) is None:
        model._tape = _Tape(model)
    return model._tape


def measure(model: AnnyModel, shape: ShapeLike = None) -> Measurements:
    """Height, bust, waist and hips in cm of `shape` (default: the model's default body) on `model`
    (dwnb.body.measure defaults the model to anny)."""
    import torch

    with torch.no_grad():
        m = _tape(model).measure(model, model.phenotypes(shape))
    return Measurements(**{n: float(m[n][0]) for n in MEASUREMENTS})


def shape_for_height(model: AnnyModel, height_cm: float, base: Shape | None = None) -> Shape:
    """`base` (default: anny's average) with the height phenotype that makes it
    `height_cm` tall (bisection; within 0.01 mm)."""
    import torch

    base = base or Shape()
    tape = _tape(model)
    values = base.as_array()
    k = PHENOTYPES.index("height")

    def height_at(h):
        v = values.copy()
        v[k] = h
        with torch.no_grad():
            return float(tape.measure(model, torch.as_tensor(v[None]))["height"][0])

    lo, hi = height_at(0.0), height_at(1.0)
    if not lo <= height_cm <= hi:
        raise ValueError(f"height: {height_cm:g} cm is outside what this shape reaches ({lo:.1f} to {hi:.1f} cm)")
    a, b = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (a + b)
        if height_at(mid) < height_cm:
            a = mid
        else:
            b = mid
    values[k] = 0.5 * (a + b)
    return Shape.from_array(values)


def shape_from_measurements(model: AnnyModel, height: float | None = None, bust: float | None = None,
                            waist: float | None = None, hips: float | None = None, *, fixed: dict | None = None,
                            prior_weight: float = 1.0) -> ShapeFit:
    """The anny shape whose measurements (cm) match those given.

    The phenotypes not in `fixed` (default {"age": 0.5}) are solved for by
    least squares on the measurement errors in cm plus `prior_weight` times the
    squared distance of the phenotypes from anny's average, which picks one body
    when fewer measurements than phenotypes are given. Raises ValueError for a
    measurement outside plausible adult ranges or when none is given."""
    import torch

    target = {"height": height, "bust": bust, "waist": waist, "hips": hips}
    ranges = {"height": (120, 220), "bust": (60, 160), "waist": (45, 160), "hips": (60, 170)}
    given = {n: float(v) for n, v in target.items() if v is not None}
    if not given:
        raise ValueError("shape_from_measurements: give at least one of height, bust, waist, hips (cm)")
    for n, v in given.items():
        lo, hi = ranges[n]
        if not np.isfinite(v) or not lo <= v <= hi:
            raise ValueError(f"{n}: {v:g} cm is outside the range this body model covers ({lo} to {hi} cm)")
    fixed = {"age": 0.5} if fixed is None else dict(fixed)
    unknown = set(fixed) - set(PHENOTYPES)
    if unknown:
        raise ValueError(f"fixed: unknown phenotypes {sorted(unknown)}; anny's are {', '.join(PHENOTYPES)}")
    tape = _tape(model)
    start = Shape(**fixed).as_array() if fixed else Shape().as_array()
    free = [i for i, n in enumerate(PHENOTYPES) if n not in fixed]
    if "height" in given and "height" not in fixed:  # start at the right height: the other measurements scale with it
        start = shape_for_height(model, given["height"], Shape.from_array(start)).as_array()
    p0 = torch.as_tensor(start)
    eps = 1e-4
    logits = torch.logit(p0[free].clamp(eps, 1 - eps)).clone().requires_grad_(True)
    names = list(given)
    goal = torch.as_tensor([given[n] for n in names])

    def phenotypes():
        p = p0.clone()
        p[free] = torch.sigmoid(logits)
        return p[None]

    def loss_fn():
        p = phenotypes()
        m = tape.measure(model, p)
        err = torch.stack([m[n][0] for n in names]) - goal
        return (err ** 2).sum() + prior_weight * ((p[0, free] - 0.5) ** 2).sum()

    if free:
        opt = torch.optim.LBFGS([logits], lr=1.0, max_iter=200, tolerance_grad=1e-9, tolerance_change=1e-12,
                                line_search_fn="strong_wolfe")

        def closure():
            opt.zero_grad()
            loss = loss_fn()
            loss.backward()
            return loss

        opt.step(closure)
    with torch.no_grad():
        shape = Shape.from_array(phenotypes()[0].numpy())
    measured = measure(model, shape)
    residual = {n: (getattr(measured, n) - given[n]) if n in given else 0.0 for n in MEASUREMENTS}
    return ShapeFit(shape=shape, measured=measured, target=target, residual=residual)
