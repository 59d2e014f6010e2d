"""A torch ``Dataset`` over a generated dataset (one item per finished sample)."""
from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dwnb.pattern import load_pattern
from dwnb.dataset.generate import finished_samples

__all__ = ["PatternDataset"]

if TYPE_CHECKING:
    from torch.utils.data import Dataset as _Base
else:
    try:
        from torch.utils.data import Dataset as _Base
    except ImportError:  # pragma: no cover - torch is a core dependency once the body lands
        _Base = object


class PatternDataset(_Base):
    """Samples of one split (or all) of a dataset folder.

    Each item is a dict: ``sample_id``, ``class``, ``split``, ``pattern`` (a
    dwnb Pattern), ``meta`` (meta.json) and ``folder`` (its Path); a
    ``transform`` callable can turn it into tensors.
    """

    def __init__(self, root: str | Path, split: str | None = None, classes: Iterable[str] | None = None,
                 transform: Callable[[dict], Any] | None = None):
        if split not in (None, "train", "val", "test"):
            raise ValueError(f"split: must be 'train', 'val', 'test' or None, got {split!r}")
        self.root = Path(root)
        rows = finished_samples(self.root)
        if split:
            rows = [r for r in rows if r["split"] == split]
        if classes:
            rows = [r for r in rows if r["class"] in set(classes)]
        self.rows = sorted(rows, key=lambda r: r["sample_id"])
        self.transform = transform

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, i: int) -> dict:
        row = self.rows[i]
        folder = self.root / row["path"]
        item = {"sample_id": row["sample_id"], "class": row["class"], "split": row["split"],
                "pattern": load_pattern(folder / "pattern.json"),
                "meta": json.loads((folder / "meta.json").read_text()), "folder": folder}
        return self.transform(item) if self.transform else item
