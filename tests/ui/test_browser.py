"""The notebook views in a real browser: Voila serves the notebook (harness.NOTEBOOK),
headless Chromium renders its widgets (WebGL through SwiftShader).

The tests share one page and run in file order: each selects the tab it needs.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .harness import ROOT, changed_fraction, drawn_fraction, png_pixels, wait_until

SCREENSHOT = ROOT / "docs" / "images" / "quickstart.png"


def visible_canvas(page, scope=None):
    scope = scope if scope is not None else page.stage()
    return scope.locator("canvas:visible").first


def canvas_pixels(canvas):
    return png_pixels(canvas.screenshot())


def test_3d_canvas_is_not_blank(page):
    page.select_tab("3D")
    canvas = visible_canvas(page)
    canvas.wait_for(state="visible", timeout=20_000)
    box = canvas.bounding_box()
    assert box["width"] > 100 and box["height"] > 100, box
    # the garment covers a good part of the view and is drawn in several colours
    wait_until(lambda: drawn_fraction(canvas_pixels(canvas)) > 0.1, what="the garment to be drawn")
    pixels = canvas_pixels(canvas)
    assert pixels.reshape(-1, 3).std(axis=0).max() > 20
    assert len(np.unique(pixels.reshape(-1, 3) // 16, axis=0)) > 8


def test_dragging_turns_the_view(page):
    page.select_tab("3D")
    canvas = visible_canvas(page)
    before = canvas_pixels(canvas)
    box = canvas.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    mouse = page.page.mouse
    mouse.move(x, y)
    mouse.down()
    mouse.move(x + 150, y + 40, steps=12)
    mouse.up()
    wait_until(lambda: changed_fraction(before, canvas_pixels(canvas)) > 0.05, what="the view to turn")
    # still a garment on screen, seen from elsewhere
    assert drawn_fraction(canvas_pixels(canvas)) > 0.05


def test_switching_tabs_hides_the_canvas(page):
    page.select_tab("3D")
    stage = page.stage()
    wait_until(lambda: stage.locator("canvas:visible").count() == 1, what="the 3D page's canvas")
    page.select_tab("Pattern")
    wait_until(lambda: stage.locator("canvas:visible").count() == 0, what="every canvas to hide")
    assert stage.locator(".dwnb-pattern-view").first.is_visible()


def test_pattern_drawing_shows_every_panel(page):
    page.select_tab("Pattern")
    view = page.stage().locator(".dwnb-pattern-view").first
    listed = [t.strip() for t in view.locator(".dwnb-panel-name").all_inner_texts()]
    assert listed, "the side panel lists no panels"
    groups = view.locator("svg.dwnb-pattern-svg g.panel")
    drawn = [groups.nth(i).get_attribute("data-panel") for i in range(groups.count())]
    assert sorted(drawn) == sorted(listed)
    for i in range(groups.count()):
        box = groups.nth(i).bounding_box()
        assert box is not None and box["width"] > 5 and box["height"] > 5, (drawn[i], box)
        name = groups.nth(i).locator("text.panel-name").first.text_content()
        assert name == drawn[i]
    # each stitch letter is drawn on two edges, in one colour
    stitches = view.locator("path.stitch")
    colours: dict[str, set] = {}
    counts: dict[str, int] = {}
    for i in range(stitches.count()):
        label = stitches.nth(i).get_attribute("data-stitch")
        colours.setdefault(label, set()).add(stitches.nth(i).get_attribute("stroke"))
        counts[label] = counts.get(label, 0) + 1
    assert colours and all(len(c) == 1 for c in colours.values()), colours
    assert all(n == 2 for n in counts.values()), counts


def test_an_edit_changes_the_drawing_and_after_meshing_the_3d_view(page):
    page.select_tab("Edit")
    editor = page.stage().locator(".dwnb-pattern-editor").first
    svg = editor.locator("svg.dwnb-pattern-svg").first
    canvas = visible_canvas(page, editor)
    canvas.wait_for(state="visible", timeout=20_000)
    wait_until(lambda: drawn_fraction(canvas_pixels(canvas)) > 0.05, what="the editor's 3D view")
    panel = editor.locator(".dwnb-edit-panel select").first.input_value()
    outline = svg.locator(f'g.panel[data-panel="{panel}"] path.outline').first
    svg_before, outline_before = svg.inner_html(), outline.get_attribute("d")
    pixels_before = canvas_pixels(canvas)

    width = editor.locator(".dwnb-edit-width input").first
    width.fill("1.6")
    width.press("Enter")
    wait_until(lambda: outline.get_attribute("d") != outline_before, what="the panel's outline to change")
    assert svg.inner_html() != svg_before
    wait_until(lambda: "press Mesh" in editor.locator(".dwnb-status").first.inner_text(),
               what="the editor to say the 3D view is out of date")
    # nothing re-meshed yet: the 3D view is as it was
    assert changed_fraction(pixels_before, canvas_pixels(canvas)) < 0.01

    editor.locator(".dwnb-mesh-button").first.click()
    wait_until(lambda: changed_fraction(pixels_before, canvas_pixels(canvas)) > 0.01,
               what="the re-meshed garment in the 3D view")
    wait_until(lambda: "vertices" in editor.locator(".dwnb-progress").first.inner_text(),
               what="the progress bar's report")
    wait_until(lambda: "press Mesh" not in editor.locator(".dwnb-status").first.inner_text(),
               what="the out-of-date note to go")


def test_readme_screenshot(page, tmp_path):
    """The README's picture of the view, taken from this page (written to docs/images
    only with DWNB_UPDATE_SCREENSHOTS=1, so a test run leaves the checkout as it was)."""
    page.select_tab("3D")
    page.stage().locator("button:visible", has_text="reset view").first.click()  # the front view
    page.page.wait_for_timeout(1500)
    target = SCREENSHOT if os.environ.get("DWNB_UPDATE_SCREENSHOTS") == "1" else tmp_path / SCREENSHOT.name
    page.stage().screenshot(path=str(target))
    pixels = png_pixels(Path(target).read_bytes())
    assert pixels.shape[0] > 300 and pixels.shape[1] > 800
    assert drawn_fraction(pixels) > 0.05


def test_console_has_no_errors_beyond_the_known_harmless_one(page, server):
    page.page.wait_for_timeout(500)  # late messages of the interactions above
    assert page.unexpected_console_errors() == []
    assert "Traceback" not in server.log(), server.log()[-4000:]
