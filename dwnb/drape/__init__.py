"""Draping: place a pattern around a body, free it from the body, sew and drape it."""
from .drape import DrapeConfig, DrapeError, DrapeReport, DrapeResult, drape, repose
from .layers import garment_layers
from .prepass import PrepassReport, push_out_of_body
from .waist import waist_triangles

__all__ = ["DrapeConfig", "DrapeError", "DrapeReport", "DrapeResult", "drape", "repose", "PrepassReport", "garment_layers", "push_out_of_body", "waist_triangles"]
