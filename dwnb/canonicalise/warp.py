"""The offline canonicaliser's warp: each body part (torso, head, upper arms, forearms,
hands, thighs, shins, feet) moved by the affine map taking its source bone to its
target bone in the canonical view, blended across joints (docs/canonical.md)."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from dwnb.canonicalise.view import CANONICAL_HEIGHT_FRACTION, _default_t_body, canonical_camera, canonical_landmarks
from dwnb.stages import CanonicalImage

__all__ = ["CanonicalWarp", "build_warp", "warp_mask"]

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
    from dwnb.body.synthetic import synthetic_photo
    from dwnb.body.estimate import estimate_pose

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

    def warp_mask(self, mask: ArrayLike) -> np.ndarray:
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
    sigma = float(np.linalg.norm(sh_c - hip_c) / torso_s)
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


def build_warp(source_landmarks: ArrayLike, visibility: ArrayLike, source_shape: tuple[int, ...], size: int = 512,
               min_visibility: float = 0.5, blend: float = 0.5) -> CanonicalWarp:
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
        idx = list(TORSO) if bone is None else [i for i in bone if i >= 0]  # the torso alone has no bone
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
        if warp.warp is None:
            raise ValueError(f"warp: this CanonicalImage ({warp.method}) has no warp: a generated image is "
                             f"segmented afresh")
        return warp.warp
    raise ValueError(f"warp: expected a CanonicalWarp, or the CanonicalImage of the offline canonicaliser, "
                     f"got {type(warp).__name__}")


def warp_mask(mask: ArrayLike, warp: CanonicalWarp | CanonicalImage) -> np.ndarray:
    """(size, size) bool: a mask of the photo, (H, W) bool or float in [0, 1] (e.g. a
    garment's), carried to the canonical view with the same per-part warp as the
    image. `warp`: a CanonicalWarp, or the offline canonicaliser's CanonicalImage. Pixels where the photo shows another part in front are filled from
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


