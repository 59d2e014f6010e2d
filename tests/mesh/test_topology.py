"""Vertex components and seam welding."""
import numpy as np

from dwnb.mesh.topology import component_labels, weld_map


def test_components_and_weld():
    pairs = np.array([[4, 2], [2, 0], [5, 6]])
    labels = component_labels(7, pairs)
    assert labels.tolist() == [0, 1, 0, 2, 0, 3, 3]
    assert weld_map(7, pairs).tolist() == [0, 1, 0, 3, 0, 5, 5]
    assert component_labels(3, np.zeros((0, 2), int)).tolist() == [0, 1, 2]
