"""dwnb: one photo of a dressed person to a sewing pattern and a draped 3D garment.

The public API, floor by floor (docs/architecture.md has the map):
pattern (Pattern, load_pattern), mesh (mesh_pattern, Garment), the C++ core's
wrappers (ClothSolver, ProximityScene, render, Camera), the body (make_body,
fit_body, estimate_pose), the stages' types (dwnb.stages), the stages
(OfflineCanonicaliser, drape), and the Pipeline that runs them.
"""
from dwnb._version import __version__
from dwnb.body import Body, Pose, Shape, interpolate_poses, make_body, named_pose, pose_names, shape_from_measurements
from dwnb.body.estimate import PoseEstimate, estimate_pose
from dwnb.body.fit import BodyFit, fit_body
from dwnb.canonicalise import OfflineCanonicaliser, canonical_camera
from dwnb.core.camera import Camera
from dwnb.core.cloth import (ClothMaterial, ClothSolver, SimulationResult, SolverError, SolverSettings, StepFailed,
                             StepFigures, simulate)
from dwnb.core.proximity import ClosestPoints, ProximityScene, closest_points, contains, signed_distance
from dwnb.core.render import Light, RenderMesh, RenderResult, render
from dwnb.drape import DrapeConfig, DrapeError, DrapeResult, drape, repose
from dwnb.errors import Cancelled, PipelineError
from dwnb.mesh import Garment, MeshQuality, mesh_pattern
from dwnb.pattern import Panel, Pattern, PatternError, Stitch, load_pattern, save_pattern
from dwnb.pipeline import Pipeline, PipelineResult
from dwnb.stages import CanonicalImage, GarmentResult, PatternPrediction, PredictInput, Segmentation

__all__ = [
    "__version__",
    # pattern and mesh
    "Panel", "Pattern", "PatternError", "Stitch", "load_pattern", "save_pattern", "Garment", "MeshQuality",
    "mesh_pattern",
    # the C++ core
    "Camera", "ClosestPoints", "ClothMaterial", "ClothSolver", "Light", "ProximityScene", "RenderMesh",
    "RenderResult", "SimulationResult", "SolverError", "SolverSettings", "StepFailed", "StepFigures", "closest_points",
    "contains", "render",
    "signed_distance", "simulate",
    # the body
    "Body", "BodyFit", "Pose", "PoseEstimate", "Shape", "estimate_pose", "fit_body", "interpolate_poses",
    "make_body", "named_pose", "pose_names", "shape_from_measurements",
    # stages and the pipeline
    "CanonicalImage", "GarmentResult", "OfflineCanonicaliser", "PatternPrediction", "PredictInput", "Segmentation",
    "canonical_camera", "DrapeConfig", "DrapeError", "DrapeResult", "drape", "repose",
    "Cancelled", "Pipeline", "PipelineError", "PipelineResult", "show",
]


def show(obj: object, **options: object) -> object:
    """The notebook view of ``obj`` (a PipelineResult, Pattern, Garment, Body or DrapeResult): see ``dwnb.widgets.show``.
    ipywidgets and pythreejs are imported on the first call, not with ``import dwnb``."""
    from dwnb.widgets import show as _show

    return _show(obj, **options)
