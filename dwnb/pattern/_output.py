"""The one check every exporter makes on the file it is asked to write."""
from __future__ import annotations

from pathlib import Path

__all__ = ["output_path"]


def output_path(path: str | Path) -> Path:
    """``path`` as a Path whose folder exists; raise FileNotFoundError naming the
    missing folder (rather than failing half-way through an export), or
    IsADirectoryError when ``path`` is a folder."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise FileNotFoundError(f"{path}: cannot write the export, folder {parent} does not exist")
    if path.is_dir():
        raise IsADirectoryError(f"{path}: is a folder, not a file to write the export to")
    return path
