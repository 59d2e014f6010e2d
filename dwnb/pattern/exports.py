"""One entry point for every export: the file's extension picks the format."""
from __future__ import annotations

from pathlib import Path

from dwnb.pattern.pattern import Pattern

__all__ = ["export_pattern", "EXPORT_FORMATS"]

EXPORT_FORMATS = (".svg", ".png", ".dxf", ".pdf")


def export_pattern(pattern: Pattern, path: str | Path, seam_allowance: float | None = None) -> Path:
    """Write ``pattern`` laid out flat and true to scale to ``path`` as SVG, PNG,
    DXF or PDF, chosen by the extension (case-insensitive); ``seam_allowance``
    (cm) adds the cutting line. Returns the path written.

    Raises ValueError for an unsupported extension or a bad seam allowance, and
    FileNotFoundError when the folder of ``path`` does not exist."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".svg":
        from dwnb.pattern.export_svg import save_svg

        return save_svg(pattern, path, seam_allowance=seam_allowance)
    if suffix == ".png":
        from dwnb.pattern.export_png import save_png

        return save_png(pattern, path, seam_allowance=seam_allowance)
    if suffix == ".dxf":
        from dwnb.pattern.export_dxf import save_dxf

        return save_dxf(pattern, path, seam_allowance=seam_allowance)
    if suffix == ".pdf":
        from dwnb.pattern.export_pdf import save_pdf

        return save_pdf(pattern, path, seam_allowance=seam_allowance)
    shown = repr(path.suffix) if path.suffix else "no extension"
    raise ValueError(f"{path}: cannot export to {shown}; supported extensions: {', '.join(EXPORT_FORMATS)}")
