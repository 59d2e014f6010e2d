"""Realistic looks of the people in rendered dataset images: fabrics for the garments,
hair and shoes for the body. The photo around them (backgrounds, extra shading,
camera effects) is dwnb.dataset.photo.

- ``fabric(rng, garment, kind)``: a `Fabric`, an albedo texture (and a bump height
  map where the cloth has relief) in the garment's atlas UVs (``garment.atlas_uv()``),
  of one of FABRIC_KINDS: solid, stripes, checks, plaid, dots, florals, knit, denim.
  Sizes are centimetres on the cloth: the atlas lays the panels out true to scale,
  so a print follows the cut as printed fabric does, and weaves run along the
  panels' own axes (their grain).
- ``hair_mesh(rng, body, style)``: a closed shell of hair over the scalp (HAIR_STYLES:
  short, bob, long, none), built from the body's own head faces, the face left free.
- ``shoe_mesh(rng, body, style)``: a closed shell around each foot (SHOE_STYLES).

Every function takes a numpy Generator, so a sample's look follows from its seed.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dwnb.dataset._procedural import band, detail, fbm, hash01, hsv

# hair and shoes live in their own module (shells of the body's surface); re-exported here
from dwnb.dataset.shells import HAIR_STYLES, SHOE_STYLES, hair_mesh, shoe_mesh

if TYPE_CHECKING:
    from dwnb.mesh.garment import Garment

__all__ = ["FABRIC_KINDS", "Fabric", "fabric", "HAIR_STYLES", "hair_mesh", "SHOE_STYLES", "shoe_mesh"]

# kind -> probability of a random draw; solid is the commonest, as in clothes shops,
# but under a third so that the data teaches texture-independent garment shape
FABRIC_KINDS = {"solid": 0.22, "stripes": 0.12, "checks": 0.10, "plaid": 0.11, "dots": 0.10, "florals": 0.11,
                "knit": 0.12, "denim": 0.12}
# each texel is baked from SUPERSAMPLE^2 samples (with the kernels' own box filtering,
# enough that edges are smooth and fine weaves do not alias)
SUPERSAMPLE = 2
_CHUNK = 64  # texel rows baked at a time, so that a 2048 texture stays within a few hundred MB


@dataclass(frozen=True, eq=False)
class Fabric:
    """A garment's cloth. albedo (R, R, 3) uint8 sRGB texture and height (R, R)
    float32 bump height in [0, 1] (None where the cloth is flat, as a print is), both
    in the garment's atlas UVs (``garment.atlas_uv()``: row 0 at v = 1, atlas cm = uv
    * ``atlas_cm``); description: JSON-serialisable parameters (colours, sizes in cm)."""

    kind: str
    albedo: np.ndarray
    height: np.ndarray | None
    atlas_cm: float
    description: dict

    @property
    def texel_cm(self) -> float:
        """Size of one texel on the cloth, cm."""
        return self.atlas_cm / self.albedo.shape[0]


# A maker draws a kind's parameters from the Generator and returns the description and
# the kernel evaluate(u, v, footprint) -> (rgb (..., 3), height (...) or None) at
# cloth points (u, v) in cm, each sample standing for a footprint cm wide.
Kernel = Callable[[np.ndarray, np.ndarray, float], tuple]


def fabric(rng: np.random.Generator, garment: Garment, kind: str | None = None, resolution: int = 512) -> Fabric:
    """A random fabric of ``kind`` (one of FABRIC_KINDS; None draws one with their
    probabilities) baked at resolution x resolution texels over ``garment``'s atlas.

    At 512 texels a tee's atlas (about 1.3 m a side) has 2.5 mm texels: the threads of
    a weave are averaged into their mixed colour, knit stitches (3-6 mm) are partly
    resolved; structure finer than two samples is replaced by its mean, never
    aliased. The renderer samples textures bilinearly without mip-maps, so for small
    images a texel should be about a ray's footprint on the cloth (a 256 px full-body
    view with supersample 2: ~4 mm, 256-512 texels); 2048 suits close-ups. Render with
    RenderMesh(garment vertices, faces, uv=garment.atlas_uv(), texture=fabric.albedo),
    and fabric.height through dwnb.dataset.photo.bump_shade."""
    from dwnb.mesh.garment import atlas_layout

    if kind is None:
        kind = str(rng.choice(list(FABRIC_KINDS), p=list(FABRIC_KINDS.values())))
    if kind not in FABRIC_KINDS:
        raise ValueError(f"kind: expected one of {', '.join(FABRIC_KINDS)}, got {kind!r}")
    if not isinstance(resolution, (int, np.integer)) or not 8 <= resolution <= 8192:
        raise ValueError(f"resolution: expected an integer number of texels from 8 to 8192, got {resolution!r}")
    _, side = atlas_layout(garment, 2.0)   # the atlas side in cm, as garment.atlas_uv() uses
    description, kernel = _MAKERS[kind](rng)
    albedo, height = _bake(kernel, float(side), int(resolution))
    description = {"kind": kind, **description, "texel_cm": round(float(side) / resolution, 4)}
    return Fabric(kind, albedo, height, float(side), description)


def _bake(kernel: Kernel, side: float, res: int) -> tuple[np.ndarray, np.ndarray | None]:
    """Texel (i, j) is the mean of SUPERSAMPLE^2 kernel samples over its square; row 0
    is v = 1 (the top of the image), as render() samples textures."""
    s = SUPERSAMPLE
    texel = side / res
    albedo = np.empty((res, res, 3), np.uint8)
    height = None
    sub = (np.arange(res * s) + 0.5) / (res * s)         # sample centres in [0, 1]
    u = sub * side
    for r0 in range(0, res, _CHUNK):
        r1 = min(res, r0 + _CHUNK)
        v = (1.0 - sub[r0 * s:r1 * s]) * side
        uu, vv = np.meshgrid(u, v)
        rgb, h = kernel(uu, vv, texel / s)
        n = r1 - r0
        rgb = np.broadcast_to(rgb, uu.shape + (3,)).reshape(n, s, res, s, 3).mean(axis=(1, 3))
        albedo[r0:r1] = np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8)
        if h is not None:
            if height is None:
                height = np.empty((res, res), np.float32)
            height[r0:r1] = np.clip(np.broadcast_to(h, uu.shape).reshape(n, s, res, s).mean(axis=(1, 3)), 0, 1)
    return albedo, height


# --------------------------------------------------------------------------- colours
def _colour(rng, s=(0.15, 0.85), v=(0.25, 0.95)) -> np.ndarray:
    return hsv(rng.uniform(), rng.uniform(*s), rng.uniform(*v))


def _contrast(rng, a: np.ndarray) -> np.ndarray:
    """A second colour that reads against ``a``: a random colour pulled away from a's brightness."""
    b = _colour(rng)
    if abs(b.mean() - a.mean()) < 0.25:
        b = np.clip(b * 0.4 if a.mean() > 0.5 else 1 - 0.4 * (1 - b), 0, 1)
    return b


def _rounded(*colours) -> list:
    return [np.round(c, 3).tolist() for c in colours]


def _rotated(u, v, angle):
    c, s = np.cos(angle), np.sin(angle)
    return c * u + s * v, -s * u + c * v


def _mix(coverage, a, b):
    """b where coverage is 1, a where 0; coverage (...), colours (3,) or (..., 3)."""
    return a + np.asarray(coverage)[..., None] * (np.asarray(b) - a)


# --------------------------------------------------------------------------- the kinds
def _solid(rng):
    a = _colour(rng)
    mottle, seed = float(rng.uniform(0, 0.05)), int(rng.integers(2**62))

    def kernel(u, v, fp):
        # a dyed cloth is never perfectly even: a few per cent of slow variation
        return a * (1 + mottle * (2 * fbm(u / 12, v / 12, seed, 2, fp / 12) - 1))[..., None], None
    return {"rgb": _rounded(a)[0], "mottle": round(mottle, 3)}, kernel


def _stripes(rng):
    a = _colour(rng)
    b = _contrast(rng, a)
    period = float(np.exp(rng.uniform(np.log(0.6), np.log(8.0))))   # cm
    duty = float(rng.uniform(0.2, 0.6))
    angle = float(rng.choice([0.0, np.pi / 2, rng.uniform(0, np.pi)], p=[0.45, 0.4, 0.15]))
    pin = rng.uniform() < 0.3   # a thin third-colour pinstripe in the middle of the wide band
    c = _colour(rng, v=(0.5, 1.0))

    def kernel(u, v, fp):
        s, _ = _rotated(u, v, angle)
        rgb = _mix(band(s, period, duty, fp), a, b)
        if pin:
            off = duty * period + 0.5 * (1 - duty) * period
            rgb = _mix(band(s - off + 0.03 * period, period, 0.06, fp), rgb, c)
        return rgb, None
    return {"rgb": _rounded(a, b) + (_rounded(c) if pin else []), "period_cm": round(period, 3),
            "duty": round(duty, 3), "angle_deg": round(float(np.degrees(angle)), 1), "pinstripe": bool(pin)}, kernel


def _checks(rng):
    a = _colour(rng)
    b = _contrast(rng, a)
    period = float(np.exp(rng.uniform(np.log(0.5), np.log(6.0))))
    style = str(rng.choice(["gingham", "checkerboard"]))
    angle = 0.0 if rng.uniform() < 0.8 else np.pi / 4

    def kernel(u, v, fp):
        s, t = _rotated(u, v, angle)
        x, y = band(s, period, 0.5, fp), band(t, period, 0.5, fp)
        if style == "gingham":   # woven: a colour's threads cross to make it full, half-way or absent
            return _mix(0.5 * (x + y), a, b), None
        return _mix(x * (1 - y) + y * (1 - x), a, b), None
    return {"rgb": _rounded(a, b), "style": style, "period_cm": round(period, 3),
            "angle_deg": round(float(np.degrees(angle)), 1)}, kernel


_TARTAN = np.array([[0.08, 0.12, 0.30], [0.05, 0.28, 0.15], [0.62, 0.08, 0.10], [0.05, 0.05, 0.06],
                    [0.85, 0.70, 0.20], [0.92, 0.90, 0.85], [0.35, 0.45, 0.70], [0.45, 0.30, 0.18]])


def _twill(u, v, pitch: float, over: int, under: int, fp: float):
    """A twill weave of threads ``pitch`` cm apart, warp along v over ``over`` weft
    threads then under ``under``: (fraction of warp on top in [0, 1], height in [0, 1]);
    threads too fine for the footprint give their mean, as a camera would see them."""
    w = detail(pitch, fp)
    n = over + under
    mean_warp = over / n
    if w == 0:
        return np.full(u.shape, mean_warp), np.full(u.shape, 0.82)
    i, j = np.floor(u / pitch), np.floor(v / pitch)
    warp = np.mod(i + j, n) < over    # the diagonal: one thread on per row
    # a thread is round: highest along its middle, low where two threads meet
    across = np.where(warp, u, v) / pitch
    h = 0.5 + 0.5 * np.sin(np.pi * (across - np.floor(across)))
    return w * warp + (1 - w) * mean_warp, w * h + (1 - w) * 0.82


def _plaid(rng):
    n_colours = int(rng.integers(2, 5))
    palette = _TARTAN[rng.choice(len(_TARTAN), n_colours, replace=False)] * rng.uniform(0.85, 1.1, (n_colours, 1))
    palette = np.clip(palette, 0, 1)
    n_bands = int(rng.integers(4, 9))
    colour_of = rng.integers(0, n_colours, n_bands)
    widths = np.exp(rng.uniform(np.log(0.15), np.log(2.5), n_bands))   # cm
    # a sett is mirrored about its last band (a symmetric tartan), then repeats
    colour_of = np.concatenate([colour_of, colour_of[-2:0:-1]])
    widths = np.concatenate([widths, widths[-2:0:-1]])
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    sett = float(edges[-1])
    # running integral of the colour over the sett: a box filter of the bands is a difference of two
    cumulative = np.concatenate([np.zeros((1, 3)), np.cumsum(palette[colour_of] * widths[:, None], axis=0)])
    pitch = float(rng.uniform(0.08, 0.16))

    def thread_colour(s, fp):
        def integral(x):
            k = np.floor(x / sett)
            r = x - k * sett
            return k[..., None] * cumulative[-1] + np.stack([np.interp(r, edges, cumulative[:, c]) for c in range(3)],
                                                            axis=-1)
        half = max(fp, 1e-6) / 2
        return (integral(s + half) - integral(s - half)) / (2 * half)

    def kernel(u, v, fp):
        warp_on, h = _twill(u, v, pitch, 2, 2, fp)
        return _mix(warp_on, thread_colour(v, fp), thread_colour(u, fp)), h
    return {"rgb": _rounded(*palette), "sett_cm": round(sett, 3), "bands_cm": np.round(widths, 3).tolist(),
            "band_colours": colour_of.tolist(), "weave": "2/2 twill", "thread_pitch_cm": round(pitch, 3)}, kernel


def _dots(rng):
    ground = _colour(rng)
    n = int(rng.integers(1, 4))
    colours = np.array([_contrast(rng, ground) for _ in range(n)])
    spacing = float(np.exp(rng.uniform(np.log(0.8), np.log(5.0))))
    radius = spacing * float(rng.uniform(0.12, 0.35))
    jitter = float(rng.uniform(0, 0.15))
    seed = int(rng.integers(2**62))
    row = spacing * np.sqrt(3) / 2      # a staggered (hexagonal) grid: odd rows shifted half a spacing

    def kernel(u, v, fp):
        best_cov, best_col = np.zeros(u.shape), np.zeros(u.shape + (3,))
        j0 = np.floor(v / row)
        for dj in (0, 1):
            j = j0 + dj
            i = np.round((u - 0.5 * spacing * np.mod(j, 2)) / spacing)
            cx = (i + 0.5 * np.mod(j, 2)) * spacing
            r = radius * (1 + jitter * (2 * hash01(seed, i, j) - 1))
            d = np.hypot(u - cx, v - j * row)
            cov = np.clip((r - d) / max(fp, 1e-6) + 0.5, 0, 1)
            col = colours[np.minimum((hash01(seed + 1, i, j) * n).astype(int), n - 1)]
            take = cov > best_cov
            best_cov = np.where(take, cov, best_cov)
            best_col = np.where(take[..., None], col, best_col)
        w = detail(spacing, fp)
        mean = np.pi * radius ** 2 / (spacing * row)
        rgb = w * _mix(best_cov, ground, best_col) + (1 - w) * _mix(mean, ground, colours.mean(0))
        return rgb, None
    return {"rgb": _rounded(ground, *colours), "spacing_cm": round(spacing, 3), "radius_cm": round(radius, 3),
            "radius_jitter": round(jitter, 3), "grid": "staggered"}, kernel


def _ellipse(x, y, a, b, fp):
    """Coverage in [0, 1] of the ellipse x^2/a^2 + y^2/b^2 <= 1, edges about fp wide."""
    q = np.sqrt((x / a) ** 2 + (y / b) ** 2)
    return np.clip((1 - q) * b / max(fp, 1e-6) + 0.5, 0, 1)


def _florals(rng):
    dark = rng.uniform() < 0.4
    ground = _colour(rng, s=(0.1, 0.7), v=(0.08, 0.3) if dark else (0.7, 0.97))
    # petal hues away from the leaves' greens, so that flowers read as flowers
    petals = np.array([hsv(rng.choice([rng.uniform(-0.1, 0.17), rng.uniform(0.45, 0.9)]), rng.uniform(0.35, 0.9),
                           rng.uniform(0.6, 1.0)) for _ in range(int(rng.integers(1, 4)))])
    heart = hsv(rng.uniform(0.08, 0.17), rng.uniform(0.6, 1.0), rng.uniform(0.5, 1.0))
    leaf = hsv(rng.uniform(0.22, 0.4), rng.uniform(0.4, 0.8), rng.uniform(0.25, 0.6))
    leaves = rng.uniform() < 0.6
    cell = float(np.exp(rng.uniform(np.log(2.0), np.log(9.0))))   # cm between flowers
    n_petals = int(rng.choice([4, 5, 5, 6, 8]))
    roundness = float(rng.uniform(0.45, 0.8))
    seed = int(rng.integers(2**62))

    def flower(u, v, ci, cj, fp, rgb):
        # one flower per cell, jittered inside it: neighbours keep apart like Poisson-disc samples
        cx = (ci + 0.5 + 0.6 * (hash01(seed, ci, cj) - 0.5)) * cell
        cy = (cj + 0.5 + 0.6 * (hash01(seed + 1, ci, cj) - 0.5)) * cell
        size = cell * (0.28 + 0.12 * hash01(seed + 2, ci, cj))
        x, y = u - cx, v - cy
        near = np.hypot(x, y) < 1.5 * size          # the reach of the leaves; the rest is untouched
        x, y, size, ci, cj = x[near], y[near], size[near], ci[near], cj[near]
        r = np.hypot(x, y)
        phi = np.arctan2(y, x) - 2 * np.pi * hash01(seed + 3, ci, cj)
        out = rgb[near]
        if leaves:
            for k, turn in enumerate((np.pi / n_petals, np.pi + 1.3 / n_petals)):
                lx, ly = r * np.cos(phi - turn), r * np.sin(phi - turn)
                out = _mix(_ellipse(lx - 0.95 * size, ly, 0.5 * size, 0.2 * size, fp), out, leaf * (0.8 + 0.2 * k))
        step = 2 * np.pi / n_petals
        local = phi - step * np.round(phi / step)          # angle from the nearest petal's axis
        px, py = r * np.cos(local), r * np.sin(local)
        a = 0.5 * size
        colour = petals[np.minimum((hash01(seed + 4, ci, cj) * len(petals)).astype(int), len(petals) - 1)]
        shade = (0.7 + 0.3 * np.clip(px / size, 0, 1))[..., None]     # petals darker at their base
        out = _mix(_ellipse(px - a, py, a, roundness * a, fp), out, colour * shade)
        rgb[near] = _mix(_ellipse(x, y, 0.22 * size, 0.22 * size, fp), out, heart)

    def kernel(u, v, fp):
        rgb = np.broadcast_to(ground, u.shape + (3,)).copy()
        w = detail(cell, fp)
        if w > 0:
            ci0, cj0 = np.floor(u / cell), np.floor(v / cell)
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    flower(u, v, ci0 + di, cj0 + dj, fp, rgb)
        mean = 0.7 * ground + 0.3 * petals.mean(0)
        return w * rgb + (1 - w) * mean, None
    return {"rgb": _rounded(ground), "petal_rgb": _rounded(*petals), "centre_rgb": _rounded(heart)[0],
            "leaf_rgb": _rounded(leaf)[0] if leaves else None, "cell_cm": round(cell, 3), "petals": n_petals,
            "petal_aspect": round(roundness, 3), "layout": "jittered grid"}, kernel


def _knit(rng):
    base = _colour(rng, s=(0.1, 0.8), v=(0.2, 0.9))
    wale = float(rng.uniform(0.3, 0.6))          # cm, one column of V stitches
    course = wale * float(rng.uniform(0.65, 0.85))
    striped = rng.uniform() < 0.3                 # colour bands of whole courses (a Breton knit)
    second = _contrast(rng, base)
    stripe_courses = int(rng.integers(3, 12))
    seed = int(rng.integers(2**62))

    def kernel(u, v, fp):
        x = u / wale - np.floor(u / wale) - 0.5                  # across the wale, [-0.5, 0.5)
        rows = v / course - 1.2 * np.abs(x)                       # the V: legs fall from the wale's sides
        i, j = np.floor(u / wale), np.floor(rows)
        along = np.sin(np.pi * (rows - j)) ** 0.6                 # a loop, grooves between courses
        across = np.sin(2 * np.pi * np.abs(x))                    # two legs, a groove down the middle
        w = min(detail(wale, fp), detail(course, fp))
        h = w * (across * along) + (1 - w) * 0.45
        colour = _mix(np.mod(np.floor(v / course), 2 * stripe_courses) >= stripe_courses, base, second) \
            if striped else np.broadcast_to(base, u.shape + (3,))
        yarn = 1 + w * 0.08 * (hash01(seed, i, j) - 0.5)         # each stitch's yarn a little different
        return colour * ((0.72 + 0.28 * h) * yarn)[..., None], h
    return {"rgb": _rounded(base, second) if striped else _rounded(base), "wale_cm": round(wale, 3),
            "course_cm": round(course, 3), "stitch": "stockinette (V)",
            "stripe_courses": stripe_courses if striped else None}, kernel


def _denim(rng):
    indigo = hsv(rng.uniform(0.58, 0.64), rng.uniform(0.45, 0.85), rng.uniform(0.18, 0.55))
    weft = hsv(rng.uniform(0.08, 0.15), rng.uniform(0.03, 0.15), rng.uniform(0.78, 0.95))
    over = int(rng.choice([2, 3], p=[0.35, 0.65]))
    pitch = float(rng.uniform(0.03, 0.06))
    fade = float(rng.uniform(0.05, 0.35))        # stone-wash: how much the indigo lightens where worn
    seed = int(rng.integers(2**62))

    def kernel(u, v, fp):
        warp_on, h = _twill(u, v, pitch, over, 1, fp)
        # vertical streaks of uneven (slub) warp yarn and slow patches of wear
        streak = fbm(u / 0.4, v / 8.0, seed, 2, fp / 0.4)
        wear = fbm(u / 15.0, v / 15.0, seed + 1, 3, fp / 15.0)
        lift = np.clip(fade * (1.6 * wear - 0.3) + 0.15 * (streak - 0.5), 0, 0.6)[..., None]
        warp = indigo + lift * (weft - indigo)
        return _mix(1 - warp_on, warp, weft), h
    return {"rgb": _rounded(indigo, weft), "weave": f"{over}/1 twill", "thread_pitch_cm": round(pitch, 3),
            "fade": round(fade, 3)}, kernel


_MAKERS = {"solid": _solid, "stripes": _stripes, "checks": _checks, "plaid": _plaid, "dots": _dots,
           "florals": _florals, "knit": _knit, "denim": _denim}
