"""The editor's controls for one panel: which panel, its width and height, a
vertex moved, an edge's bulge. They fill a :class:`~dwnb.widgets.edits.PanelEdit`
per panel; the editor applies them."""
from __future__ import annotations

from typing import Callable

import ipywidgets as widgets

from dwnb.pattern import Pattern
from dwnb.widgets.edits import PanelEdit, edge_bulge

__all__ = ["PanelControls"]

_NARROW = {"description_width": "80px"}


class PanelControls(widgets.VBox):
    """Panel Dropdown, width and height factors, a vertex with its (dx, dy) in cm,
    an edge with its bulge, and a reset button.

    ``edits`` maps panel name -> PanelEdit; ``base`` is the pattern they apply to
    (the design parameters' result), which the editor sets with ``set_base``.
    ``on_change(callback)`` calls ``callback()`` after an edit; a change of the
    selected panel calls ``on_select`` callbacks instead.
    """

    def __init__(self, pattern: Pattern):
        self.base = pattern
        self.edits: dict[str, PanelEdit] = {name: PanelEdit() for name in pattern.panel_order}
        self._callbacks: list[Callable[[], None]] = []
        self._select_callbacks: list[Callable[[], None]] = []
        self._quiet = False
        box = widgets.Layout(width="300px")
        self.panel = widgets.Dropdown(options=pattern.panel_order, description="panel", style=_NARROW, layout=box)
        self.width = widgets.BoundedFloatText(value=1.0, min=0.2, max=5.0, step=0.05, description="width ×",
                                              style=_NARROW, layout=box)
        self.height = widgets.BoundedFloatText(value=1.0, min=0.2, max=5.0, step=0.05, description="height ×",
                                               style=_NARROW, layout=box)
        self.vertex = widgets.Dropdown(description="vertex", style=_NARROW, layout=box)
        self.dx = widgets.FloatText(value=0.0, step=0.5, description="Δx cm", style=_NARROW, layout=box)
        self.dy = widgets.FloatText(value=0.0, step=0.5, description="Δy cm", style=_NARROW, layout=box)
        self.edge = widgets.Dropdown(description="edge", style=_NARROW, layout=box)
        self.bulge = widgets.FloatSlider(value=0.0, min=-0.5, max=0.5, step=0.01, description="bulge",
                                         continuous_update=False, readout_format=".2f", style=_NARROW, layout=box)
        reset = widgets.Button(description="reset panel", layout=widgets.Layout(width="auto"))
        reset.on_click(lambda _: self.reset_panel())
        for w, cls in ((self.panel, "panel"), (self.width, "width"), (self.height, "height"), (self.vertex, "vertex"),
                       (self.dx, "dx"), (self.dy, "dy"), (self.edge, "edge"), (self.bulge, "bulge")):
            w.add_class(f"dwnb-edit-{cls}")
        super().__init__([self.panel, self.width, self.height, self.vertex, self.dx, self.dy, self.edge,
                          self.bulge, reset])
        self.add_class("dwnb-panel-controls")
        self.panel.observe(self._panel_selected, names="value")
        self.vertex.observe(lambda _: self._load_fields(), names="value")
        self.edge.observe(lambda _: self._load_fields(), names="value")
        for w in (self.width, self.height, self.dx, self.dy, self.bulge):
            w.observe(self._field_changed, names="value")
        self._load_panel()

    # -- what the editor calls -------------------------------------------------
    def set_base(self, pattern: Pattern) -> None:
        self.base = pattern
        self._load_fields()

    def reset_panel(self) -> None:
        self.edits[self.panel.value] = PanelEdit()
        self._load_fields()
        self._notify(self._callbacks)

    def on_change(self, callback: Callable[[], None]) -> None:
        self._callbacks.append(callback)

    def on_select(self, callback: Callable[[], None]) -> None:
        self._select_callbacks.append(callback)

    # -- fields <-> the current panel's edit -----------------------------------------
    def _load_panel(self) -> None:
        """Fill the vertex and edge lists for the selected panel, then its fields."""
        panel = self.base.panels[self.panel.value]
        starts = {e.start: i for i, e in enumerate(panel.edges)}
        self._quiet = True
        try:
            self.vertex.options = [(f"{v} (start of edge {starts[v]})" if v in starts else str(v), v)
                                   for v in range(len(panel.vertices))]
            self.vertex.value = 0
            self.edge.options = [(f"{i} ({e.curve.kind})", i) for i, e in enumerate(panel.edges)]
            self.edge.value = 0
        finally:
            self._quiet = False
        self._load_fields()

    def _load_fields(self) -> None:
        if self._quiet:
            return
        edit = self.edits[self.panel.value]
        panel = self.base.panels[self.panel.value]
        self._quiet = True
        try:
            self.width.value, self.height.value = edit.width, edit.height
            self.dx.value, self.dy.value = edit.moves.get(self.vertex.value, (0.0, 0.0))
            current = edit.bulges.get(self.edge.value, edge_bulge(panel, self.edge.value))
            self.bulge.disabled = current is None
            value = 0.0 if current is None else float(current)
            # the range grows to take a bulge the pattern already has (sliders clamp their value)
            self.bulge.min, self.bulge.max = min(-0.5, value), max(0.5, value)
            self.bulge.value = value
        finally:
            self._quiet = False

    def _panel_selected(self, _change) -> None:
        self._load_panel()
        self._notify(self._select_callbacks)

    def _field_changed(self, change) -> None:
        if self._quiet:
            return
        edit = self.edits[self.panel.value]
        owner = change["owner"]
        if owner is self.width or owner is self.height:
            edit.width, edit.height = float(self.width.value), float(self.height.value)
        elif owner is self.dx or owner is self.dy:
            edit.moves[self.vertex.value] = (float(self.dx.value), float(self.dy.value))
        elif owner is self.bulge and not self.bulge.disabled:
            edit.bulges[self.edge.value] = float(self.bulge.value)
        self._notify(self._callbacks)

    @staticmethod
    def _notify(callbacks) -> None:
        for callback in callbacks:
            callback()
