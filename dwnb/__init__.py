"""dwnb: one photo of a dressed person to a sewing pattern and a draped 3D garment."""

__version__ = "0.1.0"

from .garment import Garment, MeshQuality, mesh_pattern
from .pattern import Panel, Pattern, PatternError, Stitch, load_pattern, save_pattern

from .camera import Camera
from .proximity import ClosestPoints, ProximityScene, closest_points, contains, signed_distance
from .render import Light, RenderMesh, RenderResult, render
from .cloth import ClothMaterial, ClothSolver, SimulationResult, SolverSettings, StepFigures, simulate
from .body import Body, Pose, Shape, interpolate_poses, make_body, named_pose, pose_names, shape_from_measurements
from .pose import PoseEstimate, estimate_pose
from .fit import BodyFit, fit_body
from .canonical import OfflineCanonicaliser, canonical_camera
from .drape import DrapeConfig, DrapeResult, drape, repose
from .pipeline import Pipeline, PipelineError, PipelineResult


def show(obj, **options):
    """The notebook view of ``obj`` (a PipelineResult, Pattern, Garment, Body or DrapeResult): see ``dwnb.widgets.show``.
    ipywidgets and pythreejs are imported on the first call, not with ``import dwnb``."""
    from .widgets import show as _show

    return _show(obj, **options)
