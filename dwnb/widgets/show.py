"""``show(obj)``: the notebook view of any dwnb object.

Each view module registers its type with ``@show.register`` next to the view
it builds (``pattern_view`` for Pattern, ``garment_view`` for Garment); a new
stage result (PipelineResult, Body, DrapeResult) gets its view the same way, in
its own module, imported by this package's ``__init__``.
"""
from __future__ import annotations

from functools import singledispatch
from typing import Any

__all__ = ["show", "supported_types"]


def supported_types() -> list[str]:
    """Names of the types ``show`` has a view for, sorted."""
    return sorted(t.__name__ for t in show.registry if t is not object)


@singledispatch
def show(obj: object, **options: Any):
    """The ipywidgets view of ``obj`` (a Pattern, a Garment, ...); display it as the
    last expression of a cell. ``options`` go to the view's constructor."""
    raise TypeError(f"show: no view for {type(obj).__name__} objects; "
                    f"supported types: {', '.join(supported_types())}")
