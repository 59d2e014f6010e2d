"""The ``draped`` worker: a sampled design draped on a random body and rendered.

For one SampleSpec it writes, beside the ``pattern`` worker's files:

- ``body.json``: the anny shape (random phenotypes) and the pose of the views;
- ``garment_tpose.obj``: the garment sewn and draped by the cloth solver on that
  body in the T-pose (the design pose of NeuralTailor templates), intersection-free;
- ``canonical.png`` / ``canonical_mask.png``: the canonical front view in the T-pose
  (``dwnb.canonical.canonical_camera``) over a plain background, the target of
  canonicalisation, and its garment mask;
- ``garment_posed.obj``: the same drape carried into a random pose of the library by
  simulation (``dwnb.drape.repose``: the body moves as a kinematic obstacle with the
  garment on it, then the cloth settles), also checked intersection-free;
- ``view_<k>.png`` / ``view_<k>_mask.png`` (k < views): that posed drape rendered
  from random viewpoints of the paper's kinds (``appearance.VIEW_KINDS``) with a
  random garment colour or texture, skin tone, underclothes, background and lights;
  the masks are the garment's pixels (255) and the person's other pixels (128).

meta.json records the cameras (K, R, t), looks, drape reports and how each image was
made. Draping is the cost; see docs/benchmarks.md ("Dataset").
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from dwnb.pattern.templates import TEMPLATE_CLASSES
from dwnb.dataset.layout import SampleSpec
from dwnb.pattern.kinds import LOWER, UPPER, kind_of_class
from dwnb.dataset.workers import pattern_worker

__all__ = ["draped_worker", "VIEW_POSES", "random_shape"]

# The pose library of the views (the paper's standing, walking, arms crossed, hands on
# hips, ... ; t_pose is the canonical view's own).
VIEW_POSES = ("a_pose", "arms_down", "walking", "arms_crossed", "hands_on_hips", "arms_forward", "arm_raised",
              "contrapposto", "stride")


def random_shape(rng: np.random.Generator):
    """A random adult anny shape: gender anywhere, age young adult to old, muscle,
    weight and proportions around the average, height anywhere in anny's range."""
    from dwnb.body import Shape

    return Shape(gender=rng.uniform(0, 1), age=rng.uniform(0.5, 0.9), muscle=rng.uniform(0.25, 0.75),
                 weight=rng.uniform(0.25, 0.75), height=rng.uniform(0.2, 0.8), proportions=rng.uniform(0.3, 0.7))


# one size up at a time when a design cannot be sewn on the sampled body (see draped_worker)
SIZE_UPS = (1.0, 1.08, 1.16)


def _fit_scale(shape, kind: str) -> float:
    """Girth of ``shape`` over the default body's where the garment hangs (bust for
    upper garments, hips for lower ones, the larger ratio for full ones), in [0.85, 1.35]."""
    from dwnb.body import measure

    m, d = measure(shape), _default_measurements()
    bust, hips = m.bust / d.bust, m.hips / d.hips
    r = bust if kind == UPPER else hips if kind == LOWER else max(bust, hips)
    return float(np.clip(r, 0.85, 1.35))


_DEFAULT_MEASUREMENTS: list = []


def _default_measurements():
    from dwnb.body import measure

    if not _DEFAULT_MEASUREMENTS:
        _DEFAULT_MEASUREMENTS.append(measure(None))
    return _DEFAULT_MEASUREMENTS[0]


def _mask_png(path: Path, object_id: np.ndarray, garment_id: int) -> None:
    from PIL import Image

    m = np.zeros(object_id.shape, np.uint8)
    m[object_id >= 0] = 128
    m[object_id == garment_id] = 255
    Image.fromarray(m, "L").save(path)


def _save_rgb(path: Path, rgb: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(rgb, "RGB").save(path)


def _camera_dict(cam) -> dict:
    return {"K": cam.K.tolist(), "R": cam.R.tolist(), "t": cam.t.tolist(), "width": cam.width,
            "height": cam.height}


def _export_draped(garment, vertices, path: Path) -> None:
    import dataclasses

    dataclasses.replace(garment, vertices=np.asarray(vertices)).export(path)


def _drape_config(s: dict, max_edge: float):
    """Dataset drapes: seams a few mm open are accepted (they do not show at these image
    sizes; meta.json keeps the gap), stitch springs 5 N/mm."""
    from dwnb.core.cloth import SolverSettings
    from dwnb.drape import DrapeConfig

    return DrapeConfig(max_edge=max_edge, max_settle_steps=int(s.get("max_settle_steps", 20)),
                       settle_speed=float(s.get("settle_speed", 0.05)),
                       pose_seconds=float(s.get("pose_seconds", 0.6)),
                       max_open_gap=float(s.get("max_open_gap", 0.006)),
                       # a pose step the solver cannot take is retried as two half steps, once
                       max_pose_split=int(s.get("max_pose_split", 1)),
                       settings=SolverSettings(spring_stiffness=float(s.get("spring_stiffness", 5000.0)),
                                               # caps in iterations, never in seconds: a sample is the same on any machine
                                               max_newton_iterations=int(s.get("max_newton_iterations", 500)),
                                               # a repose that needs more stages is given up early
                                               max_kinematic_stages=int(s.get("max_kinematic_stages", 16))))


def _sew_sized(spec: SampleSpec, folder: Path, base, base_scale: float, t_body, config, max_edge: float):
    """Sizing, as a tailor would: the design scaled by girth, its waistbands lengthened to
    close around this body's waist (fit_waistbands), and where it still cannot be sewn on
    (a part tighter than the strain limit allows: thighs, crotch), one size up at a time
    (SIZE_UPS), up to the last. The pattern that sewed is the sample's (saved over the
    sampled one). Returns the T-pose drape, its garment and the sizing record."""
    from dwnb.drape import DrapeError, drape, fit_waistbands
    from dwnb.mesh.garment import mesh_pattern

    attempts = []
    for up in SIZE_UPS:
        scale = base_scale * up
        pattern = base.scaled(scale) if abs(scale - 1) > 1e-9 else base.copy()
        pattern.name = spec.sample_id
        pattern, band_factor = fit_waistbands(pattern, t_body)
        garment = mesh_pattern(pattern, max_edge=max_edge)
        try:
            draped = drape(garment, body=t_body, pose=None, config=config)
            break
        except DrapeError as exc:
            attempts.append(f"size x{up:g}: {exc}")
            if up == SIZE_UPS[-1]:
                raise RuntimeError("drape in T-pose: " + "; ".join(attempts)) from None
    if abs(scale - 1) > 1e-9 or band_factor != 1.0:
        import json as _json

        from dwnb.pattern.export_svg import save_svg

        pattern.save(folder / "pattern.json")
        save_svg(pattern, folder / "pattern.svg")
        garment.export(folder / "garment_flat.obj")  # the flat mesh of the pattern as saved
        (folder / "garment_flat.stitches.json").write_text(_json.dumps(garment.stitches_json()) + "\n")
    sizing = {"girth_scale": round(base_scale, 5), "size_up": up, "waistband_factor": round(band_factor, 5),
              "failed_sizes": attempts}
    return draped, garment, scale, sizing


def _render_views(spec: SampleSpec, folder: Path, rng, posed, colours, look_kwargs: dict, size: int,
                  supersample: int, made_by: str) -> list[dict]:
    """spec.views random views of the posed drape over random backgrounds, with masks."""
    from dwnb.core.render import RenderMesh, render
    from dwnb.dataset.appearance import random_background, random_lights, random_view

    body = posed.body
    views = []
    for k in range(spec.views):
        cam, view_desc = random_view(rng, np.concatenate([body.vertices, posed.vertices]), size=size)
        lights, ambient, light_desc = random_lights(rng, cam)
        background, bg_desc = random_background(rng, size * supersample, size * supersample)
        res = render([RenderMesh(body.vertices, body.faces, colors=colours),
                      RenderMesh(posed.vertices, posed.faces, **look_kwargs)], cam, shading="phong",
                     lights=lights, ambient=ambient, specular=float(rng.uniform(0.02, 0.2)),
                     background=(0.5, 0.5, 0.5), supersample=supersample)
        rgb = _composite(res, background, supersample)
        _save_rgb(folder / f"view_{k}.png", rgb)
        _mask_png(folder / f"view_{k}_mask.png", res.object_id, 1)
        views.append({"image": f"view_{k}.png", "mask": f"view_{k}_mask.png", "camera": _camera_dict(cam),
                      "view": view_desc, "light": light_desc, "background": bg_desc,
                      "made_by": made_by + " rendered with dwnb.render (Embree), phong shading"})
    return views


def draped_worker(spec: SampleSpec, folder: Path) -> dict:
    from dwnb.body import make_body, named_pose
    from dwnb.canonicalise import CANONICAL_BACKGROUND, canonical_camera
    from dwnb.core.render import RenderMesh, render
    from dwnb.dataset.appearance import body_look, garment_look
    from dwnb.dataset.layout import write_json
    from dwnb.drape import DrapeError, repose
    from dwnb.pattern import Pattern

    meta = pattern_worker(spec, folder)
    s = spec.settings
    size = int(s.get("image_size", 256))
    supersample = int(s.get("supersample", 2))
    max_edge = float(s.get("max_edge", 2.0))
    rng = np.random.default_rng([spec.seed, list(TEMPLATE_CLASSES).index(spec.garment_class), spec.index, 1])
    shape = random_shape(rng)
    pose_name = str(rng.choice(VIEW_POSES))
    # The templates are sized for an average body; a design is scaled uniformly (seams
    # keep matching) by the sampled body's girth over the default body's, so that it fits
    # this body as it fits that one. The scaled pattern is the sample's pattern.
    kind = kind_of_class(spec.garment_class)
    base = Pattern.load(folder / "pattern.json")
    config = _drape_config(s, max_edge)
    t_body = make_body(shape, named_pose("t_pose"))
    times = {}
    t0 = time.perf_counter()
    draped, garment, scale, sizing = _sew_sized(spec, folder, base, _fit_scale(shape, kind), t_body, config, max_edge)
    times["drape_tpose"] = time.perf_counter() - t0
    rep = draped.report
    if rep.intersecting_pairs or not rep.on_body:
        raise RuntimeError(f"drape in T-pose: intersecting={rep.intersecting_pairs}, on_body={rep.on_body}")
    _export_draped(garment, draped.vertices, folder / "garment_tpose.obj")

    look = garment_look(rng, garment)
    look_kwargs = {k: v for k, v in look.items() if k in ("color", "uv", "texture")}
    t0 = time.perf_counter()
    # canonical view: plain background, neutral look of the body, the garment's own look
    t_colours, body_desc = body_look(rng, t_body, kind)
    cam = canonical_camera(t_body, size=size)
    bg = tuple(c / 255 for c in CANONICAL_BACKGROUND)
    res = render([RenderMesh(t_body.vertices, t_body.faces, colors=t_colours),
                  RenderMesh(draped.vertices, draped.faces, **look_kwargs)], cam, shading="phong", specular=0.05,
                 background=bg, supersample=supersample)
    _save_rgb(folder / "canonical.png", res.rgb)
    _mask_png(folder / "canonical_mask.png", res.object_id, 1)
    times["render_canonical"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    # The views' pose by simulation; where the solver cannot carry the garment there (a
    # pinch between limbs, a CCD stall), the views show the T-pose drape, and say so.
    repose_error = None
    try:
        posed = repose(draped, pose_name, config=config)
        if posed.report.intersecting_pairs:
            raise DrapeError(f"the garment intersects ({posed.report.intersecting_pairs})")
    except (DrapeError, RuntimeError) as exc:
        repose_error = f"repose to {pose_name} failed ({exc}); views show the T-pose drape"
        posed, pose_name = draped, "t_pose"
    times["repose"] = time.perf_counter() - t0
    _export_draped(garment, posed.vertices, folder / "garment_posed.obj")

    t0 = time.perf_counter()
    made_by = (f"garment_posed.obj (T-pose drape moved to {pose_name} by simulation)" if repose_error is None
               else "garment_tpose.obj (T-pose drape: " + repose_error + ")")
    # anny keeps its vertex order across poses: the T-pose look colours the posed body
    views = _render_views(spec, folder, rng, posed, t_colours, look_kwargs, size, supersample, made_by)
    times["render_views"] = time.perf_counter() - t0

    files = dict(meta["files"])
    files["pattern.json"] = ("the sampled sewing pattern sized to the body (pattern_scale, sizing), GarmentCode "
                             "JSON in cm")
    files.update({
        "body.json": "anny shape (phenotypes) and the views' pose",
        "garment_tpose.obj": "the garment sewn and draped on the body in the T-pose (metres, y up, atlas UVs)",
        "canonical.png": "canonical front view in the T-pose (dwnb.canonicalise.canonical_camera), plain background",
        "canonical_mask.png": "its mask: 255 garment, 128 the rest of the person, 0 background",
        "garment_posed.obj": f"the T-pose drape moved into {pose_name} by simulation (dwnb.drape.repose)",
    })
    for v in views:
        files[v["image"]] = "a random view of the posed drape"
        files[v["mask"]] = "its mask: 255 garment, 128 the rest of the person, 0 background"
    write_json(folder / "body.json", {"model": t_body.model, "shape": shape.to_dict(), "pose": pose_name,
                                      "height_m": round(t_body.height, 4)})
    meta.update({
        "files": files,
        "body": {"shape": shape.to_dict(), "pose": pose_name, "height_m": round(t_body.height, 4)},
        "pattern_scale": round(scale, 5),
        "sizing": sizing,
        "look": {"garment": look["description"], "body": body_desc},
        "canonical": {"image": "canonical.png", "mask": "canonical_mask.png",
                      "camera": _camera_dict(canonical_camera(t_body, size=size)),
                      "made_by": "garment_tpose.obj rendered with dwnb.render (Embree) through canonical_camera"},
        "views": views,
        "drape": {"tpose": rep.to_dict(), "posed": posed.report.to_dict(), "max_edge_cm": max_edge,
                  "repose_error": repose_error},
        "stage_seconds": {k: round(v, 3) for k, v in times.items()},
    })
    return meta


def _composite(res, background: np.ndarray, supersample: int) -> np.ndarray:
    """res.rgb (rendered over grey) with the background put behind it by the coverage alpha."""
    h, w = res.alpha.shape
    bg = background.reshape(h, supersample, w, supersample, 3).mean(axis=(1, 3)) if supersample > 1 else background
    a = res.alpha[..., None].astype(np.float64)
    fg = res.rgb.astype(np.float64) / 255
    # res.rgb = a * colour + (1 - a) * grey; recover a * colour and recomposite
    out = fg - (1 - a) * 0.5 + (1 - a) * bg
    return np.clip(np.round(out * 255), 0, 255).astype(np.uint8)
