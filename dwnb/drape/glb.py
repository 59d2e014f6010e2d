"""An animated glTF 2.0 binary (GLB) of meshes that move vertex by vertex, written with
NumPy and struct alone.

Each frame is one node whose mesh has one primitive per animated mesh (the frame's
vertex positions and normals, the faces shared by every frame); an animation toggles
the nodes' visibility by their scale (STEP interpolation: frame k's node has scale 1
from its time until the next frame's, 0 otherwise), which three.js's GLTFLoader and
Blender play and trimesh loads as a scene of every frame. Node 0 alone has scale 1 at
rest, so a viewer without animation shows the first frame. Morph targets would do the
same with one mesh, but players limit how many targets they blend at once.

Layout of the binary chunk: the face indices of each mesh (uint32), then per frame
and mesh the positions and normals (float32), then the animation's times and scales.
"""
from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["AnimatedMesh", "read_animated_glb", "vertex_normals", "write_animated_glb"]

_FLOAT, _UINT32 = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963


@dataclass(frozen=True)
class AnimatedMesh:
    """One mesh of the animation.

    name        shown in viewers ("garment", "body")
    faces       (#F, 3) int vertex ids, the same in every frame
    frames      (#frames, #V, 3) float vertex positions, metres
    colour      (r, g, b, a) linear base colour in [0, 1]
    double_sided  render both sides (an open cloth surface is seen from inside)
    """

    name: str
    faces: np.ndarray
    frames: np.ndarray
    colour: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    double_sided: bool = False


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(#V, 3) unit area-weighted vertex normals of (#V, 3) vertices and (#F, 3) faces
    (a vertex in no face gets +y)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    n_face = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])  # (#F, 3), length 2 x area
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, f[:, k], n_face)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.where(length > 0, n / np.maximum(length, 1e-300), [0.0, 1.0, 0.0])


class _Buffer:
    """The binary chunk and its buffer views and accessors, as they are appended."""

    def __init__(self) -> None:
        self.chunks: list[bytes] = []
        self.size = 0
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, array: np.ndarray, kind: str, target: int | None = None, bounds: bool = False) -> int:
        """Appends ``array`` (float32 or uint32, rows of one element each) as a buffer view
        and an accessor of glTF type ``kind``; returns the accessor's index."""
        data = np.ascontiguousarray(array)
        component = _FLOAT if data.dtype == np.float32 else _UINT32
        raw = data.tobytes()
        view: dict = {"buffer": 0, "byteOffset": self.size, "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.chunks.append(raw + b"\0" * (-len(raw) % 4))  # every view starts 4-byte aligned
        self.size += len(raw) + (-len(raw) % 4)
        self.views.append(view)
        accessor: dict = {"bufferView": len(self.views) - 1, "componentType": component,
                          "count": int(data.size if kind == "SCALAR" else len(data)), "type": kind}
        if bounds:
            rows = data.reshape(len(data), -1)
            accessor["min"] = [float(x) for x in rows.min(axis=0)]
            accessor["max"] = [float(x) for x in rows.max(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1


def write_animated_glb(path: str | Path, meshes: list[AnimatedMesh], times: np.ndarray) -> int:
    """Writes ``meshes`` (every one with #frames frames) as an animated GLB at ``path``,
    frame k shown from ``times[k]`` (s, increasing) on. Returns the file's size in bytes."""
    times = np.asarray(times, dtype=np.float32)
    n = len(times)
    if n < 1 or not meshes:
        raise ValueError("write_animated_glb: needs at least one frame and one mesh")
    if np.any(np.diff(times) <= 0):
        raise ValueError("write_animated_glb: times must increase")
    for m in meshes:
        if m.frames.ndim != 3 or m.frames.shape[0] != n or m.frames.shape[2] != 3:
            raise ValueError(f"write_animated_glb: mesh {m.name!r}: expected frames of shape ({n}, #V, 3), "
                             f"got {m.frames.shape}")
    buf = _Buffer()
    indices = [buf.add(np.asarray(m.faces, dtype=np.uint32).reshape(-1), "SCALAR", _ELEMENT_ARRAY_BUFFER)
               for m in meshes]
    gltf_meshes, nodes = [], []
    for k in range(n):
        primitives = []
        for i, m in enumerate(meshes):
            x = m.frames[k]
            position = buf.add(x.astype(np.float32), "VEC3", _ARRAY_BUFFER, bounds=True)
            normal = buf.add(vertex_normals(x, m.faces).astype(np.float32), "VEC3", _ARRAY_BUFFER)
            primitives.append({"attributes": {"POSITION": position, "NORMAL": normal}, "indices": indices[i],
                               "material": i, "mode": 4})
        gltf_meshes.append({"name": f"frame_{k:03d}", "primitives": primitives})
        node: dict = {"name": f"frame_{k:03d}", "mesh": k}
        if k > 0:
            node["scale"] = [0.0, 0.0, 0.0]
        nodes.append(node)
    time_accessor = buf.add(times, "SCALAR", bounds=True)
    channels, samplers = [], []
    for k in range(n):
        scale = np.zeros((n, 3), dtype=np.float32)
        scale[k] = 1.0
        samplers.append({"input": time_accessor, "output": buf.add(scale, "VEC3"), "interpolation": "STEP"})
        channels.append({"sampler": k, "target": {"node": k, "path": "scale"}})
    materials = [{"name": m.name, "doubleSided": m.double_sided,
                  "pbrMetallicRoughness": {"baseColorFactor": [float(c) for c in m.colour],
                                           "metallicFactor": 0.0, "roughnessFactor": 0.9}}
                 for m in meshes]
    gltf = {"asset": {"version": "2.0", "generator": "dwnb"}, "scene": 0,
            "scenes": [{"name": "animation", "nodes": list(range(n))}], "nodes": nodes, "meshes": gltf_meshes,
            "materials": materials, "animations": [{"name": "frames", "channels": channels, "samplers": samplers}],
            "accessors": buf.accessors, "bufferViews": buf.views, "buffers": [{"byteLength": buf.size}]}
    text = json.dumps(gltf, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary = b"".join(buf.chunks)
    total = 12 + 8 + len(text) + 8 + len(binary)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(text), b"JSON") + text)
        f.write(struct.pack("<I4s", len(binary), b"BIN\0") + binary)
    return total


def read_animated_glb(path: str | Path) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """The frames of a GLB written by ``write_animated_glb``: per frame (node, in order),
    [(vertices (#V, 3) float32, faces (#F, 3) uint32) of each mesh, in order]."""
    data = Path(path).read_bytes()
    magic, version, total = struct.unpack_from("<4sII", data)
    if magic != b"glTF" or version != 2 or total != len(data):
        raise ValueError(f"{path}: not a glTF 2.0 binary")
    length, kind = struct.unpack_from("<I4s", data, 12)
    gltf = json.loads(data[20:20 + length])
    (binary_length, _), start = struct.unpack_from("<I4s", data, 20 + length), 28 + length
    binary = data[start:start + binary_length]

    def accessor(i: int) -> np.ndarray:
        a = gltf["accessors"][i]
        view = gltf["bufferViews"][a["bufferView"]]
        dtype = np.float32 if a["componentType"] == _FLOAT else np.uint32
        width = {"SCALAR": 1, "VEC3": 3}[a["type"]]
        flat = np.frombuffer(binary, dtype, a["count"] * width, view["byteOffset"])
        return flat.reshape(-1, 3) if width == 3 else flat

    return [[(accessor(p["attributes"]["POSITION"]), accessor(p["indices"]).reshape(-1, 3))
             for p in gltf["meshes"][node["mesh"]]["primitives"]] for node in gltf["nodes"]]
