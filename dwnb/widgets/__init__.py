"""Notebook views of dwnb objects (ipywidgets and pythreejs live here and nowhere else).

``show(obj)`` returns the view of a PipelineResult, a Pattern, a Garment, a Body,
a DrapeResult or a GarmentTexture; ``PatternEditor`` edits
a pattern, meshes it and exports it; ``MeshView``, ``ImageView``, ``StageView``
and ``ProgressBar`` are the parts the stage views are built from.
"""
from dwnb.widgets.show import show, supported_types

# Each view module registers its type with ``show`` when imported.
from dwnb.widgets.garment_view import GarmentView, garment_mesh, stitch_lines
from dwnb.widgets.pattern_view import PatternView
from dwnb.widgets.result_view import BodyView, DrapeView, PipelineView
from dwnb.widgets.texture_view import TextureView

from dwnb.widgets.editor import PatternEditor
from dwnb.widgets.image_view import ImageView, image_to_png
from dwnb.widgets.mesh_data import LineData, MeshData
from dwnb.widgets.mesh_view import MeshView
from dwnb.widgets.progress import ProgressBar
from dwnb.widgets.stage_view import StageView

__all__ = ["show", "supported_types", "BodyView", "DrapeView", "PipelineView", "GarmentView", "PatternView",
           "TextureView", "PatternEditor", "ImageView", "MeshView", "MeshData", "LineData", "ProgressBar", "StageView", "garment_mesh", "stitch_lines", "image_to_png"]
