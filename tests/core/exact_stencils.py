"""Reference geometry for the contact kernels' tests: exact squared distances in rational
arithmetic (every float is a rational, so these are exact for the stencil given), a
vectorised float version for dense sampling along a trajectory, and the stencil families
of the degenerate-geometry tests (benchmarks/ccd_degenerate.py uses the same ones)."""
from __future__ import annotations

from fractions import Fraction
from typing import Callable, Iterator, Sequence

import numpy as np

Q = Fraction
Point = tuple[Fraction, Fraction, Fraction]


def _q(p: Sequence[float]) -> Point:
    return (Q(float(p[0])), Q(float(p[1])), Q(float(p[2])))


def _sub(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a: Point, b: Point) -> Fraction:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _along(a: Point, d: Point, t: Fraction) -> Point:
    return (a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2])


def _point_segment(p: Point, a: Point, b: Point) -> Fraction:
    e = _sub(b, a)
    ee = _dot(e, e)
    t = Q(0) if ee == 0 else min(Q(1), max(Q(0), _dot(_sub(p, a), e) / ee))
    r = _sub(p, _along(a, e, t))
    return _dot(r, r)


def point_triangle_sq(x: Sequence[Point]) -> Fraction:
    """Exact squared distance from x[0] to the (possibly degenerate) triangle x[1..3]."""
    p, a, b, c = x
    u, v, w = _sub(b, a), _sub(c, a), _sub(p, a)
    uu, uv, vv, wu, wv = _dot(u, u), _dot(u, v), _dot(v, v), _dot(w, u), _dot(w, v)
    det = uu * vv - uv * uv
    if det > 0:
        s, t = (vv * wu - uv * wv) / det, (uu * wv - uv * wu) / det
        if s >= 0 and t >= 0 and s + t <= 1:
            r = (w[0] - s * u[0] - t * v[0], w[1] - s * u[1] - t * v[1], w[2] - s * u[2] - t * v[2])
            return _dot(r, r)
    return min(_point_segment(p, a, b), _point_segment(p, b, c), _point_segment(p, c, a))


def edge_edge_sq(x: Sequence[Point]) -> Fraction:
    """Exact squared distance between the (possibly degenerate) segments x[0]x[1] and x[2]x[3]."""
    a0, a1, b0, b1 = x
    a, b, w = _sub(a1, a0), _sub(b1, b0), _sub(a0, b0)
    aa, ab, bb, aw, bw = _dot(a, a), _dot(a, b), _dot(b, b), _dot(a, w), _dot(b, w)
    det = aa * bb - ab * ab
    if det > 0:
        s, t = (ab * bw - bb * aw) / det, (aa * bw - ab * aw) / det
        if 0 <= s <= 1 and 0 <= t <= 1:
            r = (w[0] + s * a[0] - t * b[0], w[1] + s * a[1] - t * b[1], w[2] + s * a[2] - t * b[2])
            return _dot(r, r)
    return min(_point_segment(a0, b0, b1), _point_segment(a1, b0, b1),
               _point_segment(b0, a0, a1), _point_segment(b1, a0, a1))


EXACT: dict[str, Callable[[Sequence[Point]], Fraction]] = {"face_vertex": point_triangle_sq, "edge_edge": edge_edge_sq}


def exact_sq(kind: str, x: np.ndarray) -> Fraction:
    """The stencil's exact squared distance at positions x (4, 3)."""
    return EXACT[kind]([_q(p) for p in x])


def exact_sq_at(kind: str, x: np.ndarray, dx: np.ndarray, t: float) -> Fraction:
    """Exact squared distance at time t of x + t dx (t and the data taken as the rationals they are)."""
    tq = Q(float(t))
    return EXACT[kind]([_along(_q(p), _q(d), tq) for p, d in zip(x, dx)])


# --- float, vectorised over many configurations (for dense sampling) -----------------------

# sin^2 of the angle below which the interior solution is not trusted (the C++ kSliver,
# cpp/cloth/distance_type.cpp): the boundary gives the distance
SLIVER = 1e-12

def _seg_sq(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    e = b - a
    ee = np.einsum("...i,...i", e, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ee > 0, np.einsum("...i,...i", p - a, e) / np.where(ee > 0, ee, 1), 0.0)
    t = np.clip(t, 0, 1)[..., None]
    r = p - (a + t * e)
    return np.einsum("...i,...i", r, r)


def float_sq(kind: str, X: np.ndarray) -> np.ndarray:
    """Squared distances of stencils X (..., 4, 3), float64, same case analysis as the exact one."""
    if kind == "face_vertex":
        p, a, b, c = (X[..., i, :] for i in range(4))
        u, v, w = b - a, c - a, p - a
        dot = lambda m, n: np.einsum("...i,...i", m, n)  # noqa: E731
        uu, uv, vv, wu, wv = dot(u, u), dot(u, v), dot(v, v), dot(w, u), dot(w, v)
        det = uu * vv - uv * uv
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (vv * wu - uv * wv) / det
            t = (uu * wv - uv * wu) / det
        with np.errstate(all="ignore"):
            inside = (det > SLIVER * uu * vv) & (det > 0) & (s >= 0) & (t >= 0) & (s + t <= 1)
        with np.errstate(all="ignore"):  # the ill-conditioned ones are not used (inside is False)
            r = w - np.nan_to_num(s)[..., None] * u - np.nan_to_num(t)[..., None] * v
            face = np.einsum("...i,...i", r, r)
        edges = np.minimum(np.minimum(_seg_sq(p, a, b), _seg_sq(p, b, c)), _seg_sq(p, c, a))
        return np.where(inside, face, edges)
    a0, a1, b0, b1 = (X[..., i, :] for i in range(4))
    a, b, w = a1 - a0, b1 - b0, a0 - b0
    dot = lambda m, n: np.einsum("...i,...i", m, n)  # noqa: E731
    aa, ab, bb, aw, bw = dot(a, a), dot(a, b), dot(b, b), dot(a, w), dot(b, w)
    det = aa * bb - ab * ab
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (ab * bw - bb * aw) / det
        t = (aa * bw - ab * aw) / det
    inside = (det > SLIVER * aa * bb) & (det > 0) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    with np.errstate(all="ignore"):
        r = w + np.nan_to_num(s)[..., None] * a - np.nan_to_num(t)[..., None] * b
        interior = np.einsum("...i,...i", r, r)
    ends = np.minimum(np.minimum(_seg_sq(a0, b0, b1), _seg_sq(a1, b0, b1)),
                      np.minimum(_seg_sq(b0, a0, a1), _seg_sq(b1, a0, a1)))
    return np.where(inside, interior, ends)


def closest_approach(kind: str, x: np.ndarray, dx: np.ndarray, samples: int = 2001) -> tuple[float, float]:
    """(t, squared distance) of the sampled closest approach on [0, 1], refined by golden
    section around the best sample (the squared distance is not convex in t in general:
    the refinement only sharpens the sample's basin)."""
    ts = np.linspace(0.0, 1.0, samples)
    d2 = float_sq(kind, x[None] + ts[:, None, None] * dx[None])
    k = int(np.argmin(d2))
    lo, hi = ts[max(k - 1, 0)], ts[min(k + 1, samples - 1)]
    g = (np.sqrt(5) - 1) / 2
    f = lambda t: float(float_sq(kind, (x + t * dx)[None])[0])  # noqa: E731
    best_t, best = float(ts[k]), float(d2[k])
    for _ in range(60):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if f(m1) < f(m2):
            hi = m2
        else:
            lo = m1
        for t in (m1, m2):
            v = f(t)
            if v < best:
                best_t, best = float(t), v
    return best_t, best


# --- stencil families -------------------------------------------------------------------------

FAMILIES = ("generic", "coplanar", "parallel", "collinear", "coincident", "touching", "zero_motion",
            "zero_length_edge", "zero_area_triangle")


def stencil(kind: str, family: str, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A random stencil (x, dx) of a family, unit size, aimed to pass near contact."""
    x = rng.normal(size=(4, 3))
    dx = rng.normal(size=(4, 3))
    if family == "coplanar":
        x[:, 2] = 0
        dx[:, 2] = 0
    elif family == "parallel":
        if kind == "edge_edge":
            x[3] = x[2] + rng.uniform(0.3, 2) * (x[1] - x[0])
            dx[3] = dx[2] + rng.uniform(0.3, 2) * (dx[1] - dx[0]) * rng.integers(0, 2)
        else:  # the point moves parallel to the triangle's plane
            n = np.cross(x[2] - x[1], x[3] - x[1])
            dx[1:] = dx[1]
            dx[0] = dx[1] + np.cross(n, rng.normal(size=3))
    elif family == "collinear":
        d = rng.normal(size=3)
        x = x[:, :1] * d
        dx = dx[:, :1] * d
    elif family == "coincident":
        if kind == "edge_edge":
            x[2:] = x[:2]
        else:
            x[0] = x[1 + rng.integers(0, 3)]
    elif family == "touching":  # starts with the distance exactly 0 (a shared vertex)
        x[0] = x[1 + rng.integers(0, 3)] if kind == "face_vertex" else x[0]
        if kind == "edge_edge":
            x[2] = x[0]
    elif family == "zero_motion":
        dx[:] = 0
    elif family == "zero_length_edge":
        if kind == "edge_edge":
            x[1] = x[0]
            dx[1] = dx[0]
        else:
            x[2] = x[1]
            dx[2] = dx[1]
    elif family == "zero_area_triangle":
        i = 1 if kind == "face_vertex" else 0
        x[i + 2] = x[i] + rng.uniform(-1, 2) * (x[i + 1] - x[i])
        dx[i + 2] = dx[i] + rng.uniform(-1, 2) * (dx[i + 1] - dx[i])
    return x, dx


def family_cases(kind: str, family: str, n: int, seed: int,
                 scales: Sequence[float] = (1e-8, 1e-4, 1.0, 1e4)) -> Iterator[tuple[np.ndarray, np.ndarray, float]]:
    """n stencils of a family at the given scales: (x, dx, scale), with the starting
    positions at an offset of up to 10 scale units so that absolute coordinates vary too."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        x, dx = stencil(kind, family, rng)
        s = scales[i % len(scales)]
        yield x * s, dx * s, s


# --- the CCD contract, checked exactly --------------------------------------------------------

def roundoff(x: np.ndarray, dx: np.ndarray) -> float:
    """The distance a float computation can get wrong on this trajectory: 256 ulps of its
    largest coordinate (the kernels difference coordinates first; a distance below this is
    not resolved in double precision and no float kernel can be held to it)."""
    return 256 * float(np.finfo(float).eps) * float(max(np.abs(x).max(), np.abs(x + dx).max()))


def dmin_for(kind: str, x: np.ndarray, dx: np.ndarray, factor: float) -> tuple[float, float]:
    """(dmin, t*) for a stencil: ``factor`` times its sampled closest approach (floored at
    four times the round-off, so that a factor above 1 is a trajectory that does come within
    dmin by more than the round-off), and the time of that approach."""
    t_star, d2 = closest_approach(kind, x, dx)
    return factor * max(float(np.sqrt(max(d2, 0.0))), 4 * roundoff(x, dx)), t_star


def check_toi(kind: str, x: np.ndarray, dx: np.ndarray, dmin: float, toi: float, t_star: float,
              samples: int = 6) -> dict[str, bool]:
    """What a time of impact ``toi`` over [0, 1] of x + t dx does against the contract, in
    exact arithmetic, up to the round-off (``roundoff``): ``nan``; ``unsafe`` (a finite
    toi > 0 at which, or before which at ``samples`` evenly spaced times, the exact distance
    is below dmin by more than the round-off); ``witness`` (the exact distance at t*, or at
    the start, is below dmin by more than the round-off: the step does come within dmin)
    and ``false_negative`` (a witness, yet toi is later than t*, or not 0 for a start
    within dmin)."""
    out = {"nan": bool(np.isnan(toi)), "unsafe": False, "witness": False, "false_negative": False}
    tol = roundoff(x, dx)
    if out["nan"] or not dmin > tol:
        return out
    within = (Q(float(dmin)) - Q(tol)) ** 2  # squared distances below this: within dmin
    if exact_sq(kind, x) < within:
        out["witness"] = True
        out["false_negative"] = toi != 0.0
        return out
    if np.isfinite(toi) and toi > 0:
        times = [toi * k / samples for k in range(1, samples)] + [toi]
        out["unsafe"] = any(exact_sq_at(kind, x, dx, t) < within for t in times)
    out["witness"] = exact_sq_at(kind, x, dx, t_star) < within
    out["false_negative"] = out["witness"] and not toi <= t_star
    return out
