"""What one worker makes for a SampleSpec. Each worker writes only inside its
sample folder and returns the sample's metadata (meta.json), which lists every
file it wrote and how it was made.

- ``pattern``: the sampled design, its drawing and its (flat, undraped) mesh.
  Enough for pattern-side learning.
- ``draped``: all of that, plus the garment draped on a random body in the T-pose,
  its canonical view, the drape moved into a random pose, and rendered views
  (``dwnb.dataset.draped``).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dwnb.mesh.garment import mesh_pattern
from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template, sample_design
from dwnb.dataset.layout import SampleSpec

__all__ = ["design_of", "pattern_worker"]


def design_of(spec: SampleSpec):
    """The sampled design of a spec, the same as ``templates.sample_designs`` draws."""
    template = load_template(spec.garment_class)
    rng = np.random.default_rng([spec.seed, list(TEMPLATE_CLASSES).index(spec.garment_class), spec.index])
    return template, sample_design(template, rng, max_tries=int(spec.settings.get("max_tries", 100)))


def pattern_worker(spec: SampleSpec, folder: Path) -> dict:
    from dwnb.pattern.export_svg import save_svg

    template, design = design_of(spec)
    design.pattern.name = spec.sample_id
    design.pattern.save(folder / "pattern.json")
    save_svg(design.pattern, folder / "pattern.svg")
    max_edge = float(spec.settings.get("max_edge", 2.0))
    garment = mesh_pattern(design.pattern, max_edge=max_edge)
    garment.export(folder / "garment_flat.obj")
    (folder / "garment_flat.stitches.json").write_text(json.dumps(garment.stitches_json()) + "\n")
    return {
        "parameters": design.values,
        "design_tries": design.tries,
        "design_rejections": dict(design.rejected),
        "files": {
            "pattern.json": "the sampled sewing pattern, GarmentCode JSON in cm",
            "pattern.svg": "its true-to-scale drawing",
            "garment_flat.obj": f"the panels meshed at max edge {max_edge} cm, placed flat as the pattern "
                                "places them (not draped), metres, y up",
            "garment_flat.stitches.json": "stitch vertex pairs of that mesh",
        },
        "mesh": {"vertices": garment.num_vertices, "faces": int(len(garment.faces)), "max_edge_cm": max_edge},
    }
