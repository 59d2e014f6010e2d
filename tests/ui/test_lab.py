"""The quickstart notebook in JupyterLab 4 (issue 21): the Lab UI opens
``01_quickstart``, its cells run through the menu (Run > Run All Cells), and the same
checks as in Voila hold: the 3D canvas draws the garment and turns when dragged, the
tabs switch, and running the notebook logs no console error (what the Lab UI logs while
it starts is its own) and no traceback on the server."""
from __future__ import annotations

import os

import pytest

from .harness import LabServer, lab_missing_requirements, run_in_app
from .test_browser import (test_3d_canvas_is_not_blank, test_console_has_no_errors_beyond_the_known_harmless_one,
                           test_dragging_turns_the_view, test_switching_tabs_hides_the_canvas)

__all__ = ["test_3d_canvas_is_not_blank", "test_dragging_turns_the_view", "test_switching_tabs_hides_the_canvas",
           "test_console_has_no_errors_beyond_the_known_harmless_one"]


@pytest.fixture(scope="module")
def server():
    if os.environ.get("DWNB_LAB_TESTS") == "0":
        pytest.skip("the JupyterLab tests are turned off here (DWNB_LAB_TESTS=0)")
    reason = lab_missing_requirements()
    if reason:
        pytest.skip(reason)
    lab = LabServer().start()
    yield lab
    lab.stop()


@pytest.fixture(scope="module")
def page(server, browser):
    """The notebook opened in the Lab UI and run through its menu, once for the module."""
    loaded = run_in_app(browser, server, "JupyterLab")
    yield loaded
    loaded.page.close()
