"""The offline canonicaliser's per-part warp against no warp, on synthetic photos.

For each pose and body shape: render anny in the pose (an ordinary front camera,
Camera.framing) with dwnb.body.synthetic, canonicalise it with
OfflineCanonicaliser, carry the photo's true "top" mask (the short-sleeved top of
body_colors, from the render's face ids) to the canonical view with warp_mask,
and compare it (IoU) with the true canonical mask: the same body in the T-pose
rendered through canonical_camera. "no warp" places the photo's mask with the
torso's similarity alone (scale, rotation, translation: the framing without the
per-part motion). Prints the table, the mean and the time per image.

    python benchmarks/canonical_warp.py [--size 384]
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def top_mask(body, camera) -> np.ndarray:
    """(H, W) bool: the pixels of `body` seen through `camera` that body_colors paints as the top."""
    from dwnb.body.synthetic import _TOP, body_colors
    from dwnb.core.render import render

    top = np.all(np.isclose(body_colors(body), _TOP), axis=1)
    top_face = top[body.faces].sum(1) >= 2
    r = render([(body.vertices, body.faces)], camera)
    return (r.face_id >= 0) & top_face[np.maximum(r.face_id, 0)]


def main() -> None:
    import cv2

    from dwnb import Camera
    from dwnb.body import Shape, default_model
    from dwnb.body.synthetic import synthetic_photo
    from dwnb.canonicalise import OfflineCanonicaliser, canonical_camera, warp_mask
    from dwnb.segment.offline import mask_iou

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=384, help="canonical image side in pixels")
    args = parser.parse_args()
    model = default_model()
    shapes = {"average": None, "tall heavy male": Shape(gender=1.0, weight=0.75, height=0.8, muscle=0.6)}
    poses = ("a_pose", "arms_down", "walking", "hands_on_hips", "contrapposto", "arms_crossed")
    canon = OfflineCanonicaliser(size=args.size)
    rows, seconds = [], []
    for shape_name, shape in shapes.items():
        t_body = model.body(shape, "t_pose")
        truth = top_mask(t_body, canonical_camera(t_body, args.size))
        for pose in poses:
            body = model.body(shape, pose)
            camera = Camera.framing(body.vertices, width=384, height=512)
            photo = synthetic_photo(body, camera)
            start = time.perf_counter()
            result = canon(photo)
            seconds.append(time.perf_counter() - start)
            source = top_mask(body, camera)
            warp = result.warp
            warped = warp_mask(source, warp)
            placed = cv2.warpAffine(source.astype(np.uint8), warp.similarity, (args.size, args.size),
                                    flags=cv2.INTER_NEAREST) > 0
            rows.append((shape_name, pose, mask_iou(warped, truth), mask_iou(placed, truth)))
    print(f"top-garment IoU against the true canonical mask ({args.size} px canonical view, 384x512 photos)\n")
    print(f"| shape | pose | warp | no warp |\n| --- | --- | --- | --- |")
    for shape_name, pose, iou_w, iou_n in rows:
        print(f"| {shape_name} | {pose} | {iou_w:.3f} | {iou_n:.3f} |")
    w, n = np.mean([r[2] for r in rows]), np.mean([r[3] for r in rows])
    print(f"| **mean** | | **{w:.3f}** | **{n:.3f}** |\n")
    print(f"warp beats no warp on {sum(r[2] > r[3] for r in rows)} of {len(rows)}; mean IoU ratio {w / n:.3f}")
    print(f"time per image (pose estimate + warp + resampling): median {np.median(seconds):.2f} s, "
          f"first {seconds[0]:.2f} s (includes the one-off calibration render)")


if __name__ == "__main__":
    main()
