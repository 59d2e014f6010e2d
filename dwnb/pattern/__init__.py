"""The sewing-pattern model: panels of edges in cm, stitches, formats, validation, exports."""
from dwnb.pattern.curves import CircleArc, CubicBezier, QuadraticBezier, Straight
from dwnb.pattern.errors import PatternError
from dwnb.pattern.export_dxf import save_dxf
from dwnb.pattern.export_pdf import save_pdf
from dwnb.pattern.export_png import save_png
from dwnb.pattern.export_svg import pattern_to_svg, save_svg
from dwnb.pattern.exports import export_pattern
from dwnb.pattern.formats import pattern_to_dict
from dwnb.pattern.layout import Layout, PlacedPanel, layout_pattern, seam_allowance_outline
from dwnb.pattern.panel import Edge, Panel, euler_xyz_to_matrix
from dwnb.pattern.panel_image import PanelImage
from dwnb.pattern.pattern import Pattern, SeamReport, load_pattern, pattern_from_dict, save_pattern
from dwnb.pattern.stitch import EdgeRef, Stitch

__all__ = [
    "CircleArc", "CubicBezier", "Edge", "EdgeRef", "Panel", "Pattern", "PatternError", "QuadraticBezier",
    "SeamReport", "Stitch", "Straight", "euler_xyz_to_matrix", "load_pattern", "pattern_from_dict",
    "pattern_to_dict", "save_pattern",
]
__all__ += [
    "Layout", "PanelImage", "PlacedPanel", "export_pattern", "layout_pattern", "pattern_to_svg", "save_dxf", "save_pdf",
    "save_png", "save_svg", "seam_allowance_outline",
]
