"""One entry point for every export: the file's extension picks the format."""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from dwnb.pattern.pattern import Pattern

if TYPE_CHECKING:
    from dwnb.pattern.panel_image import PanelImage

__all__ = ["export_pattern", "EXPORT_FORMATS", "TEXTURED_FORMATS"]

EXPORT_FORMATS = (".svg", ".png", ".dxf", ".pdf")
TEXTURED_FORMATS = (".svg", ".pdf")  # the ones that can print a panel's fabric under its outline


def export_pattern(pattern: Pattern, path: str | Path, seam_allowance: float | None = None, *,
                   textures: Mapping[str, PanelImage] | None = None) -> Path:
    """Write ``pattern`` laid out flat and true to scale to ``path`` as SVG, PNG,
    DXF or PDF, chosen by the extension (case-insensitive); ``seam_allowance``
    (cm) adds the cutting line; ``textures`` (panel name ->
    :class:`~dwnb.pattern.panel_image.PanelImage`) draws those panels' fabric
    under their outlines, 1:1 (SVG and PDF only). Returns the path written.

    Raises ValueError for an unsupported extension, a bad seam allowance or bad
    textures (or any for PNG or DXF), and FileNotFoundError when the folder of
    ``path`` does not exist."""
    path = Path(path)
    suffix = path.suffix.lower()
    if textures and suffix in EXPORT_FORMATS and suffix not in TEXTURED_FORMATS:
        raise ValueError(f"{path}: textures: {suffix} cannot carry a fabric image; "
                         f"export to {' or '.join(TEXTURED_FORMATS)} for that")
    if suffix == ".svg":
        from dwnb.pattern.export_svg import save_svg

        return save_svg(pattern, path, seam_allowance=seam_allowance, textures=textures)
    if suffix == ".png":
        from dwnb.pattern.export_png import save_png

        return save_png(pattern, path, seam_allowance=seam_allowance)
    if suffix == ".dxf":
        from dwnb.pattern.export_dxf import save_dxf

        return save_dxf(pattern, path, seam_allowance=seam_allowance)
    if suffix == ".pdf":
        from dwnb.pattern.export_pdf import save_pdf

        return save_pdf(pattern, path, seam_allowance=seam_allowance, textures=textures)
    shown = repr(path.suffix) if path.suffix else "no extension"
    raise ValueError(f"{path}: cannot export to {shown}; supported extensions: {', '.join(EXPORT_FORMATS)}")
