"""drape(): bad input fails fast; the full drape runs in the slow suite (`pytest -m slow`)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PACKAGE_PATTERNS
from dwnb import PatternError, load_pattern, mesh_pattern
from dwnb.drape import DrapeConfig, drape

SKIRT = PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json"


def test_bad_input_is_rejected_before_simulating():
    with pytest.raises(TypeError, match="expected a Pattern or a Garment, got int"):
        drape(42)
    with pytest.raises(ValueError, match="nothing to drape"):
        drape([])
    broken = load_pattern(SKIRT)
    broken.stitches.append(broken.stitches[0])
    with pytest.raises(PatternError, match="two stitches"):
        drape(broken)


def _ipctk_intersects(result) -> bool:
    """ipctk's own test on the sewn garment (stitched vertices welded) and the body."""
    import ipctk

    from dwnb.topology import weld_map

    pairs = np.concatenate([g.stitch_pairs + o for g, o in zip(result.garments, result.offsets)])
    faces = weld_map(len(result.vertices), pairs)[result.faces]
    V = np.vstack([result.vertices, result.body.skin[0]])
    F = np.vstack([faces, result.body.skin[1] + len(result.vertices)])
    return ipctk.has_intersections(ipctk.CollisionMesh(V, ipctk.edges(F), F), V)


@pytest.mark.slow
@pytest.mark.parametrize("pose, max_edge", [("a_pose", 12.0), ("walking", 8.0)])
def test_skirt_drapes_into_a_new_pose_without_intersections(pose, max_edge):
    pytest.importorskip("ipctk")
    result = drape(load_pattern(SKIRT), pose=pose, config=DrapeConfig(max_edge=max_edge, max_settle_steps=5))
    report = result.report
    assert report.intersecting_pairs == 0 and report.on_body
    assert report.max_stitch_gap < 2e-3 and report.max_strain <= 1.0608 + 1e-6
    assert report.min_distance > 0.318e-3  # beyond the cloth thickness
    # independently: ipctk finds no intersection of the cloth with itself or the body
    assert not _ipctk_intersects(result)


def test_cli_rejects_bad_input(tmp_path, capsys):
    from dwnb.cli import main

    assert main(["drape", str(SKIRT), "--pose", "flying", "--out", str(tmp_path)]) == 2
    assert "unknown pose 'flying'" in capsys.readouterr().err
    assert main(["drape", str(tmp_path / "none.json"), "--out", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_writes_garment_body_and_report(tmp_path):
    import json

    from dwnb.cli import main

    assert main(["drape", str(SKIRT), "--pose", "a_pose", "--max-edge", "12", "--settle-steps", "3",
                 "--out", str(tmp_path)]) == 0
    for name in ("garment.obj", "garment.glb", "body.obj", "report.json"):
        assert (tmp_path / name).stat().st_size > 0
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["intersecting_pairs"] == 0
