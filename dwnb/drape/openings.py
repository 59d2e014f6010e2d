"""Can the garment be put on? Its openings against the body parts they go around, its
length against the body's height.

``fit_check`` (``grading``) compares the garment's girth with the body's from the
knees to below the armpits and grades a pattern cut for a smaller body. A design can
also be unwearable at an opening while its girth fits: a neckline narrower than the
neck, a trouser leg whose hem is narrower than the foot it has to go round. Such a
garment cannot be sewn on: the pre-pass stretches it past the strain limit where it
is placed around the body, or the springs of the seams above stop closing with the
neck between them, and the drape fails after minutes. Grading it up uniformly would
make the whole garment too large for one opening, so it is refused instead, at once,
with the two lengths.

An opening can go round a body part whose girth is at most its length times the
cloth's strain limit (1.0608 by default: the most the solver lets a triangle
stretch); beyond that no drape can put it on. The openings are the boundary loops of
the sewn garment (stitched vertices welded, so seams are not boundaries), each
measured in the panels' flat (rest) coordinates, as placed on the body
(``placement_offset``):

- the neckline: the loop round the neck's axis (its centre within 8 cm of the neck
  joint's vertical) above the shoulders, against the neck at its narrowest (the
  convex-hull perimeter of the skin's cross-sections near the neck's axis from the
  neck joint half way up to the head joint);
- trouser legs (loops below the knees on either side of the pelvis: their hems):
  from the lower hem (or 5 mm above the floor) up to the knees, the legs' girth
  (``garment_girths``, both legs' cuts together) against the two legs' cross-
  sections' convex-hull perimeters summed; below the ankles those are the feet's: a
  hem at the floor has to go round the foot.

``length_problems`` tells a garment longer than the body is tall: placed on the body,
its hem hangs below the soles. The drape has no floor, so such a hem hangs through the
ground, which a training image must not show; on a short body a floor-length dress or
trousers to the floor reach there (the random-drape campaign's failed pre-passes and
open seams of cases 40, 46 and 106: hems 4, 16 and 11 cm below the soles, the front
panels through the toes). The dataset generator and the campaign refuse such a design;
``dwnb drape`` does not (GarmentCode's jumpsuit at its own size hangs 4.2 cm below the
default body's soles, and drapes).

Open jackets have no closed neckline (their front edges join it into one loop far
longer than any neck) and pass. Cuffs are not checked: sleeves are placed along the
arms, whose girth the T-pose's arms keep small.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dwnb.body import Body
from dwnb.drape.grading import _hull_perimeter, _plane_cuts, garment_girths
from dwnb.mesh.garment import Garment, mesh_pattern
from dwnb.mesh.topology import component_labels, face_edges, weld_map
from dwnb.pattern import Pattern
from dwnb.units import CM

__all__ = ["Opening", "garment_openings", "neck_girth", "opening_problems", "length_problems", "wear_problems",
           "check_openings"]


@dataclass(frozen=True)
class Opening:
    """One opening of the sewn garment as placed on the body.

    vertices   vertex ids of the garment on the loop
    length     m, its length in the flat pattern
    centre     (3,) m, the mean of its placed vertices
    low, high  m, the lowest and highest height of its placed vertices
    """

    vertices: np.ndarray
    length: float
    centre: np.ndarray
    low: float
    high: float


def garment_openings(garment: Garment, offset: np.ndarray | None = None) -> list[Opening]:
    """The boundary loops of ``garment`` sewn (its stitch pairs welded), placed by
    ``offset`` (m, added to its vertices)."""
    X = garment.vertices + (np.zeros(3) if offset is None else np.asarray(offset))
    n = len(X)
    weld = weld_map(n, garment.stitch_pairs) if len(garment.stitch_pairs) else np.arange(n)
    edges = face_edges(garment.faces)
    key = np.sort(weld[edges], axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = (counts[inverse.ravel()] == 1) & (key[:, 0] != key[:, 1])
    edges, key = edges[boundary], key[boundary]
    if len(edges) == 0:
        return []
    labels = component_labels(n, key)
    uv = garment.uv * CM
    out = []
    for k in np.unique(labels[key[:, 0]]):
        mine = labels[key[:, 0]] == k
        e = edges[mine]
        verts = np.unique(e)
        y = X[verts, 1]
        out.append(Opening(verts, float(np.linalg.norm(uv[e[:, 0]] - uv[e[:, 1]], axis=1).sum()),
                           X[verts].mean(axis=0), float(y.min()), float(y.max())))
    return out


def _section(body: Body, h: float, keep) -> np.ndarray:
    """The skin's cross-section at height ``h`` (m) as (x, z) points, those ``keep``
    (a predicate on the (k, 3) points) selects."""
    V, F = body.skin
    pts = _plane_cuts(V[:, 1], F, V, h).reshape(-1, 3)
    return pts[keep(pts)][:, [0, 2]] if len(pts) else np.zeros((0, 2))


def neck_girth(body: Body, radius: float = 0.09, step: float = 0.005) -> float:
    """The neck's girth (m) at its narrowest: the smallest convex-hull perimeter of the
    skin's cross-sections within ``radius`` of the neck joint's vertical, from the neck
    joint half way up to the head joint (0 where the body has no such section)."""
    neck, head = body.joint("neck"), body.joint("head")

    def near(p):
        return np.hypot(p[:, 0] - neck[0], p[:, 2] - neck[2]) < radius

    girths = [_hull_perimeter(_section(body, float(h), near))
              for h in np.arange(neck[1], 0.5 * (neck[1] + head[1]), step)]
    girths = [g for g in girths if g > 0]
    return min(girths) if girths else 0.0


def _legs_girth(body: Body, h: float) -> float:
    """The two legs' (below the ankles: feet's) convex-hull perimeters (m) at height ``h``
    summed."""
    cx = float(body.joint("pelvis")[0])
    return sum(_hull_perimeter(_section(body, h, lambda p, s=s: (p[:, 0] - cx) * s > 0)) for s in (1.0, -1.0))


def opening_problems(pattern: Pattern, body: Body, garment: Garment | None = None,
                     stretch: float | None = None) -> list[str]:
    """What keeps ``pattern`` from going on ``body`` (in the pattern's design pose) at
    its openings (see the module docstring), one sentence each; [] when nothing does.
    An opening goes round a body part up to ``stretch`` times its length (default: the
    cloth's strain limit, ``ClothMaterial.strain_limit``). ``garment``: its mesh, if made
    already (a coarse one is made otherwise)."""
    from dwnb.core.cloth import ClothMaterial

    from dwnb.drape.placement import placement_offset

    stretch = ClothMaterial().strain_limit if stretch is None else float(stretch)
    g = garment if garment is not None else mesh_pattern(pattern, max_edge=4.0)
    offset, _ = placement_offset(pattern, g.vertices, body)
    openings = garment_openings(g, offset)
    problems = []
    neck = body.joint("neck")
    shoulders = min(body.joint("left_shoulder")[1], body.joint("right_shoulder")[1])
    knee = max(body.joint("left_knee")[1], body.joint("right_knee")[1])
    cx = float(body.joint("pelvis")[0])
    around_neck = [o for o in openings
                   if o.centre[1] > shoulders - 0.05 and np.hypot(o.centre[0] - neck[0], o.centre[2] - neck[2]) < 0.08]
    if around_neck:
        o = min(around_neck, key=lambda o: o.length)
        need = neck_girth(body)
        if o.length * stretch < need:
            problems.append(f"its neckline is {o.length / CM:.1f} cm round where the neck is {need / CM:.1f} cm at "
                            f"its narrowest ({(need / o.length - 1) * 100:.0f}% too small)")
    hems = [o for o in openings if o.high < knee and abs(o.centre[0] - cx) > 0.02]
    if hems:  # trouser legs: each leg's tube, from its hem up to the knee, round the leg (or the foot)
        floor = float(body.skin[0][:, 1].min())
        heights = np.arange(max(min(o.low for o in hems), floor + 0.005), knee, 0.01)
        worst = None
        for h, gg in zip(heights, garment_girths(g, heights, offset[1], closed_only=True)):
            need = _legs_girth(body, float(h))
            if gg > 0 and need > gg * stretch and (worst is None or need / gg > worst[0]):
                worst = (need / gg, float(h), float(gg), need)
        if worst is not None:
            r, h, gg, need = worst
            feet = h < max(body.joint("left_ankle")[1], body.joint("right_ankle")[1])
            problems.append(f"its legs are {gg / CM:.1f} cm round (both together) at {h / CM:.0f} cm height where "
                            f"the body's {'feet are' if feet else 'legs are'} {need / CM:.1f} cm "
                            f"({(r - 1) * 100:.0f}% too small)")
    return problems


def length_problems(pattern: Pattern, body: Body, garment: Garment | None = None) -> list[str]:
    """[] when ``pattern``, placed on ``body`` (``placement_offset``), ends above the soles;
    else one sentence: how far below them its hem hangs (see the module docstring).
    ``garment``: its mesh, if made already (a coarse one is made otherwise)."""
    from dwnb.drape.placement import placement_offset

    g = garment if garment is not None else mesh_pattern(pattern, max_edge=4.0)
    offset, _ = placement_offset(pattern, g.vertices, body)
    floor = float(body.skin[0][:, 1].min())
    low = float(g.vertices[:, 1].min() + offset[1])
    if low >= floor:
        return []
    return [f"its hem hangs {(floor - low) / CM:.1f} cm below the soles where it is placed (longer than the "
            "body is tall: the drape has no floor for it to lie on)"]


def wear_problems(pattern: Pattern, body: Body) -> list[str]:
    """``opening_problems`` and ``length_problems`` of ``pattern`` on ``body``, on one
    coarse mesh: what the dataset generator and the campaign refuse a design for."""
    g = mesh_pattern(pattern, max_edge=4.0)
    return opening_problems(pattern, body, g) + length_problems(pattern, body, g)


def check_openings(pattern: Pattern, body: Body, garment: Garment | None = None) -> None:
    """Raises DrapeError, at once and before any simulation, when ``pattern`` cannot go
    on ``body`` at its openings (``opening_problems``), with the lengths."""
    from dwnb.core.cloth import ClothMaterial
    from dwnb.drape.config import DrapeError

    problems = opening_problems(pattern, body, garment)
    if problems:
        raise DrapeError(f"{pattern.name!r} cannot be put on the body: " + "; ".join(problems)
                         + f" (too small for the body at its openings: the cloth stretches "
                         f"{(ClothMaterial().strain_limit - 1) * 100:.1f}% at most, and grading it up would make the "
                         "rest too large)")
