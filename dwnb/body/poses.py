"""Poses: joint rotations on a skeleton every body model shares, and the named pose library.

A `Pose` holds one rotation per joint of JOINTS (SMPL's 22 body joints, so a pose
carries over to the SMPL-X backend unchanged). Each rotation is the joint's
rotation relative to its parent, in the parent's axes at the **T-pose** (arms
straight out along +x for the left arm and -x for the right, legs straight
down), and those axes are dwnb's: x the body's left, y up, z forward. Identity
rotations everywhere are the T-pose. Row 0, "pelvis", rotates the whole body
about the pelvis.

Reading a rotation: the left arm points along +x in the T-pose, so a rotation
of -45 degrees about z at "left_shoulder" lowers it into an A-pose; knees flex
with positive rotations about x; hips flex (thigh forwards) with negative ones.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike

from dwnb.body.rotations import axis_rotation, matrix_to_rotvec, rotvec_to_matrix, slerp_rotvecs

__all__ = ["JOINTS", "JOINT_PARENTS", "Pose", "named_pose", "pose_names", "interpolate_poses", "mirror_pose", "as_pose"]

JOINTS = ("pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2", "left_ankle",
          "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar", "right_collar", "head",
          "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist")
JOINT_PARENTS = (-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19)


@dataclass(frozen=True, eq=False)
class Pose:
    """Joint rotations: rotvecs (22, 3) axis * angle in radians, dwnb axes, one row
    per JOINTS entry, relative to the T-pose (see the module docstring)."""

    rotvecs: np.ndarray
    name: str = ""

    def __post_init__(self):
        r = np.asarray(self.rotvecs, dtype=np.float64)
        if r.shape != (len(JOINTS), 3):
            raise ValueError(f"Pose.rotvecs: expected shape ({len(JOINTS)}, 3), got {r.shape}")
        if not np.isfinite(r).all():
            raise ValueError("Pose.rotvecs: must be finite")
        r = r.copy()
        r.setflags(write=False)
        object.__setattr__(self, "rotvecs", r)

    @classmethod
    def identity(cls, name: str = "t_pose") -> "Pose":
        """The T-pose."""
        return cls(np.zeros((len(JOINTS), 3)), name)

    @classmethod
    def from_rotations(cls, rotations: Mapping[str, object], name: str = "") -> "Pose":
        """A pose from {joint: rotation}, each a (3,) rotvec in radians or a (3, 3)
        matrix; joints left out keep the T-pose."""
        r = np.zeros((len(JOINTS), 3))
        for joint, value in rotations.items():
            if joint not in JOINTS:
                raise ValueError(f"Pose: unknown joint {joint!r}; joints are {', '.join(JOINTS)}")
            a = np.asarray(value, dtype=np.float64)
            if a.shape == (3, 3):
                if not np.allclose(a @ a.T, np.eye(3), atol=1e-6) or np.linalg.det(a) <= 0:
                    raise ValueError(f"Pose: joint {joint!r}: the (3, 3) matrix is not a rotation")
                a = matrix_to_rotvec(a)
            elif a.shape != (3,):
                raise ValueError(f"Pose: joint {joint!r}: expected a (3,) rotvec or a (3, 3) matrix, got {a.shape}")
            r[JOINTS.index(joint)] = a
        return cls(r, name)

    @property
    def matrices(self) -> np.ndarray:
        """(22, 3, 3) rotation matrices."""
        return rotvec_to_matrix(self.rotvecs)

    def rotation(self, joint: str) -> np.ndarray:
        """(3,) rotvec of `joint`."""
        if joint not in JOINTS:
            raise ValueError(f"Pose: unknown joint {joint!r}; joints are {', '.join(JOINTS)}")
        return self.rotvecs[JOINTS.index(joint)].copy()

    def to_dict(self) -> dict:
        """{"name": ..., "rotvecs": {joint: [x, y, z]}} for JSON."""
        return {"name": self.name, "rotvecs": {j: [float(v) for v in r] for j, r in zip(JOINTS, self.rotvecs)}}


def interpolate_poses(a: Pose, b: Pose, t: float) -> Pose:
    """The pose a fraction `t` in [0, 1] of the way from `a` to `b`: every joint's
    rotation slerped along the shorter arc (t = 0 gives a, t = 1 gives b)."""
    if not isinstance(a, Pose) or not isinstance(b, Pose):
        raise ValueError("interpolate_poses: a and b must be Pose objects (see dwnb.body.named_pose)")
    t = float(t)
    if not 0.0 <= t <= 1.0:
        raise ValueError(f"interpolate_poses: t must lie in [0, 1], got {t}")
    return Pose(slerp_rotvecs(a.rotvecs, b.rotvecs, t), f"{a.name or 'a'}->{b.name or 'b'}@{t:.3g}")


def mirror_pose(pose: Pose) -> Pose:
    """The mirror image of ``pose`` through the body's x = 0 plane: every left_* joint
    takes its right_* twin's rotation mirrored and the other way round, and the joints
    on the midline (pelvis, spine, neck, head) their own rotation mirrored. Mirroring
    twice gives the pose back exactly (``_mirror`` only negates components)."""
    if not isinstance(pose, Pose):
        raise ValueError(f"mirror_pose: expected a Pose, got {type(pose).__name__}")
    r = np.empty_like(pose.rotvecs)
    for i, joint in enumerate(JOINTS):
        twin = _twin(joint)
        r[JOINTS.index(twin)] = _mirror(pose.rotvecs[i])
    if pose.name.endswith("_mirrored"):
        name = pose.name[:-len("_mirrored")]
    else:
        name = pose.name + "_mirrored" if pose.name else ""
    return Pose(r, name)


def _twin(joint: str) -> str:
    """The joint on the other side (left_knee <-> right_knee); a midline joint is its own twin."""
    for side, other in (("left_", "right_"), ("right_", "left_")):
        if joint.startswith(side):
            return other + joint[len(side):]
    return joint


# --- the library --------------------------------------------------------------

def _rot(*steps) -> np.ndarray:
    """A rotvec from ("axis", degrees) steps, applied in order (each about the fixed parent axes)."""
    R = np.eye(3)
    for axis, degrees in steps:
        R = axis_rotation(axis, degrees) @ R
    return matrix_to_rotvec(R)


def _mirror(r) -> np.ndarray:
    """The rotvec of the mirror image through the x = 0 plane (left <-> right)."""
    r = np.asarray(r, dtype=np.float64)
    return np.array([r[0], -r[1], -r[2]])


def _symmetric(**left) -> dict:
    """{joint: rotvec} with each left_* joint also mirrored onto right_*."""
    out = {}
    for joint, r in left.items():
        out[joint] = np.asarray(r, dtype=np.float64)
        if joint.startswith("left_"):
            out["right_" + joint[5:]] = _mirror(r)
    return out


def _arms_down(deg_left=-75, deg_right=None):
    right = deg_left if deg_right is None else deg_right
    return {"left_shoulder": _rot(("z", deg_left)), "right_shoulder": _mirror(_rot(("z", right)))}


# Each entry: {joint: rotvec}; joints left out keep the T-pose. Legs are spread a few
# degrees wherever they would otherwise touch: a garment cannot drape between
# body parts that overlap, and tests/test_body_poses.py checks each pose with
# ipctk.has_intersections.
_LIBRARY: dict[str, dict] = {
    "t_pose": {},
    "a_pose": _symmetric(left_shoulder=_rot(("z", -45)), left_hip=_rot(("z", 3))),
    "arms_down": _symmetric(left_shoulder=_rot(("z", -72), ("y", -4)), left_elbow=_rot(("y", -8)),
                            left_hip=_rot(("z", 3))),
    "walking": {
        **_arms_down(-60),
        "left_shoulder": _rot(("z", -60), ("y", -20)),
        "right_shoulder": _mirror(_rot(("z", -58), ("y", 16))),
        "left_elbow": _rot(("y", -20)),
        "right_elbow": _mirror(_rot(("y", -12))),
        "left_hip": _rot(("x", 16), ("z", 5)),
        "right_hip": _mirror(_rot(("x", -22), ("z", 5))),
        "left_knee": _rot(("x", 22)),
        "right_knee": _rot(("x", 6)),
        "left_ankle": _rot(("x", -8)),
        "spine2": _rot(("y", 4)),
    },
    # Mid-swing of the gait cycle after "walking" (dwnb.drape.animate): the legs nearly
    # together, the left (swing) leg's thigh a little forward and its knee bent so the
    # foot clears the floor, the right (stance) leg almost straight, the arms passing
    # the body. walking -> walking_passing -> mirror_pose(walking) -> its mirror -> walking.
    "walking_passing": {
        **_arms_down(-62),
        "left_shoulder": _rot(("z", -62), ("y", -4)),
        "right_shoulder": _mirror(_rot(("z", -60), ("y", 2))),
        "left_elbow": _rot(("y", -16)),
        "right_elbow": _mirror(_rot(("y", -14))),
        "left_hip": _rot(("x", -10), ("z", 5)),
        "right_hip": _mirror(_rot(("x", 2), ("z", 5))),
        "left_knee": _rot(("x", 34)),
        "right_knee": _rot(("x", 5)),
        "left_ankle": _rot(("x", 6)),
    },
    # anny's linear blend skinning folds an elbow into itself past about 80 degrees of
    # flexion, so "arms_crossed" folds the forearms in front of the waist, hands meeting
    # without crossing, and "hands_on_hips" rests the hands at the front of the hips.
    "arms_crossed": {**_symmetric(left_hip=_rot(("z", 3))),
                     "left_shoulder": _rot(("z", -59), ("y", -52)), "left_elbow": _rot(("y", -73)),
                     "right_shoulder": _mirror(_rot(("z", -67), ("y", -54))), "right_elbow": _mirror(_rot(("y", -68)))},
    "hands_on_hips": _symmetric(left_shoulder=_rot(("x", 57), ("z", -49), ("y", 16)),
                                left_elbow=_rot(("y", -69)), left_wrist=_rot(("z", -28)),
                                left_hip=_rot(("z", 3))),
    "arms_forward": _symmetric(left_shoulder=_rot(("z", -8), ("y", -80)), left_hip=_rot(("z", 3))),
    "arms_up": _symmetric(left_shoulder=_rot(("z", 55)), left_elbow=_rot(("y", -10)), left_hip=_rot(("z", 3))),
    "arm_raised": {**_symmetric(left_hip=_rot(("z", 3))), "left_shoulder": _rot(("z", 58)),
                   "right_shoulder": _mirror(_rot(("z", -70)))},
    "contrapposto": {
        **_arms_down(-70, -66),
        "pelvis": _rot(("z", 3)),
        "left_hip": _rot(("z", 2)),
        "right_hip": _mirror(_rot(("x", -10), ("z", 9))),
        "right_knee": _rot(("x", 16)),
        "spine2": _rot(("z", -3)),
        "spine3": _rot(("z", -2)),
        "head": _rot(("z", 4)),
    },
    "stride": {
        **_arms_down(-66),
        "left_shoulder": _rot(("z", -65), ("y", 24)),
        "right_shoulder": _mirror(_rot(("z", -66), ("y", -24))),
        "left_elbow": _rot(("y", -10)),
        "right_elbow": _mirror(_rot(("y", -28))),
        "left_hip": _rot(("x", -30), ("z", 5)),
        "right_hip": _mirror(_rot(("x", 20), ("z", 5))),
        "left_knee": _rot(("x", 14)),
        "right_knee": _rot(("x", 28)),
        "right_ankle": _rot(("x", 12)),
    },
}


def pose_names() -> tuple[str, ...]:
    """Names of the poses in the library, in a fixed order."""
    return tuple(_LIBRARY)


def named_pose(name: str) -> Pose:
    """The library pose `name` (see pose_names())."""
    if name not in _LIBRARY:
        raise ValueError(f"unknown pose {name!r}; named poses are {', '.join(_LIBRARY)}")
    return Pose.from_rotations(_LIBRARY[name], name)


# What the body models take as a pose: a Pose, a library name, a {joint: rotation}
# mapping (rotvecs or matrices), or None for the A-pose.
PoseLike = Pose | str | Mapping[str, ArrayLike] | None


def as_pose(pose: PoseLike) -> Pose:
    """A Pose from a Pose, a library name, a {joint: rotation} mapping, or None (the A-pose)."""
    if pose is None:
        return named_pose("a_pose")
    if isinstance(pose, Pose):
        return pose
    if isinstance(pose, str):
        return named_pose(pose)
    if isinstance(pose, Mapping):
        return Pose.from_rotations(pose)
    raise ValueError(f"pose: expected a Pose, a pose name or a {{joint: rotation}} mapping, got {type(pose).__name__}")
