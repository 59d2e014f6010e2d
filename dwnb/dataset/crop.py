"""Placing a camera so that a vertical crop of the person fills its frame.

dwnb.dataset.framing draws what a photo is (a Framing, a direction, a lens, an
aspect); this module finds where the camera stands. The crop's top and bottom
edges are measured in the image (perspective, and which side of a pair the camera
sees, move them), the person's box is placed across the frame, and the camera
backs off where what must fit does not. Points in metres (y up, the body facing
+z); pixels as in dwnb.core.camera.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dwnb.core.camera import Camera
from dwnb.dataset.landmarks import PARTS, in_image, part_points

if TYPE_CHECKING:
    from dwnb.body.body import Body

__all__ = ["Framing", "Placed", "place_camera"]

_MARGIN_X = 0.02              # of the width, kept free either side of a person that fits
_MIN_DISTANCE = 0.20          # m: no point of the person nearer to the camera than this
_LONGER_LENS = 1.25           # the focal length's step when a framing cannot be kept (place_camera)
_LENS_STEPS = 6
_HEM_MARGIN = 0.02            # m below the hem (to_hem)


@dataclass(frozen=True)
class Framing:
    """A vertical crop of the person. The top edge passes through the point
    lerp(top[0], top[1], t), t drawn in [top[2], top[3]], between two landmarks
    (dwnb.dataset.landmarks; t < 0 reaches beyond the first, a margin), likewise the
    bottom edge. Each edge is measured in the image, where perspective and the side
    of a pair the camera sees move it: a landmark inside the crop counts by its
    member farthest out, one outside by its nearest, and head_top and soles are the
    person's top and bottom there. The crop spans `fill` (a range) of the image
    height, 1 for a crop that fills the frame.

    kinds: the garment kinds the framing shows well. weight: how often it is drawn
    among the suited ones. whole: the whole person, arms and hands too, is in frame
    (head_top and soles measure all its points, and all must fit across); otherwise
    head_top and soles are the head's and the feet's, and the parts `fit` (of
    landmarks.PARTS) must fit across. Where they do not, the camera backs off,
    keeping the crop's `anchor` edge ("top", "bottom" or "centre") where it is, by at
    most `max_back_off` (the image height over the crop's; beyond, the sides are cut
    and the description says the framing was not kept). to_hem: (a, b, t), the
    bottom edge goes down to just below the garments' hem, at most to lerp(a, b, t)."""

    name: str
    top: tuple
    bottom: tuple
    kinds: tuple
    weight: float
    fill: tuple = (1.0, 1.0)
    whole: bool = False
    fit: tuple = ()
    anchor: str = "centre"
    max_back_off: float = np.inf
    to_hem: tuple | None = None
    description: str = ""


def _orientation(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """(3, 3) world-to-camera rotation (rows: right, down, forward) of a camera seeing
    the body from `azimuth_deg`, pitched down by `elevation_deg`, y up in the image."""
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    forward = -np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
    right = np.cross(forward, (0.0, 1.0, 0.0))
    right /= np.linalg.norm(right)
    return np.stack([right, np.cross(forward, right), forward])


def _place(R: np.ndarray, f: float, width: int, height: int, top, v_top, bottom, v_bottom, centre, u_centre):
    """The camera centre (3,) at which, with orientation R and focal f pixels, point
    `top` projects to row v_top, `bottom` to row v_bottom and `centre` to column
    u_centre. Each condition, (v - cy) z_cam = f y_cam, is linear in the centre."""
    cx, cy = width / 2, height / 2
    right, down, forward = R
    A = np.stack([(v_top - cy) * forward - f * down, (v_bottom - cy) * forward - f * down,
                  (u_centre - cx) * forward - f * right])
    b = np.array([A[0] @ top, A[1] @ bottom, A[2] @ centre])
    return np.linalg.solve(A, b)


_EXTREMES = {"head_top": "top", "soles": "bottom"}  # measured on the person in the image, not a point
_PAIRS = {"eyes": "eye", "shoulders": "shoulder", "hips": "hip", "knees": "knee", "ankles": "ankle"}


def _highest(values: np.ndarray) -> float:
    """The least of `values` ignoring NaN (points behind the camera); NaN when all are."""
    finite = values[np.isfinite(values)]
    return float(finite.min()) if len(finite) else float("nan")


def _lowest(values: np.ndarray) -> float:
    """The greatest of `values` ignoring NaN; NaN when all are."""
    finite = values[np.isfinite(values)]
    return float(finite.max()) if len(finite) else float("nan")


@dataclass(frozen=True)
class _Edge:
    """One edge of the crop: `proxy` (3,) is the point the camera solve pins to the
    edge's row; `t` and the landmarks' `members` ((n, 3) points, or None for the
    person's extreme) and whether each landmark is inside the crop give the edge's row
    as measured in an image (perspective and the side of a pair the camera sees move
    it). fixed: the proxy's own row is the edge (to_hem's limit)."""

    top: bool
    proxy: np.ndarray
    t: float = 0.0
    names: tuple = ()
    members: tuple = ()
    inside: tuple = ()
    fixed: bool = False

    def row(self, project, v_top: np.ndarray, v_bottom: np.ndarray) -> float:
        """The edge's row in the image given `project` (points -> rows) and the rows of
        the points whose extremes are head_top (v_top) and soles (v_bottom)."""
        if self.fixed:
            return float(project(self.proxy[None])[0])
        rows = []
        for name, P, inside in zip(self.names, self.members, self.inside):
            if P is None:
                extreme = _highest(v_top) if _EXTREMES[name] == "top" else _lowest(v_bottom)
                if np.isfinite(extreme):
                    rows.append(extreme)
                    continue
                P = self.proxy[None]  # none of those points in front of the camera (a passing guess)
            r = project(P)
            if np.isnan(r).all():
                r = project(self.proxy[None])
            # an included landmark counts by its member farthest out of the crop, an excluded one by its nearest
            rows.append(_highest(r) if inside == self.top else _lowest(r))
        row = rows[0] + self.t * (rows[1] - rows[0]) if len(rows) > 1 else rows[0]
        # what the crop includes comes first: seen from high above, the far shoulder can show above
        # the chin, and a torso crop then keeps the shoulder rather than leave out the chin
        kept = [r for r, inside in zip(rows, self.inside) if inside]
        if kept:
            row = min(row, min(kept) - 1.0) if self.top else max(row, max(kept) + 1.0)
        return row


def _members(body: Body, marks: dict, name: str) -> np.ndarray | None:
    if name in _EXTREMES:
        return None
    if name in _PAIRS:
        return np.stack([body.keypoint(f"{side}_{_PAIRS[name]}") for side in ("left", "right")])
    return marks[name][None]


def _edge(body: Body, marks: dict, spec: tuple, u: float, top: bool) -> _Edge:
    a, b, lo, hi = spec
    t = lo + u * (hi - lo)
    proxy = marks[a] + t * (marks[b] - marks[a])
    # inside the crop: below a top edge, above a bottom one (at the edge counts as inside)
    inside = tuple(bool((marks[n][1] <= proxy[1] + 1e-9) if top else (marks[n][1] >= proxy[1] - 1e-9)) for n in (a, b))
    return _Edge(top, proxy, t, (a, b), (_members(body, marks, a), _members(body, marks, b)), inside)


def _edges(f: Framing, body: Body, marks: dict, garment_vertices, crop) -> tuple[_Edge, _Edge]:
    """The crop's top and bottom edges (to_hem: the bottom moved down to below the
    garments' lowest point in the image, or to the limit)."""
    top, bottom = _edge(body, marks, f.top, crop[0], True), _edge(body, marks, f.bottom, crop[1], False)
    if f.to_hem is not None and garment_vertices is not None and len(garment_vertices):
        a, b, t = f.to_hem
        limit = marks[a] + t * (marks[b] - marks[a])
        lowest = float(np.min(garment_vertices[:, 1])) - _HEM_MARGIN
        if lowest < bottom.proxy[1]:
            proxy = bottom.proxy.copy()
            proxy[1] = max(lowest, float(limit[1]))
            if lowest >= limit[1]:  # the hem, as the image shows it, a little below
                below = garment_vertices - np.array([0.0, _HEM_MARGIN, 0.0])
                bottom = _Edge(False, proxy, 0.0, ("hem",), (below,), (True,))
            else:
                bottom = _Edge(False, proxy, fixed=True)
    return top, bottom


@dataclass(frozen=True)
class _Subject:
    """The person as the camera must frame it: points (n, 3) (the body's vertices and
    the garments'), and masks of those nearest to the head, the feet and the forearms
    and hands (nearest joint; a sleeve counts with its arm)."""

    points: np.ndarray
    head: np.ndarray
    feet: np.ndarray
    arms: np.ndarray

    @classmethod
    def of(cls, body: Body, garment_vertices: np.ndarray | None) -> _Subject:
        P = body.vertices if garment_vertices is None else np.concatenate([body.vertices, garment_vertices])
        d2 = ((P[:, None, :] - body.joints[None]) ** 2).sum(axis=2)
        label = np.asarray(body.joint_names)[np.argmin(d2, axis=1)]
        return cls(P, label == "head", np.isin(label, ("left_ankle", "right_ankle", "left_foot", "right_foot")),
                   np.isin(label, ("left_elbow", "right_elbow", "left_wrist", "right_wrist")))


def _backed_off(want_top: float, want_bottom: float, scale: float, anchor: str, height: int) -> tuple[float, float]:
    """The crop's rows shrunk by `scale` (>= 1) about its anchor edge."""
    pivot = {"top": want_top, "bottom": want_bottom, "centre": height / 2}[anchor]
    return pivot + (want_top - pivot) / scale, pivot + (want_bottom - pivot) / scale


def _fit(R, fpx, width, height, f: Framing, top: _Edge, bottom: _Edge, subject: _Subject, must_fit, offset,
         crop) -> np.ndarray:
    """The camera centre (3,) that puts the crop's edges on their rows and the
    person's box at `offset` across the frame (see random_framing): solves of _place
    repeated as the measured edges and the box move with the camera (perspective).
    must_fit (n, 3): the points that must fit across; where they do not, the crop
    shrinks about its anchor (the camera backs off) just enough."""
    fill = f.fill[0] + crop[2] * (f.fill[1] - f.fill[0])
    base_top = crop[3] * height * (1 - fill)
    base_bottom = base_top + fill * height
    scale, c_top, c_bottom, u_centre = 1.0, 0.0, 0.0, width / 2
    centre = 0.5 * (top.proxy + bottom.proxy)
    avail = width * (1 - 2 * _MARGIN_X)
    cx, cy = width / 2, height / 2
    boxed = np.ones(len(subject.points), bool) if f.whole else ~subject.arms
    tops = boxed if f.whole else subject.head
    bottoms = boxed if f.whole else subject.feet
    C, d_top, d_bottom = None, 0.0, 0.0
    for _ in range(30):
        want_top, want_bottom = _backed_off(base_top, base_bottom, scale, f.anchor, height)
        step = 1.0
        while True:  # a step that would put the crop behind the camera (the solve's mirror image) is halved
            C_new = _place(R, fpx, width, height, top.proxy, want_top + c_top, bottom.proxy, want_bottom + c_bottom,
                           centre, u_centre)
            if C is None or min((top.proxy - C_new) @ R[2], (bottom.proxy - C_new) @ R[2]) > _MIN_DISTANCE \
                    or step < 1e-3:
                break
            step /= 2
            c_top, c_bottom = c_top - step * d_top, c_bottom - step * d_bottom
        C = C_new

        def project(P, C=C):
            X = (P - C) @ R.T
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.where(X[:, 2] > 0, fpx * X[:, 0] / X[:, 2] + cx, np.nan), \
                    np.where(X[:, 2] > 0, fpx * X[:, 1] / X[:, 2] + cy, np.nan)

        u, v = project(subject.points)
        d_top = want_top - top.row(lambda P: project(P)[1], v[tops], v[bottoms])
        d_bottom = want_bottom - bottom.row(lambda P: project(P)[1], v[tops], v[bottoms])
        if not (np.isfinite(d_top) and np.isfinite(d_bottom)):  # the crop behind the camera: a longer lens
            break
        c_top, c_bottom = c_top + d_top, c_bottom + d_bottom
        with np.errstate(invalid="ignore"):
            rows = boxed & (v >= 0) & (v < height)
        need_u = project(must_fit)[0]
        if not rows.any() or np.isnan(need_u).all():  # a lens too wide for the angle: the caller tries a longer one
            break
        lo, hi = u[rows].min(), u[rows].max()
        need_lo, need_hi = _highest(need_u), _lowest(need_u)
        if hi - lo <= avail:
            du = cx + offset * (avail - (hi - lo)) / 2 - 0.5 * (lo + hi)
        elif need_hi - need_lo <= avail:  # the person is cut at the sides, what must fit placed at offset
            du = cx + offset * (avail - (need_hi - need_lo)) / 2 - 0.5 * (need_lo + need_hi)
        else:
            du = cx - 0.5 * (need_lo + need_hi)
        # back off just enough for what must fit (and come back in when an earlier step overdid it)
        new_scale = max(1.0, scale * (need_hi - need_lo) / avail) if need_hi - need_lo > avail or scale > 1 else 1.0
        new_scale = min(new_scale, f.max_back_off)
        moved = max(abs(d_top), abs(d_bottom), abs(du), abs(new_scale - scale) * height)
        scale, u_centre = new_scale, u_centre + du
        if moved < 0.05:
            break
    assert C is not None  # the loop runs at least once
    return C


# the in_frame part each crop landmark stands for
_LANDMARK_PART = {"head_top": "head_top", "eyes": "eyes", "mouth": "mouth", "chin": "chin", "shoulders": "shoulders",
                  "hips": "hips", "knees": "knees", "ankles": "ankles", "soles": "feet"}


def _promise(f: Framing, marks: dict, top: _Edge, bottom: _Edge) -> tuple[tuple, tuple, tuple]:
    """(parts that must be in frame, parts above the crop, parts below it) for the
    framing to be what it says: the edges' landmarks as they lie between the edges on
    the body, the parts to fit in, and everything in for a whole framing."""
    if f.whole:
        return PARTS, (), ()
    inside: list = list(f.fit)
    above: list = []
    below: list = []
    lo, hi = bottom.proxy[1] - 1e-9, top.proxy[1] + 1e-9
    for name in top.names + bottom.names:
        if name in _LANDMARK_PART:
            y = marks[name][1]
            (inside if lo <= y <= hi else above if y > hi else below).append(_LANDMARK_PART[name])
    return tuple(dict.fromkeys(inside)), tuple(dict.fromkeys(above)), tuple(dict.fromkeys(below))


def _broken(camera: Camera, points: dict, must_in, above, below, roll_deg: float) -> int:
    """How many parts break the framing's promise (_promise) through `camera`: parts to
    be in that are not, parts above or below the crop that are in where a row can part
    them from those in (seen from high above, the far shoulder shows above the chin:
    no torso crop leaves out the one and keeps the other). A dutch roll may cut
    corners: nothing breaks it."""
    if roll_deg:
        return 0
    seen = {p: in_image(camera, points[p]) for p in set(must_in) | set(above) | set(below)}
    broken = sum(not seen[p][2].all() for p in must_in)
    rows_in = np.concatenate([seen[p][0][:, 1] for p in must_in]) if must_in else np.array([np.nan])
    with np.errstate(invalid="ignore"):
        broken += sum(bool(_lowest(seen[p][0][:, 1]) < _highest(rows_in) and seen[p][2].any()) for p in above)
        broken += sum(bool(_highest(seen[p][0][:, 1]) > _lowest(rows_in) and seen[p][2].any()) for p in below)
    return int(broken)


def _rolled(camera: Camera, roll_deg: float) -> Camera:
    """`camera` turned by `roll_deg` about its optical axis (a dutch angle)."""
    if not roll_deg:
        return camera
    c, s = np.cos(np.radians(roll_deg)), np.sin(np.radians(roll_deg))
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return Camera(camera.K, Rz @ camera.R, Rz @ camera.t, camera.width, camera.height)


@dataclass(frozen=True)
class Placed:
    """What place_camera found: the camera, the 35 mm-equivalent focal length and
    vertical field of view it ended with (longer than asked where the asked one could
    not keep the framing), the camera's distance to the crop's centre in metres,
    whether the framing's promise holds (every part it shows in, every part it
    leaves out out), and the person's points (n, 3) it framed."""

    camera: Camera
    focal_mm: float
    fov_y_deg: float
    distance_m: float
    kept: bool
    subject: np.ndarray


def place_camera(f: Framing, body: Body, marks: dict, garment_vertices: np.ndarray | None, crop: tuple,
                 azimuth_deg: float, elevation_deg: float, roll_deg: float, fov_of: Callable[[float], float],
                 focal_mm: float, width: int, height: int, offset: float) -> Placed:
    """The camera that frames `body` (and its garments, (n, 3) or None) as `f`,
    seen from `azimuth_deg`, pitched down `elevation_deg`, rolled `roll_deg`, through
    a 35 mm-equivalent `focal_mm` (fov_of: focal length -> vertical field of view in
    degrees, for this image's aspect), the person's box at `offset` in [-1, 1] across
    the frame. crop: four numbers in [0, 1), where in their ranges the edges and the
    fill fall. marks: landmarks(body)."""
    points = part_points(body, marks)
    subject = _Subject.of(body, garment_vertices)
    top, bottom = _edges(f, body, marks, garment_vertices, crop)
    must_in, above, below = _promise(f, marks, top, bottom)
    must_fit = subject.points if f.whole else np.concatenate([points[p] for p in f.fit])
    R = _orientation(azimuth_deg, elevation_deg)
    focal = focal_mm
    best = None
    for _ in range(_LENS_STEPS):
        fov = fov_of(focal)
        fpx = 0.5 * height / np.tan(np.radians(fov) / 2)
        C = _fit(R, fpx, width, height, f, top, bottom, subject, must_fit, offset, crop)
        cam = _rolled(Camera(np.array([[fpx, 0.0, width / 2], [0.0, fpx, height / 2], [0.0, 0.0, 1.0]]), R, -R @ C,
                             width, height), roll_deg)
        if float(np.linalg.norm(subject.points - C, axis=1).min()) >= _MIN_DISTANCE:
            broken = _broken(cam, points, must_in, above, below, roll_deg)
            if best is None or broken < best[0]:
                best = (broken, focal, fov, C, cam)
            if not broken:
                break
        # Nobody photographs a close-up with the lens against the sleeve, nor at a wide angle so steep
        # that the knees come out below the ankles: a longer lens, from further back. Where no lens
        # keeps the promise (a stride too wide for a waist-down crop in this aspect), the one that
        # breaks it least, and the description says so.
        focal *= _LONGER_LENS
    if best is None:
        raise RuntimeError(f"framing {f.name!r} from azimuth {azimuth_deg:.0f}, elevation "
                           f"{elevation_deg:.0f} deg: no lens up to {focal / _LONGER_LENS:.0f} mm keeps the "
                           f"camera {_MIN_DISTANCE} m from the person")
    broken, focal, fov, C, cam = best
    return Placed(cam, focal, fov, float(np.linalg.norm(C - 0.5 * (top.proxy + bottom.proxy))), broken == 0,
                  subject.points)
