"""Procedural backgrounds for rendered dataset images (no image files, no downloads):
``background(rng, width, height, kind)`` of BACKGROUND_KINDS.

The interiors and the street are small scenes of boxes and planes ray-cast through
a pinhole camera of their own (eye height, tilt, turn, field of view drawn at
random), so their floors, planks, tiles, windows and facades are in true
perspective. Each is rendered at twice the size and averaged down (anti-aliasing),
its lines are box filtered by the sample's footprint, and it is blurred a little at
the end: the photographer focused on the person, not the wall behind.
"""
from __future__ import annotations

import numpy as np

from dwnb.dataset._procedural import band, fbm, hash01, hsv, smoothstep

__all__ = ["BACKGROUND_KINDS", "background"]

# kind -> probability of a random draw
BACKGROUND_KINDS = {"wall_floor": 0.15, "room": 0.3, "street": 0.2, "studio": 0.15, "bokeh": 0.2}
_SS = 2   # samples per pixel along each axis


def background(rng: np.random.Generator, width: int, height: int, kind: str | None = None) -> tuple[np.ndarray, dict]:
    """(H, W, 3) float RGB in [0, 1] and a JSON-serialisable description of a random
    background of ``kind`` (BACKGROUND_KINDS; None draws one):

    "wall_floor" a painted wall over a floor, a skirting board between, contact
    shadow and light falloff; "room" an interior in perspective: back and side walls
    (or a corner), a floor of planks or tiles, a window or a door, a baseboard,
    furniture blocks, soft light falling off towards the floor and into the corners;
    "street" sky, a row of building facades with rows of windows across a road,
    paving slabs in perspective, trees; "studio" a seamless paper sweep with a light
    pool and a vignette; "bokeh" out-of-focus discs of light over a blurred gradient,
    the look of an outdoor portrait at a wide aperture."""
    for name, value in (("width", width), ("height", height)):
        if not isinstance(value, (int, np.integer)) or not 1 <= value <= 8192:
            raise ValueError(f"{name}: expected a number of pixels from 1 to 8192, got {value!r}")
    if kind is None:
        kind = str(rng.choice(list(BACKGROUND_KINDS), p=list(BACKGROUND_KINDS.values())))
    if kind not in BACKGROUND_KINDS:
        raise ValueError(f"kind: expected one of {', '.join(BACKGROUND_KINDS)}, got {kind!r}")
    # rays that miss a plane give inf and nan coordinates; they are masked out where used
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        image, desc = _KINDS[kind](rng, int(width), int(height))
    blur = float(rng.uniform(0.3, 1.5)) * max(width, height) / 256 if kind not in ("bokeh", "studio") else 0.0
    image = _blur(image, blur)
    image = image + rng.normal(0, float(rng.uniform(0.002, 0.01)), image.shape)   # paint and print grain
    return np.clip(image, 0, 1), {"kind": kind, **desc, "blur_px": round(blur, 2)}


def _blur(image: np.ndarray, sigma: float) -> np.ndarray:
    from scipy.ndimage import gaussian_filter

    return gaussian_filter(image, (sigma, sigma, 0), mode="nearest") if sigma > 0 else image


def _down(image: np.ndarray, h: int, w: int) -> np.ndarray:
    return image.reshape(h, _SS, w, _SS, 3).mean(axis=(1, 3))


def _rays(w: int, h: int, fov_deg: float, pitch_deg: float, yaw_deg: float) -> tuple[np.ndarray, float]:
    """Directions (h*_SS, w*_SS, 3) through the samples of a camera at the origin,
    looking along +z tilted down by pitch_deg and turned right by yaw_deg, y up; and
    the angle between neighbouring samples (radians)."""
    f = 0.5 * h * _SS / np.tan(np.radians(fov_deg) / 2)
    x = (np.arange(w * _SS) + 0.5 - w * _SS / 2) / f
    y = -(np.arange(h * _SS) + 0.5 - h * _SS / 2) / f
    xx, yy = np.meshgrid(x, y)
    p, a = np.radians(pitch_deg), np.radians(yaw_deg)
    forward = np.array([np.sin(a) * np.cos(p), -np.sin(p), np.cos(a) * np.cos(p)])
    right = np.array([np.cos(a), 0.0, -np.sin(a)])
    up = np.cross(forward, right)
    d = xx[..., None] * right + yy[..., None] * up + forward
    return d / np.linalg.norm(d, axis=-1, keepdims=True), 1.0 / f


def _footprint(t, pixel, cosine):
    """World size of one sample where a ray meets a surface at distance t, stretched
    by the grazing angle (capped: the far floor is blurred anyway)."""
    return t * pixel / np.maximum(np.abs(cosine), 0.1)


# --------------------------------------------------------------------------- wall and floor
def _wall_floor(rng, w, h):
    y = ((np.arange(h) + 0.5) / h)[:, None, None] * np.ones((1, w, 1))
    x = ((np.arange(w) + 0.5) / w)[None, :, None] * np.ones((h, 1, 1))
    horizon = float(rng.uniform(0.5, 0.8))
    wall = hsv(rng.uniform(), rng.uniform(0, 0.35), rng.uniform(0.5, 0.95))
    floor = hsv(rng.uniform(), rng.uniform(0, 0.45), rng.uniform(0.2, 0.6))
    board = float(rng.uniform(0.01, 0.035))
    seed = int(rng.integers(2**62))
    light_x = float(rng.uniform(0.1, 0.9))
    tex = fbm(x[..., 0] * 6, y[..., 0] * 6, seed, 3)[..., None]
    wall_img = wall * (0.93 + 0.1 * tex) * (1.0 - 0.18 * (y / horizon) ** 2)     # darker towards the floor
    depth = np.clip((y - horizon) / (1 - horizon + 1e-9), 0, 1)
    floor_img = floor * (0.8 + 0.3 * depth) * (0.95 + 0.08 * tex)                  # lighter nearer the camera
    img = np.where(y < horizon, wall_img, floor_img)
    img = np.where((y >= horizon - board) & (y < horizon), wall * 0.5 + 0.45, img)   # a skirting board
    # contact shadow where wall meets floor, a pool of light from one side
    img = img * (1 - 0.25 * np.exp(-np.abs(y - horizon) / 0.03))
    img = img * (0.85 + 0.25 * np.exp(-((x - light_x) / 0.5) ** 2))
    return img, {"horizon": round(horizon, 3), "wall_rgb": np.round(wall, 3).tolist(),
                 "floor_rgb": np.round(floor, 3).tolist(), "skirting": round(board, 3)}


# --------------------------------------------------------------------------- room
def _box_hit(o, d, lo, hi):
    """Ray-box (slab) entry distance (inf on a miss) and the entry face's axis (0, 1, 2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (lo - o) / d, (hi - o) / d
    near, far = np.minimum(t0, t1), np.maximum(t0, t1)
    enter = np.nan_to_num(near, nan=-np.inf).max(axis=-1)
    leave = np.nan_to_num(far, nan=np.inf).min(axis=-1)
    hit = (enter <= leave) & (enter > 0)
    return np.where(hit, enter, np.inf), np.nan_to_num(near, nan=-np.inf).argmax(axis=-1)


def _floor_colour(rng) -> tuple[str, np.ndarray]:
    if rng.uniform() < 0.6:
        return "planks", hsv(rng.uniform(0.05, 0.1), rng.uniform(0.3, 0.65), rng.uniform(0.3, 0.75))
    return "tiles", hsv(rng.uniform(0, 0.12), rng.uniform(0, 0.35), rng.uniform(0.4, 0.9))


def _room(rng, w, h):
    eye, pitch = float(rng.uniform(1.0, 1.6)), float(rng.uniform(-2, 8))
    yaw = float(rng.uniform(-8, 8)) if rng.uniform() < 0.5 else float(rng.choice([-1, 1]) * rng.uniform(25, 40))
    fov = float(rng.uniform(45, 70))
    size = np.array([rng.uniform(3.5, 7.0), rng.uniform(2.5, 3.2), rng.uniform(3.0, 7.0)])   # x, ceiling, z
    cam_x = float(rng.uniform(-0.3, 0.3)) * size[0]
    lo, hi = np.array([-size[0] / 2 - cam_x, -eye, -1.0]), np.array([size[0] / 2 - cam_x, size[1] - eye, size[2]])
    d, pixel = _rays(w, h, fov, pitch, yaw)
    # inside the box every ray leaves through one face: its slab's far side
    with np.errstate(divide="ignore"):
        far = np.where(d > 0, hi / d, lo / d)
    axis = far.argmin(-1)
    t = far.min(-1)
    p = t[..., None] * d + np.array([0.0, eye, 0.0])      # y from the floor
    P = p + np.array([cam_x, 0, 0])                         # x from the room's centre line
    wall = hsv(rng.uniform(), rng.uniform(0, 0.25), rng.uniform(0.6, 0.95))
    floor_kind, floor = _floor_colour(rng)
    base = float(rng.uniform(0.06, 0.13))      # baseboard height, m
    seed = int(rng.integers(2**62))
    is_floor, is_ceiling = (axis == 1) & (d[..., 1] < 0), (axis == 1) & (d[..., 1] > 0)
    fp = _footprint(t, pixel, np.take_along_axis(d, axis[..., None], -1)[..., 0])
    img = np.broadcast_to(wall, d.shape).copy()
    # walls: coordinate s along the wall, height y; a window or a door on the back wall or a side
    s = np.where(axis == 2, P[..., 0], P[..., 2])
    opening = str(rng.choice(["window", "door", "none"], p=[0.55, 0.3, 0.15]))
    on = int(rng.choice([2, 0]))            # back wall, or the side wall the camera looks towards
    on_wall = (axis == on) & ~is_floor & ~is_ceiling
    if on == 0:
        on_wall &= (d[..., 0] > 0) == (yaw > 0)
    span = size[2] if on == 0 else size[0]
    centre = float(rng.uniform(-0.3, 0.3) * span + (span / 2 if on == 0 else 0))
    ow, oh, oy = (rng.uniform(0.8, 1.8), rng.uniform(1.0, 1.5), rng.uniform(0.75, 1.0)) if opening == "window" else \
        (rng.uniform(0.8, 0.95), rng.uniform(1.95, 2.15), 0.0)
    inside = on_wall & (np.abs(s - centre) < ow / 2) & (P[..., 1] > oy) & (P[..., 1] < oy + oh)
    frame = inside & ((np.abs(s - centre) > ow / 2 - 0.05) | (P[..., 1] < oy + 0.05) | (P[..., 1] > oy + oh - 0.05))
    if opening == "window":
        sky = hsv(rng.uniform(0.55, 0.62), rng.uniform(0.05, 0.35), rng.uniform(0.85, 1.0))
        glass = sky * (1.05 - 0.25 * smoothstep(oy, oy + oh, P[..., 1]))[..., None]
        img = np.where(inside[..., None], glass, img)
        mullion = inside & ((np.abs(s - centre) < 0.025) | (np.abs(P[..., 1] - oy - 0.6 * oh) < 0.025))
        img = np.where((frame | mullion)[..., None], 0.92, img)
    elif opening == "door":
        door = hsv(rng.uniform(0.05, 0.1), rng.uniform(0, 0.5), rng.uniform(0.3, 0.9))
        img = np.where(inside[..., None], door, img)
        img = np.where(frame[..., None], door * 0.75, img)
    walls = ~is_floor & ~is_ceiling & ~inside
    img = np.where((walls & (P[..., 1] < base))[..., None], wall * 0.4 + 0.55, img)   # baseboard
    img = np.where(is_ceiling[..., None], np.array([0.93, 0.92, 0.9]), img)
    img = np.where(is_floor[..., None], _floor(rng, floor_kind, floor, P[..., 0], P[..., 2], fp, is_floor), img)
    # light: falling off towards the floor, and into the corners and edges of the box
    light = np.where(is_floor, 0.8, 0.75 + 0.25 * smoothstep(0, size[1], P[..., 1]))
    edge = np.min(np.abs(np.stack([p - lo - [0, eye, 0], hi + [0, eye, 0] - p], -1)), axis=-1)
    edge = np.sort(edge, axis=-1)[..., 1]      # the nearest edge: the face's own coordinate is 0
    light = light * (1 - 0.3 * np.exp(-edge / 0.25)) * (0.96 + 0.08 * fbm(s * 1.5, P[..., 1] * 1.5, seed, 2))
    img = img * light[..., None]
    furniture = _furniture(rng, img, d, eye, cam_x, size, t, on)
    img = _down(img, h, w)
    return img, {"eye_m": round(eye, 2), "pitch_deg": round(pitch, 1), "yaw_deg": round(yaw, 1),
                 "fov_deg": round(fov, 1), "room_m": np.round(size, 2).tolist(), "wall_rgb": np.round(wall, 3).tolist(),
                 "floor": floor_kind, "floor_rgb": np.round(floor, 3).tolist(), "opening": opening,
                 "furniture": furniture}


def _floor(rng, kind, colour, x, z, fp, mask):
    """Floor colour at floor points (x, z) metres: planks (staggered, each its own
    shade, grain along its length) or tiles (grout lines, a little variation each)."""
    seed = int(rng.integers(2**62))
    out = np.broadcast_to(colour, x.shape + (3,)).copy()
    x, z, fp = x[mask], z[mask], fp[mask]
    if kind == "planks":
        width, length = float(rng.uniform(0.1, 0.22)), float(rng.uniform(1.0, 2.2))
        row = np.floor(x / width)
        zz = z + hash01(seed, row) * length                      # staggered plank ends
        plank = np.floor(zz / length)
        shade = 0.85 + 0.3 * hash01(seed + 1, row, plank)
        grain = 0.9 + 0.2 * fbm(x / width * 4, zz / length * 2, seed + 2, 3, np.mean(fp) / width * 4)
        gap = np.maximum(band(x, width, 0.04, fp), band(zz, length, 0.01, fp))
        value = shade * grain * (1 - 0.6 * gap)
    else:
        tile = float(rng.uniform(0.3, 0.6))
        shade = 0.92 + 0.12 * hash01(seed, np.floor(x / tile), np.floor(z / tile))
        grout = np.maximum(band(x - 0.01, tile, 0.03, fp), band(z - 0.01, tile, 0.03, fp))
        value = shade * (1 - 0.35 * grout)
    out[mask] = colour * value[:, None]
    return out


def _furniture(rng, img, d, eye, cam_x, size, t_room, on) -> list:
    """0-3 boxes (cabinets, sofas, shelves) standing on the floor against the walls,
    drawn over ``img`` in place where they are nearer than the room; their faces lit
    by which way they look."""
    out = []
    o = np.array([cam_x, eye, 0.0])
    for _ in range(int(rng.integers(0, 4))):
        wide, deep, tall = rng.uniform(0.6, 2.2), rng.uniform(0.35, 0.9), rng.uniform(0.4, 2.0)
        if rng.uniform() < 0.6:   # against the back wall
            x0 = rng.uniform(-size[0] / 2, size[0] / 2 - wide)
            lo, hi = np.array([x0, 0, size[2] - deep]), np.array([x0 + wide, tall, size[2]])
        else:                     # against a side wall
            side = float(rng.choice([-1, 1]))
            z0 = rng.uniform(1.0, max(1.1, size[2] - wide))
            x_wall = side * size[0] / 2
            lo = np.array([min(x_wall, x_wall - side * deep), 0, z0])
            hi = np.array([max(x_wall, x_wall - side * deep), tall, z0 + wide])
        t, axis = _box_hit(o, d, lo, hi)
        hit = t < t_room
        colour = hsv(rng.uniform(), rng.uniform(0.05, 0.6), rng.uniform(0.15, 0.8))
        shade = np.choose(axis, [0.75, 1.1, 0.9])
        img[hit] = colour * shade[hit][:, None]
        out.append({"min_m": np.round(lo, 2).tolist(), "max_m": np.round(hi, 2).tolist(),
                    "rgb": np.round(colour, 3).tolist()})
    return out


# --------------------------------------------------------------------------- street
def _street(rng, w, h):
    eye, pitch, yaw = float(rng.uniform(1.1, 1.7)), float(rng.uniform(-4, 6)), float(rng.uniform(-20, 20))
    fov = float(rng.uniform(40, 65))
    d, pixel = _rays(w, h, fov, pitch, yaw)
    near_kerb = float(rng.uniform(2.5, 6.0))
    road = float(rng.uniform(6.0, 14.0))
    far_walk = float(rng.uniform(2.0, 5.0))
    facade_z = near_kerb + road + far_walk
    seed = int(rng.integers(2**62))
    overcast = rng.uniform() < 0.35
    zenith = hsv(0.6, 0.05, 0.75) if overcast else hsv(rng.uniform(0.55, 0.62), rng.uniform(0.35, 0.7), 0.85)
    horizon = hsv(0.6, 0.03, 0.88) if overcast else hsv(rng.uniform(0.55, 0.6), rng.uniform(0.08, 0.25), 0.97)
    elevation = np.clip(d[..., 1], 0, 1)
    img = horizon + np.sqrt(elevation)[..., None] * (zenith - horizon)
    t_best = np.full(d.shape[:2], np.inf)
    # the ground: near pavement, road with a dashed centre line, far pavement
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ground = np.where(d[..., 1] < 0, -eye / d[..., 1], np.inf)
    g = t_ground < np.inf
    X, Z = np.where(g, d[..., 0] * t_ground, 0.0), np.where(g, d[..., 2] * t_ground, 0.0)
    fp = _footprint(t_ground, pixel, d[..., 1])
    slab = float(rng.uniform(0.4, 0.7))
    paving = hsv(rng.uniform(0.05, 0.12), rng.uniform(0, 0.15), rng.uniform(0.45, 0.75))
    asphalt = hsv(0.6, rng.uniform(0, 0.08), rng.uniform(0.18, 0.32))
    on_road = g & (Z > near_kerb) & (Z < near_kerb + road)
    joints = np.maximum(band(np.where(g, X, 0), slab, 0.04, fp), band(np.where(g, Z, 0), slab, 0.04, fp))
    ground = paving * ((1 - 0.35 * joints) * (0.92 + 0.12 * hash01(seed, np.floor(np.where(g, X, 0) / slab),
                                                                       np.floor(np.where(g, Z, 0) / slab))))[..., None]
    dash = band(np.where(g, X, 0), 6.0, 0.5, fp) * band(np.where(g, Z, 0) - (near_kerb + road / 2) + 0.06, 1e3,
                                                         0.12 / 1e3, fp)
    tar = asphalt * (0.9 + 0.2 * fbm(X * 0.5, Z * 0.5, seed + 1, 3, 0.5 * float(np.median(fp[g])) if g.any() else 0))[
        ..., None]
    tar = tar + dash[..., None] * (0.85 - tar)
    ground = np.where(on_road[..., None], tar, ground)
    kerb = g & (np.abs(Z - near_kerb) < 0.15) | g & (np.abs(Z - near_kerb - road) < 0.15)
    ground = np.where(kerb[..., None], paving * 1.15, ground)
    ground = ground * (1 - 0.15 * smoothstep(facade_z - 1.5, facade_z, Z))[..., None]   # shade of the buildings
    img = np.where(g[..., None], ground, img)
    t_best = np.where(g, t_ground, t_best)
    buildings = _facades(rng, img, t_best, d, eye, facade_z, pixel)
    trees = _trees(rng, img, t_best, d, eye, facade_z - far_walk / 2, pixel)
    img = _down(img, h, w)
    return img, {"eye_m": round(eye, 2), "pitch_deg": round(pitch, 1), "yaw_deg": round(yaw, 1),
                 "fov_deg": round(fov, 1), "road_m": round(road, 2), "facade_m": round(facade_z, 2),
                 "sky": "overcast" if overcast else "clear", "buildings": buildings, "trees": trees}


_FACADE_COLOURS = [(0.03, (0.45, 0.7), (0.35, 0.6)), (0.09, (0.15, 0.4), (0.6, 0.9)), (0.6, (0, 0.1), (0.4, 0.8)),
                   (0.1, (0, 0.08), (0.8, 0.95)), (0.0, (0.2, 0.45), (0.6, 0.9))]   # brick, sandstone, concrete, ...


def _facades(rng, img, t_best, d, eye, z0, pixel) -> int:
    """Buildings side by side along x at depth about z0: each its height, colour and
    grid of windows (some lit), some set back; drawn into img where nearer."""
    ahead = d[..., 2] > 0.05
    ratio = d[..., 0][ahead] / d[..., 2][ahead]
    left, right = min(ratio.min() * z0, ratio.min() * (z0 + 2.5)), max(ratio.max() * z0, ratio.max() * (z0 + 2.5))
    x, n = left - float(rng.uniform(0, 16)), 0     # only the buildings in view
    while x < right:
        wide = float(rng.uniform(6, 16))
        z = z0 + float(rng.uniform(0, 2.5))
        tall = float(rng.uniform(7, 30))
        hue, s, v = _FACADE_COLOURS[int(rng.integers(len(_FACADE_COLOURS)))]
        colour = hsv(hue + rng.uniform(-0.02, 0.02), rng.uniform(*s), rng.uniform(*v))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d[..., 2] > 0, z / d[..., 2], np.inf)
        X, Y = d[..., 0] * t - x, d[..., 1] * t + eye
        hit = (t < t_best) & (X >= 0) & (X < wide) & (Y >= 0) & (Y < tall)
        storey, bay = float(rng.uniform(2.9, 3.6)), float(rng.uniform(2.2, 3.8))
        win_w, win_h = bay * float(rng.uniform(0.35, 0.6)), storey * float(rng.uniform(0.4, 0.6))
        fx = np.mod(X - 0.5 * (wide % bay), bay) - 0.5 * bay
        fy = np.mod(Y, storey) - 0.5 * storey - 0.1
        window = hit & (np.abs(fx) < win_w / 2) & (np.abs(fy) < win_h / 2) & (Y > storey * 0.9) & (Y < tall - 0.6)
        seed = int(rng.integers(2**62))
        lit = hash01(seed, np.floor((X - 0.5 * (wide % bay)) / bay), np.floor(Y / storey)) < 0.12
        glass = np.where(lit[..., None], np.array([0.95, 0.82, 0.55]),
                         np.array([0.22, 0.27, 0.33]) + 0.25 * np.clip(np.sqrt(np.abs(d[..., 1:2])), 0, 1))
        # a little weathering storey by storey, and a cornice line at each floor
        cornice = band(Y - 0.1, storey, 0.25 / storey, _footprint(t, pixel, d[..., 2]))
        face = colour * ((0.95 + 0.06 * hash01(seed + 1, np.floor(Y / storey))) * (1 - 0.15 * cornice)
                         * (0.95 + 0.1 * fbm(X / 3, Y / 3, seed + 2, 2)))[..., None]
        shop = hit & (Y < storey * 0.9) & (Y > 0.3) & (rng.uniform() < 0.5)
        face = np.where(window[..., None], glass, face)
        face = np.where(shop[..., None], glass * 0.8, face)
        img[hit] = face[hit]
        t_best[hit] = t[hit]
        x += wide
        n += 1
    return n


def _trees(rng, img, t_best, d, eye, z, pixel) -> int:
    """0-5 street trees on the far pavement: a trunk and a lumpy crown (noise-edged
    sphere), drawn into img where nearer than what is there."""
    count = int(rng.integers(0, 6))
    for k in range(count):
        cx = float(rng.uniform(-15, 15))
        radius, top = float(rng.uniform(1.2, 3.0)), float(rng.uniform(4.0, 8.0))
        green = hsv(rng.uniform(0.2, 0.35), rng.uniform(0.35, 0.75), rng.uniform(0.2, 0.5))
        seed = int(rng.integers(2**62))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d[..., 2] > 0, z / d[..., 2], np.inf)
        X, Y = d[..., 0] * t - cx, d[..., 1] * t + eye
        cy = top - radius
        r = np.hypot(X, (Y - cy) * 1.15) / radius
        lumpy = r < 0.8 + 0.35 * fbm(X / radius * 2 + 5, Y / radius * 2, seed, 3)
        trunk = (np.abs(X) < 0.15) & (Y >= 0) & (Y < cy)
        shade = 0.75 + 0.5 * fbm(X * 1.5, Y * 1.5, seed + 1, 2) - 0.2 * np.clip((cy - Y) / radius, -1, 1)
        colour = np.where(lumpy[..., None], green * shade[..., None], np.array([0.22, 0.16, 0.11]))
        hit = (lumpy | trunk) & (t < t_best)
        img[hit] = colour[hit]
        t_best[hit] = t[hit]
    return count


# --------------------------------------------------------------------------- studio and bokeh
def _studio(rng, w, h):
    y = ((np.arange(h) + 0.5) / h)[:, None]
    x = ((np.arange(w) + 0.5) / w)[None, :]
    paper = hsv(rng.uniform(), rng.uniform(0, 0.5) * (rng.uniform() < 0.4),
                rng.choice([rng.uniform(0.75, 0.95), rng.uniform(0.35, 0.65), rng.uniform(0.08, 0.2)]))
    sweep = float(rng.uniform(0.55, 0.85))       # where the paper curves from wall to floor
    spot = np.array([rng.uniform(0.3, 0.7), rng.uniform(0.25, 0.5)])
    # the curve: light falls off down the wall, picks up again on the floor nearer the camera
    v = np.where(y < sweep, 1.0 - 0.25 * (y / sweep), 0.75 + 0.2 * smoothstep(sweep, 1.0, y))
    v = v * (1 - 0.08 * np.exp(-((y - sweep) / 0.04) ** 2))
    pool = np.exp(-(((x - spot[0]) / 0.45) ** 2 + ((y - spot[1]) / 0.5) ** 2))
    vignette = 1 - float(rng.uniform(0.15, 0.45)) * (((x - 0.5) ** 2 + (y - 0.5) ** 2) / 0.5) ** 1.5
    img = paper * ((0.8 + 0.35 * pool) * v * vignette)[..., None]
    return img, {"paper_rgb": np.round(paper, 3).tolist(), "sweep": round(sweep, 3),
                 "light_spot": np.round(spot, 3).tolist()}


def _bokeh(rng, w, h):
    night = rng.uniform() < 0.3
    palette = np.array([hsv(rng.uniform(0.05, 0.15), rng.uniform(0.5, 0.9), rng.uniform(0.7, 1.0)) if night else
                        hsv(rng.uniform(0.15, 0.45), rng.uniform(0.2, 0.7), rng.uniform(0.4, 1.0)) for _ in range(4)])
    top = hsv(rng.uniform(0.55, 0.65), rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.2) if night else rng.uniform(0.6, 0.95))
    bottom = hsv(rng.uniform(0.1, 0.35), rng.uniform(0.2, 0.6), rng.uniform(0.05, 0.15) if night else
                 rng.uniform(0.25, 0.6))
    y = ((np.arange(h) + 0.5) / h)[:, None, None]
    x = ((np.arange(w) + 0.5) / w)[None, :, None]
    seed = int(rng.integers(2**62))
    img = top + smoothstep(0.2, 0.9, y) * (bottom - top) + np.zeros((1, w, 1))
    # out-of-focus foliage and buildings: large soft patches of the palette
    patches = fbm(x[..., 0] * 3, y[..., 0] * 3, seed, 2)[..., None]
    img = img + 0.5 * (patches - 0.5) * (palette[0] - img)
    side = max(w, h)
    count = int(rng.integers(15, 70))
    for _ in range(count):
        cx, cy = rng.uniform(0, 1), rng.uniform(0, 0.85)
        r = float(rng.uniform(0.015, 0.07)) * side
        col = palette[int(rng.integers(len(palette)))] * rng.uniform(0.8, 1.2)
        dist = np.hypot(x[..., 0] * w - cx * w, y[..., 0] * h - cy * h) / r
        disc = np.clip((1 - dist) * r / 1.5 + 0.5, 0, 1)     # a lens's disc: a soft edge, a slightly bright rim
        rim = 1 + 0.3 * smoothstep(0.6, 0.95, dist)
        a = float(rng.uniform(0.15, 0.5)) * disc * rim
        img = img + a[..., None] * (col - img) * 0.9           # a light added over what is behind
    img = _blur(img, 0.8 * side / 256)
    return img, {"night": bool(night), "discs": count, "palette_rgb": np.round(palette, 3).tolist()}


_KINDS = {"wall_floor": _wall_floor, "room": _room, "street": _street, "studio": _studio, "bokeh": _bokeh}
