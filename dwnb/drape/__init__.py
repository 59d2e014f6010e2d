"""Drape: place a pattern around a body, free it from the body, sew it and carry it into a pose."""
from dwnb.drape.drape import DrapeCancelled, DrapeConfig, DrapeError, drape, repose
from dwnb.drape.layers import garment_layers
from dwnb.drape.prepass import PrepassReport, push_out_of_body
from dwnb.drape.grading import FitCheck, fit_check, grade_to_fit, size_to_body
from dwnb.drape.sizing import fit_waistbands
from dwnb.drape.stage import PoseDraper
from dwnb.drape.waist import waist_triangles
from dwnb.stages import DrapeReport, DrapeResult

__all__ = ["DrapeCancelled", "DrapeConfig", "DrapeError", "DrapeReport", "DrapeResult", "FitCheck", "fit_check",
           "grade_to_fit", "size_to_body", "PoseDraper", "PrepassReport",
           "drape", "fit_waistbands", "garment_layers", "push_out_of_body", "repose", "waist_triangles"]
