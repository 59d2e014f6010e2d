"""The example notebooks are committed with their outputs stripped and are valid
notebooks; `make test` runs each of them top to bottom with nbmake (a real Jupyter
kernel): `pytest --nbmake notebooks`."""
from __future__ import annotations

from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def test_the_numbered_notebooks_are_there():
    names = [p.stem for p in NOTEBOOKS]
    for stem in ("01_quickstart", "02_patterns", "03_drape", "04_dataset"):
        assert stem in names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_is_stripped_and_valid(path):
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert not cell.get("outputs") and cell.get("execution_count") is None, \
                f"{path.name}: outputs must be stripped before committing"
