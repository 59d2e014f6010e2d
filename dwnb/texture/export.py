"""Writing textured garments: a glTF binary with the texture on the draped garment
and on the flat pattern beside it, a PNG per panel (with the mask of what the photo
saw), and the printable pattern with the fabric at 1:1 (PDF tiles and SVG, through
``dwnb.pattern``'s exports).
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from dwnb.mesh.garment import Garment
from dwnb.pattern.pattern import Pattern
from dwnb.stages import GarmentTexture
from dwnb.units import CM

__all__ = ["textured_trimesh", "flat_trimesh", "save_textured_glb", "save_panel_images", "save_printable"]

FLAT_GAP_M = 0.3   # the flat patterns stand this far to the right of the draped scene


def _material(texture: GarmentTexture, name: str):
    import trimesh
    from PIL import Image

    return trimesh.visual.material.PBRMaterial(name=name, baseColorTexture=Image.fromarray(texture.image, "RGB"),
                                               metallicFactor=0.0, roughnessFactor=0.9, doubleSided=True)


def textured_trimesh(garment: Garment, vertices: np.ndarray, texture: GarmentTexture | None, name: str = "garment"):
    """A trimesh.Trimesh of ``garment`` at ``vertices`` (#V, 3) with its atlas UVs and,
    where given, ``texture`` as the glTF base colour."""
    import trimesh

    uv = garment.atlas_uv()
    visual = trimesh.visual.TextureVisuals(uv=uv, material=None if texture is None else _material(texture, name))
    return trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), garment.faces, visual=visual, process=False)


def flat_trimesh(garment: Garment, texture: GarmentTexture | None, origin: Sequence[float] = (0.0, 0.0, 0.0),
                 name: str = "pattern"):
    """The garment's panels flat in the plane z = origin[2], facing +z, as the atlas lays
    them out (metres, true to scale), textured like the garment."""
    from dwnb.mesh.garment import atlas_layout

    _, side = atlas_layout(garment)
    uv = garment.atlas_uv()
    flat = np.column_stack([uv * side * CM, np.zeros(len(uv))]) + np.asarray(origin, dtype=np.float64)
    return textured_trimesh(garment, flat, texture, name)


def save_textured_glb(path: str | Path, garments: Sequence[tuple[Garment, np.ndarray, GarmentTexture | None]],
                      flat: bool = True, body: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """One GLB with every (garment, draped vertices, texture) and, with ``flat``, each
    garment's flat pattern standing to the right of the scene, side by side."""
    import trimesh

    path = Path(path)
    scene = trimesh.Scene()
    right = -np.inf
    for k, (g, V, tex) in enumerate(garments):
        scene.add_geometry(textured_trimesh(g, V, tex, f"garment_{k}"), node_name=f"garment_{k}",
                           geom_name=f"garment_{k}")
        right = max(right, float(np.max(np.asarray(V)[:, 0])))
    if body is not None:
        bv, bf = body
        scene.add_geometry(trimesh.Trimesh(bv, bf, process=False), node_name="body", geom_name="body")
        right = max(right, float(np.max(bv[:, 0])))
    if flat:
        x = right + FLAT_GAP_M
        for k, (g, _, tex) in enumerate(garments):
            mesh = flat_trimesh(g, tex, (x, 0.0, 0.0), f"pattern_{k}")
            scene.add_geometry(mesh, node_name=f"pattern_{k}", geom_name=f"pattern_{k}")
            x = float(mesh.vertices[:, 0].max()) + FLAT_GAP_M / 2
    path.write_bytes(scene.export(file_type="glb"))
    return path


def save_panel_images(folder: str | Path, texture: GarmentTexture, prefix: str = "") -> dict[str, str]:
    """``<prefix>texture.png`` (the atlas), ``<prefix>texture_seen.png`` (255 seen, 128
    filled, 0 outside the panels) and per panel ``<prefix>panel_<name>.png`` (RGBA, alpha
    0 outside the panel) and ``<prefix>panel_<name>_seen.png``; returns {file: what it is}."""
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = {}
    Image.fromarray(texture.image, "RGB").save(folder / f"{prefix}texture.png")
    files[f"{prefix}texture.png"] = (f"the texture atlas in the pattern's UV ({texture.texels_per_cm:.2f} texels "
                                     f"per cm, {texture.method})")
    inside = texture.inside if texture.inside is not None else np.ones(texture.coverage.shape, bool)
    seen = np.where(texture.coverage, 255, np.where(inside, 128, 0)).astype(np.uint8)
    Image.fromarray(seen, "L").save(folder / f"{prefix}texture_seen.png")
    files[f"{prefix}texture_seen.png"] = "which texels the photo saw: 255 seen, 128 filled, 0 outside the panels"
    for name, panel in texture.panels.items():
        Image.fromarray(panel.image, "RGBA").save(folder / f"{prefix}panel_{name}.png")
        files[f"{prefix}panel_{name}.png"] = (f"panel {name}'s fabric, {panel.texels_per_cm:.2f} texels per cm, "
                                              f"lower-left corner at ({panel.origin[0]:.2f}, {panel.origin[1]:.2f}) "
                                              f"cm of the panel; filled by {texture.fills.get(name, '?')}")
        mask = texture.panel_seen.get(name)
        if mask is not None:
            Image.fromarray((mask * 255).astype(np.uint8), "L").save(folder / f"{prefix}panel_{name}_seen.png")
            files[f"{prefix}panel_{name}_seen.png"] = f"panel {name}'s texels the photo saw (255)"
    return files


def save_printable(pattern: Pattern, texture: GarmentTexture, folder: str | Path, stem: str = "pattern_textured",
                   seam_allowance: float = 1.0, paper: str = "A4") -> dict[str, str]:
    """The pattern with its fabric at 1:1: ``<stem>.pdf`` (tiled pages) and ``<stem>.svg``,
    with a ``seam_allowance`` cm cutting line filled with the fabric."""
    from dwnb.pattern.export_pdf import save_pdf
    from dwnb.pattern.export_svg import save_svg

    folder = Path(folder)
    save_pdf(pattern, folder / f"{stem}.pdf", seam_allowance=seam_allowance, paper=paper, textures=texture.panels)
    save_svg(pattern, folder / f"{stem}.svg", seam_allowance=seam_allowance, textures=texture.panels)
    return {f"{stem}.pdf": f"the pattern with its fabric at 1:1 on {paper} tiles, {seam_allowance:g} cm seam allowance "
                           "(print at 100%)",
            f"{stem}.svg": f"the same, one true-to-scale SVG (cm), {seam_allowance:g} cm seam allowance"}
