"""Draping: place a pattern around a body, free it from the body, sew and drape it."""
from .drape import DrapeConfig, DrapeError, DrapeReport, DrapeResult, drape, repose
from .layers import garment_layers
from .placement import fit_waistbands
from .prepass import PrepassReport, push_out_of_body
from .waist import waist_triangles

__all__ = ["DrapeConfig", "DrapeError", "DrapeReport", "DrapeResult", "drape", "repose", "PrepassReport", "garment_layers", "fit_waistbands", "push_out_of_body", "waist_triangles"]
