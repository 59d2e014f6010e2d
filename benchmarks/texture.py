"""The texture stage measured on the dataset, where the true texture in pattern UV is known.

For every photo (pose k, view j) of every sample of the chosen split and every garment
in it, the stage gets the truth inputs: the true pattern (meshed as the generator
meshed it), the drape in pose k, the view's camera and the garment's label mask, and
the body in pose k and the other garments as occluders; so the texture stage alone is
measured. Against the sample's ``texture_<i>.png`` (the fabric's albedo in the same
atlas), CIEDE2000 over the texels the stage says it saw and over those it filled,
beside the flat baseline (every texel the mean colour of the seen ones). "Clean" photos
are those the generator finished without blur or motion, with read noise under 0.004
and JPEG quality 80 or more (every photo has an exposure and white-balance error).

Held-out view: with two views of a pose, the texture baked from view 0 is rendered
through view 1's camera with view 1's recorded lights, and compared (CIEDE2000) with
view 1's garment pixels; the true texture rendered the same way gives the floor (what
ambient occlusion, bump shading, noise and compression alone cost).

    .venv/bin/python benchmarks/texture.py ~/dwnb-data/train --split test --out /tmp/texture.json
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


_LUMA = np.array([0.2126, 0.7152, 0.0722])


def _garments(folder: Path, meta: dict):
    from dwnb.mesh.garment import mesh_pattern
    from dwnb.pattern import Pattern

    max_edge = float(meta["drape"]["max_edge_cm"])
    out = []
    for g in sorted(meta["garments"], key=lambda m: m["layer"]):
        mesh = mesh_pattern(Pattern.load(folder / g["pattern"]), max_edge=max_edge)
        if mesh.num_vertices != g["vertices"]:
            raise RuntimeError(f"{folder.name}: garment {g['layer']} meshes to {mesh.num_vertices} vertices, "
                               f"the sample has {g['vertices']}")
        out.append(mesh)
    return out


def _camera(d: dict):
    from dwnb.core.camera import Camera

    return Camera(np.array(d["K"]), np.array(d["R"]), np.array(d["t"]), int(d["width"]), int(d["height"]))


def _clean(finish: dict) -> bool:
    return (finish.get("blur_sigma", 1) == 0 and finish.get("motion_px", 1) == 0
            and finish.get("noise_sigma", 1) < 0.004 and finish.get("quality", 0) >= 80)


def _drape(garments, vertices, body):
    from dwnb.stages import DrapeResult

    offsets = tuple(int(x) for x in np.cumsum([0] + [g.num_vertices for g in garments[:-1]]))
    faces = np.concatenate([g.faces + o for g, o in zip(garments, offsets)])
    return DrapeResult(tuple(garments), np.concatenate(vertices), faces, offsets, body, body, None)  # type: ignore


def _lab_error(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    from dwnb.texture.colour import delta_e_2000, srgb_to_lab

    return delta_e_2000(srgb_to_lab(a), srgb_to_lab(b))


def _held_out(texture, truth8, garment, V, scene, view: dict, photo, mask) -> dict:
    from dwnb.core.render import Light, RenderMesh, render

    cam = _camera(view["camera"])
    lights = [Light(tuple(l["direction"]), tuple(l["rgb"])) for l in view["light"]["lights"]]
    ambient = float(view["light"]["ambient"])
    errs = {}
    for name, tex in (("baked", texture.image), ("truth", truth8)):
        meshes = scene + [RenderMesh(V, garment.faces, uv=garment.atlas_uv(), texture=tex)]
        r = render(meshes, cam, shading="lambert", lights=lights, ambient=ambient)
        sel = mask & (r.object_id == len(meshes) - 1)
        errs[name] = float(np.mean(_lab_error(r.rgb[sel], photo[sel]))) if sel.any() else float("nan")
    return errs


def measure_sample(folder: Path, texturer, limit_views: int | None = None) -> list[dict]:
    from PIL import Image

    from dwnb.body import Pose, Shape, make_body
    from dwnb.core.render import RenderMesh

    meta = json.loads((folder / "meta.json").read_text())
    garments = _garments(folder, meta)
    shape = Shape(**meta["body"]["shape"])
    poses = {p["index"]: p for p in meta["poses"] if "rotvecs" in p}
    rows = []
    truths = []
    for g in sorted(meta["garments"], key=lambda m: m["layer"]):
        t = np.asarray(Image.open(folder / g["texture"]).convert("RGB"))
        truths.append(t)
    by_pose: dict[int, list[dict]] = {}
    for j, view in enumerate(meta["views"]):
        by_pose.setdefault(view["pose"], []).append({**view, "index": j})
    for k, views in sorted(by_pose.items()):
        if k not in poses:
            continue
        body = make_body(shape, Pose(np.array(poses[k]["rotvecs"])))
        arrays = np.load(folder / f"pose_{k}" / "garments.npz")
        V = [arrays[f"garment_{i}"].astype(np.float64) for i in range(len(garments))]
        drape = _drape(garments, V, body)
        for view in views[:limit_views]:
            photo = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
            labels = np.asarray(Image.open(folder / view["labels"]))
            cam = _camera(view["camera"])
            for i, g in enumerate(garments):
                mask = labels == 2 + i
                if mask.sum() < 50:
                    continue
                t0 = time.perf_counter()
                try:
                    tex = texturer(photo, cam, drape, i, mask)
                except ValueError as exc:
                    rows.append({"sample": folder.name, "pose": k, "view": view["index"], "garment": i,
                                 "error": str(exc)})
                    continue
                seconds = time.perf_counter() - t0
                n = tex.image.shape[0]
                truth = np.asarray(Image.fromarray(truths[i]).resize((n, n), Image.BILINEAR))
                seen, filled = tex.coverage & tex.inside, tex.inside & ~tex.coverage
                flat = tex.image[seen].astype(np.float64).mean(0) / 255
                row = {"sample": folder.name, "split": meta.get("split"), "class": meta["garments"][i]["class"], "fabric":
                       meta["garments"][i]["fabric"]["kind"], "pose": k, "view": view["index"], "garment": i,
                       "clean": _clean(view["finish"]), "seen_share": tex.seen_share, "seconds": seconds,
                       "fills": sorted(set(tex.fills.values())),
                       "seam_before": tex.stats.get("seam_difference_before"),
                       "seam_after": tex.stats.get("seam_difference_after")}
                if seen.any():
                    # what the stage cannot know from one photo: the light's and the exposure's level
                    # (diagnostic: the seen error once the baked lightness is scaled to the truth's)
                    from dwnb.image import linear_to_srgb, srgb_to_linear

                    lin_b, lin_t = srgb_to_linear(tex.image[seen] / 255.0), srgb_to_linear(truth[seen] / 255.0)
                    ratio = float(np.mean(lin_b @ _LUMA) / max(np.mean(lin_t @ _LUMA), 1e-9))
                    row["level_ratio"] = ratio
                    matched = np.round(linear_to_srgb(lin_b / ratio) * 255).astype(np.uint8)
                    row["de_seen_level_matched"] = float(np.mean(_lab_error(matched, truth[seen])))
                if seen.any():
                    # the truth as this photo can show it: blurred to the size of a pixel on the cloth
                    from scipy.ndimage import gaussian_filter

                    _, depth = cam.project(V[i])
                    pixel_cm = 100 * float(np.median(depth[depth > 0])) / cam.K[0, 0]
                    sigma = 0.5 * pixel_cm * tex.texels_per_cm
                    soft = np.stack([gaussian_filter(truth[..., c].astype(np.float64), sigma) for c in range(3)], -1)
                    soft8 = np.clip(np.round(soft), 0, 255).astype(np.uint8)
                    row["pixel_cm"] = pixel_cm
                    row["de_seen_photo_resolution"] = float(np.mean(_lab_error(tex.image[seen], soft8[seen])))
                for name, sel in (("seen", seen), ("filled", filled)):
                    if sel.any():
                        row[f"de_{name}"] = float(np.mean(_lab_error(tex.image[sel], truth[sel])))
                        row[f"flat_{name}"] = float(np.mean(_lab_error(np.broadcast_to(flat, (int(sel.sum()), 3)),
                                                                       truth[sel])))
                others = [(V[q], garments[q].faces) for q in range(len(garments)) if q != i]
                if len(views) > 1 and view is views[0]:
                    nxt = views[1]
                    scene = [RenderMesh(body.vertices, body.faces)] + [RenderMesh(v, f) for v, f in others]
                    photo1 = np.asarray(Image.open(folder / nxt["image"]).convert("RGB"))
                    mask1 = np.asarray(Image.open(folder / nxt["labels"])) == 2 + i
                    row["held_out"] = _held_out(tex, truths[i], g, V[i], scene, nxt, photo1, mask1)
                rows.append(row)
    return rows


def measure_pipeline(folder: Path, pipeline, limit_views: int = 1) -> list[dict]:
    """The whole pipeline on the sample's photos (its own pose, fit, masks, prediction and
    drape), then its texture against the truth: the mean colour of each textured garment
    against the true fabric's mean (CIEDE2000), beside the flat baseline's (the mean of the
    photo's mask pixels), for the garment whose mask overlaps the true one most."""
    from PIL import Image

    meta = json.loads((folder / "meta.json").read_text())
    truths = [np.asarray(Image.open(folder / g["texture"]).convert("RGB"))
              for g in sorted(meta["garments"], key=lambda m: m["layer"])]
    garments = _garments(folder, meta)
    rows = []
    for view in meta["views"][::max(1, len(meta["views"]) // max(limit_views, 1))][:limit_views]:
        photo = np.asarray(Image.open(folder / view["image"]).convert("RGB"))
        labels = np.asarray(Image.open(folder / view["labels"]))
        t0 = time.perf_counter()
        try:
            result = pipeline.run(photo)
        except Exception as exc:  # a refused photo counts as such
            rows.append({"sample": folder.name, "view": view["image"], "error": f"{type(exc).__name__}: {exc}"})
            continue
        for i, truth in enumerate(truths):
            want = labels == 2 + i
            if want.sum() < 50:
                continue
            ious = [float((g.mask & want).sum() / max((g.mask | want).sum(), 1)) for g in result.garments]
            k = int(np.argmax(ious))
            g = result.garments[k]
            row = {"sample": folder.name, "view": view["image"], "garment": i, "iou": ious[k],
                   "class": meta["garments"][i]["class"], "predicted": g.prediction.garment_class,
                   "clean": _clean(view["finish"]), "seconds": time.perf_counter() - t0}
            uv = garments[i].atlas_uv()
            n = truth.shape[0]
            # the true fabric's mean over its panels (texels under the garment's UVs)
            cols = np.clip((uv[:, 0] * n).astype(int), 0, n - 1)
            rws = np.clip(((1 - uv[:, 1]) * n).astype(int), 0, n - 1)
            true_mean = truth[rws, cols].astype(np.float64).mean(0) / 255
            flat = photo[g.mask].astype(np.float64).mean(0) / 255 if g.mask.any() else np.full(3, 0.5)
            row["flat_mean_colour"] = float(_lab_error(flat[None], true_mean[None])[0])
            if g.texture is not None:
                tex = g.texture
                mean = tex.image[tex.inside].astype(np.float64).mean(0) / 255
                row["de_mean_colour"] = float(_lab_error(mean[None], true_mean[None])[0])
                row["seen_share"] = tex.seen_share
            else:
                row["texture_error"] = result.errors.get("texture") or result.errors.get("drape", "not draped")
            rows.append(row)
    return rows


def summarise(rows: list[dict]) -> dict:
    ok = [r for r in rows if "error" not in r]
    out: dict = {"photos_garments": len(rows), "errors": len(rows) - len(ok)}
    for subset, sel in (("all", ok), ("clean", [r for r in ok if r["clean"]])):
        s: dict = {"n": len(sel)}
        for key in ("de_seen", "de_filled", "flat_seen", "flat_filled", "de_seen_level_matched", "level_ratio",
                    "de_seen_photo_resolution", "pixel_cm", "seen_share", "seconds", "seam_before", "seam_after"):
            vals = [r[key] for r in sel if key in r]
            if vals:
                s[key] = round(float(np.mean(vals)), 3)
                s[key + "_median"] = round(float(np.median(vals)), 3)
        held = [r["held_out"] for r in sel if "held_out" in r]
        if held:
            s["held_out_baked"] = round(float(np.nanmean([h["baked"] for h in held])), 3)
            s["held_out_truth"] = round(float(np.nanmean([h["truth"] for h in held])), 3)
            s["held_out_n"] = len(held)
        out[subset] = s
    for split in ("train", "val", "test"):
        sel = [r for r in ok if r.get("split") == split]
        if sel:
            out[f"split_{split}"] = {"n": len(sel), "samples": len({r["sample"] for r in sel}),
                                     **{k: round(float(np.mean([r[k] for r in sel if k in r])), 3)
                                        for k in ("de_seen", "de_filled", "flat_seen", "flat_filled",
                                                  "de_seen_photo_resolution", "de_seen_level_matched")
                                        if any(k in r for r in sel)}}
    by_fabric: dict = {}
    for r in ok:
        by_fabric.setdefault(r["fabric"], []).append(r)
    out["by_fabric"] = {k: {"n": len(v), "de_seen": round(float(np.mean([r["de_seen"] for r in v if "de_seen" in r])), 2),
                            "de_filled": round(float(np.mean([r["de_filled"] for r in v if "de_filled" in r] or [np.nan])), 2)}
                        for k, v in sorted(by_fabric.items())}
    return out


def main(argv: list[str] | None = None) -> int:
    from dwnb.dataset.layout import split_of
    from dwnb.texture import PhotoTexturer

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", type=Path)
    ap.add_argument("--split", default="test", choices=("train", "val", "test", "all"))
    ap.add_argument("--shading", default="fit", choices=("fit", "renderer", "none"))
    ap.add_argument("--texels-per-cm", type=float, default=5.0)
    ap.add_argument("--plain-detail", type=float, default=None, help="PhotoTexturer.plain_detail (default its own)")
    ap.add_argument("--views", type=int, default=None, help="at most this many views per pose")
    ap.add_argument("--samples", type=int, default=None, help="at most this many samples")
    ap.add_argument("--pipeline", action="store_true",
                    help="the pipeline's own pose, masks, prediction and drape instead of the truth inputs")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    extra = {} if args.plain_detail is None else {"plain_detail": args.plain_detail}
    texturer = PhotoTexturer(texels_per_cm=args.texels_per_cm, shading=args.shading, **extra)
    folders = sorted(p.parent for p in args.dataset.glob("samples/*/*/meta.json"))
    chosen = []
    for f in folders:
        meta = json.loads((f / "meta.json").read_text())
        if meta.get("layout") != 2:
            continue
        if args.split == "all" or split_of(meta["class"], meta["index"], meta["seed"]) == args.split:
            chosen.append(f)
    chosen = chosen[:args.samples]
    rows: list[dict] = []
    t0 = time.perf_counter()
    if args.pipeline:
        from dwnb.pipeline import Pipeline

        pipe = Pipeline.default(texturer=texturer)
        for n, f in enumerate(chosen, 1):
            rows += measure_pipeline(f, pipe, args.views or 1)
            print(f"[{time.perf_counter() - t0:6.0f} s] {n}/{len(chosen)} {f.name}", file=sys.stderr, flush=True)
        ok = [r for r in rows if "de_mean_colour" in r]
        summary = {"photos_garments": len(rows), "textured": len(ok), "refused": sum("error" in r for r in rows),
                   "de_mean_colour": round(float(np.mean([r["de_mean_colour"] for r in ok])), 3) if ok else None,
                   "flat_mean_colour": round(float(np.mean([r["flat_mean_colour"] for r in ok])), 3) if ok else None,
                   "seen_share": round(float(np.mean([r["seen_share"] for r in ok])), 3) if ok else None,
                   "split": args.split, "samples": len(chosen), "mode": "pipeline"}
        print(json.dumps(summary, indent=1))
        if args.out:
            args.out.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1) + "\n")
        return 0
    for n, f in enumerate(chosen, 1):
        rows += measure_sample(f, texturer, args.views)
        print(f"[{time.perf_counter() - t0:6.0f} s] {n}/{len(chosen)} {f.name}", file=sys.stderr, flush=True)
    summary = summarise(rows)
    summary.update({"split": args.split, "samples": len(chosen), "shading": args.shading,
                    "texels_per_cm": args.texels_per_cm})
    print(json.dumps(summary, indent=1))
    if args.out:
        args.out.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
