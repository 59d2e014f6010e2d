"""Fitting the body to a photo: pose (and optionally shape) and the camera, with torch autograd.

`fit_body(image)` estimates the pose with mediapipe (dwnb.pose) and solves for
the anny joint rotations, the camera rotation and translation, and the scale
of mediapipe's world landmarks, so that
  - the body's keypoints, seen from the camera's axes and centred between the
    hips, match mediapipe's 3D world landmarks (which fix depth: which way a limb
    points towards or away from the camera);
  - the keypoints projected through the camera land on mediapipe's 2D landmarks
    (which fix the rest precisely);
  - joint limits (a box on each joint's rotation vector) and a weak pose prior
    (towards the A-pose) keep the body anatomically plausible.
The body stays upright in dwnb's frame (its pelvis rotation is the gauge: the
camera takes the view direction), so the result drops into the simulator as is.

The focal length is not observable from one photo of a standing person; it
comes from `fov_deg`, the field of view across the longer image side.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

from dwnb.body import Body, Pose, Shape
from dwnb.body.anny_model import AnnyModel
from dwnb.body.body import ShapeLike
from dwnb.body.poses import JOINTS, named_pose
from dwnb.core.camera import Camera
from dwnb.body.estimate import COCO_FROM_MEDIAPIPE, PoseEstimate, estimate_pose

if TYPE_CHECKING:
    import torch

__all__ = ["BodyFit", "FitSettings", "fit_body", "JOINT_LIMITS_DEG"]

# Box limits on each left joint's rotation vector (degrees, x, y, z in its parent's
# T-pose axes: x the body's left, y up, z forward); right joints mirror them.
JOINT_LIMITS_DEG = {
    "spine1": ((-30, 30), (-25, 25), (-20, 20)),
    "spine2": ((-30, 30), (-25, 25), (-20, 20)),
    "spine3": ((-30, 30), (-25, 25), (-20, 20)),
    "neck": ((-40, 40), (-45, 45), (-30, 30)),
    "head": ((-35, 35), (-45, 45), (-30, 30)),
    "left_hip": ((-120, 35), (-40, 40), (-25, 70)),
    "left_knee": ((0, 150), (-5, 5), (-5, 5)),
    "left_ankle": ((-40, 40), (-20, 20), (-20, 20)),
    "left_foot": ((0, 0), (0, 0), (0, 0)),
    "left_collar": ((-15, 15), (-20, 20), (-15, 25)),
    "left_shoulder": ((-90, 90), (-100, 60), (-100, 95)),
    "left_elbow": ((-60, 60), (-150, 5), (-10, 10)),
    "left_wrist": ((-60, 60), (-40, 40), (-70, 70)),
}


def _limits() -> tuple[np.ndarray, np.ndarray]:
    """(22, 3) lower and upper bounds in radians (pelvis fixed at 0)."""
    lo, hi = np.zeros((len(JOINTS), 3)), np.zeros((len(JOINTS), 3))
    for j, joint in enumerate(JOINTS):
        if joint == "pelvis":
            continue
        key = joint.replace("right_", "left_")
        box = np.radians(np.array(JOINT_LIMITS_DEG[key], dtype=np.float64))
        if joint.startswith("right_"):  # mirror: x stays, y and z change sign
            box[1:] = -box[1:, ::-1]
        lo[j], hi[j] = box[:, 0], box[:, 1]
    return lo, hi


@dataclass(frozen=True)
class FitSettings:
    """Weights and limits of the fitting objective; the defaults were tuned on the
    synthetic benchmark (benchmarks/fit_body.py)."""

    fov_deg: float = 45.0          # field of view across the longer image side (a phone's main camera: ~65)
    sigma_2d: float = 0.01         # 2D residual scale, as a fraction of the person's height in pixels
    sigma_3d: float = 0.06         # 3D residual scale, metres (mediapipe's world landmarks are coarse)
    sigma_prior: float = 1.2       # pose prior: radians from the A-pose that cost one unit
    limit_weight: float = 400.0    # per squared radian outside a joint's box
    face_weight: float = 0.3       # nose, eyes, ears count less: they barely constrain the body
    foot_weight: float = 0.5       # heels and toes
    max_iterations: int = 60          # L-BFGS iterations; 120 gave the same benchmark errors
    fit_shape: bool = False        # also solve for the phenotypes (slower)
    shape_prior: float = 2.0       # weight on phenotypes' squared distance from the starting shape


@dataclass(frozen=True, eq=False)
class BodyFit:
    """What fit_body returns: the fitted body (dwnb's frame), the camera that sees it
    as the photo does, the pose estimate it was fitted to, the final loss terms and
    the time taken. Unpacks as `body, camera = fit_body(image)`."""

    body: Body
    camera: Camera
    estimate: PoseEstimate
    losses: dict
    iterations: int
    seconds: float

    def __iter__(self):
        return iter((self.body, self.camera))

    def camera_keypoints(self) -> np.ndarray:
        """(#K, 3) the body's keypoints in the camera frame (x right, y down, z forward)."""
        return self.camera.to_camera(self.body.keypoints)


def _kabsch(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(3, 3) rotation R minimising sum |R a_i - b_i|^2 for centred (n, 3) A, B."""
    U, _, Vt = np.linalg.svd(A.T @ B)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    return Vt.T @ np.diag([1.0, 1.0, d]) @ U.T


def _solve_translation(X: np.ndarray, uv: np.ndarray, K: np.ndarray, w: np.ndarray) -> np.ndarray:
    """t minimising the weighted algebraic 2D error of camera-rotated points X (n, 3) against uv (n, 2)."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    rows, rhs = [], []
    for (x, y, z), (u, v), wi in zip(X, uv, w):
        s = np.sqrt(wi)
        # fx (x + tx) = (u - cx)(z + tz)  and  fy (y + ty) = (v - cy)(z + tz)
        rows += [s * np.array([fx, 0, -(u - cx)]), s * np.array([0, fy, -(v - cy)])]
        rhs += [s * ((u - cx) * z - fx * x), s * ((v - cy) * z - fy * y)]
    t, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
    return t


def fit_body(image_or_estimate: str | Path | np.ndarray | PoseEstimate, *, model: AnnyModel | None = None,
             shape: ShapeLike = None, settings: FitSettings | None = None,
             image_size: tuple | None = None) -> BodyFit:
    """Fits the body to a photo (a path or an (H, W, 3) array) or to a PoseEstimate.

    shape: the body shape to pose (default: the model's default body); with
    settings.fit_shape it is the starting point. Returns a BodyFit (unpacks as
    body, camera). A partial body (cropped at the chin, knee-up, waist-down) is fitted
    to what is in frame; the rest keeps the prior pose and the default proportions.
    Raises ValueError when the estimate sees too little of the body (neither both
    shoulders nor both hips visible)."""
    import torch

    # The fit works on tiny tensors (23 keypoints, 104 bones): thread start-up costs more
    # than it saves, several times over on a busy machine (measured 5x on 2 cores).
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        return _fit(image_or_estimate, model, shape, settings or FitSettings(), image_size)
    finally:
        torch.set_num_threads(threads)


@dataclass(frozen=True, eq=False)
class _Targets:
    """What the fit pulls the body towards: the COCO keypoints' mediapipe landmarks (n, 2)
    pixels and world positions (n, 3) centred at the hips, their visibility and weights,
    the camera intrinsics K (3, 3) and the 2D noise scale sigma_px."""

    names: list
    kp_index: "torch.Tensor"
    visibility: np.ndarray
    weights: np.ndarray
    uv: np.ndarray
    world: np.ndarray
    K: np.ndarray
    sigma_px: float
    hips: list


def _targets(estimate: PoseEstimate, model, settings: FitSettings, W: float, H: float) -> _Targets:
    import torch

    names = list(COCO_FROM_MEDIAPIPE)
    kp_index = torch.as_tensor([model.keypoint_names.index(n) for n in names])
    mp_index = [COCO_FROM_MEDIAPIPE[n] for n in names]
    # a landmark outside the photo is the model's guess: it does not pull the body (the
    # fit keeps the prior pose and default proportions there)
    vis = np.where(estimate.in_frame(0.0)[mp_index], np.clip(estimate.visibility[mp_index], 0.0, 1.0), 0.0)
    seen = {n for n, v in zip(names, vis) if v > 0.5}
    pairs = [("left_shoulder", "right_shoulder"), ("left_hip", "right_hip")]
    if not any(a in seen and b in seen for a, b in pairs):
        limbs = sum(1 for n in seen if any(k in n for k in ("shoulder", "hip", "knee", "elbow", "ankle", "wrist")))
        raise ValueError(f"pose estimate: neither both shoulders nor both hips are visible ({limbs} of the 12 limb "
                         "landmarks are); the photo must show at least the shoulders or the hips")
    weights = vis.copy()
    for i, n in enumerate(names):
        if n in ("nose", "left_eye", "right_eye", "left_ear", "right_ear"):
            weights[i] *= settings.face_weight
        elif "heel" in n or "toe" in n:
            weights[i] *= settings.foot_weight
    uv = estimate.landmarks[mp_index]
    world = estimate.world_landmarks[mp_index]
    hips = [names.index("left_hip"), names.index("right_hip")]
    world_c = world - world[hips].mean(0)
    # Camera intrinsics from the field of view across the longer side.
    f = 0.5 * max(W, H) / np.tan(np.radians(settings.fov_deg) / 2)
    K = np.array([[f, 0, W / 2], [0, f, H / 2], [0, 0, 1.0]])
    visible = vis > 0.3
    extent = np.ptp(uv[visible, 1]) if visible.sum() >= 2 else H
    sigma_px = settings.sigma_2d * max(extent, 0.2 * H)
    return _Targets(names, kp_index, vis, weights, uv, world_c, K, float(sigma_px), hips)


def _fit(image_or_estimate: str | Path | np.ndarray | PoseEstimate, model: AnnyModel | None, shape: ShapeLike,
         settings: FitSettings, image_size: tuple | None) -> BodyFit:
    import roma
    import torch

    from dwnb.body.anny_model import default_model

    start = time.perf_counter()
    estimate = image_or_estimate if isinstance(image_or_estimate, PoseEstimate) else estimate_pose(image_or_estimate)
    model = model or default_model()
    shape = model.as_shape(shape)
    W, H = (estimate.width, estimate.height) if image_size is None else image_size

    tg = _targets(estimate, model, settings, W, H)
    names, kp_index, vis, weights, uv, world_c, K, sigma_px, hips = (
        tg.names, tg.kp_index, tg.visibility, tg.weights, tg.uv, tg.world, tg.K, tg.sigma_px, tg.hips)

    # Initial pose, camera rotation (torso alignment with the world landmarks) and translation.
    dtype = torch.float64
    phen0 = model.phenotypes(shape)
    floor0 = model.floor(phen0)
    prior = torch.tensor(np.array(named_pose("a_pose").rotvecs), dtype=dtype)
    with torch.no_grad():
        prepared0 = model.prepare(phen0, floor0)
        kp0 = model.keypoints(prepared0, roma.rotvec_to_rotmat(prior)[None])[0, kp_index].numpy()
    torso = [names.index(n) for n in ("left_shoulder", "right_shoulder", "left_hip", "right_hip")]
    kp0_c = kp0 - kp0[hips].mean(0)
    R0 = _kabsch(kp0_c[torso] - kp0_c[torso].mean(0), world_c[torso] - world_c[torso].mean(0))
    prior_np = prior.numpy()
    init = _limb_init(model, phen0, floor0, names, world_c @ R0, vis, prior_np)
    with torch.no_grad():
        kp0 = model.keypoints(prepared0, roma.rotvec_to_rotmat(torch.as_tensor(init))[None])[0, kp_index].numpy()
    t0 = _solve_translation(kp0 @ R0.T, uv, K, weights)
    if t0[2] <= 0.5:  # a degenerate solve (behind or at the camera): stand the body 3 m away
        t0 = np.array([0.0, 0.0, 3.0]) - R0 @ kp0[hips].mean(0)

    lo, hi = (torch.as_tensor(a, dtype=dtype) for a in _limits())
    free = torch.ones(len(JOINTS), 1, dtype=dtype)
    free[0] = 0.0  # the pelvis is the gauge
    free[JOINTS.index("left_foot")] = free[JOINTS.index("right_foot")] = 0.0
    rotvecs = torch.as_tensor(init, dtype=dtype).clone().requires_grad_(True)
    omega = torch.zeros(3, dtype=dtype, requires_grad=True)
    trans = torch.as_tensor(t0, dtype=dtype).clone().requires_grad_(True)
    log_scale = torch.zeros((), dtype=dtype, requires_grad=True)
    params = [rotvecs, omega, trans, log_scale]
    shape_logits = None
    if settings.fit_shape:
        shape_logits = torch.logit(phen0[0].clamp(1e-3, 1 - 1e-3)).clone().requires_grad_(True)
        params.append(shape_logits)
    R0_t = torch.as_tensor(R0, dtype=dtype)
    K_t = torch.as_tensor(K, dtype=dtype)
    uv_t = torch.as_tensor(uv, dtype=dtype)
    world_t = torch.as_tensor(world_c, dtype=dtype)
    w_t = torch.as_tensor(weights, dtype=dtype)
    terms = {}

    def objective():
        r = rotvecs * free                                                   # (22, 3)
        if shape_logits is not None:
            phen = torch.sigmoid(shape_logits)[None]
            prepared = model.prepare(phen, floor0)
        else:
            phen, prepared = phen0, prepared0
        kp = model.keypoints(prepared, roma.rotvec_to_rotmat(r)[None])[0, kp_index]    # (n, 3) world
        R = roma.rotvec_to_rotmat(omega) @ R0_t                              # world -> camera
        X = kp @ R.T + trans                                                 # (n, 3) camera frame
        proj = X[:, :2] / X[:, 2:3].clamp(min=1e-3) * K_t[[0, 1], [0, 1]] + K_t[:2, 2]
        e2 = (((proj - uv_t) / sigma_px) ** 2).sum(1)
        centred = (kp - kp[hips].mean(0)) @ R.T * torch.exp(log_scale)
        e3 = (((centred - world_t) / settings.sigma_3d) ** 2).sum(1)
        data_2d = (w_t * e2).sum()
        data_3d = (w_t * e3).sum()
        pose_prior = (((r - prior) * free) ** 2).sum() / settings.sigma_prior ** 2
        limits = settings.limit_weight * ((torch.relu(lo - r) ** 2).sum() + (torch.relu(r - hi) ** 2).sum())
        total = data_2d + data_3d + pose_prior + limits + 10.0 * log_scale ** 2
        if shape_logits is not None:
            total = total + settings.shape_prior * ((phen - phen0) ** 2).sum() * 100
        terms.update({k: float(v.detach()) for k, v in (("data_2d", data_2d), ("data_3d", data_3d),
                                                           ("pose_prior", pose_prior), ("limits", limits),
                                                           ("total", total))})
        return total

    optimiser = torch.optim.LBFGS(params, lr=1.0, max_iter=settings.max_iterations, history_size=30,
                                  tolerance_grad=1e-7, tolerance_change=1e-10, line_search_fn="strong_wolfe")

    def closure():
        optimiser.zero_grad()
        loss = objective()
        loss.backward()
        return loss

    optimiser.step(closure)
    iterations = optimiser.state[optimiser._params[0]].get("n_iter", 0)

    with torch.no_grad():
        final_rotvecs = (rotvecs * free).numpy().copy()
        R = (roma.rotvec_to_rotmat(omega) @ R0_t).numpy()
        t = trans.numpy().copy()
        if shape_logits is not None:
            shape = Shape.from_array(torch.sigmoid(shape_logits).numpy())
    body = model.body(shape, Pose(final_rotvecs, "fitted"))
    # The floor (y shift) moves with the shape: keep what the camera saw in place.
    delta = float(model.floor(model.phenotypes(shape))[0] - floor0[0])
    t = t - R @ np.array([0.0, delta, 0.0])
    R = _orthonormal(R)
    camera = Camera(K, R, t, int(W), int(H))
    losses = dict(terms, world_scale=float(torch.exp(log_scale.detach())))
    return BodyFit(body, camera, estimate, losses, int(iterations), time.perf_counter() - start)


# (limb root joint, its child joint, keypoint at the root, at the middle, at the end, flex axis in the T-pose)
_LIMBS = (("left_shoulder", "left_elbow", "left_shoulder", "left_elbow", "left_wrist", (0.0, -1.0, 0.0)),
          ("right_shoulder", "right_elbow", "right_shoulder", "right_elbow", "right_wrist", (0.0, 1.0, 0.0)),
          ("left_hip", "left_knee", "left_hip", "left_knee", "left_ankle", (1.0, 0.0, 0.0)),
          ("right_hip", "right_knee", "right_hip", "right_knee", "right_ankle", (1.0, 0.0, 0.0)))


def _frame(a, n):
    """(3, 3) with columns a, n, a x n (a, n orthonormal)."""
    return np.column_stack([a, n, np.cross(a, n)])


def _limb_init(model, phen, floor, names, world_body, vis, prior) -> np.ndarray:
    """(22, 3) starting rotvecs: the prior, with each arm and leg turned so that its two
    segments point along mediapipe's world landmarks (`world_body` (n, 3), already in
    the body's axes), the limb's twist chosen so that its hinge (elbow, knee) bends in
    the plane the landmarks show. Limbs with a landmark of visibility < 0.5 keep the prior."""
    import torch

    from dwnb.body.rotations import matrix_to_rotvec

    with torch.no_grad():
        t_pose = model.body(model.as_shape(Shape.from_array(phen[0].numpy())), Pose.identity())
    out = prior.copy()
    for root, hinge, k0, k1, k2, axis in _LIMBS:
        idx = [names.index(k) for k in (k0, k1, k2)]
        if min(vis[idx]) < 0.5:
            continue
        T = np.array([t_pose.keypoint(k) for k in (k0, k1, k2)])
        u_a, u_f = T[1] - T[0], T[2] - T[1]
        u_a, u_f = u_a / np.linalg.norm(u_a), u_f / np.linalg.norm(u_f)
        P = world_body[idx]
        a, f = P[1] - P[0], P[2] - P[1]
        if np.linalg.norm(a) < 1e-6 or np.linalg.norm(f) < 1e-6:
            continue
        a, f = a / np.linalg.norm(a), f / np.linalg.norm(f)
        k = np.asarray(axis)
        k = k - (k @ u_a) * u_a
        k /= np.linalg.norm(k)
        n = np.cross(a, f)
        if np.linalg.norm(n) < 0.2:  # nearly straight: the hinge direction is unknown, keep the T-pose's twist
            n = k - (k @ a) * a if abs(k @ a) < 0.99 else np.cross(a, [0.0, 0.0, 1.0])
        n = n - (n @ a) * a
        n /= np.linalg.norm(n)
        R_root = _frame(a, n) @ _frame(u_a, k).T                    # takes the T-pose segment to a
        f_local = R_root.T @ f                                       # forearm / shin in the root's frame
        angle = np.arctan2(np.cross(u_f, f_local) @ k, u_f @ f_local)
        out[JOINTS.index(root)] = matrix_to_rotvec(R_root)
        out[JOINTS.index(hinge)] = k * angle
    return out


def _orthonormal(R: np.ndarray) -> np.ndarray:
    U, _, Vt = np.linalg.svd(R)
    return U @ Vt
