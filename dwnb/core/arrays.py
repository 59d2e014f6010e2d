"""The one place arrays are checked before they cross into the C++ core.

Every wrapper in dwnb.core passes its inputs through these: the C++ side then gets
C-contiguous float64 points and int64 (or int32) indices, and bad input fails here
with a ValueError that names the parameter and its actual shape."""
from __future__ import annotations

from typing import TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    import trimesh  # only duck-typed at run time

__all__ = ["MeshLike", "as_indices", "as_mesh", "as_points", "mesh_arrays"]

MeshLike = Union[tuple, "trimesh.Trimesh"]


def as_points(array: ArrayLike, name: str, columns: int = 3) -> np.ndarray:
    """`array` as a C-contiguous float64 (n, columns) array of finite values, or a ValueError naming `name`."""
    a = np.asarray(array)
    if a.ndim != 2 or a.shape[1] != columns:
        raise ValueError(f"{name}: expected an (n, {columns}) array, got shape {a.shape}")
    if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"{name}: expected a float array, got dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        raise ValueError(f"{name}: row {int(np.argmax(bad))} is not finite (shape {a.shape})")
    return a


def as_mesh(vertices: ArrayLike, faces: ArrayLike, name: str = "") -> tuple[np.ndarray, np.ndarray]:
    """Checked float64 V and int64 F. Raises ValueError naming `name`+`vertices` or `faces` for wrong shapes
    or dtypes, an empty mesh, non-finite vertices, indices out of range or zero-area faces."""
    vname, fname = f"{name}vertices", f"{name}faces"
    V = np.asarray(vertices)
    F = np.asarray(faces)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"{vname}: expected a (n, 3) array, got shape {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3:
        raise ValueError(f"{fname}: expected a (m, 3) array, got shape {F.shape}")
    if len(V) == 0:
        raise ValueError(f"{vname}: the mesh is empty, got shape {V.shape}")
    if len(F) == 0:
        raise ValueError(f"{fname}: the mesh has no faces, got shape {F.shape}")
    if not np.issubdtype(V.dtype, np.floating):
        raise ValueError(f"{vname}: expected a float array, got dtype {V.dtype}")
    if not np.issubdtype(F.dtype, np.integer):
        raise ValueError(f"{fname}: expected an integer array (int32 or int64), got dtype {F.dtype}")
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        raise ValueError(f"{vname}: vertex {int(np.argmax(bad))} is not finite (shape {V.shape})")
    out = (F < 0) | (F >= len(V))
    if out.any():
        f = int(np.argmax(out.any(axis=1)))
        raise ValueError(f"{fname}: face {f} {F[f].tolist()} has an index out of range for {len(V)} vertices")
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    twice_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    longest = np.max([((b - a) ** 2).sum(1), ((c - b) ** 2).sum(1), ((a - c) ** 2).sum(1)], axis=0)
    degenerate = ~(twice_area > 1e-12 * longest)  # the same test as the C++ core
    if degenerate.any():
        f = int(np.argmax(degenerate))
        raise ValueError(f"{fname}: face {f} {F[f].tolist()} has zero area")
    return V, F


def mesh_arrays(mesh: MeshLike, name: str) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return as_mesh(mesh.vertices, mesh.faces, name)
    try:
        vertices, faces = mesh
    except (TypeError, ValueError):
        raise ValueError(f"{name.rstrip('.')}: expected a (vertices, faces) pair or a trimesh.Trimesh, "
                         f"got {type(mesh).__name__}") from None
    return as_mesh(vertices, faces, name)


def as_indices(array: ArrayLike, name: str, columns: int) -> np.ndarray:
    """`array` as a C-contiguous int64 index array, (n, columns) or (n,) for columns 1, or a
    ValueError naming `name` (wrong shape, not integers); the C++ core checks the range."""
    a = np.asarray(array)
    if a.size == 0:
        return np.zeros((0, columns) if columns > 1 else (0,), dtype=np.int64)
    if not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name}: expected an integer array, got dtype {a.dtype}")
    if columns > 1 and (a.ndim != 2 or a.shape[1] != columns):
        raise ValueError(f"{name}: expected an (n, {columns}) array, got shape {a.shape}")
    if columns == 1 and a.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.int64)
