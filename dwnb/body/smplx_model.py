"""An optional SMPL-X backend with AnnyModel's interface, for users who have the model files.

SMPL-X's files are licence-gated (https://smpl-x.is.tue.mpg.de: register, accept
the licence, download "SMPL-X v1.1", unpack SMPLX_NEUTRAL.npz / SMPLX_FEMALE.npz /
SMPLX_MALE.npz into one folder) and the `smplx` package reads them
(`pip install smplx`). dwnb never downloads them.

SMPL-X's frame already is dwnb's (metres, y up, facing +z) and its rest pose is
the T-pose, so a dwnb Pose maps one to one: row 0 to global_orient, rows 1-21 to
body_pose (JOINTS is SMPL's joint order). Only the T-pose soles are moved to y = 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dwnb.body.body import Body
from dwnb.body.poses import JOINTS, PoseLike, as_pose

__all__ = ["SmplxModel", "SmplxShape"]

_HOW_TO_GET = ("SMPL-X model files are licence-gated: register at https://smpl-x.is.tue.mpg.de, accept the "
               "licence, download SMPL-X v1.1 and pass the folder holding SMPLX_NEUTRAL.npz (or _FEMALE/_MALE)")
# COCO keypoint name -> smplx.joint_names.JOINT_NAMES entry
_COCO_FROM_SMPLX = {
    "nose": "nose", "left_eye": "left_eye", "right_eye": "right_eye", "left_ear": "left_ear", "right_ear": "right_ear",
    "left_shoulder": "left_shoulder", "right_shoulder": "right_shoulder", "left_elbow": "left_elbow",
    "right_elbow": "right_elbow", "left_wrist": "left_wrist", "right_wrist": "right_wrist", "left_hip": "left_hip",
    "right_hip": "right_hip", "left_knee": "left_knee", "right_knee": "right_knee", "left_ankle": "left_ankle",
    "right_ankle": "right_ankle", "left_big_toe": "left_big_toe", "right_big_toe": "right_big_toe",
    "left_small_toe": "left_small_toe", "right_small_toe": "right_small_toe", "left_heel": "left_heel",
    "right_heel": "right_heel",
}


@dataclass(frozen=True, eq=False)
class SmplxShape:
    """SMPL-X shape coefficients: betas (n,), n <= the model's number of betas (10 by default)."""

    betas: np.ndarray

    def __post_init__(self):
        b = np.array(self.betas, dtype=np.float64).reshape(-1)
        if not np.isfinite(b).all():
            raise ValueError("SmplxShape.betas: must be finite")
        b.setflags(write=False)
        object.__setattr__(self, "betas", b)

    def to_dict(self) -> dict:
        return {"betas": self.betas.tolist()}


class SmplxModel:
    """SMPL-X through the `smplx` package: `SmplxModel(folder, gender="neutral").body(shape, pose)`."""

    joint_names = JOINTS
    part_names = ("body",)

    def __init__(self, model_path: str | Path, gender: str = "neutral", num_betas: int = 10):
        if gender not in ("neutral", "female", "male"):
            raise ValueError(f"gender: expected 'neutral', 'female' or 'male', got {gender!r}")
        folder = Path(model_path).expanduser()
        candidates = [folder / f"SMPLX_{gender.upper()}.{ext}" for ext in ("npz", "pkl")] + \
            [folder / "smplx" / f"SMPLX_{gender.upper()}.{ext}" for ext in ("npz", "pkl")]
        if not any(p.is_file() for p in candidates):
            raise OSError(f"SMPL-X: no SMPLX_{gender.upper()}.npz or .pkl in {folder}. {_HOW_TO_GET}")
        try:
            import smplx
            import torch  # noqa: F401
        except ImportError as exc:
            raise RuntimeError(f"the SMPL-X backend needs the smplx package: pip install smplx ({exc})") from exc
        path = next(p for p in candidates if p.is_file())
        self.name = "smplx"
        self.smplx = smplx.create(str(path.parent), model_type="smplx", gender=gender, use_pca=False,
                                  num_betas=num_betas, ext=path.suffix[1:])
        self.faces = np.asarray(self.smplx.faces, dtype=np.int64)
        self.face_parts = np.zeros(len(self.faces), dtype=np.int64)
        from smplx.joint_names import JOINT_NAMES

        self._kp_index = [JOINT_NAMES.index(v) for v in _COCO_FROM_SMPLX.values()]
        self.keypoint_names = tuple(_COCO_FROM_SMPLX)
        self.num_betas = num_betas

    def as_shape(self, shape: SmplxShape | None) -> SmplxShape:
        if shape is None:
            return SmplxShape(np.zeros(self.num_betas))
        if isinstance(shape, SmplxShape):
            if len(shape.betas) > self.num_betas:
                raise ValueError(f"shape: {len(shape.betas)} betas, the model has {self.num_betas}")
            return shape
        raise ValueError(f"shape: the SMPL-X backend takes a SmplxShape(betas), got {type(shape).__name__}")

    def _run(self, betas, rotvecs):
        import torch

        b = torch.zeros((1, self.num_betas), dtype=torch.float32)
        b[0, :len(betas)] = torch.as_tensor(betas, dtype=torch.float32)
        r = torch.as_tensor(rotvecs, dtype=torch.float32)
        with torch.no_grad():
            out = self.smplx(betas=b, global_orient=r[None, 0], body_pose=r[None, 1:22].reshape(1, -1),
                             return_verts=True)
        return out.vertices[0].numpy().astype(np.float64), out.joints[0].numpy().astype(np.float64)

    def body(self, shape: SmplxShape | None = None, pose: PoseLike = None) -> Body:
        """The Body of SmplxShape `shape` (default: mean shape) in `pose` (as AnnyModel.body)."""
        shape = self.as_shape(shape)
        pose = as_pose(pose)
        t_vertices, _ = self._run(shape.betas, np.zeros((len(JOINTS), 3)))
        vertices, joints = self._run(shape.betas, pose.rotvecs)
        shift = np.array([0.0, -t_vertices[:, 1].min(), 0.0])
        return Body(vertices=vertices + shift, faces=self.faces, face_parts=self.face_parts,
                    part_names=self.part_names, joints=joints[:len(JOINTS)] + shift, joint_names=JOINTS,
                    keypoints=joints[self._kp_index] + shift, keypoint_names=self.keypoint_names, shape=shape,
                    pose=pose, model=self.name)
