"""Writing what the editor made: the pattern (JSON, SVG, DXF) and its mesh (OBJ)."""
from __future__ import annotations

import re
from pathlib import Path

from dwnb.mesh.garment import Garment
from dwnb.pattern import Pattern
from dwnb.pattern.exports import export_pattern
from dwnb.pattern import save_pattern

__all__ = ["export_design", "file_stem"]


def file_stem(name: str) -> str:
    """A file name from a pattern name: letters, digits, '-' and '_' kept, the rest '_'."""
    stem = re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_")
    return stem or "pattern"


def export_design(pattern: Pattern, garment: Garment | None, folder: str | Path,
                  seam_allowance: float | None = None) -> list[Path]:
    """Write ``pattern`` as GarmentCode JSON, SVG and DXF (true to scale, cm) and, when
    given, ``garment`` as OBJ (metres), into ``folder`` (created if missing), each
    named after the pattern. Returns the paths written."""
    if garment is not None and garment.pattern is not pattern:
        raise ValueError("garment: it was meshed from another pattern; mesh this one first")
    folder = Path(folder).expanduser()
    folder.mkdir(parents=True, exist_ok=True)
    stem = file_stem(pattern.name)
    written = [save_pattern(pattern, folder / f"{stem}.json")]
    for suffix in (".svg", ".dxf"):
        written.append(export_pattern(pattern, folder / f"{stem}{suffix}", seam_allowance=seam_allowance))
    if garment is not None:
        written.append(garment.export(folder / f"{stem}.obj"))
    return written
