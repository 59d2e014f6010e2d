"""Photo framings: cameras placed as people photograph clothes.

A framing is a vertical crop of the person between two body landmarks (full body,
knee up, waist down, chin crop, ...; dwnb.dataset.landmarks), not a fixed share of
the image: the crop's top and bottom edges pass through points drawn between two
landmarks each. A camera then gets a viewing direction (front, three quarter, side,
back), an elevation (eye level, high or low angle, rarely a dutch roll), a lens
(35 mm-equivalent focal length), an image aspect and a horizontal placement, and is
put where the crop fills the frame through that lens: close with a wide lens, far
with a tele, as a photographer stands. Everything follows from the Generator.

Azimuth as in Camera.framing: 0 looks at the body's front (the camera on +z), 90
from +x (the body's left), 180 at its back. Elevation: the camera's pitch, positive
looking down from above.
"""
from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dwnb.core.camera import Camera
from dwnb.dataset.appearance import VIEW_KINDS
from dwnb.dataset.crop import Framing, place_camera
from dwnb.dataset.landmarks import COCO17, PARTS, in_frame, keypoints_2d, landmarks, part_points
from dwnb.pattern.kinds import FULL, GARMENT_KINDS, LOWER, UPPER

if TYPE_CHECKING:
    from dwnb.body.body import Body

__all__ = ["COCO17", "PARTS", "Framing", "FRAMINGS", "DIRECTIONS", "ELEVATIONS", "ASPECTS", "LENSES",
           "suited_framings", "random_framing", "fov_y_from_focal", "in_frame", "keypoints_2d", "landmarks",
           "part_points"]


FRAMINGS = {f.name: f for f in (
    Framing("full_body", ("head_top", "soles", -0.10, -0.03), ("soles", "head_top", -0.08, -0.02),
            (UPPER, LOWER, FULL), 0.30, whole=True,
            description="a little above the head to below the feet, the whole person in frame"),
    Framing("knee_up", ("head_top", "soles", -0.08, -0.02), ("knees", "ankles", 0.10, 0.30),
            (UPPER, FULL), 0.14, fit=("shoulders", "hips", "knees"), max_back_off=1.15,
            description="a little above the head to just below the knees"),
    Framing("waist_down", ("waist", "chest", 0.10, 0.70), ("soles", "head_top", -0.08, -0.02),
            (LOWER, FULL), 0.16, fit=("hips", "knees", "ankles", "feet"), anchor="bottom", max_back_off=1.3,
            description="a bit above the waist to below the feet: lower garments"),
    Framing("chin_crop", ("mouth", "chin", 0.35, 0.65), ("hips", "knees", 0.45, 1.10),
            (UPPER, FULL), 0.10, fit=("shoulders", "hips"), anchor="top",
            description="from between the mouth and the chin (eyes and mouth out) to mid-thigh or the knees"),
    Framing("mouth_crop", ("eyes", "mouth", 0.35, 0.65), ("hips", "knees", 0.30, 1.10),
            (UPPER, FULL), 0.08, fit=("shoulders", "hips"), anchor="top",
            description="from between the eyes and the mouth (mouth in, eyes out) to the thighs or the knees"),
    Framing("torso", ("shoulders", "chin", 0.50, 0.85), ("hips", "knees", 0.10, 0.35),
            (UPPER, FULL), 0.10, fit=("shoulders", "hips"), anchor="top", to_hem=("hips", "knees", 0.6),
            description="shoulders to hips (and to the garment's hem, at most mid-thigh): a close-up of an "
                        "upper garment"),
    Framing("small_in_frame", ("head_top", "soles", 0.0, 0.0), ("soles", "head_top", 0.0, 0.0),
            (UPPER, LOWER, FULL), 0.12, fill=(0.26, 0.49), whole=True,
            description="the whole person over 25-50% of the image height, anywhere in it"),
)}

# Viewing directions: azimuth magnitude ranges in degrees (either side of the front,
# or of the back), and how often each is drawn.
DIRECTIONS: dict[str, dict] = {
    "front": {"azimuth": (0, 20), "weight": 0.45},
    "three_quarter": {"azimuth": (25, 60), "weight": 0.30},
    "side": {"azimuth": (75, 105), "weight": 0.10},
    "back": {"azimuth": (150, 180), "weight": 0.15},
}
# Elevations of appearance.VIEW_KINDS, with their draw weights.
ELEVATIONS = {"eye_level": 0.6, "high_angle": 0.2, "low_angle": 0.2}
_ROLL_CHANCE = 0.04  # a dutch angle, rolled as VIEW_KINDS["dutch_angle"]

# Image aspects width:height with draw weights: portrait as phones and shops shoot,
# landscape rarely.
ASPECTS = {"1:1": 0.15, "4:5": 0.20, "3:4": 0.22, "2:3": 0.16, "9:16": 0.22, "4:3": 0.05}
# Lenses in 35 mm-equivalent focal length (mm): ranges and draw weights.
LENSES = {"phone_wide": ((24, 28), 0.40), "normal": ((35, 50), 0.35), "portrait": ((85, 105), 0.25)}
_FULL_FRAME_DIAGONAL = float(np.hypot(36.0, 24.0))  # mm: what "35 mm-equivalent" refers to

_CENTRED_CHANCE = 0.6         # most photos centre the person; the rest place them anywhere


def fov_y_from_focal(focal_mm: float, aspect: float) -> float:
    """Vertical field of view in degrees of a 35 mm-equivalent `focal_mm` for an
    image of `aspect` width / height (equivalence by the diagonal, as CIPA defines it)."""
    if not (focal_mm > 0 and aspect > 0):
        raise ValueError(f"focal_mm and aspect must be > 0, got {focal_mm!r} and {aspect!r}")
    height_mm = _FULL_FRAME_DIAGONAL / np.sqrt(1.0 + aspect ** 2)
    return float(np.degrees(2 * np.arctan(height_mm / (2 * focal_mm))))


def suited_framings(kinds: str | Iterable[str]) -> tuple[str, ...]:
    """The names of FRAMINGS that suit an outfit of garment `kinds` (any of upper,
    lower, full): those that show at least one of them."""
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    bad = [k for k in kinds if k not in GARMENT_KINDS]
    if bad or not kinds:
        raise ValueError(f"kinds: expected one or more of {', '.join(GARMENT_KINDS)}, got {list(kinds)!r}")
    return tuple(name for name, f in FRAMINGS.items() if set(f.kinds) & set(kinds))


def _choice(rng: np.random.Generator, weights: dict) -> str:
    names = list(weights)
    p = np.array([float(weights[n]) for n in names])
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def _draws(rng: np.random.Generator, kinds) -> dict:
    """Every random number of a framing, drawn in a fixed order whatever the caller
    overrides (overriding one value leaves the others as they were). Ranges are
    applied later (_resolve), so an overridden kind keeps the drawn place in its range."""
    suited = suited_framings(kinds)
    return {"framing": _choice(rng, {n: FRAMINGS[n].weight for n in suited}),
            "direction": _choice(rng, {k: v["weight"] for k, v in DIRECTIONS.items()}),
            "side": float(rng.choice([-1.0, 1.0])), "u_azimuth": float(rng.uniform()),
            "elevation": _choice(rng, ELEVATIONS), "u_elevation": float(rng.uniform()),
            "rolled": bool(rng.uniform() < _ROLL_CHANCE),
            "roll": float(rng.uniform(*VIEW_KINDS["dutch_angle"]["roll"])) * float(rng.choice([-1.0, 1.0])),
            "lens": _choice(rng, {k: w for k, (_, w) in LENSES.items()}), "u_focal": float(rng.uniform()),
            "aspect": _choice(rng, ASPECTS),
            "centred": bool(rng.uniform() < _CENTRED_CHANCE),
            "near_centre": float(np.clip(rng.normal(0.0, 0.15), -1, 1)), "anywhere": float(rng.uniform(-1, 1)),
            "crop": tuple(float(x) for x in rng.uniform(size=4))}


def _direction_of(azimuth_deg: float) -> str:
    """The DIRECTIONS kind an azimuth falls in ('between' when in none)."""
    a = abs((azimuth_deg + 180.0) % 360.0 - 180.0)
    for name, spec in DIRECTIONS.items():
        lo, hi = spec["azimuth"]
        if lo <= a <= hi:
            return name
    return "between"


def _check_overrides(o: dict) -> None:
    for key, table in (("framing", FRAMINGS), ("direction", DIRECTIONS), ("elevation", ELEVATIONS),
                       ("aspect", ASPECTS)):
        if o.get(key) is not None and o[key] not in table:
            raise ValueError(f"{key}: expected one of {', '.join(table)}, got {o[key]!r}")
    for key, lo, hi, what in (("focal_mm", 10, 400, "a 35 mm-equivalent focal length"),
                              ("offset", -1, 1, "a value"), ("elevation_deg", -80, 80, "degrees"),
                              ("roll_deg", -45, 45, "degrees"), ("azimuth_deg", -360, 360, "degrees")):
        if o.get(key) is not None and not lo <= o[key] <= hi:
            raise ValueError(f"{key}: expected {what} in [{lo}, {hi}], got {o[key]!r}")


def _resolve(rng: np.random.Generator, kinds, overrides: dict) -> dict:
    """The framing's values: the draws put in their kinds' ranges, the caller's
    overrides (any not None) in their place."""
    _check_overrides(overrides)
    d = _draws(rng, kinds)
    o = {k: v for k, v in overrides.items() if v is not None}
    framing = o.get("framing", d["framing"])
    if "azimuth_deg" in o:
        azimuth = float(o["azimuth_deg"])
        direction = o.get("direction", _direction_of(azimuth))
    else:
        direction = o.get("direction", d["direction"])
        lo, hi = DIRECTIONS[direction]["azimuth"]  # back: 150-180 either side, 150-210 all round
        azimuth = d["side"] * (lo + d["u_azimuth"] * (hi - lo))
    if "elevation_deg" in o:
        elevation_deg = float(o["elevation_deg"])
        elevation = o.get("elevation", "custom")
    else:
        elevation = o.get("elevation", d["elevation"])
        lo, hi = VIEW_KINDS[elevation]["elevation"]
        elevation_deg = lo + d["u_elevation"] * (hi - lo)
    roll = float(o.get("roll_deg", d["roll"] if d["rolled"] else 0.0))
    lo, hi = LENSES[d["lens"]][0]
    focal = float(o.get("focal_mm", lo + d["u_focal"] * (hi - lo)))
    offset = d["anywhere"] if framing == "small_in_frame" or not d["centred"] else d["near_centre"]
    return {"framing": framing, "direction": direction, "azimuth_deg": azimuth, "elevation": elevation,
            "elevation_deg": elevation_deg, "roll_deg": roll, "lens": "custom" if "focal_mm" in o else d["lens"],
            "focal_mm": focal,
            "aspect": o.get("aspect", d["aspect"]), "offset": float(o.get("offset", offset)), "crop": d["crop"]}


def _image_size(aspect: str, image_height: int) -> tuple[int, float]:
    """(width in pixels, a multiple of 8, and the nominal width / height) of `aspect`."""
    w, h = (int(x) for x in aspect.split(":"))
    return max(8, int(round(image_height * w / h / 8)) * 8), w / h


def random_framing(rng: np.random.Generator, body: Body, garment_vertices: ArrayLike | None = None,
                   kinds: str | Iterable[str] = (UPPER,), image_height: int = 256, *, framing: str | None = None,
                   direction: str | None = None, azimuth_deg: float | None = None, elevation: str | None = None,
                   elevation_deg: float | None = None, roll_deg: float | None = None, focal_mm: float | None = None,
                   aspect: str | None = None, offset: float | None = None) -> tuple[Camera, dict]:
    """A camera photographing `body` as people photograph clothes, and its description.

    The framing is drawn among those suited to the outfit's garment `kinds`
    (suited_framings), the direction, elevation, roll, lens, aspect and offset as
    DIRECTIONS, ELEVATIONS, ASPECTS and LENSES say; a keyword given replaces its draw
    and leaves the others as drawn. The crop fills the image height (small_in_frame:
    its drawn share of it) and the camera stands where it does through the lens.
    `offset` in [-1, 1] puts the person's box from the left edge (-1) to the right
    (+1) where it fits across; where it does not, the parts the framing must show
    (Framing.fit) are placed so, and where even those do not fit the camera backs
    off. A lens that cannot keep the framing (the camera too near, or a wide angle so
    steep that the knees show below the ankles) is lengthened, 25% at a time.

    garment_vertices: (n, 3) metres, the draped garments (they count in the person's
    box, and torso goes down to just below their hem). image_height: pixels; the
    width follows from the aspect, a multiple of 8.

    Returns (Camera, description): a JSON-serialisable dict with framing, direction,
    azimuth_deg, elevation, elevation_deg, roll_deg, lens, focal_mm (35 mm-equivalent,
    as used), fov_y_deg, aspect, offset, width, height, distance_m (camera to the
    crop's centre), person_fraction (the person's image height over the image's, for
    the whole-person framings; None for crops), kept (whether every part the framing
    shows is in frame and every part it leaves out is out, where a row can part them)
    and in_frame (in_frame's parts)."""
    if not isinstance(image_height, (int, np.integer)) or image_height < 16:
        raise ValueError(f"image_height: expected an integer number of pixels >= 16, got {image_height!r}")
    G = None
    if garment_vertices is not None:
        G = np.asarray(garment_vertices, dtype=np.float64)
        if G.ndim != 2 or G.shape[1] != 3 or not np.isfinite(G).all():
            raise ValueError(f"garment_vertices: expected a finite (n, 3) array, got shape {G.shape}")
    d = _resolve(rng, kinds, {"framing": framing, "direction": direction, "azimuth_deg": azimuth_deg,
                              "elevation": elevation, "elevation_deg": elevation_deg, "roll_deg": roll_deg,
                              "focal_mm": focal_mm, "aspect": aspect, "offset": offset})
    f = FRAMINGS[d["framing"]]
    height = int(image_height)
    width, ratio = _image_size(d["aspect"], height)
    marks = landmarks(body)
    placed = place_camera(f, body, marks, G, d["crop"], d["azimuth_deg"], d["elevation_deg"], d["roll_deg"],
                          lambda focal: fov_y_from_focal(focal, ratio), d["focal_mm"], width, height, d["offset"])
    cam, focal, fov = placed.camera, placed.focal_mm, placed.fov_y_deg
    v = cam.project(placed.subject)[0][:, 1]
    parts = in_frame(body, cam, marks)
    desc = {"framing": f.name, "direction": d["direction"], "azimuth_deg": round(d["azimuth_deg"], 2),
            "elevation": d["elevation"], "elevation_deg": round(d["elevation_deg"], 2),
            "roll_deg": round(d["roll_deg"], 2), "lens": d["lens"], "focal_mm": round(focal, 2),
            "fov_y_deg": round(fov, 2), "aspect": d["aspect"], "offset": round(d["offset"], 3), "width": width,
            "height": height, "distance_m": round(placed.distance_m, 3),
            "person_fraction": round(float((v.max() - v.min()) / height), 3) if f.whole else None,
            "kept": placed.kept, "in_frame": parts}
    return cam, desc

