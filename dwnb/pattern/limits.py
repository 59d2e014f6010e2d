"""The largest sewing pattern dwnb accepts: the limits that keep a malformed or
hostile pattern file from eating the user's memory or time.

Each is checked as early as it can be (the file's size before it is read, its
nesting once parsed, counts before panels are built, geometry in validation)
and gives a PatternError naming the value and the limit. The shipped patterns
sit far below every one of them (the largest: 48 kB, 12 panels, 21 edges on a
panel, 57 stitches, panels at most 103 cm from their origin, outlines at most
430 cm long). docs/reliability.md ("Limits") lists these with the image and
mesh limits (dwnb.image, dwnb.mesh.garment).
"""
from __future__ import annotations

__all__ = ["MAX_PATTERN_BYTES", "MAX_JSON_DEPTH", "MAX_PANELS", "MAX_EDGES_PER_PANEL", "MAX_VERTICES_PER_PANEL",
           "MAX_STITCHES", "MAX_NAME_CHARS", "MAX_COORDINATE_CM", "MAX_OUTLINE_CM", "MAX_PDF_PAGES", "json_depth",
           "size_text"]

MAX_PATTERN_BYTES = 16 * 1024 * 1024  # a pattern file: 16 MiB (the shipped ones are under 50 kB)
MAX_JSON_DEPTH = 64                   # nested objects and lists (the shipped files: 10)
MAX_PANELS = 128                      # panels in one pattern
MAX_EDGES_PER_PANEL = 256             # edges in one panel's outline
MAX_VERTICES_PER_PANEL = 256          # vertices listed by one panel
MAX_STITCHES = 4096                   # stitches in one pattern
MAX_NAME_CHARS = 256                  # a panel's name or label, an edge's label
MAX_COORDINATE_CM = 100_000.0         # |x|, |y| of a vertex, |translation|, a circle's radius: 1 km
MAX_OUTLINE_CM = 10_000.0             # one panel's outline length: 100 m
# Pages of a tiled 1:1 PDF (dwnb.pattern.export_pdf): 500 A4 pages cover 26 m^2 of
# paper and take about a minute; the shipped patterns need at most 210. Panels within
# the limits above can still lay out over hundreds of square metres.
MAX_PDF_PAGES = 500


def size_text(n_bytes: int) -> str:
    """A byte count for a message: '80 MiB', '300 kB', '12 bytes'."""
    if n_bytes >= 1024 * 1024:
        return f"{n_bytes / (1024 * 1024):.3g} MiB"
    if n_bytes >= 1024:
        return f"{n_bytes / 1024:.3g} kB"
    return f"{n_bytes} bytes"


def json_depth(data: object, stop: int = MAX_JSON_DEPTH) -> int:
    """How deeply ``data`` nests lists and dicts (a scalar is 0, ``[]`` is 1), counted
    without recursion; the count stops once it passes ``stop``."""
    deepest = 0
    stack: list[tuple[object, int]] = [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            children: list = list(value.values())
        elif isinstance(value, list):
            children = value
        else:
            continue
        depth += 1
        deepest = max(deepest, depth)
        if deepest > stop:
            return deepest
        stack.extend((c, depth) for c in children if isinstance(c, (dict, list)))
    return deepest
