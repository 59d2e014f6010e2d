"""Canonicalise offline: the canonical view, and a pose-driven warp of a photo into it.

The canonical view (docs/canonical.md) is the project's one definition of "the
person front-facing in a T-pose": `canonical_camera(body)` frames the T-posed
body from the front with a long lens, its height spanning CANONICAL_HEIGHT_FRACTION
of a square image. The dataset generator renders its canonical views through it
and `OfflineCanonicaliser` warps photos onto it, so both land on the same layout.

`OfflineCanonicaliser` needs no generative model: it estimates the pose with
mediapipe, builds the person's own skeleton re-posed into the canonical T-pose,
and moves each body part (torso, head, upper arms, forearms, hands, thighs,
shins, feet) by the affine map taking its source bone to its target bone,
blended across joints. It redraws no occluded or unseen surface: what the photo
does not show stays missing (or is filled from its surroundings), unlike a VLM.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .camera import Camera
from .stages import CanonicalImage

__all__ = ["CANONICAL_FOV_DEG", "CANONICAL_HEIGHT_FRACTION", "CANONICAL_BACKGROUND", "canonical_camera",
           "canonical_landmarks", "CanonicalWarp", "OfflineCanonicaliser", "warp_mask", "canonical_t_body"]

CANONICAL_FOV_DEG = 12.0            # a long lens: near-orthographic, so the layout hardly depends on depth
CANONICAL_HEIGHT_FRACTION = 0.85    # of the image side: room for the arms' span (about the height) and a margin
CANONICAL_BACKGROUND = (235, 235, 235)  # light grey, the plain background the VLM prompt asks for too


# --- the canonical view ----------------------------------------------------------
def _is_t_pose(body) -> bool:
    return bool(np.abs(body.pose.rotvecs).max() < 1e-9)


def canonical_t_body(body=None):
    """The T-posed version of `body` (a dwnb Body of any pose; None: the default
    anny body). A Body already in the T-pose is returned as is; another anny body
    is re-posed with the default model, keeping its shape."""
    if body is None:
        return _default_t_body()
    if _is_t_pose(body):
        return body
    if not str(body.model).startswith("anny"):
        raise ValueError(f"body: re-posing a {body.model!r} body into the T-pose is not supported; "
                         "pass it already in the T-pose")
    from .body import default_model

    return default_model().body(body.shape, "t_pose")


@lru_cache(maxsize=1)
def _default_t_body():
    from .body import default_model

    return default_model().body(None, "t_pose")


def canonical_camera(body=None, size: int = 512) -> Camera:
    """THE canonical view of `body` (a dwnb Body, any pose; None: the default anny
    body), a size x size image.

    The camera looks along -z at the body's front (from +z, y up, so the body's
    left is on the image's right) with a vertical field of view of
    CANONICAL_FOV_DEG (12 degrees: about 9.5 m away for a 1.70 m person, nearly
    orthographic). Its optical axis passes through the centre of the bounding box
    of the body's vertices **in the T-pose**, and its distance makes that box's
    height span CANONICAL_HEIGHT_FRACTION (0.85) of the image at the depth of the
    box's centre. It depends on nothing but that box, so a body always gets the
    same view whatever its pose."""
    if not isinstance(size, (int, np.integer)) or size < 16:
        raise ValueError(f"size: expected an image side of at least 16 pixels, got {size!r}")
    V = canonical_t_body(body).vertices
    lo, hi = V.min(0), V.max(0)
    centre = 0.5 * (lo + hi)
    height = float(hi[1] - lo[1])
    # fy * height / distance = fraction * size with fy = (size / 2) / tan(fov / 2)
    distance = height / (2 * CANONICAL_HEIGHT_FRACTION * np.tan(np.radians(CANONICAL_FOV_DEG) / 2))
    return Camera.look_at(centre + [0.0, 0.0, distance], centre, (0.0, 1.0, 0.0), CANONICAL_FOV_DEG, int(size),
                          int(size))


def _hand_points(body, side: str) -> np.ndarray:
    """(3, 3) world points of mediapipe's pinky, index and thumb landmarks of one
    T-posed hand: knuckles on the hand's axis beyond the wrist (the palm faces
    down in anny's T-pose, so in a front view they line up along the arm)."""
    wrist, elbow = body.joint(f"{side}_wrist"), body.joint(f"{side}_elbow")
    axis = (wrist - elbow) / np.linalg.norm(wrist - elbow)
    rel = body.vertices - wrist
    along = rel @ axis
    radial = np.linalg.norm(rel - along[:, None] * axis, axis=1)
    hand = (along > 0) & (radial < 0.08)
    length = float(along[hand].max()) if hand.any() else 0.18
    down = np.array([0.0, -1.0, 0.0])
    pinky = wrist + _HAND["pinky"][0] * length * axis + _HAND["pinky"][1] * length * down
    index = wrist + _HAND["index"][0] * length * axis + _HAND["index"][1] * length * down
    thumb = wrist + _HAND["thumb"][0] * length * axis + _HAND["thumb"][1] * length * down
    return np.array([pinky, index, thumb])


# (along the hand from the wrist, downwards), in hand lengths; checked against mediapipe on renders
_HAND = {"pinky": (0.45, 0.0), "index": (0.50, 0.0), "thumb": (0.30, 0.08)}


def _landmark_points(body) -> np.ndarray:
    """(33, 3) world positions of mediapipe's landmarks on a T-posed body."""
    k = {n: body.keypoint(n) for n in body.keypoint_names}
    P = np.zeros((33, 3))
    from .pose import COCO_FROM_MEDIAPIPE

    for name, i in COCO_FROM_MEDIAPIPE.items():
        P[i] = k[name]
    for side, inner, outer, centre in (("left", 1, 3, 2), ("right", 4, 6, 5)):
        eye = body.part(f"eye_{side}")[0]
        half = 0.5 * (eye[:, 0].max() - eye[:, 0].min())
        sign = 1.0 if side == "left" else -1.0  # the body's left is +x
        P[inner] = P[centre] - [sign * 0.7 * half, 0, 0]
        P[outer] = P[centre] + [sign * 0.7 * half, 0, 0]
    mouth = body.part("mouth")[0]
    front = mouth[mouth[:, 2] > np.percentile(mouth[:, 2], 60)]
    y = front[:, 1].mean()
    z = front[:, 2].max()
    P[9] = [front[:, 0].max(), y, z]
    P[10] = [front[:, 0].min(), y, z]
    for side, first in (("left", 17), ("right", 18)):
        pinky, index, thumb = _hand_points(body, side)
        P[first], P[first + 2], P[first + 4] = pinky, index, thumb
    return P


def canonical_landmarks(body=None, size: int = 512) -> np.ndarray:
    """(33, 2) pixels (u, v): where mediapipe's 33 landmarks (dwnb.pose.LANDMARK_NAMES)
    of `body` in the T-pose (None: the default anny body) fall in its canonical view,
    canonical_camera(body, size). Landmarks anny has (its COCO keypoints) are
    projected directly; eye corners and mouth corners come from anny's eye and mouth
    meshes, the hand landmarks from the hand's length beyond the wrist."""
    t_body = canonical_t_body(body)
    uv, _ = canonical_camera(t_body, size).project(_landmark_points(t_body))
    return uv


# --- the body parts the warp moves ---------------------------------------------------
# Landmark indices (dwnb.pose.LANDMARK_NAMES) and three derived points appended after
# them: 33 the head's centre (nose and ears), 34 / 35 the left / right hand's end
# (the fingertips, extrapolated from the wrist through the pinky and index knuckles).
_HEAD_CENTRE, _LEFT_HAND_END, _RIGHT_HAND_END = 33, 34, 35
TORSO = (11, 12, 24, 23)  # left shoulder, right shoulder, right hip, left hip: a quad around the torso
# name, bone (from, to), parent part, kind: "limb" stretches along its bone to the target
# length; "rigid" (head, hands, feet) keeps its shape, scaled with the whole person.
PARTS = (
    ("torso", None, None, "torso"),
    ("head", (-1, _HEAD_CENTRE), "torso", "rigid"),
    ("left_upper_arm", (11, 13), "torso", "limb"),
    ("left_forearm", (13, 15), "left_upper_arm", "limb"),
    ("left_hand", (15, _LEFT_HAND_END), "left_forearm", "rigid"),
    ("right_upper_arm", (12, 14), "torso", "limb"),
    ("right_forearm", (14, 16), "right_upper_arm", "limb"),
    ("right_hand", (16, _RIGHT_HAND_END), "right_forearm", "rigid"),
    ("left_thigh", (23, 25), "torso", "limb"),
    ("left_shin", (25, 27), "left_thigh", "limb"),
    ("left_foot", (27, 31), "left_shin", "rigid"),
    ("right_thigh", (24, 26), "torso", "limb"),
    ("right_shin", (26, 28), "right_thigh", "limb"),
    ("right_foot", (28, 32), "right_shin", "rigid"),
)
PART_NAMES = tuple(p[0] for p in PARTS)
# Parts that may cover others in a front view (an arm across the torso): within their
# radius they claim the photo's pixels; elsewhere the nearest part (in radii) does.
_FRONT = np.array(["arm" in n or "hand" in n for n in PART_NAMES])
# Which part carries each landmark to the canonical view.
_LANDMARK_PART = {**{i: "head" for i in range(11)}, 11: "torso", 12: "torso", 23: "torso", 24: "torso",
                  13: "left_forearm", 14: "right_forearm", 15: "left_hand", 16: "right_hand",
                  17: "left_hand", 19: "left_hand", 21: "left_hand", 18: "right_hand", 20: "right_hand",
                  22: "right_hand", 25: "left_shin", 26: "right_shin", 27: "left_foot", 28: "right_foot",
                  29: "left_foot", 31: "left_foot", 30: "right_foot", 32: "right_foot"}
_HEAD_LANDMARKS = tuple(range(11))
_FOOT_LANDMARKS = (27, 28, 29, 30, 31, 32)
_NECK_START = 0.4   # the head's bone starts this far up from the shoulders' midpoint (the chin), not on the torso


def _extended(landmarks: np.ndarray) -> np.ndarray:
    """(36, 2): the 33 landmarks and the derived points (head centre, hand ends)."""
    L = np.asarray(landmarks, dtype=np.float64)
    # the hand's end: the knuckles sit about half way from the wrist to the fingertips
    return np.vstack([L, L[[0, 7, 8]].mean(0), 2 * L[[17, 19]].mean(0) - L[15], 2 * L[[18, 20]].mean(0) - L[16]])


def _bone(P: np.ndarray, bone) -> tuple[np.ndarray, np.ndarray]:
    a, b = bone
    end = P[b]
    if a == -1:  # the head: from the chin, above the shoulders' midpoint, to the head's centre
        mid = 0.5 * (P[11] + P[12])
        return mid + _NECK_START * (end - mid), end
    return P[a], end


def _segment_distance(X: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances (n,) from points X (n, 2) to the segment a-b, and the parameter t (n,) in [0, 1]."""
    ab = b - a
    t = np.clip((X - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(X - (a + t[:, None] * ab), axis=1), t


def _polygon_distance(X: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(n,) distance from X (n, 2) to a convex-ish polygon `corners` (k, 2), 0 inside."""
    d = np.min([_segment_distance(X, corners[i], corners[(i + 1) % len(corners)])[0]
                for i in range(len(corners))], axis=0)
    inside = np.zeros(len(X), bool)
    x, y = X[:, 0], X[:, 1]
    for i in range(len(corners)):  # even-odd crossing test
        (x0, y0), (x1, y1) = corners[i], corners[(i + 1) % len(corners)]
        crosses = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < xc)
    d[inside] = 0.0
    return d


def _part_distances(X: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(n, #parts) distances in pixels from X (n, 2) to each part's bone (the torso: its quad)."""
    D = np.empty((len(X), len(PARTS)))
    for j, (name, bone, _, kind) in enumerate(PARTS):
        if kind == "torso":
            D[:, j] = _polygon_distance(X, P[list(TORSO)])
        else:
            D[:, j] = _segment_distance(X, *_bone(P, bone))[0]
    return D


@dataclass(frozen=True, eq=False)
class _Layout:
    """The default body in its canonical view at one size: landmarks (36, 2) pixels
    (with the derived points), per-part radii (#parts,) pixels (the torso's: how far
    the body extends outside its quad), and the margins from the head's highest
    landmark to the top of the body's box and from the feet's lowest to the soles."""

    size: int
    landmarks: np.ndarray
    radii: np.ndarray
    top_margin: float
    bottom_margin: float


_CALIBRATION_SIZE = 512


@lru_cache(maxsize=1)
def _detected_canonical_landmarks() -> tuple[np.ndarray, np.ndarray]:
    """mediapipe's landmarks (33, 2) and visibility (33,) on a synthetic photo of the
    default body in its canonical view, _CALIBRATION_SIZE pixels square."""
    from .body.synthetic import synthetic_photo
    from .pose import estimate_pose

    body = _default_t_body()
    est = estimate_pose(synthetic_photo(body, canonical_camera(body, _CALIBRATION_SIZE)))
    return est.landmarks, est.visibility


def _detector_landmarks(size: int) -> np.ndarray:
    """(33, 2) the warp's targets: where mediapipe finds each landmark of the default
    body in its canonical view (anny's projection where mediapipe is unsure). The
    warp maps detected landmarks of the photo to detected landmarks of the canonical
    view, so the detector's own offsets from anny's keypoints (its hips sit ~2 cm
    higher, for one) cancel out instead of distorting the layout."""
    anny = canonical_landmarks(None, size)
    found, visibility = _detected_canonical_landmarks()
    found = found * (size / _CALIBRATION_SIZE)
    return np.where((visibility >= 0.5)[:, None], found, anny)


@lru_cache(maxsize=8)
def _layout(size: int) -> _Layout:
    body = _default_t_body()
    camera = canonical_camera(body, size)
    C = _extended(_detector_landmarks(size))
    uv, _ = camera.project(body.vertices)
    D = _part_distances(uv, C)
    nearest = D.argmin(1)
    radii = np.empty(len(PARTS))
    for j, (name, bone, _, kind) in enumerate(PARTS):
        mine = nearest == j
        if kind != "torso":
            a, b = _bone(C, bone)
            _, t = _segment_distance(uv, a, b)
            mine &= (t > 0.2) & (t < 0.8)
        radii[j] = np.percentile(D[mine, j], 95) if mine.any() else 0.05 * size
    V = body.vertices
    top_v = camera.project(V[[V[:, 1].argmax()]])[0][0, 1]
    sole_v = camera.project(V[[V[:, 1].argmin()]])[0][0, 1]
    return _Layout(size, C, radii, float(C[list(_HEAD_LANDMARKS), 1].min() - top_v),
                   float(sole_v - C[list(_FOOT_LANDMARKS), 1].max()))


# --- the warp ------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CanonicalWarp:
    """How a photo maps onto the canonical view; apply it to the photo's masks with
    `warp_mask` so they stay registered with the canonical image.

    size            the canonical image's side in pixels (size x size)
    source_shape    (H, W) of the photo
    map_x, map_y    (size, size) float32: the photo pixel (u, v) each canonical pixel
                    samples (cv2.remap's inverse maps; array index = u - 0.5)
    part            (size, size) int8: the PART_NAMES index each canonical pixel belongs to
    valid           (size, size) bool: the pixel shows the part the photo shows there
    occluded        (size, size) bool: inside a part, but the photo shows another part
                    there (an arm across the torso): filled from around it
    source_landmarks, target_landmarks  (33, 2) pixels in the photo and the canonical view
    visibility      (33,) mediapipe's visibility of each landmark
    similarity      (2, 3) the photo-to-canonical similarity of the torso alone (no
                    per-part motion): x_canonical = similarity @ [u, v, 1]
    part_transforms (#parts, 2, 3) each part's photo-to-canonical affine map
    trusted         (#parts,) bool: the part's source bone was visible and not foreshortened"""

    size: int
    source_shape: tuple
    map_x: np.ndarray
    map_y: np.ndarray
    part: np.ndarray
    valid: np.ndarray
    occluded: np.ndarray
    source_landmarks: np.ndarray
    target_landmarks: np.ndarray
    visibility: np.ndarray
    similarity: np.ndarray
    part_transforms: np.ndarray
    trusted: np.ndarray
    part_names: tuple = PART_NAMES

    def warp_mask(self, mask) -> np.ndarray:
        """See dwnb.canonical.warp_mask."""
        return warp_mask(mask, self)


def _affine(M: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.column_stack([M, t])


def _apply(A: np.ndarray, X: np.ndarray) -> np.ndarray:
    return X @ A[:, :2].T + A[:, 2]


def _rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


def _bone_map(a, b, A, B, across: float) -> np.ndarray:
    """(2, 3): the affine map taking segment a-b to A-B, stretching along the bone
    and scaling across it by `across` (image handedness kept: no mirror)."""
    e1 = (b - a) / np.linalg.norm(b - a)
    E1 = (B - A) / np.linalg.norm(B - A)
    e = np.column_stack([e1, [-e1[1], e1[0]]])
    E = np.column_stack([E1, [-E1[1], E1[0]]])
    M = E @ np.diag([np.linalg.norm(B - A) / np.linalg.norm(b - a), across]) @ e.T
    return _affine(M, A - M @ a)


def _plan(source: np.ndarray, visibility: np.ndarray, layout: _Layout, min_visibility: float):
    """The canonical skeleton of the person in the photo and each part's affine map.

    source (33, 2) photo pixels, visibility (33,). Returns (part maps (#parts, 2, 3)
    photo to canonical, trusted (#parts,), the torso similarity (2, 3), the photo-to-
    canonical scale, the framing's scale from the default body's size to this person's)."""
    C = layout.landmarks
    S = _extended(source)
    vis = np.append(visibility, [visibility[[0, 7, 8]].mean(), visibility[[17, 19]].mean(),
                                 visibility[[18, 20]].mean()])
    sh_s, hip_s = 0.5 * (S[11] + S[12]), 0.5 * (S[23] + S[24])
    sh_c, hip_c = 0.5 * (C[11] + C[12]), 0.5 * (C[23] + C[24])
    torso_s = np.linalg.norm(sh_s - hip_s)
    if torso_s < 4.0:
        raise ValueError(f"image: the person's torso is only {torso_s:.1f} pixels long; cannot canonicalise")
    # 1. the torso, upright, at the default body's size (source px -> canonical px of the default body)
    sigma = np.linalg.norm(sh_c - hip_c) / torso_s
    R = _rotation(_angle(sh_c - hip_c) - _angle(sh_s - hip_s))
    torso = _affine(sigma * R, hip_c - sigma * R @ hip_s)
    T = np.full_like(S, np.nan)
    T[list(TORSO)] = _apply(torso, S[list(TORSO)])
    maps = {"torso": torso}
    rotations = {"torso": R}
    trusted = {"torso": True}
    # 2. the chains, each bone along its canonical direction from its (already placed) parent joint
    for name, bone, parent, kind in PARTS[1:]:
        a_s, b_s = _bone(S, bone)
        a_c, b_c = _bone(C, bone)
        a_t = _bone(T, bone)[0] if bone[0] != -1 else 0.5 * (T[11] + T[12]) + (a_c - sh_c)
        length_c = np.linalg.norm(b_c - a_c)
        length_s = sigma * np.linalg.norm(b_s - a_s)
        direction = (b_c - a_c) / length_c
        seen = min(vis[bone[0]] if bone[0] >= 0 else 1.0, vis[bone[1]]) >= min_visibility
        lo, hi = (0.8, 1.25) if kind == "limb" else (0.6, 1.5)
        ok = seen and lo * length_c <= length_s <= hi * length_c
        trusted[name] = bool(ok)
        if kind == "limb":
            # a foreshortened or unseen limb gets the default body's length (fore-shortening is unknowable)
            length = min(length_s, hi * length_c) if seen and length_s >= lo * length_c else length_c
            b_t = a_t + length * direction
            if np.linalg.norm(b_s - a_s) > 1e-6:
                maps[name] = _bone_map(a_s, b_s, a_t, b_t, sigma)
                rotations[name] = _rotation(_angle(b_t - a_t) - _angle(b_s - a_s))
            else:
                rotations[name] = rotations[parent]
                maps[name] = _affine(sigma * rotations[name], a_t - sigma * rotations[name] @ a_s)
        else:
            # rigid: turned to the canonical direction if its bone is reliable, else as its parent turned
            Rb = _rotation(_angle(direction) - _angle(b_s - a_s)) if ok else rotations[parent]
            rotations[name] = Rb
            maps[name] = _affine(sigma * Rb, a_t - sigma * Rb @ a_s)
            b_t = _apply(maps[name], b_s[None])[0]
        if bone[0] != -1:
            T[bone[0]] = a_t
        T[bone[1]] = b_t
    # 3. the canonical framing: the estimated T-pose box's height to the fixed fraction, centred
    placed = {i: _apply(maps[p], S[[i]])[0] for i, p in _LANDMARK_PART.items()}
    top = min(placed[i][1] for i in _HEAD_LANDMARKS) - layout.top_margin
    bottom = max(placed[i][1] for i in _FOOT_LANDMARKS) + layout.bottom_margin
    size = layout.size
    g = CANONICAL_HEIGHT_FRACTION * size / max(bottom - top, 1e-6)
    mid = T[list(TORSO), 0].mean()
    G = np.array([[g, 0, size / 2 - g * mid], [0, g, size * (1 - CANONICAL_HEIGHT_FRACTION) / 2 - g * top]])
    part_maps = np.array([_compose(G, maps[n]) for n in PART_NAMES])
    return part_maps, np.array([trusted[n] for n in PART_NAMES]), _compose(G, torso), g * sigma, g


def _compose(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(2, 3): the affine map x -> A(B(x))."""
    return _affine(A[:, :2] @ B[:, :2], A[:, :2] @ B[:, 2] + A[:, 2])


def _inverse(A: np.ndarray) -> np.ndarray:
    Mi = np.linalg.inv(A[:, :2])
    return _affine(Mi, -Mi @ A[:, 2])


def _softmin_weights(D: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """(n, #parts) weights summing to 1: exp(-(d - d_min) / tau), parts nearest dominate."""
    W = np.exp(-(D - D.min(1, keepdims=True)) / tau)
    return W / W.sum(1, keepdims=True)


def build_warp(source_landmarks, visibility, source_shape, size: int = 512, min_visibility: float = 0.5,
               blend: float = 0.5) -> CanonicalWarp:
    """The CanonicalWarp of a photo of shape `source_shape` (H, W) whose person has
    mediapipe landmarks `source_landmarks` (33, 2) pixels with `visibility` (33,).

    Each canonical pixel x is a part's (the nearest bones') and samples the photo at
    sum_b w_b(x) A_b^-1 x, A_b the part's photo-to-canonical affine map and w_b a
    soft-min of the distances from x to the parts' canonical bones with width
    `blend` times the part's radius (so parts blend only across their joints)."""
    layout = _layout(int(size))
    L = np.asarray(source_landmarks, dtype=np.float64)
    vis = np.asarray(visibility, dtype=np.float64)
    if L.shape != (33, 2) or not np.isfinite(L).all():
        raise ValueError(f"source_landmarks: expected a finite (33, 2) array, got shape {L.shape}")
    if vis.shape != (33,):
        raise ValueError(f"visibility: expected shape (33,), got {vis.shape}")
    maps, trusted, similarity, scale, g = _plan(L, vis, layout, min_visibility)
    S = _extended(L)
    # the canonical skeleton: each landmark carried by the part it belongs to, the derived points by their bones'
    T = S.copy()
    for j, (name, bone, _, kind) in enumerate(PARTS):
        idx = list(TORSO) if kind == "torso" else [i for i in bone if i >= 0]
        T[idx] = _apply(maps[j], S[idx])
    for i, name in _LANDMARK_PART.items():
        T[i] = _apply(maps[PART_NAMES.index(name)], S[[i]])[0]
    # radii in this person's canonical pixels: the default body's, times the framing's change of scale
    radii_t = layout.radii * g
    radii_s = radii_t / scale
    n = int(size)
    v, u = np.mgrid[0:n, 0:n]
    X = np.column_stack([u.ravel() + 0.5, v.ravel() + 0.5])                   # (n*n, 2) canonical pixels
    D = _part_distances(X, T)                                               # (n*n, #parts)
    W = _softmin_weights(D, np.maximum(blend * radii_t, 1.0))
    inverses = np.array([_inverse(A) for A in maps])                        # (#parts, 2, 3)
    per_part = np.einsum("pij,nj->npi", inverses[:, :, :2], X) + inverses[:, :, 2]  # (n*n, #parts, 2)
    src = np.einsum("np,npi->ni", W, per_part)                              # (n*n, 2) photo pixels
    part = D.argmin(1)
    # which part the photo shows at each sampled point: limbs in front of the torso, unseen limbs behind
    Ds = _part_distances(src, S) / radii_s
    Ds = np.where(Ds > 1.0, 1.0 + 2.0 * (Ds - 1.0), Ds)  # beyond its radius a part's claim fades fast
    Ds[:, ~_FRONT] += 0.999
    Ds[:, ~trusted & _FRONT] += 2.0
    shown = Ds.argmin(1)
    # a pixel keeps what it samples only if it sampled it through that part's own map
    consistent = W[np.arange(len(X)), shown] > 0.2
    near = D[np.arange(len(X)), part] <= 1.25 * radii_t[part]
    inside = D[np.arange(len(X)), part] <= 0.7 * radii_t[part]
    valid = consistent & near
    occluded = ~consistent & inside
    H, Wd = source_shape[:2]
    return CanonicalWarp(n, (int(H), int(Wd)), (src[:, 0] - 0.5).reshape(n, n).astype(np.float32),
                         (src[:, 1] - 0.5).reshape(n, n).astype(np.float32), part.reshape(n, n).astype(np.int8),
                         valid.reshape(n, n), occluded.reshape(n, n), L.copy(), T[:33].copy(), vis.copy(),
                         similarity, maps, trusted)


def _as_warp(warp) -> CanonicalWarp:
    if isinstance(warp, CanonicalWarp):
        return warp
    if isinstance(warp, CanonicalImage):
        warp = warp.info
    if isinstance(warp, dict) and isinstance(warp.get("warp"), CanonicalWarp):
        return warp["warp"]
    raise ValueError(f"warp: expected a CanonicalWarp, or the CanonicalImage (or its info) of the offline "
                     f"canonicaliser, got {type(warp).__name__}")


def warp_mask(mask, warp) -> np.ndarray:
    """(size, size) bool: a mask of the photo, (H, W) bool or float in [0, 1] (e.g. a
    garment's), carried to the canonical view with the same per-part warp as the
    image. `warp`: a CanonicalWarp, or the offline canonicaliser's CanonicalImage or
    its info. Pixels where the photo shows another part in front are filled from
    the mask around them."""
    import cv2

    w = _as_warp(warp)
    m = np.asarray(mask)
    if m.shape != w.source_shape:
        raise ValueError(f"mask: expected shape {w.source_shape} (the photo's), got {m.shape}")
    m = m.astype(np.float32)
    out = cv2.remap(m, w.map_x, w.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    out = np.where(w.valid, out, 0.0)
    if w.occluded.any():
        filled = cv2.inpaint(np.round(out * 255).astype(np.uint8), w.occluded.astype(np.uint8), 5,
                             cv2.INPAINT_TELEA)
        out = np.where(w.occluded, filled / 255.0, out)
    return out > 0.5


def _check_image(image) -> np.ndarray:
    from .image import MIN_SIDE

    if not isinstance(image, np.ndarray):
        raise ValueError(f"image: expected an (H, W, 3) uint8 numpy array, got {type(image).__name__} "
                         "(dwnb.image.load_image reads files)")
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image: expected an (H, W, 3) uint8 RGB array, got shape {image.shape}")
    if image.dtype != np.uint8:
        raise ValueError(f"image: expected dtype uint8, got {image.dtype} (dwnb.image.load_image converts)")
    if min(image.shape[:2]) < MIN_SIDE:
        raise ValueError(f"image: {image.shape[1]}x{image.shape[0]} px is too small "
                         f"(at least {MIN_SIDE} px on each side)")
    return np.ascontiguousarray(image)


class OfflineCanonicaliser:
    """Warps the person in a photo into the canonical view (canonical_camera's
    framing) by a per-part, pose-driven warp; no generative model, no network.

    size: the canonical image's side in pixels; min_visibility: landmarks below it
    count as unseen (their limb takes the default body's length and claims no
    pixels); blend: the width of the blend across joints, in part radii;
    background: RGB of the plain background."""

    name = "offline"

    def __init__(self, size: int = 512, min_visibility: float = 0.5, blend: float = 0.5,
                 background=CANONICAL_BACKGROUND):
        if not isinstance(size, (int, np.integer)) or size < 64:
            raise ValueError(f"size: expected an image side of at least 64 pixels, got {size!r}")
        if not 0.0 <= min_visibility <= 1.0:
            raise ValueError(f"min_visibility: expected a value in [0, 1], got {min_visibility!r}")
        if not blend > 0:
            raise ValueError(f"blend: expected a positive width, got {blend!r}")
        bg = np.asarray(background)
        if bg.shape != (3,) or bg.min() < 0 or bg.max() > 255:
            raise ValueError(f"background: expected an RGB triple in 0..255, got {background!r}")
        self.size, self.min_visibility, self.blend = int(size), float(min_visibility), float(blend)
        self.background = tuple(int(c) for c in bg)

    def __repr__(self) -> str:
        return f"OfflineCanonicaliser(size={self.size}, min_visibility={self.min_visibility}, blend={self.blend})"

    def __call__(self, image: np.ndarray, pose=None) -> CanonicalImage:
        """The CanonicalImage of `image` (H, W, 3) uint8. `pose`: the photo's
        PoseEstimate if already known (else estimated here; ValueError when the
        photo shows nobody). info holds the CanonicalWarp ("warp", for warp_mask),
        the source and target landmarks, their visibility and timings in seconds."""
        import cv2

        from .pose import PoseEstimate, estimate_pose

        rgb = _check_image(image)
        start = time.perf_counter()
        if pose is None:
            pose = estimate_pose(rgb)
        elif not isinstance(pose, PoseEstimate):
            raise ValueError(f"pose: expected a dwnb.pose.PoseEstimate, got {type(pose).__name__}")
        elif (pose.width, pose.height) != (rgb.shape[1], rgb.shape[0]):
            raise ValueError(f"pose: estimated on a {pose.width}x{pose.height} image, the image is "
                             f"{rgb.shape[1]}x{rgb.shape[0]}")
        t_pose = time.perf_counter()
        warp = build_warp(pose.landmarks, pose.visibility, rgb.shape[:2], self.size, self.min_visibility,
                          self.blend)
        t_warp = time.perf_counter()
        colour = cv2.remap(rgb, warp.map_x, warp.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        person = np.asarray(pose.mask, dtype=np.float32)
        alpha = cv2.remap(person, warp.map_x, warp.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                          borderValue=0)
        alpha = np.where(warp.valid, alpha, 0.0)
        if warp.occluded.any():
            colour = cv2.inpaint(colour, warp.occluded.astype(np.uint8), 5, cv2.INPAINT_TELEA)
            alpha = np.where(warp.occluded, 1.0, alpha)
        a = np.clip(alpha, 0, 1)[..., None]
        out = np.round(a * colour + (1 - a) * np.array(self.background, np.float32)).astype(np.uint8)
        t_end = time.perf_counter()
        info = {"warp": warp, "source_landmarks": warp.source_landmarks, "target_landmarks": warp.target_landmarks,
                "visibility": warp.visibility, "trusted_parts": [n for n, t in zip(PART_NAMES, warp.trusted) if t],
                "size": self.size,
                "seconds": {"pose": round(t_pose - start, 4), "warp": round(t_warp - t_pose, 4),
                            "resample": round(t_end - t_warp, 4), "total": round(t_end - start, 4)}}
        return CanonicalImage(out, self.name, None, info)
