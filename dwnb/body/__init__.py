"""The human body: an open, posable body model in dwnb's frame (metres, y up, facing +z).

`make_body(shape, pose)` gives a `Body` from anny (MakeHuman-based, Apache-2.0
code, CC0 assets). Shapes come from anny's phenotypes (`Shape`) or from
measurements (`shape_from_measurements`); poses from the named library
(`named_pose`, `pose_names`), explicit joint rotations (`Pose.from_rotations`)
or interpolation (`interpolate_poses`) and mirroring (`mirror_pose`). docs/body.md has the conventions.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from dwnb.body.body import PHENOTYPES, SIMULATION_PART, Body, Shape, ShapeLike
from dwnb.body import measurements as _measurements
from dwnb.body.measurements import MEASUREMENTS, Measurements, ShapeFit, shape_for_height
from dwnb.body.poses import JOINTS, Pose, PoseLike, interpolate_poses, mirror_pose, named_pose, pose_names

if TYPE_CHECKING:
    from dwnb.body.anny_model import AnnyModel
    from dwnb.body.smplx_model import SmplxModel, SmplxShape

__all__ = ["Body", "Shape", "Pose", "PHENOTYPES", "JOINTS", "SIMULATION_PART", "MEASUREMENTS", "Measurements",
           "ShapeFit", "make_body", "default_model", "measure", "shape_for_height", "shape_from_measurements",
           "named_pose", "pose_names", "interpolate_poses", "mirror_pose", "AnnyModel", "SmplxModel"]


def default_model() -> AnnyModel:
    """The process-wide anny model (loaded on first use; builds anny's cache once per machine)."""
    from dwnb.body.anny_model import default_model as _default

    return _default()


def measure(shape: ShapeLike = None, model: AnnyModel | None = None) -> Measurements:
    """Height, bust, waist and hips in cm of `shape` (default: the default body) on `model` (default anny)."""
    return _measurements.measure(model or default_model(), shape)


def shape_from_measurements(height: float | None = None, bust: float | None = None, waist: float | None = None,
                            hips: float | None = None, *, model: AnnyModel | None = None, fixed: dict | None = None,
                            prior_weight: float = 1.0) -> ShapeFit:
    """The shape whose measurements (cm) match those given, on `model` (default anny):
    dwnb.body.measurements.shape_from_measurements."""
    return _measurements.shape_from_measurements(model or default_model(), height, bust, waist, hips, fixed=fixed,
                                                 prior_weight=prior_weight)


def make_body(shape: ShapeLike | SmplxShape = None, pose: PoseLike = None,
              model: AnnyModel | SmplxModel | None = None) -> Body:
    """A Body. shape: a Shape, a {phenotype: value} dict, or None for anny's average
    phenotypes at 170 cm; pose: a Pose, a name from pose_names(), a {joint: rotation}
    dict, or None for the A-pose; model: default anny (or a SmplxModel)."""
    body: Callable[[Any, PoseLike], Body] = (model or default_model()).body  # each model checks its shape
    return body(shape, pose)


def __getattr__(name: str) -> type:
    if name == "AnnyModel":
        from dwnb.body.anny_model import AnnyModel

        return AnnyModel
    if name == "SmplxModel":
        from dwnb.body.smplx_model import SmplxModel

        return SmplxModel
    raise AttributeError(name)
