"""The random-drape campaign's helpers (benchmarks/drape_campaign.py): a case is fixed
by (seed, index) alone, failures are classed by reason, the meshes round-trip."""
import importlib.util
import sys
from pathlib import Path

import numpy as np

from dwnb.drape import DrapeError
from dwnb.pattern.templates import TEMPLATE_CLASSES

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "drape_campaign.py"
_spec = importlib.util.spec_from_file_location("drape_campaign", _PATH)
campaign = importlib.util.module_from_spec(_spec)
sys.modules["drape_campaign"] = campaign
_spec.loader.exec_module(campaign)


def test_a_case_is_fixed_by_its_seed_and_index():
    cases = [campaign.sample_case(0, k) for k in range(24)]
    assert cases == [campaign.sample_case(0, k) for k in range(24)]
    assert [c.garment_class for c in cases[:12]] == list(TEMPLATE_CLASSES)
    assert len({tuple(c.shape.values()) for c in cases}) == 24
    assert campaign.sample_case(1, 0).shape != cases[0].shape
    a = campaign._design(cases[3]).pattern
    b = campaign._design(campaign.sample_case(0, 3)).pattern
    assert a.to_dict() == b.to_dict()


def test_failures_are_classed_by_reason():
    assert campaign.reason_of(DrapeError("sewing: the largest stitch gap is still 12.0 mm after 60 steps")) \
        == "seams do not close"
    assert campaign.reason_of(DrapeError("'x' is too small for the body: ...")) == "too small"
    assert campaign.reason_of(DrapeError("something new")) == "DrapeError (other)"
    assert campaign.reason_of(KeyError("k")) == "bug: KeyError"


def test_meshes_round_trip(tmp_path):
    V = np.random.default_rng(0).normal(size=(5, 3))
    F = np.array([[0, 1, 2], [2, 3, 4]])
    campaign._write_obj(tmp_path / "m.obj", V, F)
    V2, F2 = campaign.read_obj(tmp_path / "m.obj")
    assert np.array_equal(F2, F)
    assert np.allclose(V2, V, rtol=1e-8, atol=1e-12)


def test_open_seams_are_joined_for_ipctk():
    """Two triangles whose shared edge is an open seam (two pairs of stitched vertices
    1e-7 m apart): joined, they share the edge; a face the join collapses is dropped."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 1e-7], [0, 1, 1e-7], [1, 1, 0]], float)
    F = np.array([[0, 1, 2], [3, 5, 4], [1, 3, 5]])
    seams = np.array([[1, 3], [2, 4]])
    V2, F2 = campaign._sew_shut(V, F, seams)
    assert F2.tolist() == [[0, 1, 2], [1, 5, 2]]  # [1, 3, 5] became [1, 1, 5]: dropped
    assert np.allclose(V2[1], [1, 0, 5e-8]) and np.allclose(V2[3], V2[1]) and np.allclose(V2[2], [0, 1, 5e-8])
    assert campaign._sew_shut(V, F, np.zeros((0, 2), int))[1] is F
