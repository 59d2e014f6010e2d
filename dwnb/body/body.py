"""The `Body` result type and anny's `Shape` (phenotype parameters).

A Body is in dwnb's frame: metres, y up, facing +z, the body's left on +x, the
soles of the rest pose on y = 0 and the pelvis above the origin.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dwnb.body.poses import Pose

if TYPE_CHECKING:
    from dwnb.body.smplx_model import SmplxShape

__all__ = ["Body", "Shape", "PHENOTYPES", "SIMULATION_PART"]

PHENOTYPES = ("gender", "age", "muscle", "weight", "height", "proportions")
# The mesh part the cloth simulator collides with and the signed distance is taken to:
# the skin, one closed surface. The eyes (in their sockets, in front of the skin) and the
# mouth are separate closed surfaces that no garment reaches.
SIMULATION_PART = "body"


@dataclass(frozen=True)
class Shape:
    """anny's phenotype parameters, each in [0, 1] (0.5 is anny's average):
    gender 0 female .. 1 male; age: 0 baby, 1/3 child, 2/3 young adult, 1 old
    (piecewise linear between); muscle; weight; height; proportions."""

    gender: float = 0.5
    age: float = 0.5
    muscle: float = 0.5
    weight: float = 0.5
    height: float = 0.5
    proportions: float = 0.5

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"Shape.{f.name}: expected a number in [0, 1], got {value!r}") from None
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"Shape.{f.name}: expected a number in [0, 1], got {value!r}")
            object.__setattr__(self, f.name, value)

    def as_array(self) -> np.ndarray:
        """(6,) phenotypes in PHENOTYPES order."""
        return np.array([getattr(self, n) for n in PHENOTYPES])

    @classmethod
    def from_array(cls, values: ArrayLike) -> "Shape":
        v = np.asarray(values, dtype=np.float64).reshape(-1)
        if v.shape != (len(PHENOTYPES),):
            raise ValueError(f"Shape.from_array: expected {len(PHENOTYPES)} values, got {v.shape}")
        return cls(**{n: float(np.clip(x, 0.0, 1.0)) for n, x in zip(PHENOTYPES, v)})

    def to_dict(self) -> dict:
        return {n: getattr(self, n) for n in PHENOTYPES}


# What the body models take as a shape: a Shape, a {phenotype: value} dict, or None
# for the model's default body (the SMPL-X backend takes its own SmplxShape).
ShapeLike = Shape | dict[str, float] | None


def _frozen(a, dtype, shape_tail, name):
    a = np.array(a, dtype=dtype)
    if a.ndim != 1 + len(shape_tail) or a.shape[1:] != shape_tail:
        raise ValueError(f"Body.{name}: expected shape (n, {', '.join(map(str, shape_tail))}), got {a.shape}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Body:
    """A posed body mesh in dwnb's frame.

    vertices (#V, 3) metres; faces (#F, 3) int64; face_parts (#F,) int index into
    part_names (the skin "body", "eye_left", "eye_right", "mouth"); joints (22, 3)
    metres, one per poses.JOINTS entry (joint_names); keypoints (#K, 3) metres,
    COCO-style named points on the surface model (keypoint_names: nose, eyes,
    ears, shoulders, elbows, wrists, hips, knees, ankles, toes, heels); shape: the
    model's shape parameters (`Shape` for anny); pose: the `Pose` that made it;
    model: which body model ("anny-0.6.2", "smplx")."""

    vertices: np.ndarray
    faces: np.ndarray
    face_parts: np.ndarray
    part_names: tuple
    joints: np.ndarray
    joint_names: tuple
    keypoints: np.ndarray
    keypoint_names: tuple
    shape: Shape | SmplxShape
    pose: Pose
    model: str

    def __post_init__(self):
        V = _frozen(self.vertices, np.float64, (3,), "vertices")
        F = _frozen(self.faces, np.int64, (3,), "faces")
        if F.size and (F.min() < 0 or F.max() >= len(V)):
            raise ValueError(f"Body.faces: indices must lie in [0, {len(V)})")
        parts = np.array(self.face_parts, dtype=np.int64)
        if parts.shape != (len(F),):
            raise ValueError(f"Body.face_parts: expected shape ({len(F)},), got {parts.shape}")
        parts.setflags(write=False)
        object.__setattr__(self, "vertices", V)
        object.__setattr__(self, "faces", F)
        object.__setattr__(self, "face_parts", parts)
        object.__setattr__(self, "joints", _frozen(self.joints, np.float64, (3,), "joints"))
        object.__setattr__(self, "keypoints", _frozen(self.keypoints, np.float64, (3,), "keypoints"))
        for name in ("part_names", "joint_names", "keypoint_names"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if len(self.joint_names) != len(self.joints) or len(self.keypoint_names) != len(self.keypoints):
            raise ValueError("Body: joint_names / keypoint_names must match joints / keypoints in length")

    # --- parts --------------------------------------------------------------------
    def part(self, name: str = SIMULATION_PART) -> tuple[np.ndarray, np.ndarray]:
        """(vertices (n, 3), faces (m, 3)) of one mesh part, vertices reindexed.
        The default, "body", is the skin: what the simulator and the signed distance use."""
        if name not in self.part_names:
            raise ValueError(f"Body.part: unknown part {name!r}; parts are {', '.join(self.part_names)}")
        F = self.faces[self.face_parts == self.part_names.index(name)]
        used, inverse = np.unique(F, return_inverse=True)
        return self.vertices[used], inverse.reshape(F.shape).astype(np.int64)

    @property
    def skin(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices, faces) of the skin, the closed part named SIMULATION_PART."""
        return self.part(SIMULATION_PART)

    def signed_distance(self, points: ArrayLike) -> np.ndarray:
        """(n,) signed distance in metres from `points` (n, 3) to the skin, negative inside."""
        from dwnb.core.proximity import signed_distance

        return signed_distance(*self.skin, points)

    # --- handy values -------------------------------------------------------------
    @property
    def height(self) -> float:
        """Extent along y in metres (top of the head to the soles when standing)."""
        return float(self.vertices[:, 1].max() - self.vertices[:, 1].min())

    def joint(self, name: str) -> np.ndarray:
        """(3,) position of joint `name` (see joint_names)."""
        if name not in self.joint_names:
            raise ValueError(f"Body.joint: unknown joint {name!r}; joints are {', '.join(self.joint_names)}")
        return self.joints[self.joint_names.index(name)].copy()

    def keypoint(self, name: str) -> np.ndarray:
        """(3,) position of keypoint `name` (see keypoint_names)."""
        if name not in self.keypoint_names:
            raise ValueError(f"Body.keypoint: unknown keypoint {name!r}; keypoints are {', '.join(self.keypoint_names)}")
        return self.keypoints[self.keypoint_names.index(name)].copy()

    def to_trimesh(self, part: str | None = None):
        """A trimesh.Trimesh of the whole mesh, or of one part."""
        import trimesh

        V, F = (self.vertices, self.faces) if part is None else self.part(part)
        return trimesh.Trimesh(V, F, process=False)

    def save(self, path: str | Path, part: str | None = None) -> None:
        """Writes the mesh (or one part) to `path`; the format comes from the suffix (.obj, .ply, .glb, .stl)."""
        path = Path(path)
        if not path.parent.exists():
            raise OSError(f"folder {path.parent} does not exist")
        self.to_trimesh(part).export(path)
