"""Property-based fuzzing of pattern files (issue 20): whatever JSON comes in,
``Pattern.load`` (and validation), the JSON round trip, the exports and meshing give
a clean result or a PatternError, never another exception or a hang.

The inputs are random patterns (tests/fuzz/fuzz_patterns.py: star-shaped panels with
straight, quadratic, cubic and circle edges, stitches, both dialects) and mutations
of the shipped files (wrong types, huge numbers, NaN, deep nesting, missing keys,
long strings, duplicates, truncated text, files of many MB). Examples are drawn
deterministically (``derandomize``) and no database is kept, so every run checks
the same cases; benchmarks/fuzz.py runs the same generators 100,000 times, each
case in a subprocess with a timeout and a memory limit.
"""
from __future__ import annotations

import json
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_cases import run_pattern_case, time_limit
from fuzz_patterns import (MUTATIONS, mutate_pattern_text, random_pattern_dict, random_pattern_text,
                           shipped_pattern_texts)

from dwnb.pattern import Pattern, PatternError, export_pattern
from dwnb.pattern.limits import MAX_JSON_DEPTH, MAX_PATTERN_BYTES

SHIPPED = shipped_pattern_texts()
_LIMIT_S = 120.0  # one example; a hang in Python code fails the test instead of stalling it

# Each example's randomness comes from one drawn seed (a Random the test makes from it):
# hypothesis's own st.randoms() records every draw, which made a case 10-20x slower.
_SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


def fuzz_settings(n: int) -> settings:
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.function_scoped_fixture])


@fuzz_settings(520)
@given(source=st.sampled_from(range(len(SHIPPED))), seed=_SEEDS)
def test_mutated_shipped_patterns_load_or_raise_pattern_error(source: int, seed: int, tmp_path) -> None:
    rng = random.Random(seed)
    name, text = SHIPPED[source]
    mutated, _ = mutate_pattern_text(rng, text)
    with time_limit(_LIMIT_S):
        run_pattern_case(mutated, tmp_path, ops=[])  # loading validates; the other steps run on random patterns


@fuzz_settings(300)
@given(seed=_SEEDS)
def test_mutated_random_patterns_load_or_raise_pattern_error(seed: int, tmp_path) -> None:
    rng = random.Random(seed)
    mutated, _ = mutate_pattern_text(rng, random_pattern_text(rng, max_panels=3))
    with time_limit(_LIMIT_S):
        run_pattern_case(mutated, tmp_path, ops=["roundtrip", "svg"])


@fuzz_settings(150)
@given(seed=_SEEDS)
def test_random_patterns_round_trip_and_export(seed: int, tmp_path) -> None:
    """NeuralTailor output (a least-squares fit per curved edge, the slowest step) is
    left to benchmarks/fuzz.py."""
    rng = random.Random(seed)
    text = random_pattern_text(rng, max_panels=3)
    with time_limit(_LIMIT_S):
        outcome = run_pattern_case(text, tmp_path, ops=["roundtrip", "svg", "dxf"], from_text=True)
    if outcome["load"] == "ok":
        assert outcome["roundtrip"] == "ok" and outcome["svg"] == "ok" and outcome["dxf"] == "ok", outcome


@fuzz_settings(80)
@given(seed=_SEEDS, max_edge=st.sampled_from([4.0, 6.0, 8.0]))
def test_random_patterns_mesh_and_raster(seed: int, max_edge: float, tmp_path) -> None:
    rng = random.Random(seed)
    text = random_pattern_text(rng, max_panels=3)
    with time_limit(_LIMIT_S):
        outcome = run_pattern_case(text, tmp_path, ops=["png", "mesh"], max_edge=max_edge, from_text=True)
    if outcome["load"] == "ok":
        assert outcome["png"] == "ok", outcome


@fuzz_settings(8)
@given(seed=_SEEDS)
def test_random_patterns_pdf(seed: int, tmp_path) -> None:
    rng = random.Random(seed)
    data = random_pattern_dict(rng, max_panels=2, max_vertices=6)
    with time_limit(_LIMIT_S):
        outcome = run_pattern_case(json.dumps(data), tmp_path, ops=["pdf"], from_text=True)
    if outcome["load"] == "ok":
        assert outcome["pdf"] == "ok", outcome


@pytest.mark.parametrize("kind", sorted(MUTATIONS))
def test_every_mutation_kind_reaches_the_loader(kind: str, tmp_path) -> None:
    """Each mutation on its own, on a few shipped files: PatternError or a clean load."""
    for k in range(3):
        rng = random.Random(f"{kind}:{k}")
        name, text = SHIPPED[rng.randrange(len(SHIPPED))]
        data = json.loads(text)
        raws: list[str] = []
        data = MUTATIONS[kind](rng, data, raws)
        if raws:  # a raw splice: go through the text mutator instead
            mutated, _ = mutate_pattern_text(random.Random(f"{kind}:{k}:text"), text, n_mutations=1)
        else:
            mutated = json.dumps(data)
        run_pattern_case(mutated, tmp_path, ops=[])


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path) -> None:
    path = tmp_path / "big.json"
    with open(path, "wb") as fh:
        fh.write(b'{"pattern": {"panels": {}}, "padding": "')
        fh.truncate(MAX_PATTERN_BYTES + 1)
    with pytest.raises(PatternError, match="limit"):
        Pattern.load(path)


def test_a_large_file_under_the_limit_loads(tmp_path) -> None:
    """3 MiB of padding beside a shipped pattern: read, parsed, kept as extra data."""
    name, text = SHIPPED[0]
    data = json.loads(text)
    data["padding"] = "x" * (3 * 1024 * 1024)
    path = tmp_path / "padded.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    assert Pattern.load(path).extra["padding"] == data["padding"]


@pytest.mark.parametrize("depth", [MAX_JSON_DEPTH + 1, 1000, 200_000])
def test_deep_nesting_is_a_pattern_error(depth: int, tmp_path) -> None:
    path = tmp_path / "deep.json"
    path.write_text('{"pattern": {"panels": ' + "[" * depth + "]" * depth + "}}", encoding="utf-8")
    with pytest.raises(PatternError, match="nested"):
        Pattern.load(path)


@pytest.mark.parametrize("raw", ["1" + "0" * 5000, "1e309", "NaN", "-Infinity"])
def test_huge_and_non_finite_coordinates_are_pattern_errors(raw: str, tmp_path) -> None:
    name, text = SHIPPED[0]
    data = json.loads(text)
    panel = next(iter(data["pattern"]["panels"].values()))
    panel["vertices"][0][0] = "__raw__"
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(data).replace('"__raw__"', raw), encoding="utf-8")
    with pytest.raises(PatternError):
        Pattern.load(path)


def _squares(side: float, n: int) -> dict:
    square = [[0, 0], [side, 0], [side, side], [0, side]]
    edges = [{"endpoints": [i, (i + 1) % 4]} for i in range(4)]
    return {"pattern": {"panels": {f"p{k}": {"vertices": square, "edges": edges} for k in range(n)}, "stitches": []}}


def test_a_pattern_too_large_to_print_is_a_pattern_error(tmp_path) -> None:
    """Three 24 m squares are within every pattern limit but would be 48,509 A4 pages
    (the fuzzer's first PDF hang): refused up front, as MAX_PDF_PAGES."""
    pattern = Pattern.from_dict(_squares(2400.0, 3)).validate()
    with pytest.raises(PatternError, match="pages, the limit is"):
        export_pattern(pattern, tmp_path / "big.pdf")
    assert not (tmp_path / "big.pdf").exists()


def test_a_tall_narrow_pattern_exports_to_png(tmp_path) -> None:
    """A 1 cm x 49 m strip: at the default 1500 px width its PNG would be 1.5 million
    px tall (a ValueError about a dpi nobody gave); the default dpi keeps it at most
    ten times as tall as wide."""
    from PIL import Image

    data = {"pattern": {"panels": {"strip": {"vertices": [[0, 0], [1, 0], [1, 4900], [0, 4900]],
                                             "edges": [{"endpoints": [i, (i + 1) % 4]} for i in range(4)]}}}}
    path = export_pattern(Pattern.from_dict(data).validate(), tmp_path / "strip.png")
    with Image.open(path) as img:
        assert img.height <= 15_000 and img.width >= 10
