"""Filling what the photo does not show: the back of a front photo, folds, the parts
under an arm.

In order (docs/texture.md):

1. **The matching panel.** Panels that are cut alike (front and back, left and
   right sleeve: the same area and bounding box within a tolerance) lend each
   other their seen texels, mapped through their bounding boxes (mirrored or not,
   whichever maps the outlines onto each other better).
2. **A periodic print continues its period.** The seen texels' masked
   autocorrelation finds the print's lattice (two shifts under which the fabric
   matches itself). The seen texels, folded into one period cell of that lattice,
   give the print's motif; every unseen texel takes the motif's colour at its
   place in the lattice. Per panel where the panel shows enough of it (a real
   print's phase changes from panel to panel), else for the whole garment.
3. **A plain fabric continues its colour and grain.** The panel's mean colour
   (the garment's where the panel shows too little) plus the fine grain of seen
   patches copied in.
4. **Colours continue across every seam.** Where a seam joins a filled texel to a
   seen one, the filled side is shifted towards the seen side's colours, fading
   out over a few cm from the seam.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dwnb.texture.atlas import Atlas

__all__ = ["Filled", "fill", "panel_pairs", "find_lattice", "seam_difference"]

_PAIR_TOLERANCE = 0.12        # relative difference of area, width and height for a matching panel
_MIN_PANEL_SEEN = 0.05        # share of a panel seen for its own mean colour and motif
_LATTICE_TEXELS_PER_CM = 4.0  # the autocorrelation's resolution
_LATTICE_RANGE_CM = 12.0      # the longest period looked for
_LATTICE_MIN_CM = 0.5         # shorter shifts are the fabric's own smoothness
_MIN_CORRELATION = 0.5
MIN_SEEN_SHARE = 0.02        # under this share seen, the photo's garment colour fills the rest
_OUTLIER_MADS = 4.0
PLAIN_DETAIL = 0.5              # share of a plain fabric's fine detail kept on seen texels
_PLAIN_SMOOTH_CM = 1.0
_MIN_EXPLAINED = 0.3          # share of the seen fabric's variance a print's motif must explain
_MOTIF_BINS = 24
_SEAM_FADE_CM = 4.0
_GRAIN_PATCH_CM = 3.0


@dataclass(frozen=True, eq=False)
class Filled:
    """image (N, N, 3) float64 sRGB in [0, 1] over the atlas (0 outside the panels);
    seen / filled (N, N) bool; methods: per panel name, how its unseen texels were
    filled ("seen", "matching panel <name>", "print", "plain"); stats: figures."""

    image: np.ndarray
    seen: np.ndarray
    filled: np.ndarray
    methods: dict
    stats: dict = field(default_factory=dict)


# ------------------------------------------------------------------ matching panels
def _panel_boxes(atlas: Atlas) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Per panel: its texel count and its outline's bounding box (corner, size) in cm."""
    uv = atlas.garment.uv
    counts = np.bincount(atlas.panel[atlas.panel >= 0].astype(np.int64), minlength=len(atlas.garment.panel_names))
    out = []
    for k in range(len(atlas.garment.panel_names)):
        p = uv[atlas.garment.vertex_panel == k]
        lo, hi = p.min(0), p.max(0)
        out.append((float(counts[k]), lo, hi - lo))
    return out


def panel_pairs(atlas: Atlas, boxes: list | None = None) -> dict[int, int]:
    """Panel index -> its matching panel (mutually the most alike, within the tolerance)."""
    boxes = _panel_boxes(atlas) if boxes is None else boxes
    n = len(boxes)
    score = np.full((n, n), np.inf)
    for i in range(n):
        for j in range(n):
            if i == j or boxes[i][0] == 0 or boxes[j][0] == 0:
                continue
            (ai, _, si), (aj, _, sj) = boxes[i], boxes[j]
            rel = [abs(ai - aj) / max(ai, aj)] + [abs(si[d] - sj[d]) / max(si[d], sj[d], 1e-9) for d in (0, 1)]
            if max(rel) <= _PAIR_TOLERANCE:
                score[i, j] = sum(rel)
    pairs = {}
    for i in range(n):
        j = int(np.argmin(score[i]))
        if np.isfinite(score[i, j]) and int(np.argmin(score[j])) == i:
            pairs[i] = j
    return pairs


def _map_panel(atlas: Atlas, px: np.ndarray, py: np.ndarray, src: int, dst: int, mirror: bool, boxes: list):
    """Atlas rows and columns in panel ``src`` of the texels of panel ``dst`` (its bounding box
    mapped onto src's), and which of them land inside src."""
    (_, lo_s, sz_s), (_, lo_d, sz_d) = boxes[src], boxes[dst]
    rows, cols = np.nonzero(atlas.panel == dst)
    tx = (px[rows, cols] - lo_d[0]) / max(sz_d[0], 1e-9)
    ty = (py[rows, cols] - lo_d[1]) / max(sz_d[1], 1e-9)
    if mirror:
        tx = 1 - tx
    from dwnb.mesh.garment import atlas_layout

    offsets, _ = atlas_layout(atlas.garment)
    ax = lo_s[0] + tx * sz_s[0] + offsets[src][0]
    ay = lo_s[1] + ty * sz_s[1] + offsets[src][1]
    tpc = atlas.texels_per_cm
    c = np.clip(np.floor(ax * tpc).astype(int), 0, atlas.size - 1)
    r = np.clip(np.floor((atlas.side_cm - ay) * tpc).astype(int), 0, atlas.size - 1)
    return rows, cols, r, c, atlas.panel[r, c] == src


def _fill_from_pairs(atlas: Atlas, img: np.ndarray, known: np.ndarray, seen: np.ndarray,
                     methods: dict) -> None:
    px, py = atlas.panel_cm()
    names = atlas.garment.panel_names
    boxes = _panel_boxes(atlas)
    for dst, src in panel_pairs(atlas, boxes).items():
        maps = [_map_panel(atlas, px, py, src, dst, mirror, boxes) for mirror in (False, True)]
        rows, cols, r, c, ok = max(maps, key=lambda m: float(m[-1].mean()))
        take = ok & ~known[rows, cols] & seen[r, c]
        if take.any():
            img[rows[take], cols[take]] = img[r[take], c[take]]
            known[rows[take], cols[take]] = True
            methods[names[dst]] = f"matching panel {names[src]}"


# ------------------------------------------------------------------ periodic prints
def _downsample(img: np.ndarray, known: np.ndarray, factor: int) -> tuple[np.ndarray, np.ndarray]:
    n = (img.shape[0] // factor) * factor
    a = img[:n, :n].reshape(n // factor, factor, n // factor, factor, -1)
    m = known[:n, :n].reshape(n // factor, factor, n // factor, factor)
    cnt = m.sum((1, 3))
    mean = (a * m[..., None]).sum((1, 3)) / np.maximum(cnt, 1)[..., None]
    return mean, cnt >= (factor * factor + 1) // 2


def find_lattice(luma: np.ndarray, known: np.ndarray, texels_per_cm: float) -> tuple[np.ndarray, float] | None:
    """The print's lattice from luminance (n, n) where ``known``: two shifts (2, 2) in cm
    (atlas axes: x right, y up) and the correlation at the first, or None when the
    fabric does not repeat itself."""
    if known.sum() < 100:
        return None
    rows, cols = np.nonzero(known)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    f = np.where(known, luma - luma[known].mean(), 0.0)[r0:r1, c0:c1]
    m = known[r0:r1, c0:c1].astype(np.float64)
    shape = (2 * f.shape[0], 2 * f.shape[1])
    F, M = np.fft.rfft2(f, shape), np.fft.rfft2(m, shape)
    F2 = np.fft.rfft2(f * f, shape)
    cross = np.fft.irfft2(F * np.conj(F), shape)
    overlap = np.fft.irfft2(M * np.conj(M), shape)
    energy = np.fft.irfft2(F2 * np.conj(M), shape)     # sum of f^2 over the overlap, one side
    energy_b = np.fft.irfft2(M * np.conj(F2), shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        ncc = cross / np.sqrt(np.maximum(energy * energy_b, 1e-18))
    lim = int(_LATTICE_RANGE_CM * texels_per_cm)
    dy = np.fft.fftfreq(shape[0], 1 / shape[0]).astype(int)[:, None]
    dx = np.fft.fftfreq(shape[1], 1 / shape[1]).astype(int)[None, :]
    radius = np.hypot(dx, dy) / texels_per_cm
    valid = (radius >= _LATTICE_MIN_CM) & (np.abs(dx) <= lim) & (np.abs(dy) <= lim)
    valid &= overlap > 0.25 * overlap[0, 0]
    ncc = np.where(valid, ncc, -np.inf)

    def shortest(score: np.ndarray) -> tuple[np.ndarray, float]:
        """The shortest shift among those that match nearly as well as the best one."""
        top = float(score.max())
        good = score >= top - 0.05 * max(top, 1e-9)
        k = int(np.argmin(np.where(good, radius, np.inf)))
        return np.array([dx.flat[k % shape[1]], dy.flat[k // shape[1]]], dtype=np.float64), float(score.flat[k])

    t1, best = shortest(ncc)
    if not best > _MIN_CORRELATION:
        return None
    # a second shift, far from the line of the first (for stripes, any shift along them)
    cosang = np.abs(dx * t1[0] + dy * t1[1]) / np.maximum(np.hypot(dx, dy) * np.linalg.norm(t1), 1e-9)
    t2, second = shortest(np.where(cosang < 0.8, ncc, -np.inf))
    if not second > _MIN_CORRELATION:
        return None
    # Lagrange-Gauss reduction: the shortest basis of the same lattice
    for _ in range(8):
        if np.dot(t2, t2) < np.dot(t1, t1):
            t1, t2 = t2, t1
        m = np.round(np.dot(t1, t2) / np.dot(t1, t1))
        if m == 0:
            break
        t2 = t2 - m * t1
    # image rows grow downwards; the lattice is returned in atlas cm with y up
    lattice = np.array([[t1[0], -t1[1]], [t2[0], -t2[1]]]) / texels_per_cm
    return lattice, best


def _motif_fill(img: np.ndarray, known: np.ndarray, source: np.ndarray, target: np.ndarray,
                lattice: np.ndarray, tpc: float, side: float) -> float:
    """Fill ``target`` texels from the motif of ``source`` texels; returns the share of the
    source's variance the motif explains (1 = a perfect repeat)."""
    B = _MOTIF_BINS
    inv = np.linalg.inv(lattice.T)

    def cell(rows, cols):
        xy = np.column_stack([(cols + 0.5) / tpc, side - (rows + 0.5) / tpc])
        ab = xy @ inv.T
        fr = np.mod(ab, 1.0)
        return np.minimum((fr[:, 0] * B).astype(int), B - 1) * B + np.minimum((fr[:, 1] * B).astype(int), B - 1)

    rs, cs = np.nonzero(source)
    ids = cell(rs, cs)
    cnt = np.bincount(ids, minlength=B * B).astype(np.float64)
    motif = np.stack([np.bincount(ids, img[rs, cs, ch], B * B) for ch in range(3)], 1) / np.maximum(cnt, 1)[:, None]
    if (cnt == 0).any():   # empty cells: the nearest filled cell in the wrapped grid
        grid = motif.reshape(B, B, 3)
        have = (cnt > 0).reshape(B, B)
        for _ in range(B):
            if have.all():
                break
            for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                src = np.roll(have, (da, db), (0, 1))
                new = src & ~have
                grid[new] = np.roll(grid, (da, db), (0, 1))[new]
                have = have | new
        motif = grid.reshape(B * B, 3)
    explained = 1 - (np.var(img[rs, cs] - motif[ids], 0).sum() / max(np.var(img[rs, cs], 0).sum(), 1e-12))
    rt, ct = np.nonzero(target)
    img[rt, ct] = motif[cell(rt, ct)]
    known[rt, ct] = True
    return float(explained)


# ------------------------------------------------------------------ plain fabric
def _grain_fill(img: np.ndarray, known: np.ndarray, source: np.ndarray, target: np.ndarray,
                tpc: float, rng: np.random.Generator) -> None:
    """The source's mean colour plus the fine grain (colour less its patch mean) of random
    seen patches, one patch per cell of a grid over the target."""
    rs, cs = np.nonzero(source)
    mean = img[rs, cs].mean(0)
    p = max(2, int(round(_GRAIN_PATCH_CM * tpc)))
    rt, ct = np.nonzero(target)
    n = img.shape[0]
    # candidate patches: square windows entirely seen (an integral image counts them)
    pick = np.linspace(0, len(rs) - 1, min(len(rs), 400)).astype(int)
    r0, c0 = rs[pick], cs[pick]
    fits = (r0 + p <= n) & (c0 + p <= n)
    r0, c0 = r0[fits], c0[fits]
    integral = np.pad(np.cumsum(np.cumsum(source, 0), 1), ((1, 0), (1, 0)))
    full = (integral[r0 + p, c0 + p] - integral[r0, c0 + p] - integral[r0 + p, c0] + integral[r0, c0]) == p * p
    r0, c0 = r0[full], c0[full]
    if not len(r0):
        img[rt, ct] = mean
        known[rt, ct] = True
        return
    cell = (rt // p) * (n // p + 1) + ct // p
    cells, inverse = np.unique(cell, return_inverse=True)
    choice = rng.integers(len(r0), size=len(cells))
    sr = r0[choice][inverse] + rt % p
    sc = c0[choice][inverse] + ct % p
    # the grain is the fabric's fine structure only (what a 0.5 cm blur takes away), so that
    # shading, folds and stains in a patch are not copied as blocks; outliers are clipped
    from scipy.ndimage import gaussian_filter

    sigma = 0.5 * tpc
    rows = slice(int(r0.min()), int(r0.max()) + p)
    cols = slice(int(c0.min()), int(c0.max()) + p)
    window = img[rows, cols]
    fine = window - np.stack([gaussian_filter(window[..., ch], sigma, mode="nearest") for ch in range(3)], -1)
    grain = fine[sr - rows.start, sc - cols.start]
    spread = np.std(fine[source[rows, cols]], axis=0) + 1e-6
    img[rt, ct] = np.clip(mean + np.clip(grain, -2 * spread, 2 * spread), 0, 1)
    known[rt, ct] = True


# ------------------------------------------------------------------ seams
def _seam_samples(atlas: Atlas) -> tuple[np.ndarray, np.ndarray]:
    """(S, 2) atlas (row, col) of both ends of every stitched vertex pair (columns a, b)."""
    g = atlas.garment
    uv = g.atlas_uv()
    rc = np.column_stack([(1 - uv[:, 1]) * atlas.size, uv[:, 0] * atlas.size]) - 0.5
    rc = np.clip(np.round(rc).astype(int), 0, atlas.size - 1)
    a, b = g.stitch_pairs[:, 0], g.stitch_pairs[:, 1]
    return _snap_inside(atlas, rc[a], g.vertex_panel[a]), _snap_inside(atlas, rc[b], g.vertex_panel[b])


def _snap_inside(atlas: Atlas, rc: np.ndarray, panel: np.ndarray) -> np.ndarray:
    """Each (row, col) moved to the nearest texel of its own panel within 3 texels."""
    out = rc.copy()
    ok = atlas.panel[rc[:, 0], rc[:, 1]] == panel
    for d in range(1, 4):
        if ok.all():
            break
        for dr in range(-d, d + 1):
            for dc in range(-d, d + 1):
                todo = ~ok
                r = np.clip(rc[todo, 0] + dr, 0, atlas.size - 1)
                c = np.clip(rc[todo, 1] + dc, 0, atlas.size - 1)
                hit = atlas.panel[r, c] == panel[todo]
                idx = np.nonzero(todo)[0][hit]
                out[idx] = np.column_stack([r[hit], c[hit]])
                ok[idx] = True
    return out


def seam_difference(atlas: Atlas, image: np.ndarray, seen: np.ndarray | None = None) -> np.ndarray:
    """(S,) the colour difference (RGB distance in [0, 1] units) across each stitched pair;
    with ``seen``, only the pairs with at least one end filled (the ones the fill decides)."""
    a, b = _seam_samples(atlas)
    d = np.linalg.norm(image[a[:, 0], a[:, 1]] - image[b[:, 0], b[:, 1]], axis=1)
    if seen is not None:
        d = d[~(seen[a[:, 0], a[:, 1]] & seen[b[:, 0], b[:, 1]])]
    return d


def _match_seams(atlas: Atlas, img: np.ndarray, seen: np.ndarray) -> int:
    """Shift filled texels near seams towards the colours across the seam; returns how many
    stitched pairs pulled."""
    from scipy.spatial import cKDTree

    a, b = _seam_samples(atlas)
    sa, sb = seen[a[:, 0], a[:, 1]], seen[b[:, 0], b[:, 1]]
    ca, cb = img[a[:, 0], a[:, 1]], img[b[:, 0], b[:, 1]]
    # a filled end moves all the way to a seen partner, half way to a filled one
    pulls = []
    for end, other, s_end, s_other, c_end, c_other in ((a, b, sa, sb, ca, cb), (b, a, sb, sa, cb, ca)):
        move = ~s_end
        share = np.where(s_other, 1.0, 0.5)
        pulls.append((end[move], (share[move, None] * (c_other[move] - c_end[move]))))
    points = np.concatenate([p for p, _ in pulls])
    deltas = np.concatenate([d for _, d in pulls])
    if not len(points):
        return 0
    # the correction is smooth: it is worked out on a grid of 2 mm-4 mm cells and read back per texel
    filled = (atlas.panel >= 0) & ~seen
    step = max(1, int(atlas.texels_per_cm // 2.5))
    coarse = filled[::step, ::step]
    rows, cols = np.nonzero(coarse)
    if not len(rows):
        return 0
    fade = _SEAM_FADE_CM * atlas.texels_per_cm
    tree = cKDTree(points.astype(np.float64))
    k = min(6, len(points))
    centres = np.column_stack([rows, cols]).astype(np.float64) * step
    dist, idx = tree.query(centres, k=k, distance_upper_bound=2.5 * fade)
    dist, idx = dist.reshape(len(rows), k), idx.reshape(len(rows), k)
    valid = idx < len(points)
    w = np.where(valid, 1.0 / (1.0 + dist), 0.0)
    d = np.where(valid[..., None], deltas[np.minimum(idx, len(points) - 1)], 0.0)
    mean = (w[..., None] * d).sum(1) / np.maximum(w.sum(1), 1e-12)[:, None]
    near = np.where(valid.any(1), np.exp(-(np.min(np.where(valid, dist, np.inf), 1) / fade) ** 2), 0.0)
    field = np.zeros(coarse.shape + (3,))
    field[rows, cols] = near[:, None] * mean
    # each fine texel takes its cell's correction (cells cover step x step texels)
    fine = np.repeat(np.repeat(field, step, 0), step, 1)[:atlas.size, :atlas.size]
    img[filled] = np.clip(img[filled] + fine[filled], 0, 1)
    return int(len(points))


# ------------------------------------------------------------------ all of it
def _smooth_plain(atlas: Atlas, img: np.ndarray, seen: np.ndarray, detail: float) -> None:
    """Seen texels of each panel set to their local mean (a Gaussian of ``_PLAIN_SMOOTH_CM``
    over the panel's seen texels only) plus ``detail`` times their difference from it."""
    from scipy.ndimage import gaussian_filter

    sigma = _PLAIN_SMOOTH_CM * atlas.texels_per_cm
    for k in range(len(atlas.garment.panel_names)):
        rs, cs = atlas.panel_window(k)
        sel = seen[rs, cs] & (atlas.panel[rs, cs] == k)
        if not sel.any():
            continue
        window = img[rs, cs]
        weight = gaussian_filter(sel.astype(np.float64), sigma, mode="constant")
        for ch in range(3):
            local = gaussian_filter(np.where(sel, window[..., ch], 0.0), sigma, mode="constant") / np.maximum(weight,
                                                                                                               1e-9)
            window[..., ch] = np.where(sel, local + detail * (window[..., ch] - local), window[..., ch])


def _plain_outliers(atlas: Atlas, img: np.ndarray, seen: np.ndarray) -> np.ndarray:
    """Seen texels of a plain fabric whose colour stands far out of their panel's (a hand,
    hair or the other garment inside the mask, a highlight): further from the panel's
    median colour than ``_OUTLIER_MADS`` median absolute deviations and 0.15 (RGB)."""
    out = np.zeros_like(seen)
    for k in range(len(atlas.garment.panel_names)):
        sel = seen & (atlas.panel == k)
        if sel.sum() < 50:
            continue
        c = img[sel]
        d = np.linalg.norm(c - np.median(c, axis=0), axis=1)
        limit = max(_OUTLIER_MADS * 1.4826 * float(np.median(d)), 0.15)
        rows, cols = np.nonzero(sel)
        far = d > limit
        out[rows[far], cols[far]] = True
    return out


def _fill_from_photo(atlas: Atlas, colour: np.ndarray, seen: np.ndarray, pixels: np.ndarray) -> Filled:
    img = np.where(seen[..., None], np.asarray(colour, dtype=np.float64), 0.0)
    filled = atlas.inside & ~seen
    img[filled] = np.median(pixels, axis=0)
    methods = {name: "the photo's garment colour" for name in atlas.garment.panel_names}
    stats = {"lattice_cm": None, "lattice_correlation": None, "seam_pairs_pulled": 0, "seam_difference_before": 0.0,
             "seam_difference_after": 0.0, "motif_explained": None,
             "seen_share": round(float(seen.sum() / max(atlas.inside.sum(), 1)), 4),
             "note": "the drape hardly meets the garment's mask in the photo: filled with the mask's median colour"}
    return Filled(img, seen, filled, methods, stats)


def fill(atlas: Atlas, colour: np.ndarray, seen: np.ndarray, seed: int = 0,
         fallback: np.ndarray | None = None, plain_detail: float = PLAIN_DETAIL) -> Filled:
    """Fill the texels of ``atlas`` that ``seen`` (N, N) does not cover from those it
    does (``colour`` (N, N, 3) sRGB in [0, 1]).

    Where under ``MIN_SEEN_SHARE`` of the garment is seen (its drape and its mask in the
    photo hardly meet: a prediction of another shape) and ``fallback`` colours (k, 3)
    are given (the photo's pixels in the garment's mask), the unseen texels take their
    median colour. On a plain fabric (no print found) the seen colours keep ``plain_detail``
    of their detail finer than ``_PLAIN_SMOOTH_CM`` (the rest is the photo's noise, shading
    and compression more than the cloth's). Raises ValueError when nothing is seen and
    there is no fallback."""
    inside = atlas.inside
    seen = np.asarray(seen, bool) & inside
    if fallback is not None and len(fallback) and seen.sum() < MIN_SEEN_SHARE * inside.sum():
        return _fill_from_photo(atlas, colour, seen, np.asarray(fallback, dtype=np.float64))
    if not seen.any():
        raise ValueError("nothing of the garment is seen in the photo: there is no colour to fill from")
    img = np.where(seen[..., None], np.asarray(colour, dtype=np.float64), 0.0)
    factor = max(1, int(atlas.texels_per_cm // _LATTICE_TEXELS_PER_CM))
    luma = img @ np.array([0.2126, 0.7152, 0.0722])
    small, small_known = _downsample(luma[..., None], seen, factor)
    garment_lattice = find_lattice(small[..., 0], small_known, atlas.texels_per_cm / factor)
    if garment_lattice is not None:   # a lattice whose motif does not explain the fabric is noise
        e = _motif_fill(img.copy(), seen.copy(), seen, np.zeros_like(seen), garment_lattice[0],
                        atlas.texels_per_cm, atlas.side_cm)
        if e < _MIN_EXPLAINED:
            garment_lattice = None
    rejected = 0
    if garment_lattice is None:   # a plain fabric: what stands far out of it is not the fabric
        outliers = _plain_outliers(atlas, img, seen)
        rejected = int(outliers.sum())
        seen = seen & ~outliers
        img[outliers] = 0.0
        if plain_detail < 1:
            _smooth_plain(atlas, img, seen, plain_detail)
    known = seen.copy()
    names = atlas.garment.panel_names
    methods = {name: "seen" for name in names}
    _fill_from_pairs(atlas, img, known, seen, methods)
    rng = np.random.default_rng(seed)
    stats: dict = {"lattice_cm": None if garment_lattice is None else np.round(garment_lattice[0], 3).tolist(),
                   "lattice_correlation": None if garment_lattice is None else round(garment_lattice[1], 3),
                   "outliers_rejected": rejected}
    explained = []
    for k, name in enumerate(names):
        target = (atlas.panel == k) & ~known
        if not target.any():
            continue
        own = seen & (atlas.panel == k)
        source = own if own.sum() >= _MIN_PANEL_SEEN * (atlas.panel == k).sum() else seen
        if garment_lattice is not None:
            e = _motif_fill(img, known, source, target, garment_lattice[0], atlas.texels_per_cm, atlas.side_cm)
            explained.append(e)
            if methods[name] == "seen":
                methods[name] = "print"
            else:
                methods[name] += " and print"
        else:
            _grain_fill(img, known, source, target, atlas.texels_per_cm, rng)
            methods[name] = "plain" if methods[name] == "seen" else methods[name] + " and plain"
    before = seam_difference(atlas, img, seen)
    stats["seam_pairs_pulled"] = _match_seams(atlas, img, seen)
    after = seam_difference(atlas, img, seen)
    stats["seam_difference_before"] = round(float(before.mean()), 4) if len(before) else 0.0
    stats["seam_difference_after"] = round(float(after.mean()), 4) if len(after) else 0.0
    stats["motif_explained"] = round(float(np.mean(explained)), 3) if explained else None
    stats["seen_share"] = round(float(seen.sum() / max(inside.sum(), 1)), 4)
    return Filled(img, seen, inside & ~seen, methods, stats)
