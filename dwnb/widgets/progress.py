"""A progress bar that long calls report to: ``progress(done, total, name)``.

``mesh_pattern`` (and later the pipeline's stages) take such a callback; a
ProgressBar is one, so ``mesh_pattern(p, progress=bar)`` moves the bar in the
notebook while the call runs (each update is sent to the page as it happens).
"""
from __future__ import annotations

import ipywidgets as widgets

__all__ = ["ProgressBar"]


class ProgressBar(widgets.HBox):
    """An IntProgress with a label, hidden until the first report.

    Calling it as ``bar(done, total, name)`` shows ``name (done/total)`` and
    returns True (go on). ``finish(text)`` fills it and leaves ``text``;
    ``hide()`` takes it away.
    """

    def __init__(self, description: str = ""):
        self.bar = widgets.IntProgress(value=0, min=0, max=1, description=description,
                                       layout=widgets.Layout(width="45%"))
        self.label = widgets.Label("")
        super().__init__([self.bar, self.label])
        self.add_class("dwnb-progress")
        self.hide()

    def __call__(self, done: int, total: int, name: str = "") -> bool:
        if total < 1 or not 0 <= done <= total:
            raise ValueError(f"progress: expected 0 <= done <= total and total >= 1, got done={done}, total={total}")
        self.layout.visibility = "visible"
        self.bar.bar_style = ""
        self.bar.max = total
        self.bar.value = done
        self.label.value = f"{name} ({done}/{total})" if name else f"{done}/{total}"
        return True

    def stages(self):
        """A ``progress(stage, step, total)`` callback (the form dwnb.drape and
        Pipeline.run call) that moves this bar; steps with no total only relabel it."""
        def callback(stage: str, step: int, total: int) -> bool:
            if total >= 1 and 0 <= step <= total:
                return self(step, total, stage)
            self.label.value = stage
            return True

        return callback

    def finish(self, text: str = "done", failed: bool = False) -> None:
        self.layout.visibility = "visible"
        self.bar.value = self.bar.max
        self.bar.bar_style = "danger" if failed else "success"
        self.label.value = text

    def hide(self) -> None:
        self.layout.visibility = "hidden"
