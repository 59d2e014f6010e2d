"""Fixtures of the widget tests (no browser): a template and its mesh."""
from __future__ import annotations

import pytest

pytest.importorskip("ipywidgets")
pytest.importorskip("pythreejs")

import dwnb  # noqa: E402
from dwnb.pattern.templates import load_template  # noqa: E402


@pytest.fixture(scope="module")
def skirt():
    """The four-panel skirt template: design parameters at neutral, 8 stitches."""
    return load_template("skirt_4_panels")


@pytest.fixture(scope="module")
def skirt_garment(skirt):
    return dwnb.mesh_pattern(skirt, max_edge=4.0)
