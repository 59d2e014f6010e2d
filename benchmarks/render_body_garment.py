"""Rendering a 512x512 image of a body with a garment: dwnb.render (Embree, TBB,
GIL released) against casting the same pixel-centre rays with trimesh's ray caster
(trimesh.ray.ray_triangle, the one trimesh uses without embreex), timed on every
4th row and column and scaled by 16.

The body and garment are the procedural ones of proximity_vs_trimesh.py.

    python benchmarks/render_body_garment.py [--out render.png]
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np
import trimesh

from dwnb import Camera, render
from dwnb.core.render import RenderMesh
from proximity_vs_trimesh import procedural_body, procedural_garment


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None, help="also save the image here")
    args = parser.parse_args()
    body = procedural_body()
    gV, gF = procedural_garment()
    meshes = [RenderMesh(body.vertices, body.faces, color=(0.87, 0.72, 0.62)),
              RenderMesh(gV, gF, color=(0.25, 0.45, 0.75))]
    camera = Camera.framing(np.vstack([body.vertices, gV]), azimuth_deg=20, elevation_deg=10, width=512, height=512)
    print(f"cores: {os.cpu_count()}; body {len(body.faces)} faces, garment {len(gF)} faces, 512x512")
    render(meshes, camera)  # warm-up
    for supersample in (1, 2):
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            result = render(meshes, camera, supersample=supersample)
            times.append(time.perf_counter() - t0)
        print(f"dwnb.core.render supersample {supersample}: {min(times) * 1e3:.1f} ms "
              f"(median {np.median(times) * 1e3:.1f} ms), {int(result.mask.sum())} covered pixels")
        if supersample == 1:
            t_ours, ours = min(times), result
    if args.out:
        ours.save(args.out)

    combined = trimesh.util.concatenate([trimesh.Trimesh(body.vertices, body.faces, process=False),
                                         trimesh.Trimesh(gV, gF, process=False)])
    rows, cols = np.mgrid[0:512:4, 0:512:4]
    origins, dirs = camera.pixel_rays(np.column_stack([cols.ravel() + 0.5, rows.ravel() + 0.5]))
    caster = trimesh.ray.ray_triangle.RayMeshIntersector(combined)
    caster.intersects_first(origins[:10], dirs[:10])  # builds its tree
    t0 = time.perf_counter()
    first = caster.intersects_first(origins, dirs)
    t_tm = (time.perf_counter() - t0) * 16
    agree = np.mean((first >= 0) == ours.mask[::4, ::4].ravel())
    print(f"trimesh ray_triangle, same rays, no shading: {t_tm * 1e3:.0f} ms (scaled from 1/16 of the pixels); "
          f"ratio {t_tm / t_ours:.0f}x; mask agreement {agree * 100:.2f}%")


if __name__ == "__main__":
    main()
