"""The anny body model (NAVER, Apache-2.0 code, CC0 MakeHuman assets) behind dwnb's Body.

`AnnyModel` turns a `Shape` (anny's phenotypes) and a `Pose` (rotations on the
shared JOINTS skeleton, relative to the T-pose, dwnb axes) into a `Body` in
dwnb's frame. The differentiable path, `AnnyModel.forward`, works on torch
tensors and is what the fitting uses.

How a Pose reaches anny's 104-bone rig (pose parameterization "local-ref": each
bone's delta rotation is in its parent's axes at the rest pose, anny's frame):
  - anny's rest pose is an A-pose with bent elbows, so dwnb first computes a
    T-basis, the deltas D^T that straighten the arms along x;
  - each JOINTS entry drives one or a few anny bones (JOINT_BONES; a spine joint
    is spread over two bones, each taking a share of the rotation);
  - with P^T the T-pose rotations of the bones relative to rest and Q a bone's
    rotation from the Pose (in anny axes, C^T Q C), the bone's delta is
    D = (P^T_parent)^-1 Q P^T, so the posed body equals the T-pose body with Q
    applied joint by joint.
Bones no joint drives (toes, fingers, twist bones) keep their T-basis delta.
"""
from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from dwnb.body.body import PHENOTYPES, Body, Shape, ShapeLike
from dwnb.body.cache import ANNY_CONFIG, ANNY_VERSION, _prune, ensure_anny_cache, import_anny
from dwnb.body.frame import ANNY_TO_DWNB
from dwnb.body.poses import JOINTS, PoseLike, as_pose

if TYPE_CHECKING:
    import torch

__all__ = ["AnnyModel", "default_model", "JOINT_BONES"]

# Which anny bones each shared joint drives, with the share of its rotation.
JOINT_BONES = {
    "pelvis": {"root": 1.0},
    "left_hip": {"upperleg01.L": 1.0}, "right_hip": {"upperleg01.R": 1.0},
    "left_knee": {"lowerleg01.L": 1.0}, "right_knee": {"lowerleg01.R": 1.0},
    "left_ankle": {"foot.L": 1.0}, "right_ankle": {"foot.R": 1.0},
    "left_foot": {"toe1-1.L": 1.0, "toe2-1.L": 1.0, "toe3-1.L": 1.0, "toe4-1.L": 1.0, "toe5-1.L": 1.0},
    "right_foot": {"toe1-1.R": 1.0, "toe2-1.R": 1.0, "toe3-1.R": 1.0, "toe4-1.R": 1.0, "toe5-1.R": 1.0},
    "spine1": {"spine05": 0.5, "spine04": 0.5},
    "spine2": {"spine03": 1.0},
    "spine3": {"spine02": 0.5, "spine01": 0.5},
    "neck": {"neck01": 0.5, "neck02": 0.5},
    "head": {"neck03": 0.3, "head": 0.7},
    "left_collar": {"clavicle.L": 1.0}, "right_collar": {"clavicle.R": 1.0},
    "left_shoulder": {"upperarm01.L": 1.0}, "right_shoulder": {"upperarm01.R": 1.0},
    "left_elbow": {"lowerarm01.L": 1.0}, "right_elbow": {"lowerarm01.R": 1.0},
    "left_wrist": {"wrist.L": 1.0}, "right_wrist": {"wrist.R": 1.0},
}
# The bone whose head is each joint's position.
JOINT_POSITION_BONE = {
    "pelvis": "root", "left_hip": "upperleg01.L", "right_hip": "upperleg01.R", "spine1": "spine04",
    "left_knee": "lowerleg01.L", "right_knee": "lowerleg01.R", "spine2": "spine03", "left_ankle": "foot.L",
    "right_ankle": "foot.R", "spine3": "spine02", "left_foot": "toe3-1.L", "right_foot": "toe3-1.R",
    "neck": "neck01", "left_collar": "clavicle.L", "right_collar": "clavicle.R", "head": "head",
    "left_shoulder": "upperarm01.L", "right_shoulder": "upperarm01.R", "left_elbow": "lowerarm01.L",
    "right_elbow": "lowerarm01.R", "left_wrist": "wrist.L", "right_wrist": "wrist.R",
}
PART_NAMES = ("body", "eye_left", "eye_right", "mouth")


def _face_components(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """(#F,) connected-component label of each face (faces sharing a vertex connect)."""
    from dwnb.mesh.topology import component_labels, face_edges

    roots = component_labels(n_vertices, face_edges(faces))
    _, labels = np.unique(roots[faces[:, 0]], return_inverse=True)
    return labels


def _minimal_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(3, 3) the smallest rotation taking direction a (3,) to direction b (3,)."""
    from dwnb.body.rotations import rotvec_to_matrix

    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis)
    if s < 1e-12:
        return np.eye(3)
    return rotvec_to_matrix(axis / s * np.arctan2(s, float(a @ b)))


class AnnyModel:
    """anny, loaded once (see default_model()), in dwnb's frame.

    The first construction on a machine builds anny's cache (minutes; see
    dwnb.body.cache); later ones take a few seconds."""

    name = f"anny-{ANNY_VERSION}"
    joint_names = JOINTS

    def __init__(self, progress: Callable[[str], object] | None = None):
        import torch

        anny = import_anny()
        folder = ensure_anny_cache(progress)
        previous = anny.paths.get_anny_cache_path()
        anny.paths.set_anny_cache_path(folder)
        try:
            self.anny = anny.Anny(**ANNY_CONFIG)
        finally:
            anny.paths.set_anny_cache_path(previous)
        _prune(folder)  # in case anny built something it had not found (a changed cache key)
        self.anny.requires_grad_(False)
        self.dtype = torch.float64
        self.bone_names = tuple(self.anny.bone_labels)
        self.bone_parents = np.asarray(self.anny.bone_parents, dtype=np.int64)
        self.regressor = anny.KeypointsRegressor.coco(self.anny)
        self.keypoint_names = tuple(self.regressor.labels)
        self.faces = self.anny.get_triangular_faces().cpu().numpy().astype(np.int64)
        self.C = torch.tensor(np.array(ANNY_TO_DWNB), dtype=self.dtype)
        self._label_parts()
        self._build_joint_maps()
        self._build_t_basis()
        self._default_shape: Shape | None = None

    # --- static structure ---------------------------------------------------------
    def _label_parts(self) -> None:
        rest = self.anny()["vertices"][0].cpu().numpy() @ ANNY_TO_DWNB.T
        labels = _face_components(self.faces, len(rest))
        sizes = np.bincount(labels)
        if len(sizes) != 4:
            raise RuntimeError(f"anny's mesh: expected 4 connected parts (body, two eyes, mouth), found {len(sizes)}")
        order = np.argsort(-sizes)
        body, small = order[0], order[1:]
        centres = {c: rest[np.unique(self.faces[labels == c])].mean(0) for c in small}
        eyes = sorted(small, key=lambda c: sizes[c])[:2]  # the eyes are the two equal smallest parts
        mouth = [c for c in small if c not in eyes][0]
        eye_left, eye_right = sorted(eyes, key=lambda c: -centres[c][0])  # the body's left is +x
        mapping = {body: 0, eye_left: 1, eye_right: 2, mouth: 3}
        self.face_parts = np.array([mapping[c] for c in labels], dtype=np.int64)
        self.part_names = PART_NAMES

    def _build_joint_maps(self) -> None:
        import torch

        index = {b: i for i, b in enumerate(self.bone_names)}
        joint_of = np.full(len(self.bone_names), len(JOINTS), dtype=np.int64)  # len(JOINTS): no joint
        share = np.zeros(len(self.bone_names))
        for j, joint in enumerate(JOINTS):
            for bone, s in JOINT_BONES[joint].items():
                joint_of[index[bone]] = j
                share[index[bone]] = s
        self._joint_of = torch.as_tensor(joint_of)
        self._share = torch.as_tensor(share, dtype=self.dtype)
        self._joint_position_bones = torch.as_tensor([index[JOINT_POSITION_BONE[j]] for j in JOINTS])
        self._bone_index = index

    def _build_t_basis(self) -> None:
        """D^T: deltas that straighten anny's arms along +x (left) and -x (right), at the average shape."""
        import torch

        idx = self._bone_index
        out = self.anny()
        heads = out["bone_poses"][0, :, :3, 3].cpu().numpy()
        n = len(self.bone_names)
        D = np.tile(np.eye(3), (n, 1, 1))
        for side, x in (("L", 1.0), ("R", -1.0)):
            target = np.array([x, 0.0, 0.0])  # anny's x is dwnb's x
            chain = [(f"upperarm01.{side}", f"lowerarm01.{side}"), (f"lowerarm01.{side}", f"wrist.{side}"),
                     (f"wrist.{side}", f"finger3-1.{side}")]
            P = np.eye(3)  # posed rotation (relative to rest) of the chain's parent so far
            for bone, tip in chain:
                direction = P @ (heads[idx[tip]] - heads[idx[bone]])
                W = _minimal_rotation(direction, target) @ P  # this bone's posed rotation
                D[idx[bone]] = P.T @ W
                P = W
        # anny's little toes pierce the fourth toes in its rest pose: spread them a little.
        from dwnb.body.rotations import axis_rotation

        for side, sign in (("L", 1.0), ("R", -1.0)):
            for bone, degrees in ((f"toe5-1.{side}", 9.0), (f"toe4-1.{side}", 3.0)):
                D[idx[bone]] = ANNY_TO_DWNB.T @ axis_rotation("y", sign * degrees) @ ANNY_TO_DWNB
        self._D_T = torch.as_tensor(D, dtype=self.dtype)
        # P^T: the T-pose rotation of every bone relative to rest (chain of the deltas).
        P_T = np.zeros_like(D)
        for b in range(n):  # parents come before children in anny's bone order
            p = self.bone_parents[b]
            P_T[b] = D[b] if p < 0 else P_T[p] @ D[b]
        P_T_parent = np.stack([np.eye(3) if p < 0 else P_T[p] for p in self.bone_parents])
        self._P_T = torch.as_tensor(P_T, dtype=self.dtype)
        self._P_T_parent_inv = torch.as_tensor(np.transpose(P_T_parent, (0, 2, 1)), dtype=self.dtype)

    # --- shapes -------------------------------------------------------------------
    def phenotypes(self, shape: ShapeLike) -> "torch.Tensor":
        """(1, 6) tensor of a Shape's phenotypes (PHENOTYPES order)."""
        import torch

        shape = self.as_shape(shape)
        return torch.as_tensor(shape.as_array()[None], dtype=self.dtype)

    def as_shape(self, shape: ShapeLike) -> Shape:
        """A Shape from a Shape, a {phenotype: value} mapping or None (the default body)."""
        if shape is None:
            return self.default_shape()
        if isinstance(shape, Shape):
            return shape
        if isinstance(shape, dict):
            unknown = set(shape) - set(PHENOTYPES)
            if unknown:
                raise ValueError(f"shape: unknown phenotypes {sorted(unknown)}; anny's are {', '.join(PHENOTYPES)}")
            return Shape(**shape)
        raise ValueError(f"shape: expected a dwnb.body.Shape or a {{phenotype: value}} dict, got {type(shape).__name__}")

    def default_shape(self) -> Shape:
        """anny's average phenotypes with the height phenotype set for a 170 cm body."""
        if self._default_shape is None:
            from dwnb.body.measurements import shape_for_height

            self._default_shape = shape_for_height(self, 170.0)
        return self._default_shape

    def rest_vertices(self, phenotypes: torch.Tensor) -> "torch.Tensor":
        """(B, #V, 3) unposed vertices in anny's frame (metres, z up) for (B, 6) phenotypes."""
        coeffs = self._coefficients(phenotypes)
        return self.anny.get_rest_vertices(coeffs)

    def _coefficients(self, phenotypes):
        z = phenotypes.new_zeros((phenotypes.shape[0], 0))
        return self.anny._get_phenotype_blendshape_coefficients(phenotypes, z, z)

    # --- posing -------------------------------------------------------------------
    def deltas(self, rotations: torch.Tensor) -> "torch.Tensor":
        """(B, 104, 4, 4) anny local-ref deltas for (B, 22, 3, 3) joint rotations (dwnb axes, relative to the T-pose)."""
        import roma
        import torch

        B = rotations.shape[0]
        rotvecs = roma.rotmat_to_rotvec(rotations)                                # (B, 22, 3)
        rotvecs = torch.cat([rotvecs, rotvecs.new_zeros((B, 1, 3))], dim=1)        # (B, 23, 3): row 22 = none
        bone_rotvecs = rotvecs[:, self._joint_of] * self._share[None, :, None]      # (B, 104, 3)
        Q = roma.rotvec_to_rotmat(bone_rotvecs)                                    # (B, 104, 3, 3) dwnb axes
        Q = self.C.T @ Q @ self.C                                                   # anny axes
        D = self._P_T_parent_inv @ Q @ self._P_T                                    # (B, 104, 3, 3)
        H = torch.zeros((B, len(self.bone_names), 4, 4), dtype=self.dtype)
        H[..., :3, :3] = D
        H[..., 3, 3] = 1.0
        return H

    def floor(self, phenotypes: torch.Tensor) -> "torch.Tensor":
        """(B,) the height, in metres, of anny's origin (the root bone's head) above the
        soles of the T-pose body of (B, 6) `phenotypes`: the y shift into dwnb's frame.
        A constant for autograd (the floor moves with shape, not with pose)."""
        import torch

        with torch.no_grad():
            rest = self.anny.get_rest_model(self._coefficients(phenotypes))
            t_pose = torch.eye(3, dtype=self.dtype).expand(phenotypes.shape[0], len(JOINTS), 3, 3)
            transforms, _ = self.anny.get_bone_transforms(self.deltas(t_pose), rest["rest_bone_poses"])
            v = self.anny.get_skinned_vertices(rest["rest_vertices"], transforms)
            return -v[..., 2].min(dim=1).values

    def forward(self, phenotypes: torch.Tensor, rotations: torch.Tensor, vertices: bool = True,
                floor: torch.Tensor | None = None) -> dict:
        """The differentiable model. phenotypes (B, 6) in [0, 1]; rotations (B, 22, 3, 3)
        joint rotations in dwnb axes relative to the T-pose; floor (B,) the y shift
        (default self.floor(phenotypes)). Returns a dict of torch tensors in dwnb's
        frame (metres, y up, facing +z, T-pose soles on y = 0, pelvis above the
        origin): "vertices" (B, #V, 3) if asked, "keypoints" (B, #K, 3), "joints"
        (B, 22, 3), "bone_heads" (B, 104, 3), "floor" (B,)."""
        B = max(phenotypes.shape[0], rotations.shape[0])
        prepared = self.prepare(phenotypes, floor)
        transforms, poses = self.anny.get_bone_transforms(self.deltas(rotations), prepared["rest_bone_poses"])
        shift = prepared["shift"]
        out = {"floor": prepared["floor"].expand(B),
               "keypoints": self._posed_keypoints(prepared["moments"], transforms) @ self.C.T + shift[:, None]}
        out["bone_heads"] = poses[..., :3, 3] @ self.C.T + shift[:, None]
        out["joints"] = out["bone_heads"][:, self._joint_position_bones]
        if vertices:
            rest_v = prepared["rest_vertices"]
            v = self.anny.get_skinned_vertices(rest_v.expand(transforms.shape[0], -1, -1), transforms)
            out["vertices"] = v @ self.C.T + shift[:, None]
        return out

    def prepare(self, phenotypes: torch.Tensor, floor: torch.Tensor | None = None) -> dict:
        """What posing needs from a shape, computed once: the rest model, the keypoint
        moments and the floor shift, for (B, 6) phenotypes (differentiable)."""
        floor = self.floor(phenotypes) if floor is None else floor
        rest = self.anny.get_rest_model(self._coefficients(phenotypes))
        shift = floor.new_zeros((floor.shape[0], 3))
        shift[:, 1] = floor
        return {"rest_bone_poses": rest["rest_bone_poses"], "rest_vertices": rest["rest_vertices"],
                "moments": self._keypoint_moments(rest["rest_vertices"]), "floor": floor, "shift": shift}

    def keypoints(self, prepared: dict, rotations: torch.Tensor) -> "torch.Tensor":
        """(B, #K, 3) keypoints in dwnb's frame for (B, 22, 3, 3) joint rotations, from prepare()'s output.
        Cheap (no vertex is skinned): the fitting calls it every iteration."""
        transforms, _ = self.anny.get_bone_transforms(self.deltas(rotations), prepared["rest_bone_poses"])
        return self._posed_keypoints(prepared["moments"], transforms) @ self.C.T + prepared["shift"][:, None]

    def _keypoint_moments(self, rest_vertices):
        """(B, K, 104, 3) keypoint moments m_kb = sum_v w_kv W_vb x_v of (B, #V, 3) rest vertices.

        A keypoint is a fixed blend of vertices, sum_v w_kv x'_v, and linear blend
        skinning gives x'_v = sum_b W_vb T_b x_v, so the posed keypoint is
        sum_b (G_b m_kb + g_b a_kb) with T_b = [G_b | g_b] and a_kb = sum_v w_kv W_vb:
        23 x 104 moments instead of 13,718 skinned vertices."""
        import torch

        if not hasattr(self, "_kp_a"):
            W = self.regressor.regression_weights                                 # (K, V)
            used = torch.nonzero(W.abs().sum(0) > 0).reshape(-1)
            self._kp_used = used
            self._kp_w = W[:, used].contiguous()                                   # (K, U)
            self._kp_dense = self.anny.dense_vertex_bone_weights[used]             # (U, 104)
            self._kp_a = self._kp_w @ self._kp_dense                               # (K, 104)
        x = rest_vertices[:, self._kp_used]                                        # (B, U, 3)
        X = self._kp_dense[None, :, :, None] * x[:, :, None, :]                    # (B, U, 104, 3)
        n, U = X.shape[0], X.shape[1]
        return (self._kp_w @ X.reshape(n, U, -1)).reshape(n, len(self._kp_w), -1, 3)

    def _posed_keypoints(self, moments, transforms):
        """(B, K, 3) anny-frame keypoints from moments (B, K, 104, 3) and bone transforms (B, 104, 4, 4)."""
        import torch

        G = transforms[..., :3, :3]                                                # (B, 104, 3, 3)
        g = transforms[..., :3, 3]                                                 # (B, 104, 3)
        return torch.einsum("njde,nkje->nkd", G, moments) + torch.einsum("kj,njd->nkd", self._kp_a, g)

    # --- bodies -------------------------------------------------------------------
    def body(self, shape: ShapeLike = None, pose: PoseLike = None) -> Body:
        """The Body of `shape` (Shape, dict or None: the default 170 cm body) in `pose`
        (Pose, a library name such as "t_pose", a {joint: rotation} dict, or None: "a_pose")."""
        import torch

        shape = self.as_shape(shape)
        pose = as_pose(pose)
        with torch.no_grad():
            out = self.forward(self.phenotypes(shape), torch.as_tensor(pose.matrices[None], dtype=self.dtype))
        return Body(vertices=out["vertices"][0].numpy(), faces=self.faces, face_parts=self.face_parts,
                    part_names=self.part_names, joints=out["joints"][0].numpy(), joint_names=JOINTS,
                    keypoints=out["keypoints"][0].numpy(), keypoint_names=self.keypoint_names, shape=shape,
                    pose=pose, model=self.name)


@lru_cache(maxsize=1)
def default_model() -> AnnyModel:
    """The process-wide AnnyModel (loaded on first use; builds anny's cache once per machine)."""
    return AnnyModel()
