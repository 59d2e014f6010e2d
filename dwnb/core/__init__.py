"""Thin wrappers of the C++ core (``dwnb._core``): the cloth solver, proximity queries
(Embree), the renderer and its camera. Arrays are checked once, in dwnb.core.arrays."""
from dwnb.core.camera import Camera
from dwnb.core.cloth import ClothMaterial, ClothSolver, SimulationResult, SolverSettings, StepFigures, simulate
from dwnb.core.proximity import ClosestPoints, ProximityScene, closest_points, contains, signed_distance
from dwnb.core.render import Light, RenderMesh, RenderResult, render

__all__ = ["Camera", "ClosestPoints", "ClothMaterial", "ClothSolver", "Light", "ProximityScene", "RenderMesh",
           "RenderResult", "SimulationResult", "SolverSettings", "StepFigures", "closest_points", "contains",
           "render", "signed_distance", "simulate"]
