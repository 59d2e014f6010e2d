"""A pythreejs view of triangle meshes and line segments, with orbit controls.

The building block of every 3D view (garment, body, draped scene): give it
:class:`~dwnb.widgets.mesh_data.MeshData` and optional
:class:`~dwnb.widgets.mesh_data.LineData` and it builds the scene, lights it
from the camera (so the lit side turns with the view) and frames it. The
renderer sits in a VBox, which keeps it hidden on a Tab's other pages (a bare
pythreejs Renderer in a Tab shows on every page).

Buffers go to the browser as WebGL wants them: float32 positions, normals,
colours and uv, uint32 indices. A textured mesh carries its texture as an RGBA
DataTexture of at most MAX_TEXTURE texels a side, and a "texture" checkbox swaps
it for the flat colours.
"""
from __future__ import annotations

from typing import Sequence

import ipywidgets as widgets
import numpy as np
import pythreejs as three

from dwnb.widgets.image_view import downscale
from dwnb.widgets.mesh_data import LineData, MeshData, bounding_sphere, vertex_normals
from dwnb.widgets.view_camera import frame_sphere, look_at_quaternion

__all__ = ["MeshView", "mesh_geometry", "line_geometry", "mesh_texture", "texture_texels", "MAX_TEXTURE"]

FOV = 35.0  # degrees, vertical: little perspective distortion on a body-sized scene
# texels a side sent to the browser: every WebGL device takes 4096, but a 4096^2 RGBA
# atlas is 64 MiB of widget state; 1024 (4 MiB) is finer than a 560 px canvas shows
MAX_TEXTURE = 1024


def mesh_geometry(mesh: MeshData) -> three.BufferGeometry:
    """BufferGeometry with position, normal, color (#V by 3 float32), index (3#F uint32)
    and, where the mesh has texture coordinates, uv (#V by 2 float32)."""
    assert mesh.colours is not None  # MeshData fills colours in from colour
    attributes = {
        "position": three.BufferAttribute(mesh.vertices.astype(np.float32), normalized=False),
        "normal": three.BufferAttribute(vertex_normals(mesh.vertices, mesh.faces).astype(np.float32),
                                        normalized=False),
        "color": three.BufferAttribute(mesh.colours.astype(np.float32), normalized=False),
        "index": three.BufferAttribute(mesh.faces.astype(np.uint32).ravel(), normalized=False),
    }
    if mesh.uv is not None:
        attributes["uv"] = three.BufferAttribute(mesh.uv.astype(np.float32), normalized=False)
    return three.BufferGeometry(attributes=attributes)


def texture_texels(texture: np.ndarray, max_side: int = MAX_TEXTURE) -> np.ndarray:
    """(h, w, 4) uint8 RGBA rows as a three.js DataTexture takes them, from ``texture``
    (H, W, 3|4) uint8 with row 0 at the top (v = 1): shrunk to at most ``max_side`` a
    side, opaque alpha added to RGB, and the rows flipped, since a DataTexture's first
    row is v = 0 (and it does not flip: flipY is off for data textures)."""
    t = downscale(np.asarray(texture, np.uint8), max_side)
    if t.shape[2] == 3:
        t = np.concatenate([t, np.full(t.shape[:2] + (1,), 255, np.uint8)], axis=2)
    return np.ascontiguousarray(t[::-1])


def mesh_texture(mesh: MeshData) -> three.DataTexture:
    """The DataTexture of a textured MeshData (see ``texture_texels``)."""
    if mesh.texture is None:
        raise ValueError(f"mesh {mesh.name!r}: has no texture")
    # Linear filters without mipmaps: an atlas is rarely a power of two, which WebGL 1
    # samples only so. The sRGB texels go through unconverted (LinearEncoding), as the
    # vertex colours do, so a texture shows the colours its image has.
    return three.DataTexture(data=texture_texels(mesh.texture), format="RGBAFormat", type="UnsignedByteType",
                             magFilter="LinearFilter", minFilter="LinearFilter")


def _materials(mesh: MeshData) -> tuple[three.MeshLambertMaterial, three.MeshLambertMaterial | None]:
    """The flat (vertex colours) material of a mesh and, if it has a texture, its textured one."""
    flat = three.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide")
    if not mesh.textured:
        return flat, None
    return flat, three.MeshLambertMaterial(map=mesh_texture(mesh), color="#ffffff", vertexColors="NoColors",
                                           side="DoubleSide")


def line_geometry(lines: LineData) -> three.BufferGeometry:
    """BufferGeometry with position and color (2#S by 3 float32), two points per segment."""
    assert lines.colours is not None  # LineData fills colours in from colour
    return three.BufferGeometry(attributes={
        "position": three.BufferAttribute(lines.segments.reshape(-1, 3).astype(np.float32), normalized=False),
        "color": three.BufferAttribute(np.repeat(lines.colours, 2, axis=0).astype(np.float32), normalized=False),
    })


def _close(objects, materials=()) -> None:
    """Close the widget models of replaced scene objects, their materials (and the
    ``materials`` not in use at the time, such as a flat one while the texture shows) and
    textures, so re-meshing many times does not pile up geometry in the kernel and the page."""
    unique: dict[int, three.Material] = {}
    for obj in objects:
        geometry = obj.geometry
        unique[id(obj.material)] = obj.material
        obj.close()
        for attribute in geometry.attributes.values():
            attribute.close()
        geometry.close()
    for material in materials:
        unique[id(material)] = material
    for material in unique.values():
        texture = getattr(material, "map", None)
        material.close()
        if texture is not None:
            texture.close()


class MeshView(widgets.VBox):
    """Meshes and lines in a pythreejs scene, orbit controls, a framing camera.

    meshes      list of MeshData
    lines       LineData drawn on top (seams, bones), or None
    width, height  canvas size in pixels
    line_label  the checkbox that shows or hides the lines
    focus       names of the meshes the camera frames (None: all)
    texture     whether textured meshes start with their texture (``show_texture``,
                the "texture" checkbox, shown only when a mesh has one) or flat colours

    ``set_content(meshes, lines, reframe)`` replaces what is drawn; ``frame()``
    puts the camera back in front of it. ``renderer``, ``camera``, ``controls``
    and ``scene`` are the pythreejs objects.
    """

    def __init__(self, meshes: Sequence[MeshData] = (), lines: LineData | None = None, width: int = 560,
                 height: int = 480, background: str = "#f4f4f4", line_label: str = "lines",
                 focus: Sequence[str] | None = None, texture: bool = True):
        self.focus = None if focus is None else tuple(focus)
        self.camera = three.PerspectiveCamera(fov=FOV, aspect=width / height, near=0.01, far=100.0, up=[0, 1, 0],
                                              children=[three.DirectionalLight(color="#ffffff", intensity=0.55,
                                                                               position=[0.5, 1.0, 0.2])])
        self._content = three.Group()
        self.scene = three.Scene(children=[self._content, self.camera,
                                           three.AmbientLight(color="#ffffff", intensity=0.6)],
                                 background=background)
        self.controls = three.OrbitControls(controlling=self.camera)
        self.renderer = three.Renderer(camera=self.camera, scene=self.scene, controls=[self.controls],
                                       width=width, height=height, antialias=True)
        self.renderer.add_class("dwnb-canvas")
        self.show_lines = widgets.Checkbox(value=True, description=line_label, indent=False,
                                           layout=widgets.Layout(width="auto"))
        self.show_lines.observe(self._toggle_lines, names="value")
        self.show_texture = widgets.Checkbox(value=texture, description="texture", indent=False,
                                             layout=widgets.Layout(width="auto", display="none"))
        self.show_texture.observe(self._toggle_texture, names="value")
        reset = widgets.Button(description="reset view", layout=widgets.Layout(width="auto"))
        reset.on_click(lambda _: self.frame())
        self.toolbar = widgets.HBox([reset, self.show_lines, self.show_texture])
        super().__init__([self.renderer, self.toolbar])
        self.add_class("dwnb-mesh-view")
        self.meshes: list[MeshData] = []
        self.lines: LineData | None = None
        self._line_object = None
        # (mesh object, flat material, textured material) of each textured mesh
        self._textured: list[tuple[three.Mesh, three.MeshLambertMaterial, three.MeshLambertMaterial]] = []
        self.set_content(meshes, lines, reframe=True)

    def set_content(self, meshes: Sequence[MeshData], lines: LineData | None = None, reframe: bool = False) -> None:
        """Draw ``meshes`` (and ``lines``) instead of what is shown; ``reframe`` moves
        the camera to fit them (otherwise the view the user orbited to stays)."""
        meshes = list(meshes)
        for i, m in enumerate(meshes):
            if not isinstance(m, MeshData):
                raise TypeError(f"meshes[{i}]: expected a MeshData, got {type(m).__name__}")
        if lines is not None and not isinstance(lines, LineData):
            raise TypeError(f"lines: expected a LineData or None, got {type(lines).__name__}")
        objects, textured = [], []
        for m in meshes:
            flat, with_texture = _materials(m)
            shown = with_texture if with_texture is not None and self.show_texture.value else flat
            objects.append(three.Mesh(mesh_geometry(m), shown, name=m.name))
            if with_texture is not None:
                textured.append((objects[-1], flat, with_texture))
        self._line_object = None
        if lines is not None and len(lines.segments):
            self._line_object = three.LineSegments(line_geometry(lines),
                                                   three.LineBasicMaterial(vertexColors="VertexColors"),
                                                   visible=self.show_lines.value)
            objects.append(self._line_object)
        self.show_lines.layout.display = None if self._line_object is not None else "none"
        self.show_texture.layout.display = None if textured else "none"
        old, old_materials = self._content.children, [m for _, a, b in self._textured for m in (a, b)]
        self._content.children = tuple(objects)
        _close(old, old_materials)
        self.meshes, self.lines, self._textured = meshes, lines, textured
        if reframe:
            self.frame()

    #: names of the meshes the camera frames (None: all of them); a DrapeView frames the
    #: garment, with the body around it partly out of view
    focus: tuple | None = None

    def frame(self) -> None:
        """Camera in front of the content (+z), slightly above and to the right, all of it
        (or the meshes named in ``focus``) in view."""
        meshes = [m for m in self.meshes if self.focus is None or m.name in self.focus] or self.meshes
        centre, radius = bounding_sphere(meshes, self.lines if self.focus is None else None)
        # The content is moved so that what is framed sits at the origin, the orbit
        # target: the browser's OrbitControls can start from its default target (0, 0, 0)
        # before the one set here arrives, which pointed the first view at the floor.
        self._content.position = tuple(float(-x) for x in centre)
        origin = np.zeros(3)
        eye, distance = frame_sphere(origin, radius, FOV, self.camera.aspect)
        self.camera.near = max(distance / 100, 1e-4)
        self.camera.far = distance * 10
        self.camera.position = tuple(float(x) for x in eye)
        self.camera.quaternion = tuple(float(x) for x in look_at_quaternion(eye, origin))
        self.controls.target = (0.0, 0.0, 0.0)

    def _toggle_lines(self, change) -> None:
        if self._line_object is not None:
            self._line_object.visible = change["new"]

    def _toggle_texture(self, change) -> None:
        # a material swap rather than a map set to None: three.js compiles a material's
        # shader once, with or without a map, and would need needsUpdate to drop it
        for obj, flat, with_texture in self._textured:
            obj.material = with_texture if change["new"] else flat
