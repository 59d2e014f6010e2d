"""Pattern to simulation mesh: boundary sampling, CGAL panel triangulation, seams (mirrors cpp/mesh)."""
from dwnb.mesh.garment import Garment, MeshQuality, mesh_pattern, triangle_angles
from dwnb.mesh.sampling import edge_fractions
from dwnb.mesh.topology import component_labels, face_edges, weld_map

__all__ = ["Garment", "MeshQuality", "component_labels", "edge_fractions", "face_edges", "mesh_pattern",
           "triangle_angles", "weld_map"]
