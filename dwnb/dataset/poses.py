"""The poses of a dataset sample and the order in which the drape reaches them.

A design is draped once in its design pose (the T-pose); then it is carried into P
poses: library poses (``dwnb.body.pose_names``) and random blends of two of them
(every joint slerped a random fraction of the way), kept only where the body does not
cross itself. Each pose is reached from the nearest pose already reached (the
largest joint-angle difference: the motion the cloth must follow), so a sample is a
chain of short moves rather than P long ones from the T-pose.
"""
from __future__ import annotations

import numpy as np

from dwnb.body import Pose, Shape, interpolate_poses, named_pose

__all__ = ["SAMPLE_POSES", "sample_poses", "pose_distance", "reach_order"]

# The library poses a sample draws from (the paper's standing, walking, arms crossed,
# hands on hips, a raised arm, contrapposto; arms along the body), t_pose excluded:
# it is the design pose every drape starts from.
SAMPLE_POSES = ("a_pose", "arms_down", "walking", "walking_passing", "arms_crossed", "hands_on_hips",
                "arms_forward", "arm_raised", "contrapposto", "stride")


def pose_distance(a: Pose, b: Pose) -> float:
    """The largest rotation (radians) between the two poses' joints: how far the
    farthest-moving joint turns from ``a`` to ``b``."""
    from scipy.spatial.transform import Rotation

    ra, rb = Rotation.from_rotvec(np.array(a.rotvecs)), Rotation.from_rotvec(np.array(b.rotvecs))
    return float(np.max((ra.inv() * rb).magnitude()))


def _body_crosses_itself(shape: Shape | None, pose: Pose) -> bool:
    from dwnb.body import make_body
    from dwnb.drape.animate import check_body_frames

    return not check_body_frames([make_body(shape, pose)]).ok


def sample_poses(rng: np.random.Generator, n: int, shape: Shape | None = None, blend_share: float = 0.4,
                 check_body: bool = True) -> list[Pose]:
    """``n`` distinct poses: library poses (SAMPLE_POSES) and, a ``blend_share`` of the
    time, a random blend of two of them, named "blend:<a>+<b>@<t>". A blend whose body
    crosses itself (``check_body``, the exact test on ``shape``'s skin) is redrawn."""
    if n < 1:
        raise ValueError(f"n: expected at least one pose, got {n}")
    out: list[Pose] = []
    names = list(SAMPLE_POSES)
    order = list(rng.permutation(names))
    tries = 0
    while len(out) < n and tries < 20 * n:
        tries += 1
        if rng.uniform() < blend_share:
            a, b = (str(x) for x in rng.choice(names, size=2, replace=False))
            t = float(np.round(rng.uniform(0.25, 0.75), 2))
            p = interpolate_poses(named_pose(a), named_pose(b), t)
            p = Pose(p.rotvecs, name=f"blend:{a}+{b}@{t:g}")
            if check_body and _body_crosses_itself(shape, p):
                continue
        elif order:
            p = named_pose(str(order.pop()))
        else:
            continue
        if all(q.name != p.name for q in out):
            out.append(p)
    if len(out) < n:  # more poses than the library and the blends gave: repeat none, say so
        raise ValueError(f"n: could draw only {len(out)} distinct poses, asked for {n}")
    return out


def reach_order(start: Pose, poses: list[Pose]) -> list[tuple[int, int]]:
    """The order to reach ``poses`` from ``start``: (target index, source index) pairs,
    source -1 for ``start``. Greedy: each step reaches the pose nearest (pose_distance)
    to any already reached one, from that one."""
    reached = [(-1, start)]
    todo = set(range(len(poses)))
    plan = []
    while todo:
        best = min(((pose_distance(src, poses[j]), j, i) for i, src in reached for j in todo))
        _, j, i = best
        plan.append((j, i))
        reached.append((j, poses[j]))
        todo.remove(j)
    return plan
