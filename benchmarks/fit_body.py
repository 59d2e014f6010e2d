"""Body fitting on synthetic photos: fitting time and joint error, dwnb against mediapipe's world landmarks.

For each named pose and two views: pose the default anny body, render it with
the Embree renderer (dwnb.body.synthetic), estimate the pose with mediapipe and
fit the body. Joint error: the mean distance over the 17 named COCO joints
between the fitted and the true anny keypoints, both in the camera frame (the
fitted camera for the fit, the true one for the truth), after root alignment
(mid-hips) and after Procrustes alignment (rotation, scale, translation). The
peer is mediapipe's world landmarks alone (camera-aligned, hip-centred),
measured the same way. The fitting assumes its default field of view (45
degrees across the longer side); the renders use 40.

    python benchmarks/fit_body.py
"""
from __future__ import annotations

import time

import numpy as np

from dwnb import Camera, fit_body
from dwnb.body import default_model, pose_names
from dwnb.body.metrics import COCO17, procrustes_error, root_aligned_error
from dwnb.body.synthetic import synthetic_photo
from dwnb.body.estimate import COCO_FROM_MEDIAPIPE, estimate_pose

VIEWS = [(-35.0, 5.0), (25.0, 12.0)]  # (azimuth, elevation) degrees; 0 = from the front


def main() -> None:
    model = default_model()
    rows = []
    fit_body(estimate_pose(synthetic_photo(model.body(pose="a_pose"), Camera.framing(
        model.body(pose="a_pose").vertices, width=384, height=512))))  # warm-up: first-call costs out of the timings
    for p_index, pose in enumerate(pose_names()):
        body = model.body(pose=pose)
        idx = [body.keypoint_names.index(n) for n in COCO17]
        for k, (az, el) in enumerate(VIEWS):
            az = az + 7.0 * (p_index % 3)  # vary the views a little between poses
            camera = Camera.framing(body.vertices, azimuth_deg=az, elevation_deg=el, width=384, height=512)
            image = synthetic_photo(body, camera, seed=k)
            t0 = time.perf_counter()
            estimate = estimate_pose(image)
            t1 = time.perf_counter()
            fit = fit_body(estimate)
            t2 = time.perf_counter()
            truth = camera.to_camera(body.keypoints)[idx]
            ours = fit.camera.to_camera(fit.body.keypoints)[idx]
            theirs = estimate.world_landmarks[[COCO_FROM_MEDIAPIPE[n] for n in COCO17]]
            rows.append(dict(pose=pose, az=az, el=el, t_estimate=t1 - t0, t_fit=t2 - t1, iters=fit.iterations,
                             ours_root=root_aligned_error(ours, truth), ours_pa=procrustes_error(ours, truth),
                             mp_root=root_aligned_error(theirs, truth), mp_pa=procrustes_error(theirs, truth)))
            r = rows[-1]
            print(f"{pose:14s} az {az:6.1f} el {el:4.1f}  estimate {r['t_estimate']:.2f} s  fit {r['t_fit']:.2f} s "
                  f"({r['iters']} it)  root {100 * r['ours_root']:5.1f} cm (mp {100 * r['mp_root']:5.1f})  "
                  f"PA {100 * r['ours_pa']:4.1f} cm (mp {100 * r['mp_pa']:4.1f})", flush=True)
    a = {k: np.array([r[k] for r in rows]) for k in rows[0] if k not in ("pose",)}
    print(f"\n{len(rows)} photos ({len(pose_names())} poses x {len(VIEWS)} views), 384 x 512 px")
    print(f"fit time: mean {a['t_fit'].mean():.2f} s, median {np.median(a['t_fit']):.2f} s, max {a['t_fit'].max():.2f} s;"
          f" estimate {a['t_estimate'].mean():.2f} s")
    for name, key in (("root-aligned", "root"), ("Procrustes", "pa")):
        o, m = 100 * a[f"ours_{key}"], 100 * a[f"mp_{key}"]
        print(f"{name:13s} joint error: dwnb fit {o.mean():.2f} cm (median {np.median(o):.2f}, max {o.max():.2f}); "
              f"mediapipe world {m.mean():.2f} cm (median {np.median(m):.2f}, max {m.max():.2f}); "
              f"ratio dwnb / mediapipe {o.mean() / m.mean():.2f}; fit better on {int((o < m).sum())}/{len(o)}")


if __name__ == "__main__":
    main()
