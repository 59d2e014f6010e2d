"""`dwnb pose`: estimate the pose in a photo and fit the body to it."""
from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("pose", help="estimate the pose in a photo (mediapipe) and fit the body and camera to it")
    p.add_argument("image", type=Path, metavar="IMAGE", help="a photo of one person (PNG, JPEG, ...)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="folder for landmarks.json, overlay.png, body.obj and camera.json (created if missing)")
    p.add_argument("--fov", type=float, default=45.0, metavar="DEG",
                   help="the camera's field of view across the longer image side (default 45)")
    p.add_argument("--fit-shape", action="store_true", help="also solve for the body shape (slower)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np
    from PIL import Image

    from dwnb.body.fit import FitSettings, fit_body
    from dwnb.body.estimate import draw_landmarks, estimate_pose, load_image

    if not 5 <= args.fov <= 150:
        raise ValueError(f"--fov: expected degrees in [5, 150], got {args.fov}")
    image = load_image(args.image)
    estimate = estimate_pose(image)
    fit = fit_body(estimate, settings=FitSettings(fov_deg=args.fov, fit_shape=args.fit_shape))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "landmarks.json").write_text(json.dumps(estimate.to_dict(), indent=1))
    projected, _ = fit.camera.project(fit.body.keypoints)
    Image.fromarray(draw_landmarks(image, estimate, projected)).save(args.out / "overlay.png")
    fit.body.save(args.out / "body.obj")
    cam = fit.camera
    (args.out / "camera.json").write_text(json.dumps({
        "convention": "OpenCV: x_cam = R x_world + t; camera x right, y down, z forward; pixels from the "
                      "top-left corner; world in metres, y up, the body facing +z (see docs/camera.md)",
        "K": cam.K.tolist(), "R": cam.R.tolist(), "t": cam.t.tolist(), "width": cam.width, "height": cam.height,
    }, indent=1))
    (args.out / "fit.json").write_text(json.dumps({
        "pose": fit.body.pose.to_dict(), "shape": fit.body.shape.to_dict(), "losses": fit.losses,
        "iterations": fit.iterations, "seconds": fit.seconds}, indent=1))
    err = np.nanmedian(np.linalg.norm(projected[[fit.body.keypoint_names.index(n) for n in
                                                 ("left_shoulder", "right_shoulder", "left_hip", "right_hip")]]
                                      - estimate.landmarks[[11, 12, 23, 24]], axis=1))
    print(f"wrote landmarks.json, overlay.png, body.obj, camera.json, fit.json to {args.out} "
          f"(fit {fit.seconds:.2f} s, torso reprojection {err:.1f} px)")
    return 0
