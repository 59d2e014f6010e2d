"""The 2D view of a Pattern: the drawing beside a table of its panels and stitches."""
from __future__ import annotations

import ipywidgets as widgets

from dwnb.pattern import Pattern
from dwnb.widgets.pattern_info import pattern_info
from dwnb.widgets.pattern_svg import pattern_markup
from dwnb.widgets.show import show

__all__ = ["PatternView"]


class PatternView(widgets.HBox):
    """The pattern's SVG drawing (panel names, stitched edges in matching colours,
    panels tinted as in the 3D view) and, beside it, its panels with their sizes
    and its stitches with their lengths and gather ratios.

    ``update(pattern)`` redraws it; ``svg`` and ``info`` are the two HTML widgets.
    """

    def __init__(self, pattern: Pattern, highlight: str | None = None, info: bool = True,
                 seam_allowance: float | None = None):
        self.svg = widgets.HTML(layout=widgets.Layout(flex="3 1 0%", min_width="320px"))
        self.svg.add_class("dwnb-pattern-drawing")
        self.info = widgets.HTML(layout=widgets.Layout(flex="2 1 0%", max_height="520px", overflow="auto",
                                                        display=None if info else "none"))
        self.seam_allowance = seam_allowance
        super().__init__([self.svg, self.info], layout=widgets.Layout(width="100%"))
        self.add_class("dwnb-pattern-view")
        self.pattern: Pattern | None = None
        self.update(pattern, highlight)

    def update(self, pattern: Pattern, highlight: str | None = None) -> None:
        """Redraw for ``pattern`` (``highlight``: a panel name to stress)."""
        if not isinstance(pattern, Pattern):
            raise TypeError(f"pattern: expected a dwnb.Pattern, got {type(pattern).__name__}")
        self.svg.value = pattern_markup(pattern, highlight=highlight, seam_allowance=self.seam_allowance)
        self.info.value = pattern_info(pattern)
        self.pattern = pattern


@show.register(Pattern)
def _show_pattern(pattern: Pattern, **options) -> PatternView:
    return PatternView(pattern, **options)
