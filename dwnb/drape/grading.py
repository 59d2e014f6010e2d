"""Does a pattern go around the body? A girth check before draping, and grading to fit.

A garment sewn around a body must be at least as long around, at every height it
covers, as the body is there; a pattern cut for a smaller body cannot be sewn on
(the stitch springs pull it against the strain limit and the solve stalls after
minutes). ``fit_check`` compares, at every centimetre of height the placed garment
covers, the garment's girth with the body's:

- the garment's girth at height y: the panels that hang upright once placed (their
  pattern y axis vertical in 3D: bodices, skirts, trouser legs; not sleeves, which
  run along the arms) are cut by the horizontal plane y, and the cuts' lengths are
  measured in the panels' own flat (rest) coordinates and summed: the length of cloth
  around the body at that height once the side seams are sewn;
  heights where the cuts do not close into a loop across the seams (a cut ending on a
  hem, or on a seam whose partner edge the plane does not cross: a curved hem's sides,
  a circle skirt's waist arc, the gap between a tiered skirt's tiers) are left out;
- the body's girth there: the convex-hull perimeter of the skin's cross-section, the
  arms left out (skin nearer the arm bones than the spine's), below the crotch of
  both legs together.

Heights where the garment is much shorter around than the body (under 70%: a hood,
a collar, a yoke, the panels above a shoulder seam, which do not close around the
body) and its top 5 cm (shoulder seams, waistbands, handled by ``fit_waistbands``) are
not counted: the check catches patterns cut for a smaller body, not every way a
design can fail to fit.

The ratio body / garment (with ``ease``, 3% by default: cloth over skin needs room
for the barrier's thickness and the seams) over all heights is the uniform scale
the pattern needs. ``grade_to_fit`` scales the pattern by it when that is at most
``max_scale``, and otherwise refuses with how much too small it is and where
(docs/drape.md, "Sizing").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dwnb.body import Body
from dwnb.mesh.garment import Garment, mesh_pattern
from dwnb.pattern import Pattern
from dwnb.units import CM

__all__ = ["FitCheck", "fit_check", "grade_to_fit", "garment_girths", "body_girth"]


@dataclass(frozen=True)
class FitCheck:
    """How a pattern's girth compares with the body's.

    scale         the uniform scale the pattern needs to go around the body with the
                  ease (<= 1: it fits as cut)
    height        m, the body height where it is tightest
    garment_girth m, the garment's girth there (as cut)
    body_girth    m, the body's girth there
    region        "torso" or "legs"
    """

    scale: float
    height: float
    garment_girth: float
    body_girth: float
    region: str

    @property
    def fits(self) -> bool:
        return self.scale <= 1.0

    @property
    def grade(self) -> float:
        """The uniform scale grading applies: ``scale`` rounded up to 1%, 1 when it fits."""
        return 1.0 if self.fits else float(np.ceil(self.scale * 100) / 100)

    def describe(self) -> str:
        return (f"{self.garment_girth / CM:.0f} cm around at {self.height / CM:.0f} cm height ({self.region}) "
                f"where the body is {self.body_girth / CM:.0f} cm")

    def to_dict(self) -> dict:
        return {"scale": round(self.scale, 4), "height_m": round(self.height, 4),
                "garment_girth_m": round(self.garment_girth, 4), "body_girth_m": round(self.body_girth, 4),
                "region": self.region}


def _upright_faces(garment: Garment) -> np.ndarray:
    """Faces of the panels whose pattern y axis is near vertical once placed (|cos| > 0.7:
    flared skirt panels too), waistbands left out (``fit_waistbands`` sizes them)."""
    from dwnb.drape.sizing import is_waistband

    keep = np.zeros(len(garment.faces), dtype=bool)
    names = garment.panel_names
    for p in np.unique(garment.face_panel):
        if is_waistband(garment.pattern.panel(names[p])):
            continue
        f = garment.faces[garment.face_panel == p]
        idx = np.unique(f)
        uv = garment.uv[idx] * CM
        X = garment.vertices[idx]
        # the panel is placed rigidly: fit X = A [u, v, 1] and read A's v column
        M = np.column_stack([uv, np.ones(len(idx))])
        A, *_ = np.linalg.lstsq(M, X, rcond=None)
        up = A[1] / max(np.linalg.norm(A[1]), 1e-12)
        keep[garment.face_panel == p] = abs(up[1]) > 0.7
    return keep


def _plane_cuts(y: np.ndarray, F: np.ndarray, values: np.ndarray, h: float) -> np.ndarray:
    """(#cut triangles, 2, D): where the plane y = h cuts each triangle of F that it
    crosses, as the two points of ``values`` (#V by D, linearly interpolated along the
    two crossed edges)."""
    ya, yb, yc = y[F[:, 0]], y[F[:, 1]], y[F[:, 2]]
    lo, hi = np.minimum(np.minimum(ya, yb), yc), np.maximum(np.maximum(ya, yb), yc)
    tri = F[(lo < h) & (hi > h)]
    if len(tri) == 0:
        return np.zeros((0, 2, values.shape[1]))
    pts, hit = [], []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        ia, ib = tri[:, a], tri[:, b]
        da, db = y[ia] - h, y[ib] - h
        cross = (da * db) < 0
        t = np.where(cross, da / np.where(cross, da - db, 1.0), 0.0)
        pts.append(values[ia] + t[:, None] * (values[ib] - values[ia]))
        hit.append(cross)
    P, H = np.stack(pts, axis=1), np.stack(hit, axis=1)
    two = H.sum(axis=1) == 2  # (a vertex exactly on the plane: left out)
    order = np.argsort(~H[two], axis=1, kind="stable")[:, :2]
    return np.take_along_axis(P[two], order[:, :, None], axis=1)


def garment_girths(garment: Garment, heights: np.ndarray, offset_y: float = 0.0,
                   closed_only: bool = False) -> np.ndarray:
    """(len(heights),) the garment's girth (m, rest lengths) at each height, the garment
    shifted up by ``offset_y`` (m): the summed flat lengths of the upright panels' cuts.

    closed_only: 0 at heights where the cuts do not close into loops once sewn: where a
    cut ends on an outline edge that is not stitched, or whose stitched partner the plane
    does not cross (a hem or waist that is not level: a curved hem's sides, the ends of a
    circle skirt's waist arc, the gap between a tiered skirt's tiers, the lower of a front
    and back hem). There only part of the way around is cloth, which is not the girth."""
    F = garment.faces[_upright_faces(garment)]
    y = garment.vertices[:, 1] + offset_y
    uv = garment.uv * CM
    out = np.zeros(len(heights))
    outline = _outline_edges(garment) if closed_only else {}
    partners = _stitch_partners(garment) if closed_only else {}
    for k, h in enumerate(heights):
        gap = _cuts_close(y, F, float(h), garment, outline, partners) if closed_only else 0.0
        if gap is None:
            continue
        seg = _plane_cuts(y, F, uv, float(h))
        out[k] = float(np.linalg.norm(seg[:, 0] - seg[:, 1], axis=1).sum()) + gap
    return out


def _outline_edges(garment: Garment) -> dict:
    """(smaller vertex id, larger) of each pair of consecutive samples on a panel outline
    -> (panel name, edge id)."""
    out = {}
    for key, ids in garment.edge_vertices.items():
        for a, b in zip(ids[:-1], ids[1:]):
            out[(int(min(a, b)), int(max(a, b)))] = key
    return out


def _stitch_partners(garment: Garment) -> dict:
    """(panel name, edge id) -> the (panel name, edge id) of every edge stitched to it."""
    partners: dict = {}
    for s in garment.pattern.stitches:
        a, b = (s.a.panel, s.a.edge), (s.b.panel, s.b.edge)
        partners.setdefault(a, []).append(b)
        partners.setdefault(b, []).append(a)
    return partners


def _cuts_close(y: np.ndarray, F: np.ndarray, h: float, garment: Garment, outline: dict,
                partners: dict) -> float | None:
    """Whether the plane y = h's cuts through F close into a loop once sewn: every end of
    them on an outline edge stitched (``partners``) to an edge the plane also crosses (so
    the loop goes on across the seam), or the two ends left the edges of an open front
    (``_front_closure``): 0.0 (the gap the loop has, counted in the girth: none), or None
    where it does not close."""

    def crossed(key) -> bool:
        ys = y[garment.edge_vertices[key]]
        return bool(ys.min() < h < ys.max())

    ya = y[F]
    tri = F[(ya.min(axis=1) < h) & (ya.max(axis=1) > h)]
    free = []  # where the cuts end on an edge sewn to nothing the plane crosses
    for c0, c1 in ((0, 1), (1, 2), (2, 0)):
        i, j = tri[:, c0], tri[:, c1]
        hit = (y[i] - h) * (y[j] - h) < 0
        for u, v in zip(i[hit], j[hit]):
            key = outline.get((int(min(u, v)), int(max(u, v))))
            if key is None:
                continue  # inside a panel: the cut goes on in the next triangle
            if not any(crossed(p) for p in partners.get(key, [])):
                t = (h - y[u]) / (y[v] - y[u])
                free.append(garment.vertices[u] + t * (garment.vertices[v] - garment.vertices[u]))
    return 0.0 if not free else _front_closure(np.array(free), garment.vertices)


def _front_closure(ends: np.ndarray, V: np.ndarray, reach: float = 0.08) -> float | None:
    """0 where the cuts' free ends ``ends`` (k, 3) are the two edges of an open front:
    exactly two, in front of the garment's middle and within ``reach`` (m) of its centre
    line (NeuralTailor's jacket fronts meet on it, 0 to 2 mm apart; its hooded jacket's
    are cut 10 cm apart, to be worn open); else None. The gap is not counted in the
    girth: the cloth must go around the body as a closed garment's does, or its back
    and shoulders are too narrow (graded by its girth with the gap, 0.98, the hooded
    sleeveless jacket was not graded and stopped sewing 27 mm open at the shoulders;
    its cloth is the tee's 87 cm, which needs x1.10)."""
    if len(ends) != 2:
        return None
    centre_x, middle_z = 0.5 * (V[:, 0].min() + V[:, 0].max()), 0.5 * (V[:, 2].min() + V[:, 2].max())
    if not ((np.abs(ends[:, 0] - centre_x) < reach).all() and (ends[:, 2] > middle_z).all()):
        return None
    return 0.0


def _hull_perimeter(points: np.ndarray) -> float:
    from scipy.spatial import ConvexHull

    if len(points) < 8:
        return 0.0
    return float(ConvexHull(points).area)  # a 2D hull's "area" is its perimeter


def _segment_distance(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip((P - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(P - (a + t[:, None] * ab), axis=1)


def _torso_points(body: Body, P: np.ndarray) -> np.ndarray:
    """Which of the skin points P lie nearer the torso's bones (pelvis, spine, neck) than
    the arms' (collar, shoulder, elbow, wrist): the arms are left out of a torso girth."""
    j = body.joint
    torso = [("pelvis", "spine1"), ("spine1", "spine2"), ("spine2", "spine3"), ("spine3", "neck"),
             ("pelvis", "left_hip"), ("pelvis", "right_hip")]
    arms = [(f"{s}_{a}", f"{s}_{b}") for s in ("left", "right")
            for a, b in (("shoulder", "elbow"), ("elbow", "wrist"))]
    d_torso = np.min([_segment_distance(P, j(a), j(b)) for a, b in torso], axis=0)
    d_arms = np.min([_segment_distance(P, j(a), j(b)) for a, b in arms], axis=0)
    return d_torso <= d_arms


def body_girth(body: Body, height: float) -> tuple[float, str]:
    """The body's girth (m) at ``height`` (m) and the region ("torso" above the crotch,
    "legs" below): the convex-hull perimeter of the skin's cross-section there without
    the arms; below the crotch the smaller of the two legs' perimeters summed and the
    hull of both (what trousers and what a skirt must go around: a lenient bound)."""
    V, F = body.skin
    band = _plane_cuts(V[:, 1], F, V, height).reshape(-1, 3)
    if len(band) < 8:
        return 0.0, "torso"
    band = band[_torso_points(body, band)]
    crotch = min(body.joint("left_hip")[1], body.joint("right_hip")[1]) - 0.08
    if height >= crotch:
        return _hull_perimeter(band[:, [0, 2]]), "torso"
    cx = float(body.joint("pelvis")[0])
    legs = _hull_perimeter(band[band[:, 0] >= cx][:, [0, 2]]) + _hull_perimeter(band[band[:, 0] < cx][:, [0, 2]])
    return min(_hull_perimeter(band[:, [0, 2]]), legs), "legs"


def fit_check(pattern: Pattern, body: Body, ease: float = 0.03, step: float = 0.01,
              garment: Garment | None = None) -> FitCheck:
    """The girth check of ``pattern`` placed on ``body`` (in the pattern's design pose):
    the scale it needs (see the module docstring). ``garment``: its mesh, if made
    already (a coarse one is made otherwise)."""
    from dwnb.drape.placement import placement_offset

    g = garment if garment is not None else mesh_pattern(pattern, max_edge=4.0)
    offset, _ = placement_offset(pattern, g.vertices, body)
    y = g.vertices[:, 1] + offset[1]
    # the heights the garment covers on the body: from the knees to below the armpits (above, the arms join the torso and the
    # garment narrows into shoulder seams and collars), 2 cm in from the hems
    armpit = min(body.joint("left_shoulder")[1], body.joint("right_shoulder")[1]) - 0.15
    knee = max(body.joint("left_knee")[1], body.joint("right_knee")[1])
    lo, hi = max(y.min() + 0.02, knee), min(y.max() - 0.05, armpit)
    heights = np.arange(lo, hi, step) if hi > lo else np.zeros(0)
    G = garment_girths(g, heights, offset[1], closed_only=True)
    best = FitCheck(0.0, float(y.mean()), 0.0, 0.0, "torso")
    for h, gg in zip(heights, G):
        if gg <= 0:
            continue
        b, region = body_girth(body, float(h))
        if not gg >= 0.7 * b:
            continue  # not a loop around the body here (see the module docstring)
        s = b * (1 + ease) / gg
        if b > 0 and s > best.scale:
            best = FitCheck(float(s), float(h), float(gg), float(b), region)
    return best


def grade_to_fit(pattern: Pattern, body: Body, ease: float = 0.03, max_scale: float = 1.4) -> tuple[Pattern, FitCheck]:
    """``pattern`` scaled up uniformly (seams keep matching) just enough to go around
    ``body`` (rounded up to 1%), or as it is when it fits; with its FitCheck as cut.
    Raises DrapeError when it would need more than ``max_scale``."""
    from dwnb.drape.config import DrapeError

    check = fit_check(pattern, body, ease)
    if check.fits:
        return pattern, check
    if check.scale > max_scale:
        raise DrapeError(f"{pattern.name!r} is too small for the body: {check.describe()}; it would need "
                         f"scaling by {check.scale:.2f} (more than {max_scale:g}); cut it larger or drape it on a "
                         "smaller body")
    graded = pattern.scaled(check.grade)
    graded.name = pattern.name
    return graded, check


def size_to_body(pattern: Pattern, body: Body, ease: float = 0.03, max_scale: float = 1.4) -> tuple[Pattern, dict]:
    """Sizing before a drape, as the dataset generator does for its samples: the pattern
    graded up uniformly where it is too small around (``grade_to_fit``; refused beyond
    ``max_scale``), then its waistbands lengthened to close around the waist
    (``fit_waistbands``). ``body`` is in the pattern's design pose. Returns the pattern
    and the record the drape's report keeps."""
    from dwnb.drape.sizing import fit_waistbands

    graded, check = grade_to_fit(pattern, body, ease, max_scale)
    out, band = fit_waistbands(graded, body)
    return out, {"fit_check": check.to_dict(), "scale": check.grade, "waistband_factor": round(band, 4)}
