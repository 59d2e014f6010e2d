"""A ray-cast renderer for bodies and garments (Embree, multithreaded, GIL released).

`render(meshes, camera)` returns a RenderResult: shaded RGB and, per pixel, the
alpha mask, the object id (the mesh's index in `meshes`: body first, then each
garment), the depth (z_cam), the world-space normal, and the face id with its
barycentrics. Camera conventions are those of `dwnb.camera.Camera`.

Texture coordinates follow OBJ and trimesh: uv (0, 0) is the bottom-left corner
of the texture image and (1, 1) the top-right; the texture is sampled bilinearly
with texel centres at ((x + 0.5) / W, 1 - (y + 0.5) / H) for column x and row y
from the top, clamped to the edge outside [0, 1].
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import ArrayLike

from dwnb import _core
from dwnb.core.camera import Camera
from dwnb.core.arrays import as_mesh, as_points

if TYPE_CHECKING:
    import trimesh  # only duck-typed at run time

__all__ = ["RenderMesh", "Light", "RenderResult", "render", "default_lights"]


def _rgb(value, name) -> np.ndarray:
    c = np.asarray(value, dtype=np.float64)
    if c.shape != (3,) or not np.isfinite(c).all():
        raise ValueError(f"{name}: expected 3 finite RGB values, got {np.asarray(value).tolist()!r}")
    return np.ascontiguousarray(c)


def _texture(image, name) -> np.ndarray:
    """(H, W, 3) float32 in [0, 1] from uint8 or float (H, W, 3|4) or (H, W); alpha is dropped."""
    a = np.asarray(image)
    if a.ndim == 2:
        a = np.repeat(a[:, :, None], 3, axis=2)
    if a.ndim != 3 or a.shape[2] not in (3, 4) or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"{name}: expected an (H, W, 3) image, got shape {a.shape}")
    a = a[:, :, :3]
    if a.dtype == np.uint8:
        return np.ascontiguousarray(a, dtype=np.float32) / np.float32(255)
    if not np.issubdtype(a.dtype, np.floating):
        raise ValueError(f"{name}: expected uint8 or float values, got dtype {a.dtype}")
    if not np.isfinite(a).all() or a.min() < 0 or a.max() > 1:
        raise ValueError(f"{name}: float values must lie in [0, 1]")
    return np.ascontiguousarray(a, dtype=np.float32)


@dataclass(frozen=True, eq=False)
class RenderMesh:
    """One mesh to render and how it looks. The colour comes from, in order: the
    texture (sampled through uv), the per-vertex colours, `color`.

    vertices (#V, 3) metres; faces (#F, 3) int; colors (#V, 3) RGB in [0, 1] (or
    uint8, or (#V, 4) with alpha dropped); uv (#V, 2); texture (H, W, 3) uint8 or
    float in [0, 1]; color an RGB triple in [0, 1]."""

    vertices: np.ndarray
    faces: np.ndarray
    colors: np.ndarray | None = None
    uv: np.ndarray | None = None
    texture: np.ndarray | None = None
    color: tuple = (0.8, 0.8, 0.8)

    @classmethod
    def from_trimesh(cls, mesh: trimesh.Trimesh, color: tuple = (0.8, 0.8, 0.8)) -> "RenderMesh":
        """Geometry plus whatever the trimesh carries: a texture with uv (TextureVisuals)
        or vertex colours (ColorVisuals); otherwise `color`."""
        visual = getattr(mesh, "visual", None)
        if visual is None:
            return cls(mesh.vertices, mesh.faces, color=color)
        kind = getattr(visual, "kind", None)
        if kind == "texture" and getattr(visual, "uv", None) is not None:
            image = getattr(getattr(visual, "material", None), "image", None)
            if image is None:
                image = getattr(getattr(visual, "material", None), "baseColorTexture", None)
            if image is not None:
                return cls(mesh.vertices, mesh.faces, uv=visual.uv, texture=np.asarray(image.convert("RGB")),
                           color=color)
        if kind == "vertex":
            return cls(mesh.vertices, mesh.faces, colors=visual.vertex_colors, color=color)
        if kind == "face":
            # Per-face colours become per-vertex by averaging; a renderer of record would split vertices.
            fc = np.asarray(visual.face_colors, dtype=np.float64)[:, :3]
            acc = np.zeros((len(mesh.vertices), 3))
            np.add.at(acc, np.asarray(mesh.faces).ravel(), np.repeat(fc, 3, axis=0))
            cnt = np.bincount(np.asarray(mesh.faces).ravel(), minlength=len(mesh.vertices))[:, None]
            return cls(mesh.vertices, mesh.faces, colors=(acc / np.maximum(cnt, 1)) / 255.0, color=color)
        return cls(mesh.vertices, mesh.faces, color=color)


@dataclass(frozen=True)
class Light:
    """A directional light. `direction` (3,) points from the scene towards the light,
    world frame; `color` is its RGB intensity (1 = full)."""

    direction: tuple
    color: tuple = (1.0, 1.0, 1.0)


@dataclass(frozen=True, eq=False)
class RenderResult:
    """What `render` returns; images are (H, W, ...) with row 0 at the top.

    Background pixels: alpha 0, object_id -1, depth inf, normals 0, face_id -1,
    barycentrics 0. The per-pixel buffers come from the ray through each pixel's
    centre; rgb and alpha average the supersample^2 rays of the pixel."""

    rgb: np.ndarray           # (H, W, 3) uint8, composited over the background
    alpha: np.ndarray         # (H, W) float32 coverage in [0, 1]
    object_id: np.ndarray     # (H, W) int32 index into `meshes`, -1 background
    depth: np.ndarray         # (H, W) float64 z_cam in metres (not ray length)
    normals: np.ndarray       # (H, W, 3) float32 world-space unit normals, turned towards the camera
    face_id: np.ndarray       # (H, W) int32 face of mesh object_id
    barycentrics: np.ndarray  # (H, W, 3) float64 w.r.t. that face's corners
    camera: Camera

    @property
    def mask(self) -> np.ndarray:
        """(H, W) bool: pixels whose centre sees a mesh."""
        return self.object_id >= 0

    def save(self, path: str | Path) -> None:
        """Writes rgb as an image (format from the suffix, e.g. .png); .png keeps alpha as a fourth channel."""
        from PIL import Image

        path = Path(path)
        if path.suffix.lower() == ".png":
            a = np.round(np.clip(self.alpha, 0, 1) * 255).astype(np.uint8)
            Image.fromarray(np.dstack([self.rgb, a]), "RGBA").save(path)
        else:
            Image.fromarray(self.rgb, "RGB").save(path)


def default_lights(camera: Camera) -> list[Light]:
    """A key light from above-left of the camera and a dim fill from the right, both
    fixed to the camera so every view is lit from the front."""
    key_cam = np.array([-0.4, -0.6, -1.0])   # camera frame: left, up, towards the camera
    fill_cam = np.array([0.8, -0.1, -0.6])
    key, fill = (camera.R.T @ d for d in (key_cam, fill_cam))
    return [Light(tuple(key / np.linalg.norm(key)), (0.75, 0.75, 0.75)),
            Light(tuple(fill / np.linalg.norm(fill)), (0.25, 0.25, 0.25))]


def _as_render_mesh(mesh, i) -> RenderMesh:
    if isinstance(mesh, RenderMesh):
        return mesh
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return RenderMesh.from_trimesh(mesh)
    try:
        vertices, faces = mesh
    except (TypeError, ValueError):
        raise ValueError(f"meshes[{i}]: expected a RenderMesh, a trimesh.Trimesh or a (vertices, faces) pair, "
                         f"got {type(mesh).__name__}") from None
    return RenderMesh(vertices, faces)


def render(meshes: Sequence, camera: Camera, width: int | None = None, height: int | None = None, *,
           shading: str = "lambert", lights: Sequence[Light] | None = None, ambient: float = 0.25,
           specular: float = 0.3, shininess: float = 32.0, background: ArrayLike = (1.0, 1.0, 1.0),
           supersample: int = 1) -> RenderResult:
    """Ray-casts `meshes` (RenderMesh, trimesh.Trimesh or (vertices, faces) pairs;
    mesh i gets object id i) through `camera`.

    width, height: image size in pixels; default the camera's. A different size
    renders the same view (K scaled, see Camera.resized).
    shading: "lambert" (diffuse) or "phong" (diffuse plus a white highlight of weight
    `specular` and exponent `shininess`). lights: one to three Light; default
    `default_lights(camera)`. ambient: fraction of the albedo lit without lights.
    background: RGB in [0, 1] behind the meshes. supersample: s gives s x s rays per
    pixel for anti-aliased rgb and alpha.
    """
    if not isinstance(camera, Camera):
        raise ValueError(f"camera: expected a dwnb.Camera, got {type(camera).__name__}")
    w = camera.width if width is None else width
    h = camera.height if height is None else height
    for name, value in (("width", w), ("height", h)):
        if not isinstance(value, (int, np.integer)) or value <= 0:
            raise ValueError(f"{name}: expected a positive number of pixels, got {value!r}")
    if (w, h) != (camera.width, camera.height):
        camera = camera.resized(int(w), int(h))
    if isinstance(meshes, (RenderMesh,)) or hasattr(meshes, "faces"):
        meshes = [meshes]
    meshes = [_as_render_mesh(m, i) for i, m in enumerate(meshes)]
    if not meshes:
        raise ValueError("meshes: expected at least one mesh, got none")
    if shading not in ("lambert", "phong"):
        raise ValueError(f"shading: expected 'lambert' or 'phong', got {shading!r}")
    lights = default_lights(camera) if lights is None else list(lights)
    if not 1 <= len(lights) <= 3:
        raise ValueError(f"lights: expected 1 to 3 lights, got {len(lights)}")
    light_dirs = np.array([_rgb(l.direction, f"lights[{i}].direction") for i, l in enumerate(lights)])
    if (np.linalg.norm(light_dirs, axis=1) == 0).any():
        raise ValueError("lights: a direction has zero length")
    light_colors = np.array([_rgb(l.color, f"lights[{i}].color") for i, l in enumerate(lights)])
    if not isinstance(supersample, (int, np.integer)) or not 1 <= supersample <= 16:
        raise ValueError(f"supersample: expected an integer from 1 to 16, got {supersample!r}")
    for name, number in (("ambient", ambient), ("specular", specular), ("shininess", shininess)):
        if not (np.isfinite(number) and number >= 0):
            raise ValueError(f"{name}: expected a finite number >= 0, got {number!r}")

    V, F, C, UV, T, B = [], [], [], [], [], []
    for i, m in enumerate(meshes):
        v, f = as_mesh(m.vertices, m.faces, f"meshes[{i}].")
        V.append(v)
        F.append(f)
        if m.colors is not None:
            c = np.asarray(m.colors)
            if c.ndim != 2 or c.shape[0] != len(v) or c.shape[1] not in (3, 4):
                raise ValueError(f"meshes[{i}].colors: expected shape ({len(v)}, 3), got {c.shape}")
            c = c[:, :3].astype(np.float32) / (255 if c.dtype == np.uint8 else 1)
            if not np.isfinite(c).all() or c.min() < 0 or c.max() > 1:
                raise ValueError(f"meshes[{i}].colors: values must lie in [0, 1] (or be uint8)")
            C.append(np.ascontiguousarray(c, dtype=np.float32))
        else:
            C.append(np.zeros((0, 3), np.float32))
        if m.texture is not None:
            if m.uv is None:
                raise ValueError(f"meshes[{i}].uv: a texture needs per-vertex uv")
            uv = as_points(m.uv, f"meshes[{i}].uv", columns=2)
            if len(uv) != len(v):
                raise ValueError(f"meshes[{i}].uv: expected shape ({len(v)}, 2), got {uv.shape}")
            UV.append(uv)
            T.append(_texture(m.texture, f"meshes[{i}].texture"))
        else:
            UV.append(np.zeros((0, 2)))
            T.append(np.zeros((0, 0, 3), np.float32))
        B.append(_rgb(m.color, f"meshes[{i}].color"))

    rgb, alpha, object_id, depth, normals, face_id, bary = _core.render(
        V, F, C, UV, T, B, np.ascontiguousarray(camera.K), np.ascontiguousarray(camera.R),
        np.ascontiguousarray(camera.t), camera.width, camera.height, shading,
        np.ascontiguousarray(light_dirs), np.ascontiguousarray(light_colors), float(ambient), float(specular),
        float(shininess), _rgb(background, "background"), int(supersample))
    rgb8 = np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8)
    return RenderResult(rgb8, alpha, object_id, depth, normals, face_id, bary, camera)
