"""The on-disk layout of a generated dataset.

    DIR/
      manifest.json                 generator version, seed, classes, views, settings
      index.jsonl                   one line per finished sample (appended as they finish)
      failures.jsonl                samples that failed every retry, with the error
      samples/<class>/<sample_id>/
        meta.json                   class, design index, seed, split, parameters, body,
                                    cameras, and how every file was made
        pattern.json                the sampled sewing pattern (GarmentCode JSON, cm)
        ...                         the stage outputs listed in meta.json["files"]
        DONE                        written last: a sample without it is redone on resume

Splits are 7:2:1 (train / val / test) by design: a sample is one design with all
its views, and its split comes from a hash of (class, design index, seed), so it
never changes as a dataset grows and no design is in two splits.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

__all__ = ["SampleSpec", "split_of", "sample_dir", "read_manifest", "write_json", "read_index", "SPLITS",
           "LAYOUT_VERSION", "view_garment_mask", "view_pose", "primary_label", "camera_of"]

# 2: outfits, several poses per design, photos as JPEG with label maps (dwnb.dataset.draped)
LAYOUT_VERSION = 2
SPLITS = (("train", 0.7), ("val", 0.2), ("test", 0.1))


@dataclass(frozen=True)
class SampleSpec:
    """What one worker makes: design ``index`` of ``garment_class`` with ``views`` images."""

    garment_class: str
    index: int
    seed: int
    views: int = 1
    settings: dict = field(default_factory=dict)

    @property
    def sample_id(self) -> str:
        return f"{self.garment_class}_{self.seed:04d}_{self.index:06d}"

    @property
    def split(self) -> str:
        return split_of(self.garment_class, self.index, self.seed)

    def to_dict(self) -> dict:
        return asdict(self)


def split_of(garment_class: str, index: int, seed: int) -> str:
    """'train', 'val' or 'test' for a design, stable under growth of the dataset."""
    digest = hashlib.sha256(f"{garment_class}/{seed}/{index}".encode()).digest()
    u = int.from_bytes(digest[:8], "big") / 2**64
    edge = 0.0
    for name, share in SPLITS:
        edge += share
        if u < edge:
            return name
    return SPLITS[-1][0]


def sample_dir(root: str | Path, spec: SampleSpec) -> Path:
    return Path(root) / "samples" / spec.garment_class / spec.sample_id


def write_json(path: str | Path, data: object) -> None:
    """Write JSON atomically (a crash never leaves half a file)."""
    path = Path(path)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    tmp.replace(path)


def read_manifest(root: str | Path) -> dict:
    path = Path(root) / "manifest.json"
    if not path.is_file():
        raise ValueError(f"{root}: not a dwnb dataset (no manifest.json)")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: malformed manifest ({exc.msg})") from None


def read_index(root: str | Path) -> list[dict]:
    """Finished samples, one dict per line of index.jsonl (a torn last line is ignored)."""
    path = Path(root) / "index.jsonl"
    if not path.is_file():
        return []
    out = []
    for line in path.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    seen, unique = set(), []
    for row in reversed(out):  # a redone sample keeps its newest line
        if row.get("sample_id") not in seen:
            seen.add(row.get("sample_id"))
            unique.append(row)
    return unique[::-1]


def primary_label(meta: dict) -> int:
    """The label-map value of the sample's own garment (the spec's class)."""
    for g in meta.get("garments", []):
        if g.get("primary"):
            return int(g["label"])
    raise ValueError(f"sample {meta.get('sample_id')}: no primary garment in meta.json")


def view_garment_mask(folder: str | Path, meta: dict, view: dict, label: int | None = None):
    """(H, W) bool mask of one garment in a view: ``label`` (default: the sample's own
    garment) in the view's label map, or, in layout-1 samples, the 255 of its mask PNG."""
    import numpy as np
    from PIL import Image

    folder = Path(folder)
    if "labels" in view:
        return np.asarray(Image.open(folder / view["labels"])) == (primary_label(meta) if label is None else label)
    return np.asarray(Image.open(folder / view["mask"])) == 255


def view_pose(meta: dict, view: dict):
    """The body Pose a view shows (a library name in layout 1, rotations in layout 2)."""
    from dwnb.body import Pose, named_pose

    if "pose" in view and isinstance(view["pose"], int):
        p = next(p for p in meta["poses"] if p["index"] == view["pose"])
        return Pose(p["rotvecs"], name=p["name"])
    return named_pose(meta["body"]["pose"])


def camera_of(d: dict):
    """The Camera a meta.json camera record ({K, R, t, width, height}) describes."""
    import numpy as np

    from dwnb.core.camera import Camera

    return Camera(np.array(d["K"]), np.array(d["R"]), np.array(d["t"]), int(d["width"]), int(d["height"]))
