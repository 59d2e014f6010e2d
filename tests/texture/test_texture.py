"""The texture stage: colour difference, atlas, bake (visibility, mask, shading), fill,
the stage and its outputs. Scenes are rendered by dwnb's own renderer from a known
texture, so what the stage bakes can be compared texel by texel."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.core.camera import Camera
from dwnb.core.render import RenderMesh, render
from dwnb.mesh.garment import mesh_pattern
from dwnb.pattern.templates import load_template
from dwnb.texture import PhotoTexturer, bake, delta_e_2000, fill, make_atlas, srgb_to_lab
from dwnb.texture.fill import find_lattice, panel_pairs, seam_difference


# --------------------------------------------------------------------------- colour
# (L, a, b) pairs and their CIEDE2000 difference, from Sharma, Wu and Dalal (2005)'s test data
SHARMA = [((50.0, 2.6772, -79.7751), (50.0, 0.0, -82.7485), 2.0425),
          ((50.0, 3.1571, -77.2803), (50.0, 0.0, -82.7485), 2.8615),
          ((50.0, 2.8361, -74.0200), (50.0, 0.0, -82.7485), 3.4412),
          ((50.0, -1.3802, -84.2814), (50.0, 0.0, -82.7485), 1.0000),
          ((50.0, 2.5, 0.0), (73.0, 25.0, -18.0), 27.1492),
          ((50.0, 2.5, 0.0), (61.0, -5.0, 29.0), 22.8977),
          ((50.0, 2.5, 0.0), (56.0, -27.0, -3.0), 31.9030),
          ((50.0, 2.5, 0.0), (58.0, 24.0, 15.0), 19.4535)]


def test_ciede2000_matches_the_published_test_pairs():
    a = np.array([p[0] for p in SHARMA])
    b = np.array([p[1] for p in SHARMA])
    expected = np.array([p[2] for p in SHARMA])
    assert np.allclose(delta_e_2000(a, b), expected, atol=1e-4)
    assert np.allclose(delta_e_2000(b, a), expected, atol=1e-4)   # symmetric
    assert delta_e_2000(a, a).max() == 0


def test_lab_of_srgb_primaries():
    lab = srgb_to_lab(np.array([[255, 255, 255], [0, 0, 0], [255, 0, 0]], np.uint8))
    assert np.allclose(lab[0], [100, 0, 0], atol=0.01) and np.allclose(lab[1], 0, atol=1e-9)
    assert np.allclose(lab[2], [53.24, 80.09, 67.20], atol=0.05)
    with pytest.raises(ValueError, match="expected"):
        srgb_to_lab(np.zeros((4, 2)))


# --------------------------------------------------------------------------- scene
@pytest.fixture(scope="module")
def tee():
    return mesh_pattern(load_template("tee"), max_edge=4.0)


@pytest.fixture(scope="module")
def atlas(tee):
    return make_atlas(tee, 6.0)


def _stripes(atlas, period_cm=4.0, colours=((0.80, 0.20, 0.20), (0.90, 0.90, 0.80))):
    N = atlas.size
    c = (np.arange(N) + 0.5) / atlas.texels_per_cm
    _, Y = np.meshgrid(c, atlas.side_cm - c)
    band = (np.floor(Y / (period_cm / 2)) % 2) == 0
    tex = np.where(band[..., None], np.array(colours[0]), np.array(colours[1]))
    return np.round(tex * 255).astype(np.uint8)


def _photo(garment, texture, camera, extra=()):
    meshes = [RenderMesh(garment.vertices, garment.faces, uv=garment.atlas_uv(), texture=texture)] + list(extra)
    return render(meshes, camera, shading="lambert")


def test_the_atlas_maps_every_texel_onto_its_face(tee, atlas):
    assert atlas.texels_per_cm >= 6.0 and atlas.size == atlas.face.shape[0]
    inside = atlas.inside
    assert 0.2 < inside.mean() < 0.9
    # the barycentric point of each texel's face in atlas uv is the texel's centre
    uv = tee.atlas_uv()
    rows, cols = np.nonzero(inside)
    f = tee.faces[atlas.face[inside]]
    p = np.einsum("kj,kjd->kd", atlas.barycentrics[inside], uv[f])
    centre = np.column_stack([(cols + 0.5) / atlas.size, 1 - (rows + 0.5) / atlas.size])
    assert np.abs(p - centre).max() < 1e-6
    assert (atlas.panel[inside] == tee.face_panel[atlas.face[inside]]).all()
    with pytest.raises(ValueError, match="texels a side"):
        make_atlas(tee, 100.0)
    with pytest.raises(ValueError, match="positive"):
        make_atlas(tee, 0)


def test_panel_images_sit_in_the_panels_own_frame(tee, atlas):
    img = _stripes(atlas)
    panels = atlas.panel_images(img)
    assert set(panels) == set(tee.panel_names)
    for k, name in enumerate(tee.panel_names):
        p = panels[name]
        lo, hi = p.bounds
        outline = tee.uv[tee.vertex_panel == k]
        # the image covers the panel's outline to within a texel
        assert (outline.min(0) >= lo - 1 / p.texels_per_cm).all() and (outline.max(0) <= hi + 1 / p.texels_per_cm).all()
        assert p.image[..., 3].any() and not p.image[..., 3].all()


def test_a_rendered_photo_bakes_back_to_its_texture(tee, atlas):
    truth = _stripes(atlas)
    cam = Camera.framing(tee.vertices, azimuth_deg=15, width=400, height=400)
    res = _photo(tee, truth, cam)
    seen = bake(atlas, res.rgb, cam, tee.vertices, res.object_id == 0, (), "renderer")
    assert seen.stats["inside"] > seen.stats["unoccluded"] >= seen.stats["in_mask"] > 0
    de = delta_e_2000(srgb_to_lab(seen.colour[seen.seen]), srgb_to_lab(truth[seen.seen]))
    assert np.median(de) < 1.0 and de.mean() < 4.0
    # the back panel is behind the front: seen only through the neckline and past the sides
    back = atlas.panel == tee.panel_names.index("back")
    assert seen.seen[back].mean() < 0.25
    front = atlas.panel == tee.panel_names.index("front")
    assert seen.seen[front].mean() > 0.9
    # without removing the shading the colours are darker
    raw = bake(atlas, res.rgb, cam, tee.vertices, res.object_id == 0, (), "none")
    de_raw = delta_e_2000(srgb_to_lab(raw.colour[seen.seen]), srgb_to_lab(truth[seen.seen]))
    assert de_raw.mean() > de.mean()


def test_the_fitted_shading_recovers_the_fabric_under_an_unknown_light(tee, atlas):
    from dwnb.core.render import Light

    truth = np.full((atlas.size, atlas.size, 3), (150, 110, 60), np.uint8)
    V = tee.vertices.copy()
    # bend the front panel around a vertical axis so that its normals vary
    V[:, 2] += 0.8 * (V[:, 0] - V[:, 0].mean()) ** 2
    cam = Camera.framing(V, azimuth_deg=0, width=400, height=400)
    lights = [Light((0.6, 0.3, 0.75), (0.9, 0.9, 0.9))]
    res = render([RenderMesh(V, tee.faces, uv=tee.atlas_uv(), texture=truth)], cam, shading="lambert",
                 lights=lights, ambient=0.2)
    errors = {}
    for mode in ("fit", "none"):
        ob = bake(atlas, res.rgb, cam, V, res.object_id == 0, (), mode)
        lab = srgb_to_lab(ob.colour[ob.seen])
        # the spread of lightness over the panel: a uniform fabric should come out uniform
        errors[mode] = float(np.std(lab[:, 0]))
    assert errors["fit"] < 0.5 * errors["none"]


def test_what_is_hidden_or_outside_the_mask_is_not_seen(tee, atlas):
    truth = _stripes(atlas)
    cam = Camera.framing(tee.vertices, azimuth_deg=0, width=300, height=300)
    lo, hi = tee.vertices.min(0), tee.vertices.max(0)
    # a plate in front of the garment's left half
    z = hi[2] + 0.05
    x0, x1 = lo[0] - 0.1, 0.5 * (lo[0] + hi[0])
    plate_v = np.array([[x0, lo[1] - 0.1, z], [x1, lo[1] - 0.1, z], [x1, hi[1] + 0.1, z], [x0, hi[1] + 0.1, z]])
    plate_f = np.array([[0, 1, 2], [0, 2, 3]])
    res = _photo(tee, truth, cam, [RenderMesh(plate_v, plate_f)])
    everywhere = np.ones(res.object_id.shape, bool)
    hidden = bake(atlas, res.rgb, cam, tee.vertices, everywhere, [(plate_v, plate_f)])
    free = bake(atlas, res.rgb, cam, tee.vertices, everywhere, [])
    assert hidden.stats["unoccluded"] < 0.7 * free.stats["unoccluded"]
    P = atlas.texel_points(tee.vertices, hidden.seen)
    assert (P[:, 0] > x1 - 0.01).all()
    # a mask of the image's right half only
    half = np.zeros_like(everywhere)
    half[:, 150:] = True
    masked = bake(atlas, res.rgb, cam, tee.vertices, half, [])
    uv, _ = cam.project(atlas.texel_points(tee.vertices, masked.seen))
    assert (uv[:, 0] >= 149).all()
    with pytest.raises(ValueError, match="mask"):
        bake(atlas, res.rgb, cam, tee.vertices, half[:10], [])
    with pytest.raises(ValueError, match="shading"):
        bake(atlas, res.rgb, cam, tee.vertices, half, [], "sunlight")


# --------------------------------------------------------------------------- fill
def test_front_and_back_and_the_sleeves_are_matching_panels(tee, atlas):
    pairs = panel_pairs(atlas)
    names = tee.panel_names
    assert {names[a]: names[b] for a, b in pairs.items()}.get("back") == "front"
    assert all(pairs[b] == a for a, b in pairs.items())


def test_a_print_continues_its_period_and_the_back_takes_the_front(tee, atlas):
    truth = _stripes(atlas, period_cm=4.0)
    cam = Camera.framing(tee.vertices, azimuth_deg=10, width=400, height=400)
    res = _photo(tee, truth, cam)
    seen = bake(atlas, res.rgb, cam, tee.vertices, res.object_id == 0, (), "renderer")
    out = fill(atlas, seen.colour, seen.seen)
    assert (out.seen | out.filled).sum() == atlas.inside.sum() and not (out.seen & out.filled).any()
    assert out.methods["back"].startswith("matching panel front")
    lattice = np.array(out.stats["lattice_cm"])
    # one of the lattice's shifts crosses the stripes by one period (4 cm in y)
    assert np.isclose(np.abs(lattice[:, 1]).max(), 4.0, atol=0.35) or np.isclose(np.abs(lattice[:, 1]).min(), 4.0,
                                                                                   atol=0.35)
    de_fill = delta_e_2000(srgb_to_lab(out.image[out.filled]), srgb_to_lab(truth[out.filled])).mean()
    flat = seen.colour[seen.seen].mean(0)
    de_flat = delta_e_2000(srgb_to_lab(np.broadcast_to(flat, (int(out.filled.sum()), 3))),
                           srgb_to_lab(truth[out.filled])).mean()
    assert de_fill < 0.6 * de_flat
    assert out.stats["seam_difference_after"] < out.stats["seam_difference_before"]


def test_find_lattice_on_dots_and_on_noise():
    n, tpc = 160, 4.0
    c = (np.arange(n) + 0.5) / tpc
    X, Y = np.meshgrid(c, c)
    dots = ((np.mod(X, 3.0) - 1.5) ** 2 + (np.mod(Y, 2.0) - 1.0) ** 2 < 0.4).astype(float)
    known = np.ones((n, n), bool)
    known[:, n // 2:] = False
    lattice, corr = find_lattice(dots, known, tpc)
    lengths = sorted(np.linalg.norm(lattice, axis=1))
    assert corr > 0.9 and np.isclose(lengths[0], 2.0, atol=0.3) and np.isclose(lengths[1], 3.0, atol=0.3)
    noise = np.random.default_rng(0).random((n, n))
    assert find_lattice(noise, known, tpc) is None


def test_a_plain_fabric_fills_with_its_colour(tee, atlas):
    rng = np.random.default_rng(1)
    base = np.array([0.2, 0.35, 0.6])
    colour = np.clip(base + rng.normal(0, 0.02, (atlas.size, atlas.size, 3)), 0, 1)
    seen = atlas.panel == tee.panel_names.index("front")
    # a hand inside the mask: a skin-coloured blob on the seen front
    rows, cols = np.nonzero(seen)
    r0, c0 = rows.mean().astype(int), cols.mean().astype(int)
    colour[r0 - 10:r0 + 10, c0 - 10:c0 + 10] = (0.85, 0.65, 0.55)
    out = fill(atlas, colour, seen)
    assert out.stats["lattice_cm"] is None
    assert out.stats["outliers_rejected"] >= 400 and not out.seen[r0, c0] and out.filled[r0, c0]
    assert np.abs(out.image[out.filled].mean(0) - base).max() < 0.02
    assert np.abs(out.image[r0, c0] - base).max() < 0.1
    with pytest.raises(ValueError, match="nothing of the garment is seen"):
        fill(atlas, colour, np.zeros_like(seen))


def test_seams_join_filled_panels_to_seen_ones(tee, atlas):
    # the front is seen red and the back blue; the sleeves, unseen, are filled with the mean of
    # both (purple) and then pulled towards the colour of the panel each is sewn to
    colour = np.zeros((atlas.size, atlas.size, 3))
    front = atlas.panel == tee.panel_names.index("front")
    back = atlas.panel == tee.panel_names.index("back")
    colour[front] = (0.9, 0.1, 0.1)
    colour[back] = (0.1, 0.1, 0.9)
    out = fill(atlas, colour, front | back)
    before, after = out.stats["seam_difference_before"], out.stats["seam_difference_after"]
    assert before > 0.1 and after < 0.5 * before
    assert np.isclose(seam_difference(atlas, out.image, out.seen).mean(), after, atol=1e-4)


# --------------------------------------------------------------------------- the stage
def _drape_of(garment, body=None):
    from dwnb.body import make_body
    from dwnb.stages import DrapeResult

    body = body or make_body()
    return DrapeResult((garment,), garment.vertices, garment.faces, (0,), body, body, None)  # type: ignore[arg-type]


def test_the_stage_paints_a_garment_and_writes_its_outputs(tee, tmp_path):
    import trimesh
    from PIL import Image

    from dwnb.texture.export import save_panel_images, save_printable, save_textured_glb

    drape = _drape_of(tee)
    atlas = make_atlas(tee, 5.0)
    truth = _stripes(atlas)
    cam = Camera.framing(tee.vertices, azimuth_deg=0, width=320, height=320)
    res = render([RenderMesh(drape.body.vertices, drape.body.faces),
                  RenderMesh(tee.vertices, tee.faces, uv=tee.atlas_uv(), texture=truth)], cam)
    tex = PhotoTexturer(texels_per_cm=5.0)(res.rgb, cam, drape, 0, res.object_id == 1)
    assert tex.image.shape == (atlas.size, atlas.size, 3) and tex.image.dtype == np.uint8
    assert 0.1 < tex.seen_share < 0.9 and set(tex.panels) == set(tee.panel_names)
    assert set(tex.stats["seconds"]) == {"atlas", "bake", "fill", "total"}
    for name, mask in tex.panel_seen.items():
        assert mask.shape == tex.panels[name].image.shape[:2]
    files = save_panel_images(tmp_path, tex)
    assert "texture.png" in files and all((tmp_path / f).is_file() for f in files)
    seen_png = np.asarray(Image.open(tmp_path / "texture_seen.png"))
    assert set(np.unique(seen_png)) <= {0, 128, 255} and (seen_png == 255).sum() == tex.coverage.sum()
    save_textured_glb(tmp_path / "t.glb", [(tee, tee.vertices, tex)])
    scene = trimesh.load(tmp_path / "t.glb")
    assert {"garment_0", "pattern_0"} <= set(scene.geometry)
    flat = scene.geometry["pattern_0"]
    assert np.ptp(flat.vertices[:, 2]) < 1e-9 and flat.visual.material.baseColorTexture is not None
    printable = save_printable(tee.pattern, tex, tmp_path)
    assert all((tmp_path / f).stat().st_size > 0 for f in printable)
    with pytest.raises(ValueError, match="index"):
        PhotoTexturer()(res.rgb, cam, drape, 3, res.object_id == 1)
    with pytest.raises(ValueError, match="shading"):
        PhotoTexturer(shading="sun")
    # nothing of the garment in the mask: a clear error
    with pytest.raises(ValueError, match="nothing of the garment is seen"):
        PhotoTexturer(texels_per_cm=2.0)(res.rgb, cam, drape, 0, np.zeros(res.object_id.shape, bool))


def test_a_drape_that_misses_the_mask_takes_the_photos_garment_colour(tee):
    drape = _drape_of(tee)
    cam = Camera.framing(tee.vertices, azimuth_deg=0, width=200, height=200)
    photo = np.full((200, 200, 3), 40, np.uint8)
    photo[:, :30] = (200, 30, 60)
    mask = np.zeros((200, 200), bool)
    mask[:, :30] = True   # the garment in the photo is at the left edge, the drape in the middle
    tex = PhotoTexturer(texels_per_cm=2.0)(photo, cam, drape, 0, mask)
    assert tex.seen_share < 0.02 and set(tex.fills.values()) == {"the photo's garment colour"}
    assert np.abs(tex.image[tex.inside & ~tex.coverage].astype(int) - (200, 30, 60)).max() <= 1
