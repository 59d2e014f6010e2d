"""`dwnb render`: render meshes (body first, then garments) from a camera that frames them."""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dwnb.core.camera import Camera
from dwnb.core.render import RenderMesh, render

# Colours for meshes that carry none: a skin tone for the first (the body), then garments.
PALETTE = [(0.87, 0.72, 0.62), (0.25, 0.45, 0.75), (0.80, 0.30, 0.30), (0.35, 0.65, 0.40), (0.85, 0.70, 0.25)]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("render", help="render meshes to an image from a camera that frames them")
    p.add_argument("meshes", type=Path, nargs="+", metavar="MESH", help="OBJ/GLB/PLY/STL files (body first)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE", help="image.png (or .jpg)")
    p.add_argument("--width", type=int, default=512, metavar="W", help="pixels (default 512)")
    p.add_argument("--height", type=int, default=512, metavar="H", help="pixels (default 512)")
    p.add_argument("--azimuth", type=float, default=0.0, metavar="DEG",
                   help="camera angle about +y; 0 looks at the front (+z) (default 0)")
    p.add_argument("--elevation", type=float, default=0.0, metavar="DEG", help="camera angle above the horizon")
    p.add_argument("--fov", type=float, default=40.0, metavar="DEG", help="vertical field of view (default 40)")
    p.add_argument("--shading", choices=["lambert", "phong"], default="lambert")
    p.add_argument("--supersample", type=int, default=2, metavar="S", help="S x S rays per pixel (default 2)")
    p.set_defaults(func=run)


def load_mesh(path: Path, index: int) -> RenderMesh:
    import trimesh

    if not path.exists():
        raise ValueError(f"MESH: {path} does not exist")
    mesh = trimesh.load(path, force="mesh", process=False)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"MESH: {path} holds no triangles")
    return RenderMesh.from_trimesh(mesh, color=PALETTE[index % len(PALETTE)])


def run(args: argparse.Namespace) -> int:
    if args.out.suffix.lower() not in (".png", ".jpg", ".jpeg"):
        raise ValueError(f"--out: unsupported image format {args.out.suffix!r} (use .png or .jpg)")
    if not args.out.parent.exists():
        raise ValueError(f"--out: folder {args.out.parent} does not exist")
    if args.width <= 0 or args.height <= 0:
        raise ValueError(f"--width/--height: expected positive sizes, got {args.width} by {args.height}")
    meshes = [load_mesh(path, i) for i, path in enumerate(args.meshes)]
    everything = np.concatenate([np.asarray(m.vertices, dtype=np.float64) for m in meshes])
    camera = Camera.framing(everything, azimuth_deg=args.azimuth, elevation_deg=args.elevation,
                            fov_y_deg=args.fov, width=args.width, height=args.height)
    result = render(meshes, camera, shading=args.shading, supersample=args.supersample)
    result.save(args.out)
    print(f"wrote {args.out} ({args.width}x{args.height}, {len(meshes)} meshes, "
          f"{int(result.mask.sum())} covered pixels)")
    return 0
