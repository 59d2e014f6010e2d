"""`dwnb render`: meshes in, a framed image out; bad arguments are one line and exit 2."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from PIL import Image

from dwnb.cli import main


@pytest.fixture
def meshes(tmp_path):
    body = trimesh.creation.capsule(height=1.2, radius=0.2)
    body.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # along y
    body.apply_translation([0, 0.9, 0])
    garment = trimesh.creation.cylinder(radius=0.23, height=0.5)
    garment.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    garment.apply_translation([0, 1.1, 0])
    paths = [tmp_path / "body.obj", tmp_path / "garment.ply"]
    body.export(paths[0])
    garment.export(paths[1])
    return paths


def test_render_writes_a_framed_image(tmp_path, meshes, capsys):
    out = tmp_path / "view.png"
    assert main(["render", *map(str, meshes), "--out", str(out), "--width", "64", "--height", "48",
                 "--azimuth", "30", "--elevation", "10"]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (48, 64, 4)
    alpha = img[:, :, 3]
    assert alpha.any() and not alpha[0].any() and not alpha[-1].any()  # framed: the border is empty
    assert "wrote" in capsys.readouterr().out
    # The garment (second mesh, blue) is in front of the body around the chest.
    rgb = img[:, :, :3].astype(int)
    assert ((rgb[:, :, 2] > rgb[:, :, 0] + 40) & (alpha > 0)).any()


@pytest.mark.parametrize("extra, message", [
    (["--out", "x.gif"], "--out: unsupported image format"),
    (["--out", "/no/such/folder/x.png"], "--out: folder /no/such/folder does not exist"),
    (["--out", "OUT", "--width", "0"], "--width/--height: expected positive sizes"),
])
def test_bad_arguments_exit_2(tmp_path, meshes, capsys, extra, message):
    extra = [str(tmp_path / "x.png") if e == "OUT" else e for e in extra]
    assert main(["render", str(meshes[0]), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_missing_mesh_file_exits_2(tmp_path, capsys):
    assert main(["render", str(tmp_path / "nope.obj"), "--out", str(tmp_path / "x.png")]) == 2
    assert "MESH:" in capsys.readouterr().err
