# Generated from the built extension by nanobind's stubgen; regenerate after changing the bindings:
#   python -m nanobind.stubgen -m dwnb._core -r -O dwnb
"""
dwnb's C++ core: panel meshing (CGAL), proximity queries and rendering (Embree)
"""

from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray

from dwnb._core import cloth as cloth


def triangulate_panel(boundary: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], max_edge: float, min_angle_deg: float = 20.0, max_vertices: int = 5000000, progress: object | None = None) -> tuple:
    """
    Constrained Delaunay triangulation of one panel outline, refined without splitting its boundary.

    boundary  #B by 2 float64 C-contiguous outline points (not closed)
    returns (V #V by 2 float64, F #F by 3 int64); V[:#B] == boundary.
    Raises ValueError on bad input, RuntimeError when the vertex cap is hit or progress returns False.
    """

class ProximityScene:
    """
    Embree BVH over one or more triangle meshes; all answers in double precision.
    """

    def __init__(self, vertices: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]], faces: Sequence[Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]]) -> None:
        """
        vertices  list of #V_i by 3 float64 arrays; faces  list of #F_i by 3 int64 arrays
        """

    @property
    def num_meshes(self) -> int: ...

    def vertices(self, mesh_id: int) -> NDArray[numpy.float64]: ...

    def faces(self, mesh_id: int) -> NDArray[numpy.int64]: ...

    def edges(self, mesh_id: int) -> NDArray[numpy.int64]: ...

    def set_vertices(self, mesh_id: int, vertices: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]) -> None: ...

    def closest_points(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], max_distance: float, mesh_id: int) -> tuple:
        """returns (distances, points, face_ids, barycentrics, mesh_ids)"""

    def within_radius(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], radius: float) -> tuple:
        """returns (point_ids, mesh_ids, face_ids, distances)"""

    def first_hits(self, origins: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], directions: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], tmax: float) -> tuple:
        """returns (distances, face_ids, barycentrics, mesh_ids)"""

    def contains(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], mesh_id: int) -> NDArray[numpy.uint8]: ...

    def signed_distances(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], mesh_id: int) -> NDArray[numpy.float64]: ...

    def point_triangle_pairs(self, mesh_a: int, mesh_b: int, distance: float, exclude_rings: int) -> tuple:
        """returns (vertex_ids, face_ids, distances)"""

    def edge_edge_pairs(self, mesh_a: int, mesh_b: int, distance: float, exclude_rings: int) -> tuple:
        """returns (edge_ids_a, edge_ids_b, distances)"""

def render(vertices: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]], faces: Sequence[Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]], colors: Sequence[Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)]], uv: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)]], textures: Sequence[Annotated[NDArray[numpy.float32], dict(shape=(None, None, 3), order='C', device='cpu', writable=False)]], base_colors: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(3), order='C', device='cpu', writable=False)]], K: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], R: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], t: Annotated[NDArray[numpy.float64], dict(shape=(3), order='C', device='cpu', writable=False)], width: int, height: int, shading: str, light_directions: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], light_colors: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], ambient: float, specular: float, shininess: float, background: Annotated[NDArray[numpy.float64], dict(shape=(3), order='C', device='cpu', writable=False)], supersample: int) -> tuple:
    """
    Ray-cast render; returns (rgb, alpha, object_id, depth, normals, face_id, barycentrics). Use dwnb.render, which documents every argument.
    """
