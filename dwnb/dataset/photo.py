"""The photo around a rendered person: the shading the ray caster leaves out, the
background, and what a real camera does to the picture.

- ``ambient_occlusion(depth, normals, camera)``: (H, W) screen-space ambient
  occlusion from the renderer's depth and normal buffers, 1 on open surfaces and
  lower in creases and where the garment meets the body (the soft contact shadows
  of a real photo, which plain Phong shading does not have).
- ``bump_shade(result, mesh_index, vertices, faces, uv, height, lights)``: (H, W)
  shading factor from a fabric's bump height map (dwnb.dataset.looks.Fabric.height):
  knit stitches and weave relief catch the light.
- ``background(rng, width, height, kind)``: procedural backgrounds
  (dwnb.dataset.backgrounds: wall_floor, room, street, studio, bokeh).
- ``finish(rgb, alpha, background, rng)``: the render composited over the background,
  then exposure and white-balance error, lens or motion blur, vignetting, sensor
  noise and JPEG compression, all drawn at random: a uint8 photo and what was done.
- ``save_jpeg(path, image, quality)``.

A view is made as: render(...) the body, hair, shoes and garments; multiply its rgb by
bump_shade (per textured mesh) and ambient_occlusion; finish() over background().
"""
from __future__ import annotations

import io
from pathlib import Path
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dwnb.core.camera import Camera
from dwnb.image import linear_to_srgb, srgb_to_linear
from dwnb.dataset._procedural import smoothstep
from dwnb.dataset.backgrounds import BACKGROUND_KINDS, background

if TYPE_CHECKING:
    from dwnb.core.render import Light, RenderResult

__all__ = ["ambient_occlusion", "bump_shade", "background", "BACKGROUND_KINDS", "finish", "save_jpeg",
           "srgb_to_linear", "linear_to_srgb"]


# --------------------------------------------------------------------------- ambient occlusion
def ambient_occlusion(depth: ArrayLike, normals: ArrayLike, camera: Camera, radius_m: float = 0.05,
                      samples: int = 8, rng: np.random.Generator | None = None) -> np.ndarray:
    """(H, W) float32 ambient occlusion in [0, 1] from a render's buffers: depth (H, W)
    z_cam metres (inf on the background), normals (H, W, 3) world unit normals turned
    towards the camera (RenderResult.depth, .normals), camera the view's Camera (its
    K is rescaled when its size differs from the buffers').

    For each pixel, ``samples`` points within ``radius_m`` in the hemisphere about
    its normal (randomly turned per pixel, from ``rng``; default seed 0) are projected
    into the image, and the surface seen there occludes by how far it rises above
    the pixel's tangent plane (the cosine of its elevation), fading out beyond the
    radius. A plane, however tilted, occludes nothing (exactly 1); creases, folds and
    the contact between garment and body darken, as soft contact shadows do in a
    real photo. Background pixels are 1. Multiply the rendered rgb by it (or by
    1 - k (1 - ao) for a lighter touch); a 3x3 blur within the foreground hides the
    sampling noise."""
    Z = np.asarray(depth, dtype=np.float64)
    N = np.asarray(normals, dtype=np.float64)
    if Z.ndim != 2:
        raise ValueError(f"depth: expected an (H, W) array, got shape {Z.shape}")
    if N.shape != Z.shape + (3,):
        raise ValueError(f"normals: expected shape {Z.shape + (3,)}, got {N.shape}")
    if not isinstance(camera, Camera):
        raise ValueError(f"camera: expected a dwnb Camera, got {type(camera).__name__}")
    if not (np.isfinite(radius_m) and radius_m > 0):
        raise ValueError(f"radius_m: expected a positive number of metres, got {radius_m!r}")
    if not isinstance(samples, (int, np.integer)) or not 1 <= samples <= 256:
        raise ValueError(f"samples: expected an integer from 1 to 256, got {samples!r}")
    rng = np.random.default_rng(0) if rng is None else rng
    h, w = Z.shape
    if (camera.width, camera.height) != (w, h):
        camera = camera.resized(w, h)
    K = camera.K
    fg = np.isfinite(Z) & (Z > 0)
    ao = np.ones((h, w))
    if not fg.any():
        return ao.astype(np.float32)
    rows, cols = np.nonzero(fg)
    z = Z[fg]
    P = np.stack([(cols + 0.5 - K[0, 2]) / K[0, 0] * z, (rows + 0.5 - K[1, 2]) / K[1, 1] * z, z], 1)
    n = N[fg] @ camera.R.T                                 # world to camera frame
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    occlusion = np.zeros(len(z))
    for _ in range(int(samples)):
        v = rng.normal(size=P.shape)
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        direction = n * 1.2 + v                            # about the normal, never below the tangent plane
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        S = P + direction * (radius_m * (0.15 + 0.85 * rng.uniform(size=(len(z), 1)) ** 2))   # more samples near
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.floor(K[0, 0] * S[:, 0] / S[:, 2] + K[0, 2]).astype(np.int64)
            r = np.floor(K[1, 1] * S[:, 1] / S[:, 2] + K[1, 2]).astype(np.int64)
        inside = (S[:, 2] > 0) & (u >= 0) & (u < w) & (r >= 0) & (r < h)
        zq = np.full(len(z), np.inf)
        zq[inside] = Z[r[inside], u[inside]]
        seen = np.isfinite(zq)
        Q = np.zeros_like(P)
        uq, rq = u[seen], r[seen]
        Q[seen] = np.stack([(uq + 0.5 - K[0, 2]) / K[0, 0] * zq[seen], (rq + 0.5 - K[1, 2]) / K[1, 1] * zq[seen],
                            zq[seen]], 1)
        d = Q - P
        dist = np.linalg.norm(d, axis=1)
        # the rise of the seen surface above this pixel's tangent plane; a small bias keeps
        # curved but smooth surfaces from shading themselves
        rise = np.where(seen & (dist > 1e-9), ((d * n).sum(1) - 0.02 * radius_m) / np.maximum(dist, 1e-9), 0.0)
        occlusion += np.clip(rise, 0, 1) * (1 - smoothstep(radius_m, 2 * radius_m, dist))
    ao[fg] = 1 - occlusion / samples
    return _masked_blur(ao, fg).astype(np.float32)


def _masked_blur(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """A 3x3 binomial blur of image over mask's pixels only (the rest unchanged)."""
    from scipy.ndimage import convolve

    k = np.outer([1, 2, 1], [1, 2, 1]) / 16.0
    m = mask.astype(np.float64)
    num = convolve(image * m, k, mode="nearest")
    den = convolve(m, k, mode="nearest")
    return np.where(mask, num / np.maximum(den, 1e-12), image)


# --------------------------------------------------------------------------- bump shading
def bump_shade(result: RenderResult, mesh_index: int, vertices: ArrayLike, faces: ArrayLike, uv: ArrayLike,
               height: ArrayLike, lights: Sequence[Light], depth_m: float = 0.001,
               ambient: float = 0.25) -> np.ndarray:
    """(H, W) float32 factor to multiply a render's rgb by, from a bump height map:
    1 off mesh ``mesh_index`` and where the height is flat.

    result: the RenderResult; mesh_index: the mesh's index in the list rendered
    (its pixels are result.object_id == mesh_index); vertices (#V, 3), faces (#F, 3)
    and uv (#V, 2) that mesh's, as rendered (uv in the texture convention of
    dwnb.core.render); height (R, R) in [0, 1] (Fabric.height); lights: the Lights
    it was rendered with; depth_m: the relief of height 1 in metres (knit ~1.5 mm,
    a twill ~0.3 mm); ambient as rendered.

    Each pixel's texture coordinate comes from its face and barycentrics; the height
    map's gradient there, from a mip level matching the pixel's footprint on the
    cloth (so relief finer than a pixel averages out instead of sparkling), tilts
    the normal within the face's plane; the factor is the Lambert shading (ambient
    plus the lights) of the tilted normal over that of the untilted one."""
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces)
    UV = np.asarray(uv, dtype=np.float64)
    H = np.asarray(height, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"vertices: expected shape (#V, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or not np.issubdtype(F.dtype, np.integer):
        raise ValueError(f"faces: expected an integer (#F, 3) array, got {F.dtype} {F.shape}")
    if F.size and (F.min() < 0 or F.max() >= len(V)):
        raise ValueError(f"faces: indices must lie in [0, {len(V)})")
    if UV.shape != (len(V), 2):
        raise ValueError(f"uv: expected shape ({len(V)}, 2), got {UV.shape}")
    if H.ndim != 2 or min(H.shape) < 2:
        raise ValueError(f"height: expected an (R, R) array, got shape {H.shape}")
    if not (np.isfinite(depth_m) and depth_m >= 0):
        raise ValueError(f"depth_m: expected a number of metres >= 0, got {depth_m!r}")
    if not lights:
        raise ValueError("lights: expected at least one Light")
    out = np.ones(result.object_id.shape, np.float32)
    sel = result.object_id == mesh_index
    if not sel.any():
        return out
    f = result.face_id[sel]
    if f.max() >= len(F):
        raise ValueError(f"faces: the render has face ids up to {f.max()} on mesh {mesh_index}, "
                         f"but {len(F)} faces were given")
    b = result.barycentrics[sel]
    grad_u, grad_v = _uv_gradients(V, F, UV)                # (#F, 3) each: uv units per metre on the surface
    t = np.einsum("nk,nkc->nc", b, UV[F[f]])                 # the pixels' texture coordinates
    rows, cols = H.shape
    # texels per pixel: metres per pixel over the cloth, times texels per metre
    cam = result.camera
    metres = result.depth[sel] / cam.K[0, 0]
    n = result.normals[sel].astype(np.float64)
    view = cam.centre - _pixel_points(result, sel)
    view /= np.maximum(np.linalg.norm(view, axis=1, keepdims=True), 1e-12)
    slant = np.maximum(np.abs((n * view).sum(1)), 0.2)
    texels = metres / slant * np.maximum(np.linalg.norm(grad_u[f], axis=1) * cols,
                                         np.linalg.norm(grad_v[f], axis=1) * rows)
    hu, hv = _mip_gradient(H, t, np.log2(np.maximum(texels, 1.0)))
    tilt = depth_m * (hu[:, None] * grad_u[f] + hv[:, None] * grad_v[f])
    bumped = n - tilt
    bumped /= np.maximum(np.linalg.norm(bumped, axis=1, keepdims=True), 1e-12)
    dirs = np.array([np.asarray(l.direction, dtype=np.float64) / np.linalg.norm(l.direction) for l in lights])
    power = np.array([float(np.mean(l.color)) for l in lights])
    flat = ambient + np.clip(n @ dirs.T, 0, None) @ power
    lit = ambient + np.clip(bumped @ dirs.T, 0, None) @ power
    out[sel] = np.where(flat > 1e-6, np.clip(lit / np.maximum(flat, 1e-6), 0, 3), 1.0)
    return out


def _pixel_points(result: RenderResult, sel: np.ndarray) -> np.ndarray:
    """World points (n, 3) seen by the pixels of ``sel``."""
    rows, cols = np.nonzero(sel)
    origins, dirs = result.camera.pixel_rays(np.stack([cols + 0.5, rows + 0.5], 1))
    forward = result.camera.R[2]
    return origins + dirs * (result.depth[sel] / (dirs @ forward))[:, None]


def _uv_gradients(V: np.ndarray, F: np.ndarray, UV: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per face, the surface gradients (#F, 3) of the texture coordinates u and v, in
    uv units per metre; zero on faces degenerate in space or in uv."""
    e1, e2 = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    a, b, c = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
    det = a * c - b * b
    ok = det > 1e-18
    inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
    # dual basis of (e1, e2) in the face's plane: g1 . e1 = 1, g1 . e2 = 0, and so on
    g1 = (c * inv)[:, None] * e1 - (b * inv)[:, None] * e2
    g2 = (a * inv)[:, None] * e2 - (b * inv)[:, None] * e1
    d1, d2 = UV[F[:, 1]] - UV[F[:, 0]], UV[F[:, 2]] - UV[F[:, 0]]
    return d1[:, :1] * g1 + d2[:, :1] * g2, d1[:, 1:] * g1 + d2[:, 1:] * g2


def _mip_gradient(H: np.ndarray, t: np.ndarray, level: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The height map's gradient (dh/du, dh/dv per uv unit) at texture coordinates
    t (n, 2), from a pyramid of 2x2 averages, blended between the two levels about
    ``level`` (n,) (log2 of texels per pixel)."""
    levels = [H]
    while min(levels[-1].shape) >= 4:
        L = levels[-1]
        r, c = (L.shape[0] // 2) * 2, (L.shape[1] // 2) * 2
        levels.append(L[:r, :c].reshape(r // 2, 2, c // 2, 2).mean(axis=(1, 3)))
    level = np.clip(level, 0, len(levels) - 1)
    lo = np.floor(level).astype(int)
    frac = level - lo
    hu, hv = np.zeros(len(t)), np.zeros(len(t))
    for k, L in enumerate(levels):
        weight = np.where(lo == k, 1 - frac, 0) + np.where(lo + 1 == k, frac, 0)
        use = weight > 0
        if not use.any():
            continue
        rows, cols = L.shape
        dy, dx = np.gradient(L)          # per texel, along rows (down, v decreasing) and columns (u)
        x = t[use, 0] * cols - 0.5
        y = (1 - t[use, 1]) * rows - 0.5
        hu[use] += weight[use] * _bilinear(dx, x, y) * cols
        hv[use] += weight[use] * -_bilinear(dy, x, y) * rows
    return hu, hv


def _bilinear(image: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """image sampled at (x, y) pixel coordinates (column, row; centres at integers),
    wrapping around: the textures are tiled prints and weaves."""
    rows, cols = image.shape
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - x0, y - y0
    x1, y1 = np.mod(x0 + 1, cols), np.mod(y0 + 1, rows)
    x0, y0 = np.mod(x0, cols), np.mod(y0, rows)
    return (image[y0, x0] * (1 - fx) + image[y0, x1] * fx) * (1 - fy) + \
        (image[y1, x0] * (1 - fx) + image[y1, x1] * fx) * fy


# --------------------------------------------------------------------------- camera effects
def finish(rgb: ArrayLike, alpha: ArrayLike, background: ArrayLike, rng: np.random.Generator, *,
           over: ArrayLike | None = None, linear: bool = False, exposure: float | None = None,
           white_balance: ArrayLike | None = None, blur_sigma: float | None = None,
           motion_px: float | None = None, vignette: float | None = None, noise_sigma: float | None = None,
           shot_noise: float | None = None, quality: int | None = None) -> tuple[np.ndarray, dict]:
    """A photo of a render: (uint8 (H, W, 3), JSON-serialisable description).

    rgb (H, W, 3) float in [0, 1] (or uint8): the rendered colours, sRGB (linear=True:
    linear light); over: the colour render() composited them over (its background;
    RenderResult.rgb is premultiplied over it), taken out again, or None for straight
    colours; alpha (H, W) coverage in [0, 1]; background (H, W, 3) in [0, 1], or an
    integer multiple of that size (averaged down), e.g. photo.background(...).

    Then, in linear light, as a camera does and each drawn from ``rng`` unless given:
    an exposure error (stops, N(0, 0.2) within +-0.5), a white-balance error (per
    channel gains, warm or cool, a little tint), a blur (none; Gaussian sigma
    0.3-1 px; or motion along a random direction, 1.5-4 px long), vignetting (corner
    fall-off 0-35%), sensor noise (Gaussian read noise sigma 0.001-0.012, log-uniform,
    plus shot noise of variance shot_noise x signal), and JPEG compression at
    quality 40-95 (encoded and decoded with PIL, so the artefacts are in the image).
    Every draw is made whether or not it is overridden, so giving one leaves the
    others as they were."""
    from scipy.ndimage import convolve, gaussian_filter

    a = np.asarray(alpha, dtype=np.float64)
    if a.ndim != 2:
        raise ValueError(f"alpha: expected an (H, W) array, got shape {a.shape}")
    h, w = a.shape
    c = _image(rgb, "rgb", (h, w))
    bg = _image(background, "background", None)
    if bg.shape[0] % h or bg.shape[1] % w or bg.shape[0] // h != bg.shape[1] // w:
        raise ValueError(f"background: expected shape ({h}, {w}, 3) or an integer multiple of it, got {bg.shape}")
    k = bg.shape[0] // h
    if k > 1:
        bg = bg.reshape(h, k, w, k, 3).mean(axis=(1, 3))
    a = np.clip(a, 0, 1)[..., None]
    if over is not None:
        over = np.asarray(over, dtype=np.float64).reshape(-1)
        if over.shape != (3,):
            raise ValueError(f"over: expected an RGB triple, got {np.asarray(over).tolist()!r}")
        c = np.clip((c - (1 - a) * over) / np.maximum(a, 1e-6), 0, 1)   # straight colours again
    if linear:
        c = linear_to_srgb(c)
    image = srgb_to_linear(a * c + (1 - a) * bg)

    draws = _draw_camera(rng)
    given = {"exposure": exposure, "white_balance": white_balance, "blur_sigma": blur_sigma, "motion_px": motion_px,
             "vignette": vignette, "noise_sigma": noise_sigma, "shot_noise": shot_noise, "quality": quality}
    for name, value in given.items():
        if value is not None:
            draws[name] = np.asarray(value, dtype=np.float64).tolist() if name == "white_balance" else value
            if name in ("blur_sigma", "motion_px"):   # one blur at a time: the one given
                draws["motion_px" if name == "blur_sigma" else "blur_sigma"] = 0.0
    q = draws["quality"]
    if not isinstance(q, (int, np.integer)) or not 1 <= q <= 100:
        raise ValueError(f"quality: expected a JPEG quality from 1 to 100, got {q!r}")
    gains = np.asarray(draws["white_balance"], dtype=np.float64)
    if gains.shape != (3,) or (gains <= 0).any():
        raise ValueError(f"white_balance: expected 3 positive channel gains, got {gains.tolist()!r}")
    image = image * (2.0 ** float(draws["exposure"])) * gains
    if draws["blur_sigma"] > 0:
        image = gaussian_filter(image, (draws["blur_sigma"], draws["blur_sigma"], 0), mode="nearest")
    if draws["motion_px"] > 0:
        kernel = _motion_kernel(float(draws["motion_px"]), float(draws["motion_angle_deg"]))
        image = np.stack([convolve(image[..., i], kernel, mode="nearest") for i in range(3)], -1)
    yy, xx = np.mgrid[0:h, 0:w]
    r2 = (((xx + 0.5) / w - 0.5) ** 2 + ((yy + 0.5) / h - 0.5) ** 2) / 0.5      # 1 in the corners
    image = image * (1 - float(draws["vignette"]) * r2)[..., None]
    noise_rng = np.random.default_rng(draws["noise_seed"])
    sigma = np.sqrt(float(draws["noise_sigma"]) ** 2 + float(draws["shot_noise"]) * np.clip(image, 0, None))
    image = image + sigma * noise_rng.standard_normal(image.shape)
    out = np.round(linear_to_srgb(image) * 255).astype(np.uint8)
    out = _jpeg_roundtrip(out, int(q))
    desc = {k: (round(float(v), 5) if isinstance(v, float) else v) for k, v in draws.items() if k != "noise_seed"}
    desc["white_balance"] = np.round(gains, 4).tolist()
    return out, desc


def _image(value, name, hw) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim != 3 or a.shape[2] != 3 or (hw is not None and a.shape[:2] != hw):
        want = f"({hw[0]}, {hw[1]}, 3)" if hw is not None else "(H, W, 3)"
        raise ValueError(f"{name}: expected shape {want}, got {a.shape}")
    if a.dtype == np.uint8:
        return a.astype(np.float64) / 255
    a = a.astype(np.float64)
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: values must be finite")
    return np.clip(a, 0, 1)


def _draw_camera(rng: np.random.Generator) -> dict:
    """One draw of every camera effect, always in this order (the stream stays fixed)."""
    exposure = float(np.clip(rng.normal(0, 0.2), -0.5, 0.5))
    warm, tint = float(rng.normal(0, 0.04)), float(rng.normal(0, 0.015))
    gains = np.array([1 + warm - 0.5 * tint, 1 + tint, 1 - warm - 0.5 * tint])
    blur = str(rng.choice(["none", "gaussian", "motion"], p=[0.55, 0.3, 0.15]))
    sigma, length, angle = float(rng.uniform(0.3, 1.0)), float(rng.uniform(1.5, 4.0)), float(rng.uniform(0, 180))
    return {"exposure": exposure, "white_balance": gains.tolist(),
            "blur_sigma": sigma if blur == "gaussian" else 0.0, "motion_px": length if blur == "motion" else 0.0,
            "motion_angle_deg": angle, "vignette": float(rng.uniform(0, 0.35)),
            "noise_sigma": float(np.exp(rng.uniform(np.log(0.001), np.log(0.012)))),
            "shot_noise": float(rng.uniform(0, 0.001)), "quality": int(rng.integers(40, 96)),
            "noise_seed": int(rng.integers(2**62))}


def _motion_kernel(length: float, angle_deg: float) -> np.ndarray:
    """A normalised line kernel ``length`` pixels long at ``angle_deg`` (a camera shake
    during the exposure), drawn by splatting points along the line."""
    size = int(np.ceil(length)) // 2 * 2 + 3
    kernel = np.zeros((size, size))
    c = size // 2
    a = np.radians(angle_deg)
    for s in np.linspace(-length / 2, length / 2, 4 * size):
        x, y = c + s * np.cos(a), c - s * np.sin(a)
        x0, y0 = int(np.floor(x)), int(np.floor(y))
        fx, fy = x - x0, y - y0
        for dx, dy, wgt in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)), (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
            kernel[y0 + dy, x0 + dx] += wgt
    return kernel / kernel.sum()


def _jpeg_roundtrip(image: np.ndarray, quality: int) -> np.ndarray:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image, "RGB").save(buffer, format="JPEG", quality=quality)
    buffer.seek(0)
    return np.asarray(Image.open(buffer).convert("RGB")).copy()


def save_jpeg(path: str | Path, image: ArrayLike, quality: int = 90) -> Path:
    """Writes an (H, W, 3) uint8 image as a JPEG of ``quality`` (1-100); returns the path."""
    from PIL import Image

    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8:
        raise ValueError(f"image: expected an (H, W, 3) uint8 array, got {a.dtype} {a.shape}")
    if not isinstance(quality, (int, np.integer)) or not 1 <= quality <= 100:
        raise ValueError(f"quality: expected a JPEG quality from 1 to 100, got {quality!r}")
    path = Path(path)
    if not path.parent.exists():
        raise OSError(f"folder {path.parent} does not exist")
    Image.fromarray(a, "RGB").save(path, format="JPEG", quality=int(quality))
    return path
