"""A pythreejs view of triangle meshes and line segments, with orbit controls.

The building block of every 3D view (garment, body, draped scene): give it
:class:`~dwnb.widgets.mesh_data.MeshData` and optional
:class:`~dwnb.widgets.mesh_data.LineData` and it builds the scene, lights it
from the camera (so the lit side turns with the view) and frames it. The
renderer sits in a VBox, which keeps it hidden on a Tab's other pages (a bare
pythreejs Renderer in a Tab shows on every page).

Buffers go to the browser as WebGL wants them: float32 positions, normals and
colours, uint32 indices.
"""
from __future__ import annotations

from typing import Sequence

import ipywidgets as widgets
import numpy as np
import pythreejs as three

from dwnb.widgets.mesh_data import LineData, MeshData, bounding_sphere, vertex_normals
from dwnb.widgets.view_camera import frame_sphere, look_at_quaternion

__all__ = ["MeshView", "mesh_geometry", "line_geometry"]

FOV = 35.0  # degrees, vertical: little perspective distortion on a body-sized scene


def mesh_geometry(mesh: MeshData) -> three.BufferGeometry:
    """BufferGeometry with position, normal, color (#V by 3 float32) and index (3#F uint32)."""
    assert mesh.colours is not None  # MeshData fills colours in from colour
    return three.BufferGeometry(attributes={
        "position": three.BufferAttribute(mesh.vertices.astype(np.float32), normalized=False),
        "normal": three.BufferAttribute(vertex_normals(mesh.vertices, mesh.faces).astype(np.float32),
                                        normalized=False),
        "color": three.BufferAttribute(mesh.colours.astype(np.float32), normalized=False),
        "index": three.BufferAttribute(mesh.faces.astype(np.uint32).ravel(), normalized=False),
    })


def line_geometry(lines: LineData) -> three.BufferGeometry:
    """BufferGeometry with position and color (2#S by 3 float32), two points per segment."""
    assert lines.colours is not None  # LineData fills colours in from colour
    return three.BufferGeometry(attributes={
        "position": three.BufferAttribute(lines.segments.reshape(-1, 3).astype(np.float32), normalized=False),
        "color": three.BufferAttribute(np.repeat(lines.colours, 2, axis=0).astype(np.float32), normalized=False),
    })


def _close(objects) -> None:
    """Close the widget models of replaced scene objects, so re-meshing many times
    does not pile up geometry in the kernel and the page."""
    for obj in objects:
        geometry, material = obj.geometry, obj.material
        obj.close()
        for attribute in geometry.attributes.values():
            attribute.close()
        geometry.close()
        material.close()


class MeshView(widgets.VBox):
    """Meshes and lines in a pythreejs scene, orbit controls, a framing camera.

    meshes      list of MeshData
    lines       LineData drawn on top (seams, bones), or None
    width, height  canvas size in pixels
    line_label  the checkbox that shows or hides the lines
    focus       names of the meshes the camera frames (None: all)

    ``set_content(meshes, lines, reframe)`` replaces what is drawn; ``frame()``
    puts the camera back in front of it. ``renderer``, ``camera``, ``controls``
    and ``scene`` are the pythreejs objects.
    """

    def __init__(self, meshes: Sequence[MeshData] = (), lines: LineData | None = None, width: int = 560,
                 height: int = 480, background: str = "#f4f4f4", line_label: str = "lines",
                 focus: Sequence[str] | None = None):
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
        reset = widgets.Button(description="reset view", layout=widgets.Layout(width="auto"))
        reset.on_click(lambda _: self.frame())
        self.toolbar = widgets.HBox([reset, self.show_lines])
        super().__init__([self.renderer, self.toolbar])
        self.add_class("dwnb-mesh-view")
        self.meshes: list[MeshData] = []
        self.lines: LineData | None = None
        self._line_object = None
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
        material = dict(vertexColors="VertexColors", side="DoubleSide")
        objects = [three.Mesh(mesh_geometry(m), three.MeshLambertMaterial(**material), name=m.name) for m in meshes]
        self._line_object = None
        if lines is not None and len(lines.segments):
            self._line_object = three.LineSegments(line_geometry(lines),
                                                   three.LineBasicMaterial(vertexColors="VertexColors"),
                                                   visible=self.show_lines.value)
            objects.append(self._line_object)
        self.show_lines.layout.display = None if self._line_object is not None else "none"
        old = self._content.children
        self._content.children = tuple(objects)
        _close(old)
        self.meshes, self.lines = meshes, lines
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
