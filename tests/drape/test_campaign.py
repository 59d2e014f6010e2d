"""The random-drape campaign's helpers (benchmarks/drape_campaign.py): a case is fixed
by (seed, index) alone, failures are classed by reason, the meshes round-trip."""
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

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


def test_a_design_that_cannot_go_on_its_body_is_drawn_again():
    # case 82 of seed 0 first draws a dress whose neckline is 13% narrower than its body's
    # neck (it failed sewing at three sizes); the case's own generator draws another
    from dwnb.body import Shape

    case = campaign.sample_case(0, 82)
    row: dict = {}
    first = campaign._design(case).pattern
    again = campaign._design(case, Shape(**case.shape), row)
    assert len(row["redrawn"]) == 1 and "neckline" in row["redrawn"][0]
    assert again.pattern.to_dict() != first.to_dict()
    assert campaign._design(case, Shape(**case.shape), {}).pattern.to_dict() == again.pattern.to_dict()
    assert "on their body: 1 (cases 82)" in campaign.report([{"index": 82, "class": case.garment_class, "outcome": "ok", "seconds": 1.0,
                                         "newton_iterations": 1, "vertices": 10, "min_distance": 0.001,
                                         **row}])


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


def test_a_design_too_tight_for_its_pose_is_draped_a_size_up(monkeypatch):
    """A repose the body cannot make ("pose blocked") drapes the design one size up and
    tries again, from where the T-pose sizing got; other failures are raised at once."""
    from dwnb.dataset.draped import SIZE_UPS

    sized = []

    def drape_sized(pattern, shape, t_body, config, max_edge, row, first=0):
        sized.append(first)
        return f"drape x{SIZE_UPS[first]}", first

    blocked = DrapeError("pose: cloth step: obstacles or fixed vertices could not reach their targets in "
                         "16 CCD-safe stages")
    outcomes = {}

    def repose(draped, pose, config=None, progress=None):
        err = outcomes[draped]
        if err:
            raise err
        return f"{draped} in {pose}"

    monkeypatch.setattr(campaign, "_drape_sized", drape_sized)
    # (sys.modules: the name dwnb.drape is also the function dwnb exports)
    monkeypatch.setattr(sys.modules["dwnb.drape"], "repose", repose)
    outcomes.update({f"drape x{u}": blocked for u in SIZE_UPS[:-1]}, **{f"drape x{SIZE_UPS[-1]}": None})
    row: dict = {}
    draped, posed = campaign._drape_and_repose(None, None, "walking", None, 6.0, row)
    assert sized == list(range(len(SIZE_UPS))) and posed == f"drape x{SIZE_UPS[-1]} in walking"
    assert len(row["pose_size_ups"]) == len(SIZE_UPS) - 1 and row["stage"] == "repose"
    # blocked at every size: the last failure; another reason: raised at the first size
    sized.clear()
    outcomes[f"drape x{SIZE_UPS[-1]}"] = blocked
    with pytest.raises(DrapeError, match="CCD-safe stages"):
        campaign._drape_and_repose(None, None, "walking", None, 6.0, {})
    sized.clear()
    outcomes[f"drape x{SIZE_UPS[0]}"] = DrapeError("sewing: the largest stitch gap is still 12.0 mm")
    with pytest.raises(DrapeError, match="stitch gap"):
        campaign._drape_and_repose(None, None, "walking", None, 6.0, {})
    assert sized == [0]
