"""The texture stage: the photo's fabric baked into each garment's pattern (its
panels' own 2D frame), the unseen parts filled, written as a textured GLB, a PNG
per panel and a printable pattern (docs/texture.md).

    from dwnb.texture import PhotoTexturer
    texture = PhotoTexturer()(image, fit.camera, drape, 0, garment_mask)
"""
from dwnb.texture.atlas import Atlas, make_atlas
from dwnb.texture.bake import Observation, bake
from dwnb.texture.colour import delta_e_2000, srgb_to_lab
from dwnb.texture.fill import Filled, fill
from dwnb.texture.stage import DEFAULT_TEXELS_PER_CM, PhotoTexturer

__all__ = ["Atlas", "make_atlas", "Observation", "bake", "Filled", "fill", "PhotoTexturer", "DEFAULT_TEXELS_PER_CM",
           "delta_e_2000", "srgb_to_lab"]
