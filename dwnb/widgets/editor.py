"""PatternEditor: edit a pattern in the notebook, see it redrawn, mesh it, export it.

The edited pattern is always rebuilt from the original: the design parameters
(for a template) are applied first, then each panel's direct edits. So every
control can be changed back, and nothing accumulates rounding.

``pattern`` and ``garment`` are traits: a later view (the drape) follows the
editor with ``editor.observe(callback, names="garment")``.
"""
from __future__ import annotations

from html import escape

import ipywidgets as widgets
import traitlets

from dwnb.mesh.garment import Garment, mesh_pattern
from dwnb.pattern import Pattern, PatternError
from dwnb.pattern.templates import apply_parameters
from dwnb.widgets.export_files import export_design
from dwnb.widgets.garment_view import GarmentView
from dwnb.widgets.panel_controls import PanelControls
from dwnb.widgets.parameter_controls import ParameterControls
from dwnb.widgets.pattern_info import edges_table
from dwnb.widgets.pattern_view import PatternView
from dwnb.widgets.progress import ProgressBar

__all__ = ["PatternEditor"]

_BUILD_ERRORS = (PatternError, ValueError, ZeroDivisionError, FloatingPointError)


def _message(text: str, error: bool = False) -> str:
    colour = "#b00020" if error else "#333333"
    return f'<div class="dwnb-status" style="font-size:12px;color:{colour}">{text}</div>'


class PatternEditor(widgets.HBox):
    """Controls (panel edits, design parameters, meshing, export), the pattern
    drawing and the 3D view of its mesh.

    pattern   the pattern to start from (a NeuralTailor template gets parameter sliders)
    max_edge  initial longest triangle edge for meshing, cm
    folder    initial export folder
    mesh      mesh the starting pattern at once, so the 3D view is not empty

    Raises PatternError for a pattern that is not valid to begin with. An edit
    that makes it invalid is reported in the editor and disables Mesh.
    """

    pattern = traitlets.Instance(Pattern)
    garment = traitlets.Instance(Garment, allow_none=True)

    def __init__(self, pattern: Pattern, max_edge: float = 2.0, folder: str = "out", mesh: bool = True):
        if not isinstance(pattern, Pattern):
            raise TypeError(f"pattern: expected a dwnb.Pattern, got {type(pattern).__name__}")
        pattern.validate()
        self.original = pattern.copy()
        self.parameters = ParameterControls(self.original)
        self.panels = PanelControls(self.original)
        self.edges = widgets.HTML()
        self.drawing = PatternView(self.original, highlight=self.panels.panel.value, info=False)
        self.max_edge = widgets.BoundedFloatText(value=max_edge, min=0.2, max=50.0, step=0.1,
                                                 description="max edge cm", style={"description_width": "90px"},
                                                 layout=widgets.Layout(width="220px"))
        self.mesh_button = widgets.Button(description="Mesh", button_style="primary")
        self.mesh_button.add_class("dwnb-mesh-button")
        self.progress = ProgressBar("meshing")
        self.folder = widgets.Text(value=str(folder), description="folder", style={"description_width": "80px"},
                                   layout=widgets.Layout(width="330px"))
        self.export_button = widgets.Button(description="Export")
        self.export_button.add_class("dwnb-export-button")
        self.status = widgets.HTML()
        self.view3d: GarmentView | None = None

        sections = widgets.Accordion(children=[widgets.VBox([self.panels, self.edges]), self.parameters],
                                     titles=("panel", "design parameters"), selected_index=0)
        controls = widgets.VBox([sections, widgets.HBox([self.max_edge, self.mesh_button]), self.progress,
                                 self.folder, self.export_button, self.status],
                                layout=widgets.Layout(width="360px", min_width="360px"))
        self._right = widgets.VBox([], layout=widgets.Layout(min_width="480px"))
        super().__init__([controls, widgets.VBox([self.drawing], layout=widgets.Layout(flex="1 1 0%",
                                                                                       min_width="360px")),
                          self._right], layout=widgets.Layout(flex_flow="row wrap", width="100%"))
        self.add_class("dwnb-pattern-editor")
        self.pattern = self.original
        self.garment = None

        self.parameters.on_change(self.rebuild)
        self.panels.on_change(self.rebuild)
        self.panels.on_select(self._redraw)
        self.mesh_button.on_click(lambda _: self.mesh())
        self.export_button.on_click(lambda _: self.export())
        self.rebuild()
        if mesh:
            self.mesh()

    # -- the pattern ---------------------------------------------------------------
    def build(self) -> Pattern:
        """The pattern the controls describe: parameters applied, then each panel's edits."""
        base = apply_parameters(self.original, self.parameters.values) if self.parameters.available \
            else self.original.copy()
        self.panels.set_base(base)
        out = base.copy()
        for name, edit in self.panels.edits.items():
            if not edit.is_identity:
                out.panels[name] = edit.apply(base.panels[name])
        return out

    def rebuild(self) -> None:
        """Rebuild the pattern from the controls and redraw it; report problems."""
        try:
            pattern = self.build()
        except _BUILD_ERRORS as exc:
            self.status.value = _message(f"this edit cannot be applied: {escape(str(exc))}", error=True)
            return
        self.pattern = pattern
        self._redraw()

    def _redraw(self) -> None:
        name = self.panels.panel.value
        self.edges.value = edges_table(self.pattern, name)
        try:
            self.drawing.update(self.pattern, highlight=name)
        except _BUILD_ERRORS as exc:
            self.status.value = _message(f"cannot draw this pattern: {escape(str(exc))}", error=True)
            self.mesh_button.disabled = True
            return
        problems = self.pattern.problems()
        self.mesh_button.disabled = bool(problems)
        if problems:
            shown = "<br>".join(escape(str(p)) for p in problems[:5])
            more = f"<br>(and {len(problems) - 5} more)" if len(problems) > 5 else ""
            self.status.value = _message(f"the pattern is not valid:<br>{shown}{more}", error=True)
        elif self.stale:
            self.status.value = _message("the 3D view shows the pattern before this edit: press Mesh")
        else:
            self.status.value = _message("")

    @property
    def stale(self) -> bool:
        """True when the mesh is missing or was made from an earlier pattern."""
        return self.garment is None or self.garment.pattern is not self.pattern

    # -- meshing and export ------------------------------------------------------------
    def mesh(self) -> Garment | None:
        """Mesh the current pattern at ``max_edge`` (progress in the bar) and show it in 3D."""
        try:
            garment = mesh_pattern(self.pattern, max_edge=float(self.max_edge.value), progress=self.progress)
        except (PatternError, ValueError, RuntimeError) as exc:
            self.progress.finish("failed", failed=True)
            self.status.value = _message(f"meshing failed: {escape(str(exc))}", error=True)
            return None
        self.progress.finish(f"{garment.num_vertices} vertices, {len(garment.faces)} faces")
        if self.view3d is None:
            self.view3d = GarmentView(garment, width=480, height=420)
            self._right.children = (self.view3d,)
        else:
            self.view3d.update(garment)
        self.garment = garment
        self._redraw()
        return garment

    def export(self) -> list:
        """Write JSON, SVG, DXF and OBJ of the current design to the folder (meshing first
        when the mesh is out of date). Returns the paths written."""
        if self.stale and self.mesh() is None:
            return []
        try:
            written = export_design(self.pattern, self.garment, self.folder.value)
        except (OSError, ValueError) as exc:
            self.status.value = _message(f"export failed: {escape(str(exc))}", error=True)
            return []
        self.status.value = _message("wrote " + ", ".join(escape(str(p)) for p in written))
        return written
