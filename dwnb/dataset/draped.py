"""The ``draped`` worker: a design (or an outfit around it) draped on a random body,
carried into several poses, and photographed as people photograph clothes.

For one SampleSpec it writes, beside the ``pattern`` worker's files (the spec's own
design: ``pattern.json``, ``pattern.svg``, ``garment_flat.obj``):

- ``pattern_<i>.json`` (i >= 1): the outfit's other garments' patterns (``outfits``);
- ``body.json``: the anny shape (random phenotypes) and the poses;
- ``garment_<i>_tpose.obj``: every garment sewn and draped by the cloth solver on that
  body in the T-pose (the design pose), the outer layer over the inner one,
  intersection-free by the exact test;
- ``texture_<i>.png``: garment i's fabric in its pattern's atlas UV (the UVs of its
  OBJ): the ground truth of the texture stage;
- ``canonical_<i>.png`` / ``canonical_<i>_mask.png``: garment i alone in the T-pose
  through ``dwnb.canonicalise.canonical_camera`` over the plain canonical background
  (the canonicaliser's and predictor's target) and its mask (255 garment, 128 the rest
  of the person); ``canonical.png`` / ``canonical_mask.png`` are garment 0's;
- ``pose_<k>/garments.npz``: the drape carried into pose k (``poses``: the library
  and random blends), each pose reached from the nearest pose already reached, by
  simulation (``dwnb.drape.repose``), intersection-free; meta.json says from which;
- ``pose_<k>/view_<j>.jpg`` and ``pose_<k>/view_<j>_labels.png``: V photos of each
  pose (``framing``: full body, knee-up, waist-down, crops at the chin or the mouth,
  side, back and three-quarter views, high and low angles, portrait ratios, phone-wide
  to tele lenses; ``looks``: fabrics, hair, shoes, rooms and streets, AO and bump
  shading, noise, blur and JPEG) and their label maps: 0 background, 1 the person
  (skin, hair, shoes, underclothes), 2 + i garment i.

meta.json records per garment its class, layer and label; per pose how it was made;
per view the camera, the framing and what part of the body is in frame, the COCO-17
keypoints (u, v, visibility), the look; the drape reports and the stage times.
"""
from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from dwnb.dataset.layout import SampleSpec
from dwnb.dataset.outfits import outfit_classes
from dwnb.dataset.workers import design_of, pattern_worker
from dwnb.pattern.kinds import LOWER, UPPER, kind_of_class
from dwnb.pattern import Pattern
from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template, sample_design
from dwnb.stages import DrapeResult

__all__ = ["draped_worker", "random_shape", "DEFAULTS"]

# The worker's settings and their defaults (spec.settings overrides any of them).
DEFAULTS = {
    "max_edge": 6.0,            # cm: ~650 vertices for a tee, smooth at these image sizes
    "image_size": 256,          # px, the photos' height (the width follows the aspect ratio)
    "supersample": 2,
    "poses": 4,                 # poses per design beside the T-pose drape
    "outfit_share": 0.5,
    "pose_seconds": 0.4,        # s of simulated motion from one pose to the next
    "max_settle_steps": 3,      # the photos need a garment near rest, not to 1 mm/s
    "newton_tolerance": 1e-2,   # m/s: settled to 1 cm/s (measured: 20% fewer iterations than 1e-3)
    "settle_speed": 0.05,
    "intermediate_tolerance": 1e-2,
    "spring_stiffness": 5000.0,
    "max_newton_iterations": 500,
    "max_kinematic_stages": 16,
    "max_open_gap": 0.006,
    "max_pose_split": 1,
}


def _setting(s: dict, key: str):
    return type(DEFAULTS[key])(s.get(key, DEFAULTS[key]))


def random_shape(rng: np.random.Generator):
    """A random adult anny shape: gender anywhere, age young adult to old, muscle,
    weight and proportions around the average, height anywhere in anny's range."""
    from dwnb.body import Shape

    return Shape(gender=rng.uniform(0, 1), age=rng.uniform(0.5, 0.9), muscle=rng.uniform(0.25, 0.75),
                 weight=rng.uniform(0.25, 0.75), height=rng.uniform(0.2, 0.8), proportions=rng.uniform(0.3, 0.7))


# one size up at a time when a design cannot be sewn on the sampled body (see _sew_sized)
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


def _drape_config(s: dict):
    """Dataset drapes: seams a few mm open are accepted (they do not show at these image
    sizes; meta.json keeps the gap), stitch springs 5 N/mm, short pose moves, a loose
    tolerance for the moves and a short settle (DEFAULTS)."""
    from dwnb.core.cloth import SolverSettings
    from dwnb.drape import DrapeConfig

    return DrapeConfig(max_edge=_setting(s, "max_edge"), max_settle_steps=_setting(s, "max_settle_steps"),
                       settle_speed=_setting(s, "settle_speed"), pose_seconds=_setting(s, "pose_seconds"),
                       max_open_gap=_setting(s, "max_open_gap"),
                       intermediate_tolerance=_setting(s, "intermediate_tolerance"),
                       # a pose step the solver cannot take is retried as two half steps, once
                       max_pose_split=_setting(s, "max_pose_split"),
                       settings=SolverSettings(spring_stiffness=_setting(s, "spring_stiffness"),
                                               newton_tolerance=_setting(s, "newton_tolerance"),
                                               # caps in iterations, never in seconds: a sample is the same on any machine
                                               max_newton_iterations=_setting(s, "max_newton_iterations"),
                                               # a repose that needs more stages is given up early
                                               max_kinematic_stages=_setting(s, "max_kinematic_stages")))


def _outfit_patterns(spec: SampleSpec, folder: Path, classes: list[str], primary: int) -> list[Pattern]:
    """The outfit's patterns in layer order: the spec's own design (pattern.json, as the
    pattern worker wrote it) at ``primary``, the others drawn from the spec's seed."""
    from dwnb.pattern.export_svg import save_svg

    out: list[Pattern] = []
    slot = 1
    for i, c in enumerate(classes):
        if i == primary:
            out.append(Pattern.load(folder / "pattern.json"))
            continue
        rng = np.random.default_rng([spec.seed, list(TEMPLATE_CLASSES).index(spec.garment_class), spec.index, 3, i])
        design = sample_design(load_template(c), rng, max_tries=int(spec.settings.get("max_tries", 100)))
        design.pattern.name = f"{spec.sample_id}_{c}"
        design.pattern.save(folder / f"pattern_{slot}.json")
        save_svg(design.pattern, folder / f"pattern_{slot}.svg")
        out.append(design.pattern)
        slot += 1
    return out


def _sew_sized(patterns: list[Pattern], kinds: list[str], shape, t_body, config,
               max_edge: float) -> tuple[DrapeResult, list[Pattern], list[dict], list[str]]:
    """Sizing, as a tailor would: each design scaled by girth (_fit_scale), its
    waistbands lengthened to close around this body's waist (fit_waistbands), and where
    the outfit still cannot be sewn on (a part tighter than the strain limit allows:
    thighs, crotch), one size up at a time for all its garments (SIZE_UPS). Returns the
    T-pose drape, the sized patterns and the sizing record per garment."""
    from dwnb.drape import DrapeError, drape, fit_waistbands
    from dwnb.mesh.garment import Garment, mesh_pattern

    from dwnb.drape.openings import wear_problems

    attempts = []
    base = [_fit_scale(shape, k) for k in kinds]
    for p, b in zip(patterns, base):  # refused before any simulation: it cannot go on this body
        q = fit_waistbands(p.scaled(b), t_body)[0]
        problems = wear_problems(q, t_body)
        if problems:
            raise RuntimeError(f"drape in T-pose: {p.name!r} cannot be put on the body: "
                               + "; ".join(problems))
    for up in SIZE_UPS:
        sized, bands = [], []
        for p, b in zip(patterns, base):
            q = p.scaled(b * up) if abs(b * up - 1) > 1e-9 else p.copy()
            q.name = p.name
            q, band = fit_waistbands(q, t_body)
            q.name = p.name  # the drape's garments are matched back to their patterns by name
            sized.append(q)
            bands.append(band)
        garments: list[Pattern | Garment] = [mesh_pattern(q, max_edge=max_edge) for q in sized]
        try:
            draped = drape(garments, body=t_body, pose=None, config=config)
            break
        except DrapeError as exc:
            attempts.append(f"size x{up:g}: {exc}")
            if up == SIZE_UPS[-1]:
                raise RuntimeError("drape in T-pose: " + "; ".join(attempts)) from None
    sizing = [{"girth_scale": round(b, 5), "size_up": up, "pattern_scale": round(b * up, 5),
               "waistband_factor": round(band, 5)} for b, band in zip(base, bands)]
    return draped, sized, sizing, attempts


def _reach(result: DrapeResult, pose, config, source: str) -> tuple[DrapeResult, str]:
    """``result`` carried to ``pose`` by simulation (``repose``: the body moves as a
    kinematic obstacle with the garment on it, then the cloth settles). Skinning plus a
    few settling steps was tried and measured: linear-blend skinning stretches the cloth
    past the strain limit where bones diverge (the waist), so the solver cannot start
    from it (docs/dataset.md)."""
    from dwnb.drape import DrapeError, repose

    out = repose(result, pose, config=config)
    if out.report.intersecting_pairs:
        raise DrapeError(f"the garment intersects ({out.report.intersecting_pairs} pairs)")
    return out, f"simulated from {source} ({config.pose_seconds:g} s of motion, then settled)"


def _camera_dict(cam) -> dict:
    return {"K": cam.K.tolist(), "R": cam.R.tolist(), "t": cam.t.tolist(), "width": cam.width,
            "height": cam.height}


def _export_draped(garment, vertices, path: Path) -> None:
    dataclasses.replace(garment, vertices=np.asarray(vertices)).export(path)


def _label_png(path: Path, object_id: np.ndarray, labels: np.ndarray) -> None:
    """object ids (-1 background) -> the label map: ``labels[object_id]``, 0 where background."""
    from PIL import Image

    out = np.zeros(object_id.shape, np.uint8)
    hit = object_id >= 0
    out[hit] = labels[object_id[hit]]
    Image.fromarray(out, "L").save(path)


def _mask_png(path: Path, object_id: np.ndarray, garment_id: int) -> None:
    from PIL import Image

    m = np.zeros(object_id.shape, np.uint8)
    m[object_id >= 0] = 128
    m[object_id == garment_id] = 255
    Image.fromarray(m, "L").save(path)


class _Clock:
    """Wall and CPU seconds per stage."""

    def __init__(self, wall: dict, cpu: dict):
        self.wall, self.cpu = wall, cpu

    def start(self) -> None:
        self.t, self.c = time.perf_counter(), time.process_time()

    def stop(self, stage: str) -> None:
        self.wall[stage] = time.perf_counter() - self.t
        self.cpu[stage] = time.process_time() - self.c


def _drape_stage(spec: SampleSpec, folder: Path, shape, classes: list[str], primary: int, config,
                 max_edge: float) -> dict:
    """1. The T-pose drape of the outfit (or, where its layers cannot be sewn together,
    of the spec's garment alone), its garments in the drape's layer order, the sized
    patterns saved. Returns the stage's results by name."""
    from dwnb.body import make_body, named_pose
    from dwnb.mesh.garment import mesh_pattern
    from dwnb.pattern.export_svg import save_svg

    kinds = [kind_of_class(c) for c in classes]
    patterns = _outfit_patterns(spec, folder, classes, primary)
    t_body = make_body(shape, named_pose("t_pose"))
    outfit_error = None
    try:
        draped, sized, sizing, failed_sizes = _sew_sized(patterns, kinds, shape, t_body, config, max_edge)
    except RuntimeError as exc:
        if len(classes) == 1:
            raise
        # an outfit whose layers cannot be sewn together: the spec's garment alone
        # (single garments stay in the mix anyway); meta.json keeps why
        outfit_error = f"outfit {'+'.join(classes)} could not be draped ({str(exc)[:300]}); the garment alone"
        for k in range(1, len(classes)):
            for ext in (".json", ".svg"):
                (folder / f"pattern_{k}{ext}").unlink(missing_ok=True)
        classes, kinds, patterns, primary = [classes[primary]], [kinds[primary]], [patterns[primary]], 0
        draped, sized, sizing, failed_sizes = _sew_sized(patterns, kinds, shape, t_body, config, max_edge)
    # the drape orders the garments bottom layer first by its own test: follow it
    by_name = {p.name: i for i, p in enumerate(sized)}
    perm = [by_name[g.pattern.name] for g in draped.garments]
    classes, kinds = [classes[i] for i in perm], [kinds[i] for i in perm]
    sized, sizing = [sized[i] for i in perm], [sizing[i] for i in perm]
    primary = perm.index(primary)
    rep = draped.report
    if rep.intersecting_pairs or not rep.on_body:
        raise RuntimeError(f"drape in T-pose: intersecting={rep.intersecting_pairs}, on_body={rep.on_body}")
    # the patterns as they were sewn (sized) are the sample's: the spec's own in pattern.json
    pattern_files = ["pattern.json"] + [f"pattern_{k}.json" for k in range(1, len(classes))]
    order = [primary] + [i for i in range(len(classes)) if i != primary]  # file slot -> layer index
    for slot, i in enumerate(order):
        sized[i].save(folder / pattern_files[slot])
        save_svg(sized[i], folder / pattern_files[slot].replace(".json", ".svg"))
    primary_garment = mesh_pattern(sized[primary], max_edge=max_edge)
    primary_garment.export(folder / "garment_flat.obj")
    (folder / "garment_flat.stitches.json").write_text(json.dumps(primary_garment.stitches_json()) + "\n")
    return {"draped": draped, "t_body": t_body, "classes": classes, "kinds": kinds, "primary": primary,
            "sizing": sizing, "failed_sizes": failed_sizes, "outfit_error": outfit_error,
            "pattern_files": pattern_files, "order": order}


def _looks_stage(folder: Path, rng: np.random.Generator, d: dict, size: int, supersample: int) -> dict:
    """2. A fabric per garment, the body's skin and underclothes, each garment's texture,
    T-pose OBJ and canonical view (alone on the T-pose body)."""
    from PIL import Image

    from dwnb.canonicalise import CANONICAL_BACKGROUND, canonical_camera
    from dwnb.core.render import RenderMesh, render
    from dwnb.dataset import looks
    from dwnb.dataset.appearance import body_look

    draped, t_body, kinds = d["draped"], d["t_body"], d["kinds"]
    fabrics = [looks.fabric(rng, g) for g in draped.garments]
    # what the underclothes cover: the torso under an open jacket worn over no dress or
    # top, the hips where no lower or full garment does
    jacket = any(c in ("jacket", "jacket_hood") for c in d["classes"])
    covered_torso = "full" in kinds or any(c in ("tee", "tee_sleeveless") for c in d["classes"])
    if "full" in kinds:
        body_kind = "full"
    elif set(kinds) == {"upper"}:
        body_kind = "open" if jacket and not covered_torso else "upper"
    elif set(kinds) == {"lower"}:
        body_kind = "lower"
    else:  # a top over a lower garment
        body_kind = "lower" if jacket and not covered_torso else "full"
    t_colours, body_desc = body_look(rng, t_body, body_kind)
    garments_meta: list[dict] = []
    for slot, i in enumerate(d["order"]):
        g = draped.garments[i]
        Image.fromarray(fabrics[i].albedo, "RGB").save(folder / f"texture_{i}.png")
        _export_draped(g, draped.garment_vertices(i), folder / f"garment_{i}_tpose.obj")
        garments_meta.append({"class": d["classes"][i], "kind": kinds[i], "layer": i, "label": 2 + i,
                              "pattern": d["pattern_files"][slot], "primary": i == d["primary"],
                              "tpose_obj": f"garment_{i}_tpose.obj", "texture": f"texture_{i}.png",
                              "fabric": fabrics[i].description, "sizing": d["sizing"][i],
                              "vertices": g.num_vertices})
    garments_meta.sort(key=lambda m: m["layer"])
    cam = canonical_camera(t_body, size=size)
    bg = tuple(c / 255 for c in CANONICAL_BACKGROUND)
    for i, g in enumerate(draped.garments):
        res = render([RenderMesh(t_body.vertices, t_body.faces, colors=t_colours),
                      RenderMesh(draped.garment_vertices(i), g.faces, uv=g.atlas_uv(), texture=fabrics[i].albedo)],
                     cam, shading="phong", specular=0.05, background=bg, supersample=supersample)
        Image.fromarray(res.rgb, "RGB").save(folder / f"canonical_{i}.png")
        _mask_png(folder / f"canonical_{i}_mask.png", res.object_id, 1)
        garments_meta[i]["canonical"] = {"image": f"canonical_{i}.png", "mask": f"canonical_{i}_mask.png"}
        if i == d["primary"]:
            Image.fromarray(res.rgb, "RGB").save(folder / "canonical.png")
            _mask_png(folder / "canonical_mask.png", res.object_id, 1)
    return {"fabrics": fabrics, "t_colours": t_colours, "body_desc": body_desc, "garments": garments_meta,
            "canonical_camera": cam}


def _poses_stage(rng: np.random.Generator, s: dict, shape, d: dict, config) -> tuple[list, dict, list[dict]]:
    """3. P poses, each reached from the nearest one already reached (or from the T-pose
    drape where that fails). Returns (poses, reached index -> DrapeResult, pose records)."""
    from dwnb.dataset.poses import reach_order, sample_poses
    from dwnb.drape import DrapeError

    draped = d["draped"]
    poses = sample_poses(rng, _setting(s, "poses"), shape)
    reached: dict[int, DrapeResult] = {}
    pose_meta: list[dict] = []
    for target, source in reach_order(d["t_body"].pose, poses):
        start = draped if source < 0 or source not in reached else reached[source]
        tp = time.perf_counter()
        try:
            out, how = _reach(start, poses[target], config, "t_pose" if start is draped else poses[source].name)
        except (DrapeError, RuntimeError) as exc:
            if start is draped:
                pose_meta.append({"index": target, "name": poses[target].name, "error": str(exc)[:300]})
                continue
            try:  # from the T-pose drape instead
                out, how = _reach(draped, poses[target], config, "t_pose")
            except (DrapeError, RuntimeError) as exc2:
                pose_meta.append({"index": target, "name": poses[target].name, "error": str(exc2)[:300]})
                continue
        reached[target] = out
        pose_meta.append({"index": target, "name": poses[target].name, "made_by": how,
                          "rotvecs": np.round(poses[target].rotvecs, 5).tolist(),
                          "seconds": round(time.perf_counter() - tp, 3), "report": out.report.to_dict()})
    if not reached:
        raise RuntimeError("no pose could be reached: " + "; ".join(p.get("error", "") for p in pose_meta))
    pose_meta.sort(key=lambda p: p["index"])
    return poses, reached, pose_meta


def _scene(spec: SampleSpec, posed: DrapeResult, t_colours, fabrics) -> tuple[list, int, dict, dict]:
    """The meshes of one pose's photos: body, hair and shoes (where any), the garments.
    Returns (meshes, object id of the first garment, hair and shoe descriptions)."""
    from dwnb.core.render import RenderMesh
    from dwnb.dataset import looks

    body = posed.body
    # the same hair and shoes in every pose of a sample; drawn per sample (class and index)
    who = [spec.seed, list(TEMPLATE_CLASSES).index(spec.garment_class), spec.index]
    hair_v, hair_f, hair_desc = looks.hair_mesh(np.random.default_rng(who + [7]), body)
    shoe_v, shoe_f, shoe_desc = looks.shoe_mesh(np.random.default_rng(who + [8]), body)
    scene = [RenderMesh(body.vertices, body.faces, colors=t_colours)]
    for v, f, desc in ((hair_v, hair_f, hair_desc), (shoe_v, shoe_f, shoe_desc)):
        if len(f):
            scene.append(RenderMesh(v, f, color=tuple(desc["rgb"])))
    first = len(scene)
    for i, g in enumerate(posed.garments):
        scene.append(RenderMesh(posed.garment_vertices(i), g.faces, uv=g.atlas_uv(), texture=fabrics[i].albedo))
    return scene, first, hair_desc, shoe_desc


def _photo(folder: Path, name: str, rng: np.random.Generator, scene: list, first: int, posed: DrapeResult,
           fabrics: list, kinds: list[str], size: int, supersample: int) -> dict:
    """One framed, lit, shaded, finished photo of a pose with its label map and labels."""
    from dwnb.core.render import render
    from dwnb.dataset import photo
    from dwnb.dataset.appearance import random_lights
    from dwnb.dataset.framing import random_framing
    from dwnb.dataset.landmarks import keypoints_2d

    body = posed.body
    cam, framing = random_framing(rng, body, posed.vertices, kinds=tuple(kinds), image_height=size)
    lights, ambient, light_desc = random_lights(rng, cam)
    res = render(scene, cam, shading="phong", lights=lights, ambient=ambient,
                 specular=float(rng.uniform(0.02, 0.2)), background=(0.5, 0.5, 0.5), supersample=supersample)
    shade = photo.ambient_occlusion(res.depth, res.normals, cam, rng=rng)
    for i, g in enumerate(posed.garments):
        if fabrics[i].height is not None:
            shade = shade * photo.bump_shade(res, first + i, posed.garment_vertices(i), g.faces, g.atlas_uv(),
                                             np.asarray(fabrics[i].height), lights, ambient=ambient)
    # res.rgb = a * colour + (1 - a) * grey: the colour alone, shaded, then put over the background
    a = res.alpha[..., None].astype(np.float64)
    fg = (res.rgb.astype(np.float64) / 255 - (1 - a) * 0.5) / np.maximum(a, 1e-6)
    fg = np.clip(fg * shade[..., None], 0, 1)
    background, bg_desc = photo.background(rng, cam.width, cam.height)
    image, finish_desc = photo.finish(fg, res.alpha, background, rng)
    photo.save_jpeg(folder / f"{name}.jpg", image, quality=95)
    labels = np.array([1] * first + [2 + i for i in range(len(posed.garments))], np.uint8)  # object id -> label
    _label_png(folder / f"{name}_labels.png", res.object_id, labels)
    kp = keypoints_2d(body, cam, depth=res.depth)
    return {"image": f"{name}.jpg", "labels": f"{name}_labels.png", "camera": _camera_dict(cam), "framing": framing,
            "in_frame": framing["in_frame"], "keypoints_coco17": np.round(kp, 2).tolist(), "light": light_desc,
            "background": bg_desc, "finish": finish_desc}


_FILES = {
    "pattern.json": "the spec's own design, sized to the body (garments[i].sizing), GarmentCode JSON in cm",
    "pattern_<i>.json": "the outfit's other garments' patterns (garments[].pattern), sized",
    "body.json": "anny shape (phenotypes) and the poses",
    "garment_<i>_tpose.obj": "garment i (layer i) sewn and draped on the body in the T-pose (m, y up, atlas UVs)",
    "texture_<i>.png": "garment i's fabric in its atlas UV (the OBJ's UVs): the texture's ground truth",
    "canonical_<i>.png": "garment i alone in the T-pose through canonical_camera, plain background",
    "canonical_<i>_mask.png": "its mask: 255 garment, 128 the rest of the person, 0 background",
    "canonical.png": "canonical_<i>.png of the spec's own garment (and canonical_mask.png)",
    "pose_<k>/garments.npz": "garment_<i>: (#V_i, 3) float32 positions in pose k (faces: the T-pose OBJ's)",
    "pose_<k>/view_<j>.jpg": "a photo of pose k (views[].framing, looks)",
    "pose_<k>/view_<j>_labels.png": "its labels: 0 background, 1 person (skin, hair, shoes), 2 + i garment i",
}


def draped_worker(spec: SampleSpec, folder: Path) -> dict:
    from dwnb.dataset.layout import write_json

    # the worker's mesh size for the flat mesh too (the pattern worker's default is finer)
    spec = dataclasses.replace(spec, settings={"max_edge": DEFAULTS["max_edge"], **spec.settings})
    meta = pattern_worker(spec, folder)
    s = spec.settings
    size, supersample, max_edge = _setting(s, "image_size"), _setting(s, "supersample"), _setting(s, "max_edge")
    config = _drape_config(s)
    rng = np.random.default_rng([spec.seed, list(TEMPLATE_CLASSES).index(spec.garment_class), spec.index, 1])
    shape = random_shape(rng)
    classes, primary = outfit_classes(spec.garment_class, np.random.default_rng(
        [spec.seed, list(TEMPLATE_CLASSES).index(spec.garment_class), spec.index, 2]), _setting(s, "outfit_share"))
    times: dict[str, float] = {}
    cpu: dict[str, float] = {}
    clock = _Clock(times, cpu)
    clock.start()
    d = _drape_stage(spec, folder, shape, classes, primary, config, max_edge)
    clock.stop("drape_tpose")
    clock.start()
    lk = _looks_stage(folder, rng, d, size, supersample)
    clock.stop("looks_and_canonical")
    clock.start()
    poses, reached, pose_meta = _poses_stage(rng, s, shape, d, config)
    clock.stop("poses")
    clock.start()
    views = []
    hair_desc = shoe_desc = None
    for k in sorted(reached):
        posed = reached[k]
        (folder / f"pose_{k}").mkdir(exist_ok=True)
        arrays: dict = {f"garment_{i}": posed.garment_vertices(i).astype(np.float32)
                        for i in range(len(posed.garments))}
        np.savez_compressed(folder / f"pose_{k}" / "garments.npz", **arrays)
        scene, first, hair_desc, shoe_desc = _scene(spec, posed, lk["t_colours"], lk["fabrics"])
        for j in range(spec.views):
            view = _photo(folder, f"pose_{k}/view_{j}", rng, scene, first, posed, lk["fabrics"], d["kinds"], size,
                          supersample)
            views.append({**view, "pose": k, "pose_name": poses[k].name})
    clock.stop("photos")
    t_body, sizing = d["t_body"], d["sizing"]
    write_json(folder / "body.json", {"model": t_body.model, "shape": shape.to_dict(),
                                      "poses": [p["name"] for p in pose_meta], "height_m": round(t_body.height, 4)})
    meta.update({
        "layout": 2,
        "files": {**meta["files"], **_FILES},
        "outfit": d["classes"],
        "outfit_error": d["outfit_error"],
        "garments": lk["garments"],
        "body": {"shape": shape.to_dict(), "height_m": round(t_body.height, 4), "look": lk["body_desc"],
                 "hair": hair_desc, "shoes": shoe_desc},
        "pattern_scale": sizing[d["primary"]]["pattern_scale"],
        "sizing": {"garments": sizing, "failed_sizes": d["failed_sizes"]},
        "canonical": {"image": "canonical.png", "mask": "canonical_mask.png",
                      "camera": _camera_dict(lk["canonical_camera"]),
                      "made_by": "the T-pose drape rendered with dwnb.render (Embree) through canonical_camera"},
        "poses": pose_meta,
        "views": views,
        "drape": {"tpose": d["draped"].report.to_dict(), "max_edge_cm": max_edge},
        "stage_seconds": {k: round(v, 3) for k, v in times.items()},
        # CPU time of this process, its solver threads included: the throughput measure
        "stage_cpu_seconds": {k: round(v, 3) for k, v in cpu.items()},
    })
    return meta
