"""The quickstart notebook in Jupyter Notebook 7 (issue 21), opt-in (``DWNB_NB7_TESTS=1``
and ``pip install notebook``): its page opens ``01_quickstart``, the cells run through the
menu (Run > Run All Cells) and the same checks as in Voila and JupyterLab hold. Not in
`make test`: the notebook's pipeline would run a fourth time there, about 100 s of a
worker, on top of a suite kept under 20 minutes."""
from __future__ import annotations

import os

import pytest

from .harness import NotebookServer, lab_missing_requirements, run_in_app
from .test_browser import (test_3d_canvas_is_not_blank, test_console_has_no_errors_beyond_the_known_harmless_one,
                           test_dragging_turns_the_view, test_switching_tabs_hides_the_canvas)

__all__ = ["test_3d_canvas_is_not_blank", "test_dragging_turns_the_view", "test_switching_tabs_hides_the_canvas",
           "test_console_has_no_errors_beyond_the_known_harmless_one"]


@pytest.fixture(scope="module")
def server():
    if os.environ.get("DWNB_NB7_TESTS") != "1":
        pytest.skip("the Notebook 7 tests are opt-in: DWNB_NB7_TESTS=1, with the notebook package installed")
    pytest.importorskip("notebook", reason="Jupyter Notebook 7 is not installed (pip install 'notebook>=7')")
    reason = lab_missing_requirements()
    if reason:
        pytest.skip(reason)
    nb = NotebookServer().start()
    yield nb
    nb.stop()


@pytest.fixture(scope="module")
def page(server, browser):
    """The notebook opened in Notebook 7 and run through its menu, once for the module."""
    loaded = run_in_app(browser, server, "Notebook 7")
    yield loaded
    loaded.page.close()
