"""Random looks for rendered dataset samples: garment colours and textures, skin
tones, underclothes, backgrounds, lights and the paper's kinds of camera views.

Every function takes a numpy Generator, so a sample's look follows from its seed.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dwnb.core.camera import Camera
from dwnb.core.render import Light

if TYPE_CHECKING:
    from dwnb.body.body import Body
    from dwnb.mesh.garment import Garment

__all__ = ["VIEW_KINDS", "garment_look", "body_look", "random_background", "random_lights", "random_view"]

# The paper's kinds of viewpoint; elevation in degrees (positive: from above), roll
# about the optical axis in degrees.
VIEW_KINDS = {
    "eye_level": {"elevation": (-5, 8), "roll": (0, 0)},
    "high_angle": {"elevation": (20, 40), "roll": (0, 0)},
    "low_angle": {"elevation": (-25, -12), "roll": (0, 0)},
    "worms_eye": {"elevation": (-50, -35), "roll": (0, 0)},
    "dutch_angle": {"elevation": (-8, 12), "roll": (12, 28)},
}

# Skin tones spanning light to dark (linear-ish sRGB in [0, 1]).
_SKIN_TONES = np.array([[0.96, 0.80, 0.69], [0.90, 0.72, 0.60], [0.80, 0.60, 0.46], [0.66, 0.46, 0.33],
                        [0.50, 0.34, 0.24], [0.36, 0.23, 0.16]])


def _hsv(h, s, v) -> np.ndarray:
    import colorsys

    return np.array(colorsys.hsv_to_rgb(h, s, v))


def _random_colour(rng: np.random.Generator) -> np.ndarray:
    return _hsv(rng.uniform(), rng.uniform(0.15, 0.85), rng.uniform(0.25, 0.95))


def garment_look(rng: np.random.Generator, garment: Garment) -> dict:
    """RenderMesh keyword arguments for a garment: a solid colour (half the samples),
    stripes or checks of a random period in cm, laid on the panels' own 2D frame (so
    they follow the cut, as printed fabric does). Returns {"kind", "colors" or "uv" and
    "texture", "description"}."""
    from dwnb.mesh.garment import atlas_layout

    kind = rng.choice(["solid", "solid", "stripes", "checks"])
    a = _random_colour(rng)
    if kind == "solid":
        return {"kind": "solid", "color": tuple(float(c) for c in a), "description": {"kind": "solid",
                                                                                      "rgb": a.round(3).tolist()}}
    b = np.clip(a * rng.uniform(0.3, 0.6) + rng.uniform(0.3, 0.6) * _random_colour(rng), 0, 1)
    period = float(rng.uniform(1.5, 6.0))      # cm
    angle = float(rng.uniform(0, np.pi))
    _, size = atlas_layout(garment, 2.0)          # the atlas side in cm (atlas_uv = cm / size)
    res = 512
    ii, jj = np.meshgrid(np.arange(res) + 0.5, np.arange(res) + 0.5, indexing="ij")
    # texture pixel -> atlas cm (row 0 at v = 1, as trimesh/glTF images are stored)
    u_cm = jj / res * size
    v_cm = (1 - ii / res) * size
    s = np.cos(angle) * u_cm + np.sin(angle) * v_cm
    t = -np.sin(angle) * u_cm + np.cos(angle) * v_cm
    if kind == "stripes":
        on = (np.floor(s / period) % 2) == 0
    else:
        on = ((np.floor(s / period) + np.floor(t / period)) % 2) == 0
    tex = np.where(on[..., None], a, b)
    texture = np.round(tex * 255).astype(np.uint8)
    return {"kind": kind, "uv": garment.atlas_uv(), "texture": texture,
            "description": {"kind": kind, "rgb": [a.round(3).tolist(), b.round(3).tolist()],
                            "period_cm": round(period, 2), "angle_deg": round(float(np.degrees(angle)), 1)}}


def body_look(rng: np.random.Generator, body: Body, garment_kind: str = "upper") -> tuple[np.ndarray, dict]:
    """(#V, 3) body vertex colours: a random skin tone, hair, shoes, and plain
    underclothes in a random dark or neutral colour where the garment leaves the
    body bare (shorts under an upper garment, a top above a lower one; the regions of
    dwnb.body.synthetic.body_colors), with a description. garment_kind: 'open' (an
    open-front jacket alone: a plain top and shorts under it), 'upper',
    'lower' or 'full' (a dress or jumpsuit: no underclothes)."""
    from dwnb.body import synthetic as syn

    base = syn.body_colors(body)
    skin = _SKIN_TONES[rng.integers(len(_SKIN_TONES))] * rng.uniform(0.95, 1.05)
    under = _hsv(rng.uniform(), rng.uniform(0, 0.3), rng.uniform(0.15, 0.5))
    hair = _hsv(rng.uniform(0.03, 0.1), rng.uniform(0.3, 0.8), rng.uniform(0.05, 0.45))
    # "open": an open-front jacket alone, over a plain top and shorts
    top = under if garment_kind in ("lower", "open") else skin
    shorts = under if garment_kind in ("upper", "open") else skin
    out = base.copy()
    for ref, new in ((syn._SKIN, skin), (syn._TOP, top), (syn._SHORTS, shorts), (syn._HAIR, hair)):
        out[np.all(np.isclose(base, ref), axis=1)] = np.clip(new, 0, 1)
    if garment_kind in ("upper", "open"):
        # the painted shorts stop at the hip joints; worn shorts come up to the waist,
        # round the seat too (the arms and hands hanging beside them stay skin)
        out[_seat_to_waist(body)] = np.clip(under, 0, 1)
    return out, {"skin_rgb": np.clip(skin, 0, 1).round(3).tolist(), "underclothes_rgb": under.round(3).tolist(),
                 "hair_rgb": hair.round(3).tolist()}


def _seat_to_waist(body: Body) -> np.ndarray:
    """(#V,) bool: the skin between mid-thigh height and 6 cm above the pelvis joint,
    off the arms."""
    V = body.vertices
    pelvis, knee = body.joint("pelvis"), 0.5 * (body.joint("left_knee") + body.joint("right_knee"))
    band = (V[:, 1] < pelvis[1] + 0.06) & (V[:, 1] > 0.5 * (pelvis[1] + knee[1]))

    def near(a, b, r):
        ab = b - a
        t = np.clip((V - a) @ ab / max(float(ab @ ab), 1e-12), 0, 1)
        return np.linalg.norm(V - (a + t[:, None] * ab), axis=1) < r

    arms = np.zeros(len(V), bool)
    for side in ("left", "right"):
        sh, el, wr = (body.joint(f"{side}_{j}") for j in ("shoulder", "elbow", "wrist"))
        hand = wr + 1.6 * (wr - el) * 0.25
        arms |= near(sh, el, 0.07) | near(el, wr, 0.06) | near(wr, hand, 0.07)
    return band & ~arms


def random_background(rng: np.random.Generator, width: int, height: int) -> tuple[np.ndarray, dict]:
    """(H, W, 3) float background: a wall over a floor with random colours, horizon and noise."""
    horizon = float(rng.uniform(0.45, 0.8))
    wall = _hsv(rng.uniform(), rng.uniform(0, 0.35), rng.uniform(0.45, 0.95))
    floor = _hsv(rng.uniform(), rng.uniform(0, 0.4), rng.uniform(0.2, 0.6))
    y = (np.arange(height) + 0.5)[:, None] / height
    grad = float(rng.uniform(0, 0.2))
    img = np.where((y < horizon)[..., None], wall - grad * y[..., None], floor - 0.5 * grad * (y[..., None] - horizon))
    img = img * np.ones((1, width, 1)) + rng.normal(0, float(rng.uniform(0.003, 0.02)), (height, width, 3))
    return np.clip(img, 0, 1), {"horizon": round(horizon, 3), "wall_rgb": wall.round(3).tolist(),
                                "floor_rgb": floor.round(3).tolist()}


def random_lights(rng: np.random.Generator, camera: Camera) -> tuple[list[Light], float, dict]:
    """A key light from the camera's side of the body, a fill light, and an ambient level."""
    back = -camera.R[2]                      # from the scene towards the camera
    lights = []
    desc = []
    for k, strength in enumerate((rng.uniform(0.6, 1.0), rng.uniform(0.1, 0.4))):
        d = back + rng.normal(0, 0.6, 3) + np.array([0, rng.uniform(0.2, 1.0), 0])
        d /= np.linalg.norm(d)
        warm = rng.uniform(-0.08, 0.08)
        colour = np.clip(strength * np.array([1 + warm, 1.0, 1 - warm]), 0, 1.5)
        lights.append(Light(tuple(d), tuple(colour)))
        desc.append({"direction": d.round(3).tolist(), "rgb": colour.round(3).tolist()})
    ambient = float(rng.uniform(0.15, 0.35))
    return lights, ambient, {"lights": desc, "ambient": round(ambient, 3)}


def random_view(rng: np.random.Generator, vertices: ArrayLike, kind: str | None = None,
                size: int = 256) -> tuple[Camera, dict]:
    """A camera of one of VIEW_KINDS (random when None) framing ``vertices``: azimuth
    within 40 degrees of the front, the kind's elevation and roll, a random field of view."""
    if kind is None:
        kind = str(rng.choice(list(VIEW_KINDS)))
    if kind not in VIEW_KINDS:
        raise ValueError(f"kind: expected one of {', '.join(VIEW_KINDS)}, got {kind!r}")
    spec = VIEW_KINDS[kind]
    az = float(rng.uniform(-40, 40))
    el = float(rng.uniform(*spec["elevation"]))
    roll = float(rng.uniform(*spec["roll"])) * float(rng.choice([-1, 1]))
    fov = float(rng.uniform(30, 50))
    cam = Camera.framing(vertices, azimuth_deg=az, elevation_deg=el, fov_y_deg=fov, width=size, height=size,
                         margin=float(rng.uniform(1.0, 1.15)))
    if roll:
        c, s = np.cos(np.radians(roll)), np.sin(np.radians(roll))
        Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        cam = Camera(cam.K, Rz @ cam.R, Rz @ cam.t, cam.width, cam.height)
    return cam, {"kind": kind, "azimuth_deg": round(az, 2), "elevation_deg": round(el, 2), "roll_deg": round(roll, 2),
                 "fov_y_deg": round(fov, 2)}
