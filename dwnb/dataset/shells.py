"""Hair and shoes for rendered bodies: closed shells offset outwards from the body's
own surface (a patch of its skin faces pushed out along the vertex normals, walled
down to the skin at its boundary and closed by a copy just above the skin).

They are only rendered, never simulated: the shells may touch each other or the
garment, but they stay outside the skin and off the face. The styles follow the
head and feet of any pose, because the patches are chosen in frames built from the
body's own joints and keypoints.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dwnb.dataset._procedural import hsv, smoothstep

if TYPE_CHECKING:
    from dwnb.body.body import Body

__all__ = ["HAIR_STYLES", "SHOE_STYLES", "hair_mesh", "shoe_mesh", "offset_shell"]

# style -> probability of a random draw
HAIR_STYLES = {"short": 0.4, "bob": 0.25, "long": 0.3, "none": 0.05}
SHOE_STYLES = {"sneaker": 0.4, "flat": 0.33, "boot": 0.22, "barefoot": 0.05}
_INNER = 0.0005   # m above the skin: the shell's closing copy, hidden under the shell itself

# natural hair colours (HSV ranges) and how often each occurs
_HAIR_COLOURS = {"black": (0.3, (0.02, 0.08), (0.1, 0.4), (0.03, 0.09)),
                 "dark_brown": (0.3, (0.04, 0.09), (0.35, 0.65), (0.1, 0.22)),
                 "brown": (0.15, (0.05, 0.09), (0.4, 0.65), (0.22, 0.38)),
                 "auburn": (0.07, (0.02, 0.05), (0.55, 0.8), (0.25, 0.45)),
                 "blonde": (0.12, (0.1, 0.13), (0.3, 0.6), (0.5, 0.82)),
                 "grey": (0.06, (0.05, 0.12), (0.0, 0.08), (0.45, 0.85))}


def _vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(#V, 3) area-weighted unit normals of ``faces`` (vertices no face uses get 0)."""
    fn = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    n = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(n, faces[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def offset_shell(vertices: np.ndarray, faces: np.ndarray, selected: np.ndarray, outer: np.ndarray,
                 smoothing: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A closed shell over the faces of a surface whose three corners are all
    ``selected``: those vertices moved to ``outer``, a wall down along each boundary
    edge, and a reversed copy _INNER above the surface underneath.

    vertices (#V, 3) metres; faces (#F, 3), closed; selected (#V,) bool; outer (#V, 3)
    the selected vertices' places on the shell, outside the surface; smoothing: passes
    of Taubin smoothing of the outer surface (its boundary held), which irons out what
    the shell should not show (toes, ears); what it sinks under the surface is pushed
    back out. Returns (vertices (n, 3), faces (m, 3)) with outward-facing faces;
    empty arrays when no face is selected."""
    normals = _vertex_normals(vertices, faces)
    patch = faces[selected[faces].all(axis=1)]
    if len(patch) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    used, local = np.unique(patch, return_inverse=True)
    local = local.reshape(patch.shape)
    n = len(used)
    outer = np.asarray(outer, dtype=np.float64)[used]
    inner = vertices[used] + normals[used] * _INNER
    # boundary edges: directed edges whose reverse no face of the patch uses
    edges = np.concatenate([local[:, [0, 1]], local[:, [1, 2]], local[:, [2, 0]]])
    key = edges[:, 0] * n + edges[:, 1]
    reverse = edges[:, 1] * n + edges[:, 0]
    a, b = edges[~np.isin(key, reverse)].T
    if smoothing:
        outer = _smoothed(outer, edges, np.isin(np.arange(n), a), smoothing)
    from dwnb.core.proximity import signed_distance

    # nothing of the shell under the surface (smoothing a convex patch pulls it in, and
    # cuts through toes): push what sank out along the shell's own normals
    for _ in range(4):
        sunk = np.clip(2 * _INNER - signed_distance(vertices, faces, outer), 0, None)
        if not sunk.any():
            break
        outer = outer + sunk[:, None] * _vertex_normals(outer, local)
    wall = np.concatenate([np.stack([b, a, a + n], 1), np.stack([b, a + n, b + n], 1)])
    F = np.concatenate([local, local[:, [0, 2, 1]] + n, wall])
    return np.concatenate([outer, inner]), F.astype(np.int64)


def _smoothed(points: np.ndarray, edges: np.ndarray, fixed: np.ndarray, passes: int) -> np.ndarray:
    """Taubin's smoothing: each pass moves every free point half-way to the mean of
    its edge neighbours, then back out a little more than that (lambda 0.5, mu
    -0.53), which removes bumps without shrinking the whole."""
    from scipy.sparse import coo_matrix

    n = len(points)
    A = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n)).tocsr()
    A = ((A + A.T) > 0).astype(np.float64)
    degree = np.asarray(A.sum(axis=1)).ravel()
    free = (~fixed & (degree > 0))[:, None]
    for _ in range(passes):
        for step in (0.5, -0.53):
            mean = (A @ points) / np.maximum(degree, 1)[:, None]
            points = np.where(free, points + step * (mean - points), points)
    return points


def _skin_faces(body: Body) -> np.ndarray:
    return body.faces[body.face_parts == body.part_names.index("body")]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def _segment_distance(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip((P - a) @ ab / max(float(ab @ ab), 1e-12), 0, 1)
    return np.linalg.norm(P - (a + t[:, None] * ab), axis=1)


def _off_the_arms(body: Body, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(#V,) bool: vertices nearer the bone a-b (the head's, the spine's) than any arm
    bone, so that a hand raised to the head or behind the back gets no hair."""
    V = body.vertices
    own = _segment_distance(V, a, b)
    arm = np.full(len(V), np.inf)
    for s in ("left", "right"):
        shoulder, elbow, wrist = (body.joint(f"{s}_{j}") for j in ("shoulder", "elbow", "wrist"))
        hand = wrist + 0.12 * _unit(wrist - elbow)
        for p, q in ((shoulder, elbow), (elbow, wrist), (wrist, hand)):
            arm = np.minimum(arm, _segment_distance(V, p, q))
    return own < arm


def _hair_colour(rng: np.random.Generator) -> tuple[str, np.ndarray]:
    names = list(_HAIR_COLOURS)
    name = str(rng.choice(names, p=[_HAIR_COLOURS[k][0] for k in names]))
    _, h, s, v = _HAIR_COLOURS[name]
    return name, hsv(rng.uniform(*h), rng.uniform(*s), rng.uniform(*v))


def hair_mesh(rng: np.random.Generator, body: Body, style: str | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
    """A hair volume over the scalp: (vertices (n, 3) metres, faces (m, 3), description).

    style (HAIR_STYLES; None draws one): "short" a cap 0.5-2.5 cm thick over the
    crown, down to above the ears and the nape; "bob" down to the jaw at the sides
    and back, hanging straight from the widest part of the head; "long" the bob
    continued down the back past the shoulders, falling from the back of the head
    and lying on the back where that stands out further; "none" bald (empty arrays:
    leave it out of the render and paint the scalp skin). The hairline is placed in a
    head frame from the ears, nose and neck: in front it stays 4.5-6.5 cm above the
    eyes, so the face is never covered; the shell thins to the skin along it, as hair
    does. description: style, colour name and rgb (render with color=rgb), thickness_cm."""
    if style is None:
        style = str(rng.choice(list(HAIR_STYLES), p=list(HAIR_STYLES.values())))
    if style not in HAIR_STYLES:
        raise ValueError(f"style: expected one of {', '.join(HAIR_STYLES)}, got {style!r}")
    colour_name, rgb = _hair_colour(rng)
    thickness = float(rng.uniform(0.005, 0.025))
    forehead = float(rng.uniform(0.045, 0.065))
    length = float(rng.uniform(0.1, 0.3))       # long: how far below the shoulders, m
    desc = {"style": style, "colour": colour_name, "rgb": np.round(rgb, 3).tolist(),
            "thickness_cm": round(100 * thickness, 2)}
    if style == "none":
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64), desc
    if style == "long":
        desc["length_below_shoulders_cm"] = round(100 * length, 1)

    V = body.vertices
    F = _skin_faces(body)
    normals = _vertex_normals(V, F)
    head, neck = body.joint("head"), body.joint("neck")
    ears = 0.5 * (body.keypoint("left_ear") + body.keypoint("right_ear"))
    eyes = 0.5 * (body.keypoint("left_eye") + body.keypoint("right_eye"))
    forward = _unit(body.keypoint("nose") - ears)
    up = _unit((head - neck) - ((head - neck) @ forward) * forward)
    side = np.cross(up, forward)
    rel = V - ears                                         # the head's axis runs up between the ears
    x, y, z = rel @ side, rel @ up, rel @ forward
    y_eye = float((eyes - ears) @ up)
    theta = np.degrees(np.abs(np.arctan2(x, z)))          # 0 straight ahead, 180 straight behind
    front = y_eye + forehead
    # the hairline's height around the head: at the forehead, over the temples and ears, at the back
    if style == "short":
        nodes = ([0, 40, 75, 110, 180], [front, front, y_eye - 0.005, -0.01, -0.055])
    else:
        nodes = ([0, 40, 62, 95, 180], [front, front, y_eye - 0.01, -0.085, -0.095])
    hairline = np.interp(theta, *nodes)
    on_head = (np.linalg.norm(V - head, axis=1) < 0.17) & (y > hairline) & _off_the_arms(body, neck, head + 0.1 * up)
    taper = smoothstep(0.0, 0.025, y - hairline)
    crown = smoothstep(y_eye, y_eye + 0.09, y)          # most of the volume on the crown
    outer = V + normals * (thickness * taper * (0.5 + 0.8 * crown))[:, None]
    if style != "short":
        # below the ears hair hangs from the widest part of the head instead of following the jaw and neck
        radius = _head_radius(x, y, z, on_head)
        r = np.hypot(x, z)
        hang = np.maximum(np.interp(np.arctan2(x, z), *radius) + thickness, r) - r
        fall = smoothstep(0.0, -0.04, y)[:, None] * on_head[:, None]
        outer = outer + fall * hang[:, None] * np.stack([x, z], 1) @ np.stack([side, forward]) / \
            np.maximum(r, 1e-9)[:, None]
    selected = on_head
    if style == "long":
        selected, outer = _long_back(body, selected, outer, normals, length, thickness,
                                     float(np.interp(np.pi, *radius)) + thickness, ears)
    verts, faces = offset_shell(V, F, selected, outer, smoothing=6)
    return verts, faces, desc


def _head_radius(x, y, z, on_head) -> tuple[np.ndarray, np.ndarray]:
    """The head's horizontal radius about the axis between the ears, by direction:
    (angles (38,) radians, increasing and wrapping, radii (38,) metres), measured from
    2 cm below to 4 cm above the ears."""
    ring = on_head & (y > -0.02) & (y < 0.04)
    bins = np.linspace(-np.pi, np.pi, 37)
    angle = np.arctan2(x[ring], z[ring])
    r = np.hypot(x[ring], z[ring])
    k = np.clip(np.digitize(angle, bins) - 1, 0, 35)
    radius = np.zeros(36)
    np.maximum.at(radius, k, r)
    radius = np.where(radius > 0, radius, radius[radius > 0].mean())
    centres = 0.5 * (bins[1:] + bins[:-1])
    return np.concatenate([[centres[-1] - 2 * np.pi], centres, [centres[0] + 2 * np.pi]]), \
        np.concatenate([[radius[-1]], radius, [radius[0]]])


def _long_back(body: Body, selected: np.ndarray, outer: np.ndarray, normals: np.ndarray, length: float,
               thickness: float, back_radius: float, ears: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Long hair: the head's patch and a band of the back from the nape down to
    ``length`` below the shoulders, about as wide as the head. The band hangs in the
    plane ``back_radius`` behind the ears (the back of the hair on the head) and lies
    on the back, ``thickness`` off it, where the back stands out further."""
    V = body.vertices
    neck, pelvis = body.joint("neck"), body.joint("pelvis")
    shoulders = 0.5 * (body.joint("left_shoulder") + body.joint("right_shoulder"))
    torso_up = _unit(neck - pelvis)
    across = _unit(body.joint("left_shoulder") - body.joint("right_shoulder"))
    torso_forward = _unit(np.cross(across, torso_up))
    rel = V - neck
    down = -(rel @ torso_up)                         # m below the neck joint
    drop = float((neck - shoulders) @ torso_up) + length
    width = 0.075 + 0.035 * smoothstep(0.05, 0.2, down)   # from the head's width, spreading a little
    lateral = np.abs(rel @ across)
    back = (rel @ torso_forward < -0.02) & (down > -0.05) & (down < drop) & (lateral < width) & ~selected & \
        _off_the_arms(body, pelvis, neck)
    lying = V + normals * max(thickness, 0.01)
    plane = float((ears - neck) @ torso_forward) - back_radius     # the hanging curtain, along torso_forward
    depth = (lying - neck) @ torso_forward
    hanging = lying + np.minimum(plane - depth, 0)[:, None] * torso_forward
    # the curtain's sides close in on the back, so that it reads as a mass of hair
    edge = smoothstep(0.0, 0.03, width - lateral)[:, None]
    outer = np.where(back[:, None], lying + edge * (hanging - lying), outer)
    return selected | back, outer


def shoe_mesh(rng: np.random.Generator, body: Body, style: str | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
    """Shoes: (vertices (n, 3) metres, faces (m, 3), description), a closed convex
    shell around each foot, 0.5-1 cm off the skin, with a thicker sole.

    style (SHOE_STYLES; None draws one): "sneaker" up to the ankle bone, a thick sole;
    "flat" cut low below the ankle, a thin sole; "boot" up the shin; "barefoot"
    (empty arrays: leave it out of the render and paint the feet skin). The feet are
    found from the keypoints (heels, toes, ankles) and the knees, so a raised or
    turned foot is shod too. description: style, rgb (render with color=rgb),
    offset_cm, sole_cm, collar_cm (the opening's height above the ankle keypoint)."""
    if style is None:
        style = str(rng.choice(list(SHOE_STYLES), p=list(SHOE_STYLES.values())))
    if style not in SHOE_STYLES:
        raise ValueError(f"style: expected one of {', '.join(SHOE_STYLES)}, got {style!r}")
    if style == "sneaker":
        rgb = hsv(rng.uniform(), rng.uniform(0, 0.6), rng.choice([rng.uniform(0.1, 0.3), rng.uniform(0.75, 0.95)]))
        collar, sole = float(rng.uniform(-0.01, 0.02)), float(rng.uniform(0.012, 0.025))
    elif style == "flat":
        rgb = hsv(rng.uniform(0, 0.12), rng.uniform(0.1, 0.6), rng.uniform(0.05, 0.45))
        collar, sole = float(rng.uniform(-0.04, -0.025)), float(rng.uniform(0.004, 0.01))
    else:
        rgb = hsv(rng.uniform(0.03, 0.1), rng.uniform(0.2, 0.7), rng.uniform(0.05, 0.35))
        collar, sole = float(rng.uniform(0.06, 0.15)), float(rng.uniform(0.01, 0.02))
    offset = float(rng.uniform(0.005, 0.01))
    desc = {"style": style, "rgb": np.round(rgb, 3).tolist(), "offset_cm": round(100 * offset, 2),
            "sole_cm": round(100 * sole, 2), "collar_cm": round(100 * collar, 2)}
    if style == "barefoot":
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64), desc
    import trimesh

    V = body.vertices
    normals = _vertex_normals(V, _skin_faces(body))
    verts: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    for s in ("left", "right"):
        heel, ankle = body.keypoint(f"{s}_heel"), body.keypoint(f"{s}_ankle")
        toe = 0.5 * (body.keypoint(f"{s}_big_toe") + body.keypoint(f"{s}_small_toe"))
        shin = _unit(body.joint(f"{s}_knee") - ankle)
        axis = toe - heel
        t = np.clip((V - heel) @ axis / (axis @ axis), 0, 1)
        near_foot = np.linalg.norm(V - (heel + t[:, None] * axis), axis=1) < 0.09
        height = (V - ankle) @ shin
        # the shaft of a boot: the leg up to the collar, within a shin's reach of the ankle
        near_leg = np.linalg.norm((V - ankle) - height[:, None] * shin, axis=1) < 0.08
        foot = (near_foot | (near_leg & (height > 0))) & (height < collar)
        down = smoothstep(-0.3, -0.7, normals[foot] @ shin)     # the sole, facing away from the knee
        toe_box = smoothstep(0.7, 1.0, t[foot]) * 0.005
        points = V[foot] + normals[foot] * (offset + sole * down + toe_box)[:, None]
        # a shoe is the convex hull of the foot it holds, near enough: smooth over the toes,
        # straight from the collar down the instep, closed; its top sits inside the leg
        hull = trimesh.convex.convex_hull(points)
        faces.append(np.asarray(hull.faces, np.int64) + sum(len(v) for v in verts))
        verts.append(np.asarray(hull.vertices, np.float64))
    return np.concatenate(verts), np.concatenate(faces), desc
