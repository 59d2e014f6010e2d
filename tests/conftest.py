"""Shared fixtures: the real pattern files the tests run over."""
from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_PATTERNS = ROOT / "dwnb" / "data" / "patterns"
# The shared originals sit beside the checkout; the package ships copies of them.
SHARED_PATTERNS = ROOT.parent / "shared" / "patterns"


def pattern_files() -> list[Path]:
    files = sorted(p for p in PACKAGE_PATTERNS.rglob("*.json"))
    assert files, f"no bundled patterns under {PACKAGE_PATTERNS}"
    return files


def pattern_id(path: Path) -> str:
    return str(path.relative_to(PACKAGE_PATTERNS))


PATTERN_FILES = pattern_files()


@pytest.fixture(params=PATTERN_FILES, ids=[pattern_id(p) for p in PATTERN_FILES])
def pattern_file(request) -> Path:
    return request.param


# A tiny draped dataset (two designs, one pose, two photos each), made once per session:
# the predictor's and the segmenter's training tests both read it.
TINY_SEED = 6  # skirt design 0 in train, sleeveless tee design 0 in val (asserted below)
TINY_SETTINGS = {"max_edge": 10.0, "image_size": 128, "supersample": 1, "max_settle_steps": 2, "pose_seconds": 0.3,
                 "poses": 1, "outfit_share": 0.0}


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory):
    from dwnb.dataset import generate
    from dwnb.dataset.layout import split_of

    assert split_of("skirt_2_panels", 0, TINY_SEED) == "train" and split_of("tee_sleeveless", 0, TINY_SEED) == "val"
    root = tmp_path_factory.mktemp("train_data")
    report = generate(root, classes=["skirt_2_panels", "tee_sleeveless"], n=1, views=2, seed=TINY_SEED, workers=2,
                      retries=1, worker="draped", settings=TINY_SETTINGS)
    assert report.made == 2, report.failed
    return root
