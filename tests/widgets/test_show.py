"""show(obj): one view per type, a clear error for the rest, and no widget import with dwnb."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import dwnb
from dwnb.widgets import GarmentView, PatternView, show


def test_import_dwnb_does_not_import_the_widget_libraries():
    code = "import sys, dwnb; print('ipywidgets' in sys.modules, 'pythreejs' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_show_dispatches_on_the_type(skirt, skirt_garment):
    assert isinstance(dwnb.show(skirt), PatternView)
    assert isinstance(show(skirt_garment), GarmentView)


@pytest.mark.parametrize("bad", [42, "pattern.json", None, np.zeros((3, 3))])
def test_show_of_an_unsupported_object_names_the_supported_types(bad):
    with pytest.raises(TypeError, match=r"no view for \w+ objects; supported types: Body, DrapeResult, Garment, "
                                        r"GarmentTexture, Pattern, PipelineResult"):
        dwnb.show(bad)
