"""Views of a pipeline run, a body and a drape.

``show(result)`` for a PipelineResult is a StageView with one page per stage:
the photo, the canonical image, the masks, the pose, the pattern (SVG with panel
names and matching stitch colours), the 3D body and garment, and an editor that
re-meshes and drapes the pattern again. ``show(body)`` and ``show(drape_result)``
are the 3D views on their own. Where the run has a texture stage, the 3D garments
wear their GarmentTexture (a "texture" checkbox turns it off) and each pattern page
shows its atlas.
"""
from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import ipywidgets as widgets
import numpy as np

from dwnb.body import Body
from dwnb.drape import DrapeResult
from dwnb.pipeline import PipelineResult
from dwnb.stages import GarmentTexture, Segmentation
from dwnb.widgets.colours import panel_colour, hex_to_rgb
from dwnb.widgets.image_view import ImageView
from dwnb.widgets.mesh_data import MeshData
from dwnb.widgets.mesh_view import MeshView
from dwnb.widgets.pattern_view import PatternView
from dwnb.widgets.progress import ProgressBar
from dwnb.widgets.show import show
from dwnb.widgets.stage_view import StageView
from dwnb.widgets.texture_view import TextureView

__all__ = ["BodyView", "DrapeView", "PipelineView", "body_mesh", "drape_meshes", "drape_textures", "mask_overlay"]

_SKIN = "#e3c2a8"


def body_mesh(body: Body) -> MeshData:
    V, F = body.skin
    return MeshData(V, F, colour=_SKIN, name="body")


def drape_meshes(result: DrapeResult, textures: Sequence[GarmentTexture | None] | None = None) -> list[MeshData]:
    """One MeshData per garment, each vertex tinted by its panel's colour (as in the SVG).

    textures  one per garment of ``result`` (None where a garment has none), or None: a
              garment with a texture also gets its atlas and ``Garment.atlas_uv()``
    """
    if textures is not None and len(textures) != len(result.garments):
        raise ValueError(f"textures: expected one per garment of the drape ({len(result.garments)}), "
                         f"got {len(textures)}")
    out = []
    for i, g in enumerate(result.garments):
        colours = np.array([hex_to_rgb(panel_colour(k)) for k in range(len(g.panel_names))])[g.vertex_panel]
        texture = textures[i] if textures is not None else None
        if texture is not None and not isinstance(texture, GarmentTexture):
            raise TypeError(f"textures[{i}]: expected a GarmentTexture or None, got {type(texture).__name__}")
        uv, image = (g.atlas_uv(), texture.image) if texture is not None else (None, None)
        out.append(MeshData(result.garment_vertices(i), g.faces, colours=colours, name=g.pattern.name, uv=uv,
                            texture=image))
    return out


def drape_textures(result: PipelineResult, drape: DrapeResult) -> list[GarmentTexture | None]:
    """The texture of each garment of ``drape`` (in its order) that ``result`` has; None
    for a garment without one."""
    out: list[GarmentTexture | None] = [None] * len(drape.garments)
    for g in result.garments:
        if g.drape is drape and g.texture is not None:
            out[g.drape_index] = g.texture
    return out


def mask_overlay(image: np.ndarray, seg: Segmentation) -> np.ndarray:
    """The photo dimmed outside the person, upper garment tinted blue, lower orange."""
    img = np.asarray(image, np.float64) / 255
    out = img * 0.35 + 0.65 * np.where(seg.person[..., None], img, 1.0)
    for mask, colour in ((seg.upper, (0.2, 0.45, 0.95)), (seg.lower, (0.95, 0.55, 0.15))):
        out[mask] = 0.5 * out[mask] + 0.5 * np.array(colour)
    rest = seg.garment & ~seg.upper & ~seg.lower
    out[rest] = 0.5 * out[rest] + 0.5 * np.array((0.3, 0.8, 0.4))
    return np.clip(np.round(out * 255), 0, 255).astype(np.uint8)


class BodyView(MeshView):
    """A body in 3D."""

    def __init__(self, body: Body, **options: Any):
        if not isinstance(body, Body):
            raise TypeError(f"body: expected a dwnb Body, got {type(body).__name__}")
        super().__init__([body_mesh(body)], **options)
        self.body = body


class DrapeView(widgets.VBox):
    """A drape: the body and the garments in 3D, and the drape's report; ``textures``
    as ``drape_meshes`` takes them."""

    def __init__(self, result: DrapeResult, body: bool = True,
                 textures: Sequence[GarmentTexture | None] | None = None, **options: Any):
        if not isinstance(result, DrapeResult):
            raise TypeError(f"result: expected a DrapeResult, got {type(result).__name__}")
        garments = drape_meshes(result, textures)
        meshes = garments + ([body_mesh(result.body)] if body else [])
        self.view = MeshView(meshes, focus=[m.name for m in garments], **options)
        self.report = widgets.HTML(report_html(result.report.to_dict()))
        self.report.add_class("dwnb-drape-report")
        super().__init__([self.view, self.report])
        self.add_class("dwnb-drape-view")
        self.result = result

    @property
    def renderer(self):
        return self.view.renderer


def report_html(report: dict) -> str:
    r = report
    rows = [("wall time", f"{r['wall_time']:.1f} s"), ("frames", r["frames"]),
            ("Newton iterations", r["newton_iterations"]), ("min distance", f"{r['min_distance'] * 1000:.2f} mm"),
            ("intersecting pairs", r["intersecting_pairs"]), ("max strain", f"{r['max_strain']:.3f}"),
            ("largest stitch gap", f"{r['max_stitch_gap'] * 1000:.2f} mm"), ("on the body", r["on_body"])]
    body = "".join(f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
    notes = "".join(f"<li>{html.escape(str(n))}</li>" for n in r.get("notes", ()))
    return (f'<table class="dwnb-report" style="font-size:12px">{body}</table>'
            + (f'<ul style="font-size:12px">{notes}</ul>' if notes else ""))


def _prediction_note(p: Any) -> str:
    """One line on how the pattern was predicted: the transformer's confidence, or the
    retrieval baseline's nearest samples."""
    head = f'<div class="dwnb-prediction" style="font-size:12px"><b>{html.escape(p.method)}</b>: ' \
           f"{html.escape(p.garment_class)}"
    if p.info.get("drape_fallback"):  # the best prediction did not drape: say which did and why
        failed = "; ".join(f"{html.escape(f['class'])}: {html.escape(f['error'][:160])}" for f in p.info["drape_fallback"])
        head += f" (candidate {p.info.get('rank')}: the better ones did not drape, {failed})"
    if "confidence" in p.info:
        c = p.info["confidence"]
        repairs = len(p.info.get("repairs", []))
        proj = p.info.get("projection") or {}
        projected = (f"; projected onto the class's design space ({html.escape(str(proj.get('reason', '')))}: "
                     f"{proj.get('rms_cm', 0):.1f} cm RMS)" if proj.get("applied") else "")
        return (head + f", confidence {c['mean_token_probability']:.2f} (class {c['class_probability']:.2f}, "
                f"{c['tokens']} tokens" + (f", {repairs} repairs" if repairs else "") + ")" + projected + "</div>")
    neighbours = ", ".join(f"{html.escape(n['sample_id'])} ({n['distance']:.3f})" for n in p.neighbours[:3])
    return (head + f", scaled {p.scale:.3f} to the fitted body. {html.escape(p.info.get('note', ''))}"
            + (f"<br>nearest: {neighbours}" if neighbours else "") + "</div>")


class PipelineView(StageView):
    """Every stage of a run, a page each, with the stages' times under the tabs."""

    def __init__(self, result: PipelineResult, width: int = 560):
        if not isinstance(result, PipelineResult):
            raise TypeError(f"result: expected a PipelineResult, got {type(result).__name__}")
        from dwnb.body.estimate import draw_landmarks

        self.result = result
        p = result.prediction
        photo = ImageView(result.image, caption=f"photo, {result.image.shape[1]} x {result.image.shape[0]} px",
                          width=min(width, 480))
        canonical = ImageView(result.canonical.image, caption=f"canonical image ({html.escape(result.canonical.method)})",
                              width=min(width, 480))
        masks = ImageView(mask_overlay(result.image, result.segmentation),
                          caption="garment masks: blue upper, orange lower, green other"
                                  + ("" if result.segmentation.split else " (one garment)"), width=min(width, 480))
        pose = ImageView(draw_landmarks(result.image, result.pose), caption="pose landmarks", width=min(width, 480))
        # one pattern view per garment (outermost first); several garments in tabs
        self.pattern_views = [PatternView(g.prediction.pattern) for g in result.garments]
        self.pattern_view = self.pattern_views[0]
        self.texture_views = [TextureView(g.texture) if g.texture is not None else None for g in result.garments]
        pattern_pages = [widgets.VBox([widgets.HTML(_prediction_note(g.prediction)), v]
                                      + ([t] if t is not None else []))
                         for g, v, t in zip(result.garments, self.pattern_views, self.texture_views)]
        if len(pattern_pages) == 1:
            pattern_page: widgets.Widget = pattern_pages[0]
        else:
            pattern_page = widgets.Tab(children=pattern_pages)
            for k, g in enumerate(result.garments):
                pattern_page.set_title(k, f"{k}: {g.prediction.garment_class} (layer {g.layer})")
        pages = [("Photo", photo), ("Canonical", canonical), ("Masks", masks), ("Pose", pose),
                 ("Pattern", pattern_page)]
        drapes = [g.drape for g in result.garments]
        if result.drape is not None:
            views: list[widgets.Widget] = [DrapeView(result.drape, width=width,
                                                     textures=drape_textures(result, result.drape))]
            if len(result.drape.garments) > 1:
                views.insert(0, widgets.HTML(f"<b>the outfit</b>: {len(result.drape.garments)} garments draped "
                                             "together, the innermost first"))
            # garments draped one by one (the outfit did not drape together): a view each
            views += [DrapeView(d, width=width, textures=drape_textures(result, d))
                      for d in drapes[1:] if d is not None and d is not result.drape]
            self.view3d = views[0] if len(views) == 1 else widgets.VBox(views)
        else:
            self.view3d = widgets.VBox([BodyView(result.body, width=width), widgets.HTML(
                "<i>not draped</i>" + (f": {html.escape(result.errors['drape'])}" if "drape" in result.errors else ""))])
        pages.append(("3D", self.view3d))
        pages.append(("Edit", _EditPage(result)))
        super().__init__(pages, times=result.seconds, selected="Pattern")
        self.add_class("dwnb-pipeline-view")


class _EditPage(widgets.VBox):
    """The predicted pattern in the editor, and a button that drapes the edit on the fitted body."""

    def __init__(self, result: PipelineResult):
        from dwnb.widgets.editor import PatternEditor

        self.result = result
        self.editor = PatternEditor(result.pattern, max_edge=4.0, mesh=True)
        self.drape_button = widgets.Button(description="Drape", button_style="primary")
        self.drape_button.add_class("dwnb-drape-button")
        self.progress = ProgressBar("draping")
        self.status = widgets.HTML()
        self.output = widgets.VBox()
        self.drape_button.on_click(lambda _: self.drape())
        super().__init__([self.editor, widgets.HBox([self.drape_button, self.progress]), self.status, self.output])

    def drape(self):
        from dwnb.drape import DrapeConfig, DrapeError, drape

        if self.editor.garment is None:
            self.status.value = "<b>mesh the pattern first</b>"
            return
        self.drape_button.disabled = True
        self.status.value = "draping..."
        try:
            body = self.result.body
            res = drape(self.editor.garment, body=body, pose=body.pose, config=DrapeConfig(max_edge=4.0),
                        progress=self.progress.stages())
            self.output.children = [DrapeView(res, width=480)]
            self.progress.finish(f"draped in {res.report.wall_time:.1f} s")
            self.status.value = ""
        except (DrapeError, ValueError, RuntimeError) as exc:
            self.status.value = f'<span style="color:#b00">{html.escape(str(exc))}</span>'
        finally:
            self.drape_button.disabled = False


@show.register(PipelineResult)
def _show_result(result: PipelineResult, **options) -> PipelineView:
    return PipelineView(result, **options)


@show.register(Body)
def _show_body(body: Body, **options) -> BodyView:
    return BodyView(body, **options)


@show.register(DrapeResult)
def _show_drape(result: DrapeResult, **options) -> DrapeView:
    return DrapeView(result, **options)
