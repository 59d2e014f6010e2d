"""The texture stage on real photos: the whole pipeline per photo, its outputs kept, and
one picture per photo row: the photo, the textured garment(s) seen through the fitted
camera over it, the same turned to a three-quarter view, and the printable pattern with
the fabric (the flat panels as the PDF prints them).

    .venv/bin/python benchmarks/texture_real.py shrine26_navy_trousers shrine22_pinstripe_shirt \\
        --out /tmp/texture_real --figure docs/images/texture_real_photos.png
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

PHOTOS = Path(__file__).parent / "real_photos" / "images"


def _scene(result, textured: bool = True):
    from dwnb.core.render import RenderMesh

    meshes = [RenderMesh(result.body.vertices, result.body.faces, color=(0.82, 0.7, 0.6))]
    seen = set()
    for g in result.garments:
        if g.drape is None or (id(g.drape), g.drape_index) in seen:
            continue
        seen.add((id(g.drape), g.drape_index))
        garment = g.drape.garments[g.drape_index]
        V = g.drape.garment_vertices(g.drape_index)
        if textured and g.texture is not None:
            meshes.append(RenderMesh(V, garment.faces, uv=garment.atlas_uv(), texture=g.texture.image))
        else:
            meshes.append(RenderMesh(V, garment.faces, color=(0.5, 0.5, 0.55)))
    return meshes


def _views(result) -> tuple[np.ndarray, np.ndarray]:
    from dwnb.core.camera import Camera
    from dwnb.core.render import render

    meshes = _scene(result)
    h, w = result.image.shape[:2]
    over = render(meshes, result.fit.camera, w, h)
    alpha = over.alpha[..., None]
    composite = (alpha * over.rgb + (1 - alpha) * (0.35 * result.image + 0.65 * 255)).astype(np.uint8)
    V = np.concatenate([m.vertices for m in meshes[1:]]) if len(meshes) > 1 else meshes[0].vertices
    cam = Camera.framing(V, azimuth_deg=35, elevation_deg=8, width=int(w * 512 / h), height=512, margin=1.15)
    turned = render(meshes, cam, supersample=2, background=(1, 1, 1)).rgb
    return composite, turned


def _pattern_sheet(texture, pattern) -> np.ndarray:
    """The panels with their fabric laid out as the printed pattern lays them (1 px per mm)."""
    from dwnb.pattern.layout import layout_pattern
    from dwnb.image import erode_mask

    layout = layout_pattern(pattern)
    tpc = texture.texels_per_cm
    W, H = (int(np.ceil(s * tpc)) + 1 for s in layout.size)
    sheet = np.full((H, W, 3), 255, np.uint8)
    for name, placed in layout.panels.items():
        img = texture.panels.get(name)
        if img is None:
            continue
        x0, y0 = placed.to_sheet(img.origin)
        c0 = int(round(x0 * tpc))
        r0 = int(round(H - (y0 * tpc) - img.image.shape[0]))
        h, w = img.image.shape[:2]
        rs, cs = slice(max(r0, 0), min(r0 + h, H)), slice(max(c0, 0), min(c0 + w, W))
        sub = img.image[rs.start - r0:rs.stop - r0, cs.start - c0:cs.stop - c0]
        a = sub[..., 3:] / 255.0
        sheet[rs, cs] = (a * sub[..., :3] + (1 - a) * sheet[rs, cs]).astype(np.uint8)
        inside = sub[..., 3] > 0   # the outline, so that a white fabric shows on the white sheet
        edge = inside & ~erode_mask(inside)
        edge |= np.roll(edge, 1, 0) | np.roll(edge, 1, 1)
        view = sheet[rs, cs]
        view[edge] = (70, 70, 70)
    return sheet


def main(argv: list[str] | None = None) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dwnb.pipeline import Pipeline

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("photos", nargs="+", help="names in benchmarks/real_photos/images (without .jpg) or paths")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--figure", type=Path, default=None)
    args = ap.parse_args(argv)
    pipe = Pipeline.default()
    rows, summary = [], []
    for name in args.photos:
        path = Path(name) if Path(name).is_file() else PHOTOS / f"{name}.jpg"
        t0 = time.perf_counter()
        result = pipe.run(path)
        seconds = time.perf_counter() - t0
        result.save(args.out / path.stem)
        composite, turned = _views(result)
        sheets = [_pattern_sheet(g.texture, g.pattern) for g in result.garments if g.texture is not None]
        rows.append((path.stem, result.image, composite, turned, sheets))
        summary.append({"photo": path.stem, "seconds": round(seconds, 1), "errors": result.errors,
                        "garments": [{"class": g.prediction.garment_class,
                                      "texture_seen": None if g.texture is None else round(g.texture.seen_share, 3),
                                      "texture_seconds": None if g.texture is None else
                                      g.texture.stats["seconds"]["total"],
                                      "fills": None if g.texture is None else sorted(set(g.texture.fills.values()))}
                                     for g in result.garments]})
        print(json.dumps(summary[-1]), file=sys.stderr, flush=True)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    if args.figure:
        cols = 3 + max(1, max(len(r[4]) for r in rows))
        fig, axes = plt.subplots(len(rows), cols, figsize=(3.2 * cols, 3.6 * len(rows)), squeeze=False)
        for i, (stem, photo, composite, turned, sheets) in enumerate(rows):
            panels = [(photo, stem), (composite, "textured drape, photo's camera"), (turned, "three-quarter view")]
            panels += [(s, f"printable pattern {k}" if len(sheets) > 1 else "printable pattern (1:1 in the PDF)")
                       for k, s in enumerate(sheets)]
            for j in range(cols):
                ax = axes[i, j]
                ax.axis("off")
                if j < len(panels):
                    ax.imshow(panels[j][0])
                    ax.set_title(panels[j][1], fontsize=8)
        fig.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=110)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
