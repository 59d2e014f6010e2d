"""`dwnb dataset stats DIR`: what a dataset holds."""
from __future__ import annotations

import json
from collections import Counter, defaultdict
from pathlib import Path

from dwnb.dataset.generate import finished_samples
from dwnb.dataset.layout import read_manifest

__all__ = ["dataset_stats"]


def dataset_stats(root: str | Path) -> dict:
    """Counts per class and split, failures, design rejections, generation time."""
    root = Path(root)
    manifest = read_manifest(root)
    rows = finished_samples(root)
    by: defaultdict[str, Counter[str]] = defaultdict(Counter)
    seconds: Counter[str] = Counter()
    rejections: defaultdict[str, Counter[str]] = defaultdict(Counter)
    for r in rows:
        by[r["class"]][r["split"]] += 1
        seconds[r["class"]] += r.get("seconds", 0.0)
        meta_path = root / r["path"] / "meta.json"
        if meta_path.is_file():
            meta = json.loads(meta_path.read_text())
            rejections[r["class"]].update(meta.get("design_rejections", {}))
    failures = []
    fpath = root / "failures.jsonl"
    if fpath.is_file():
        failures = [json.loads(l) for l in fpath.read_text().splitlines() if l.strip()]
    done = {r["sample_id"] for r in rows}
    return {
        "samples": len(rows),
        "classes": {c: dict(v) for c, v in sorted(by.items())},
        "splits": dict(sum(by.values(), Counter())),
        "seconds_per_sample": {c: round(seconds[c] / max(1, sum(by[c].values())), 3) for c in sorted(by)},
        "design_rejections": {c: dict(v) for c, v in sorted(rejections.items())},
        "failures": [f for f in failures if f["sample_id"] not in done],
        "runs": manifest.get("runs", []),
    }
