"""Notebook views of dwnb objects (ipywidgets and pythreejs live here and nowhere else).

``show(obj)`` returns the view of a PipelineResult, a Pattern, a Garment, a Body
or a DrapeResult; ``PatternEditor`` edits
a pattern, meshes it and exports it; ``MeshView``, ``ImageView``, ``StageView``
and ``ProgressBar`` are the parts the stage views are built from.
"""
from .show import show, supported_types

# Each view module registers its type with ``show`` when imported.
from .garment_view import GarmentView, garment_mesh, stitch_lines
from .pattern_view import PatternView
from .result_view import BodyView, DrapeView, PipelineView

from .editor import PatternEditor
from .image_view import ImageView, image_to_png
from .mesh_data import LineData, MeshData
from .mesh_view import MeshView
from .progress import ProgressBar
from .stage_view import StageView

__all__ = ["show", "supported_types", "BodyView", "DrapeView", "PipelineView", "GarmentView", "PatternView", "PatternEditor", "ImageView", "MeshView",
           "MeshData", "LineData", "ProgressBar", "StageView", "garment_mesh", "stitch_lines", "image_to_png"]
