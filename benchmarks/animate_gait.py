"""Gait animation figures (docs/drape.md, "Animation"): reads what `dwnb animate` wrote
and checks every frame of its animation.glb with ipctk, independently of dwnb's test.

    dwnb animate dwnb/data/patterns/neuraltailor/skirts/skirt_4_panels.json --out out/skirt
    python benchmarks/animate_gait.py out/skirt [out/pants ...] [--strip docs/images/gait_skirt.png]

Prints, per run: garment vertices, frames, seconds per frame (mean, max), Newton
iterations per frame (mean, max), half-step frames, the smallest distance, dwnb's exact
test at the end, the body's self-intersection check, and ipctk.has_intersections on the
garment and the skin at every frame (the GLB's float32 positions; the garment is the
solver's welded mesh, so faces on the two sides of a welded seam share their vertices).
With --strip, renders eight frames of the first run side by side from the left (the
picture in docs/drape.md).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def ipctk_every_frame(glb: Path) -> list[bool]:
    import ipctk

    from dwnb.drape.glb import read_animated_glb

    hits = []
    for (GV, GF), (BV, BF) in read_animated_glb(glb):
        V = np.vstack([GV, BV]).astype(np.float64)
        F = np.vstack([GF, BF + len(GV)]).astype(np.int64)
        hits.append(bool(ipctk.has_intersections(ipctk.CollisionMesh(V, ipctk.edges(F), F), V)))
    return hits


def render_strip(glb: Path, out: Path, frames: list[int]) -> None:
    from PIL import Image

    from dwnb.core.camera import Camera
    from dwnb.core.render import RenderMesh, render
    from dwnb.drape.glb import read_animated_glb

    meshes = read_animated_glb(glb)
    everything = np.concatenate([meshes[k][1][0] for k in frames]).astype(np.float64)
    camera = Camera.framing(everything, azimuth_deg=90, elevation_deg=5, fov_y_deg=30, width=600, height=1000)
    tiles = []
    for k in frames:
        (GV, GF), (BV, BF) = meshes[k]
        scene = [RenderMesh(BV.astype(np.float64), BF.astype(np.int64), color=(0.87, 0.72, 0.62)),
                 RenderMesh(GV.astype(np.float64), GF.astype(np.int64), color=(0.25, 0.45, 0.75))]
        tiles.append(np.asarray(render(scene, camera, shading="lambert", supersample=2).rgb))
    ink = np.any([np.any(t < 250, axis=2) for t in tiles], axis=0)  # crop to what any frame covers
    rows, cols = np.flatnonzero(ink.any(1)), np.flatnonzero(ink.any(0))
    strip = np.concatenate([t[max(rows[0] - 8, 0):rows[-1] + 8, max(cols[0] - 8, 0):cols[-1] + 8] for t in tiles], 1)
    image = Image.fromarray(strip)
    image = image.resize((image.width * 3 // 4, image.height * 3 // 4), Image.LANCZOS)
    image.convert("RGB").quantize(colors=96, method=Image.Quantize.MEDIANCUT).save(out, optimize=True)
    print(f"wrote {out}")


def main(argv: list[str]) -> int:
    strip = None
    if "--strip" in argv:
        i = argv.index("--strip")
        strip, argv = Path(argv[i + 1]), argv[:i] + argv[i + 2:]
    if strip is not None:
        n = len(json.loads((Path(argv[0]) / "report.json").read_text())["seconds_per_frame"])
        render_strip(Path(argv[0]) / "animation.glb", strip, [round(k * n / 8) for k in range(8)])
    for folder in map(Path, argv):
        r = json.loads((folder / "report.json").read_text())
        s = np.array(r["seconds_per_frame"])
        it = np.array(r["newton_iterations_per_frame"])
        halves = sum(1 for n in r["solver_steps_per_frame"] if n > 1)
        try:
            hits = ipctk_every_frame(folder / "animation.glb")
            ipc = f"ipctk: {sum(hits)} of {len(hits)} frames intersect" + (
                f" (first: frame {hits.index(True)})" if any(hits) else "")
        except ImportError as exc:
            ipc = f"ipctk not available ({exc})"
        print(f"{r['pattern']} at {r['max_edge_cm']} cm (x{r['scale']}): {r['garment_vertices']} vertices, "
              f"{r['simulated_frames']} frames ({'complete' if r['completed'] else 'NOT complete'}); "
              f"{s.mean():.2f} s per frame (max {s.max():.2f}); Newton iterations {it.mean():.1f} per frame "
              f"(max {it.max()}, {it.sum()} in all); {halves} frames taken as half steps; min distance "
              f"{r['min_distance'] * 1000:.3f} mm; intersecting pairs at the end {r['intersecting_pairs']}; body "
              f"self-intersection {'none' if r['body_self_intersection']['ok'] else r['body_self_intersection']} in "
              f"{r['body_self_intersection']['frames_checked']} frames; {ipc}; drape into walking "
              f"{r['drape']['wall_time']:.1f} s, cycle {r['wall_time'] - r['drape']['wall_time']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
