"""The 3D view of a Garment: its panels placed around the body, each in the tint it
has in the pattern drawing, with the stitch pairs as segments in their stitch's colour."""
from __future__ import annotations

from typing import Any

import numpy as np

from dwnb.mesh.garment import Garment
from dwnb.widgets.colours import hex_to_rgb, panel_colour, stitch_colour
from dwnb.widgets.mesh_data import LineData, MeshData
from dwnb.widgets.mesh_view import MeshView
from dwnb.widgets.show import show

__all__ = ["GarmentView", "garment_mesh", "stitch_lines"]


def garment_mesh(garment: Garment) -> MeshData:
    """The garment as one MeshData, each vertex coloured by its panel's tint."""
    palette = np.array([hex_to_rgb(panel_colour(k)) for k in range(len(garment.panel_names))])
    return MeshData(garment.vertices, garment.faces, palette[garment.vertex_panel], name=garment.pattern.name)


def stitch_lines(garment: Garment) -> LineData:
    """One segment per stitch pair (#S by 2 by 3, metres), coloured by its stitch."""
    n = len(garment.pattern.stitches)
    palette = np.array([hex_to_rgb(stitch_colour(k)) for k in range(n)]) if n else np.zeros((0, 3))
    return LineData(garment.vertices[garment.stitch_pairs], palette[garment.stitch_of_pair])


class GarmentView(MeshView):
    """A MeshView of a Garment; ``update(garment)`` redraws it, keeping the camera."""

    def __init__(self, garment: Garment, stitches: bool = True, **options: Any):
        super().__init__(line_label="stitches", **options)
        self.show_lines.value = stitches
        self.garment: Garment | None = None
        self.update(garment, reframe=True)

    def update(self, garment: Garment, reframe: bool = False) -> None:
        if not isinstance(garment, Garment):
            raise TypeError(f"garment: expected a dwnb.Garment, got {type(garment).__name__}")
        self.set_content([garment_mesh(garment)], stitch_lines(garment), reframe=reframe)
        self.garment = garment


@show.register(Garment)
def _show_garment(garment: Garment, **options) -> GarmentView:
    return GarmentView(garment, **options)
