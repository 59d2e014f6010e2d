"""The `dwnb` command line: pattern check, convert and mesh, bad input included."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest
import trimesh

from conftest import PACKAGE_PATTERNS
from dwnb.cli import main

SHIRT = PACKAGE_PATTERNS / "garmentcode/shirt_mean_specification.json"
SKIRT = PACKAGE_PATTERNS / "neuraltailor/skirts/skirt_2_panels.json"


def run(*args):
    """The installed CLI as a user runs it (a real process, real exit status)."""
    return subprocess.run([sys.executable, "-m", "dwnb", *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def test_check_valid_pattern(capsys):
    assert main(["pattern", "check", str(SHIRT)]) == 0
    out = capsys.readouterr().out
    assert "valid garmentcode pattern 'shirt_mean'" in out
    assert "8 panels, 48 edges, 18 stitches, total seam length" in out
    assert out.count("  panel '") == 8


def test_check_reports_gathers(capsys):
    assert main(["pattern", "check", str(PACKAGE_PATTERNS / "neuraltailor/combos/wb_dress_sleeveless.json")]) == 0
    assert "gather: skirt_front:2 (66.7 cm) to wb_front:0 (30.0 cm), ratio 2.222" in capsys.readouterr().out


def test_check_invalid_pattern_one_line_per_problem(tmp_path):
    data = json.loads(SKIRT.read_text())
    data["pattern"]["panels"]["front"]["edges"][1]["endpoints"][1] = data["pattern"]["panels"]["front"]["edges"][1]["endpoints"][0]
    data["pattern"]["stitches"][0][0]["panel"] = "nowhere"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    result = run("pattern", "check", bad)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert any("panel 'front', edge 1: open loop" in l for l in lines)
    assert any("panel 'nowhere'" in l and "does not exist" in l for l in lines)
    assert lines[-1].endswith("problems)")
    assert all(l.startswith(str(bad)) for l in lines)


@pytest.mark.parametrize("content, message", [
    ("{not json", "malformed JSON"),
    ('{"pattern": {"panels": {"a": {"vertices": 3, "edges": []}}}}', "'vertices' must be a list"),
])
def test_check_broken_files(tmp_path, content, message):
    bad = tmp_path / "broken.json"
    bad.write_text(content)
    result = run("pattern", "check", bad)
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_missing_file_and_bad_arguments(tmp_path, capsys):
    assert main(["pattern", "check", str(tmp_path / "none.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["mesh", str(SKIRT), "--out", str(tmp_path / "g.stl")]) == 2
    assert "unsupported mesh format '.stl'" in capsys.readouterr().err
    assert main(["mesh", str(SKIRT), "--max-edge", "-2", "--out", str(tmp_path / "g.obj")]) == 2
    assert "max_edge" in capsys.readouterr().err
    assert main(["mesh", str(SKIRT), "--out", str(tmp_path / "missing" / "g.obj")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_mesh_writes_obj_and_stitches(tmp_path):
    out = tmp_path / "garment.obj"
    result = run("mesh", SKIRT, "--max-edge", "3", "--out", out)
    assert result.returncode == 0, result.stderr
    assert "vertices" in result.stdout and "min angle" in result.stdout
    mesh = trimesh.load(out, process=False)
    stitches = json.loads((tmp_path / "garment.stitches.json").read_text())
    assert stitches["num_vertices"] == len(mesh.vertices)
    assert len(stitches["stitches"]) == 4
    for s in stitches["stitches"]:
        assert len(s["a_vertices"]) == len(s["b_vertices"]) >= 2
        assert max(s["a_vertices"] + s["b_vertices"]) < len(mesh.vertices)


def test_convert_to_neuraltailor_and_back(tmp_path, capsys):
    out = tmp_path / "skirt_nt.json"
    assert main(["pattern", "convert", str(SKIRT), "--to", "neuraltailor", "--out", str(out)]) == 0
    assert main(["pattern", "check", str(out)]) == 0
    capsys.readouterr()
    hoody = PACKAGE_PATTERNS / "garmentcode/hoody_mean_specification.json"
    assert main(["pattern", "convert", str(hoody), "--to", "neuraltailor", "--tolerance", "0.001",
                 "--out", str(tmp_path / "h.json")]) == 2
    assert "cannot be written as one quadratic Bezier" in capsys.readouterr().err
    assert not (tmp_path / "h.json").exists()


def test_drape_refuses_a_pattern_far_too_small_at_once(tmp_path, capsys):
    # the girth check runs before anything is meshed or simulated: exit 2, the figures,
    # and no output folder
    import dwnb

    tee = dwnb.load_pattern(PACKAGE_PATTERNS / "neuraltailor/basic_tee/tee.json").scaled(0.6)
    spec = tmp_path / "small_tee.json"
    tee.save(spec)
    out = tmp_path / "drape"
    assert main(["drape", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "too small for the body" in err and "would need scaling by" in err
    assert not out.exists()
