"""Sliders for a NeuralTailor template's design parameters.

One slider per parameter (two for a curve parameter with an (x, y) value),
over the parameter's range, starting at its neutral value. The values go to
:func:`dwnb.templates.apply_parameters`, which applies them to the template,
so the sliders are offered only when the pattern is a template: every
parameter at its neutral value (a pattern with values already applied would
get them twice).
"""
from __future__ import annotations

from typing import Callable

import ipywidgets as widgets

from dwnb.pattern import Pattern

__all__ = ["ParameterControls", "is_template"]

# The value at which each parameter type leaves the pattern as it is (as in dwnb.templates).
NEUTRAL = {"length": 1.0, "additive_length": 0.0, "curve": 1.0}
STEPS = 200  # slider positions across a parameter's range


def _components(spec) -> tuple[list[float], list[list[float]]]:
    """A parameter's value and range as lists with one entry per component."""
    if isinstance(spec["value"], list):
        return [float(v) for v in spec["value"]], [list(map(float, r)) for r in spec["range"]]
    return [float(spec["value"])], [list(map(float, spec["range"]))]


def is_template(pattern: Pattern) -> bool:
    """True when ``pattern`` has design parameters, all at their neutral values."""
    if not pattern.parameters:
        return False
    for spec in pattern.parameters.values():
        neutral = NEUTRAL.get(spec.get("type"))
        if neutral is None or any(v != neutral for v in _components(spec)[0]):
            return False
    return True


class ParameterControls(widgets.VBox):
    """The design-parameter sliders of ``template``.

    ``values`` is what :func:`dwnb.templates.apply_parameters` takes (name -> value,
    or [x, y]); ``on_change(callback)`` calls ``callback()`` after a slider moves;
    ``reset()`` puts every slider back to neutral. ``available`` is False (and
    a note says why) when the pattern has no parameters or is not a template.
    """

    def __init__(self, template: Pattern):
        self.template = template
        self.available = is_template(template)
        self.sliders: dict[str, list[widgets.FloatSlider]] = {}
        self._callbacks: list[Callable[[], None]] = []
        self._quiet = False
        children: list[widgets.Widget] = []
        if not template.parameters:
            children.append(widgets.HTML("<i>This pattern has no design parameters.</i>"))
        elif not self.available:
            children.append(widgets.HTML("<i>Its design parameters are already applied (not all neutral): "
                                         "load the template to edit them.</i>"))
        else:
            for name in template.parameter_order:
                values, ranges = _components(template.parameters[name])
                row = []
                for j, (value, (lo, hi)) in enumerate(zip(values, ranges)):
                    lo, hi = min(lo, value), max(hi, value)  # the neutral value may lie outside the range
                    label = name if len(values) == 1 else f"{name} {'xy'[j]}"
                    slider = widgets.FloatSlider(value=value, min=lo, max=hi, step=(hi - lo) / STEPS,
                                                 description=label, continuous_update=False, readout_format=".2f",
                                                 style={"description_width": "110px"},
                                                 layout=widgets.Layout(width="300px"))
                    slider.add_class("dwnb-parameter")
                    slider.add_class(f"dwnb-parameter-{name}")
                    slider.observe(self._changed, names="value")
                    row.append(slider)
                self.sliders[name] = row
                children += row
            reset = widgets.Button(description="neutral design", layout=widgets.Layout(width="auto"))
            reset.on_click(lambda _: self.reset())
            children.append(reset)
        super().__init__(children)
        self.add_class("dwnb-parameters")

    @property
    def values(self) -> dict:
        out = {}
        for name, row in self.sliders.items():
            v = [s.value for s in row]
            out[name] = v if isinstance(self.template.parameters[name]["value"], list) else v[0]
        return out

    def set_values(self, values: dict) -> None:
        """Move the sliders to ``values`` (name -> value or [x, y]); one change report."""
        unknown = set(values) - set(self.sliders)
        if unknown:
            raise ValueError(f"values: unknown parameters {sorted(unknown)} (sliders: {sorted(self.sliders)})")
        self._quiet = True
        try:
            for name, value in values.items():
                for slider, v in zip(self.sliders[name], value if isinstance(value, list) else [value]):
                    slider.value = float(v)
        finally:
            self._quiet = False
        self._notify()

    def reset(self) -> None:
        """Every slider back to the template's (neutral) value."""
        neutral = {}
        for name in self.sliders:
            spec = self.template.parameters[name]
            values = _components(spec)[0]
            neutral[name] = values if isinstance(spec["value"], list) else values[0]
        self.set_values(neutral)

    def on_change(self, callback: Callable[[], None]) -> None:
        self._callbacks.append(callback)

    def _changed(self, _change) -> None:
        if not self._quiet:
            self._notify()

    def _notify(self) -> None:
        for callback in self._callbacks:
            callback()
