"""Fuzz case generators shared by the hypothesis tests (tests/fuzz) and the long run
(benchmarks/fuzz.py).

Every generator takes a ``random.Random``: hypothesis hands one in through
``st.randoms()`` (so its examples stay reproducible and shrink), the long run makes
one per case from ``(seed, index)``. Nothing here imports dwnb: the generators
write pattern JSON text and image bytes, the runners (tests/fuzz/fuzz_cases.py) feed them
to dwnb.

Pattern cases are either random patterns that should be valid (panels of random
star-shaped polygons, convex or concave, with straight, quadratic, cubic and circle
edges and stitches between panels), in either JSON dialect, or mutations of the
shipped pattern files: a random node replaced by a wrong type, a huge number
(1e308, 10**5000), NaN or Infinity, deep nesting, a deleted key, a long string,
duplicated panels, edges, stitches and keys, truncated text, many-MB files.
"""
from __future__ import annotations

import copy
import json
import math
import random
from pathlib import Path

__all__ = ["PATTERN_DIR", "shipped_pattern_files", "shipped_pattern_texts", "random_pattern_dict",
           "random_pattern_text", "mutate_pattern_text", "pattern_case", "MUTATIONS"]

PATTERN_DIR = Path(__file__).resolve().parents[2] / "dwnb" / "data" / "patterns"

_SHIPPED: list[tuple[str, str]] = []


def shipped_pattern_files() -> list[Path]:
    files = sorted(PATTERN_DIR.rglob("*.json"))
    assert files, f"no shipped patterns under {PATTERN_DIR}"
    return files


def shipped_pattern_texts() -> list[tuple[str, str]]:
    """(name relative to the pattern folder, text) of every shipped pattern, read once."""
    if not _SHIPPED:
        _SHIPPED.extend((str(p.relative_to(PATTERN_DIR)), p.read_text(encoding="utf-8"))
                        for p in shipped_pattern_files())
    return _SHIPPED


# --------------------------------------------------------------------------- random patterns
def _polygon(rng: random.Random, k: int, size: float) -> list[list[float]]:
    """A star-shaped polygon about the origin, counter-clockwise or not: convex when the
    radii are equal, concave (or nearly degenerate) otherwise."""
    gaps = [rng.uniform(0.2, 1.0) for _ in range(k)]
    total = sum(gaps)
    angle, points = rng.uniform(0, 2 * math.pi), []
    spread = rng.choice([0.0, 0.1, 0.5, 0.9])
    for g in gaps:
        r = size * (1.0 - spread * rng.random())
        points.append([r * math.cos(angle), r * math.sin(angle)])
        angle += 2 * math.pi * g / total
    if rng.random() < 0.5:
        points.reverse()
    return points


def _curvature(rng: random.Random, kind: str, chord: float, dialect: str, units_scale: float):
    bulge = rng.choice([0.05, 0.15, 0.3, 0.6])
    if kind == "quadratic":
        c = [rng.uniform(0.1, 0.9), rng.uniform(-bulge, bulge)]
        return c if dialect == "neuraltailor" else {"type": "quadratic", "params": [c]}
    if kind == "cubic":
        return {"type": "cubic", "params": [[rng.uniform(0.0, 0.5), rng.uniform(-bulge, bulge)],
                                            [rng.uniform(0.5, 1.0), rng.uniform(-bulge, bulge)]]}
    radius = chord / 2 * rng.choice([1.0, 1.0001, 1.2, 2.0, 5.0]) / units_scale
    return {"type": "circle", "params": [radius, rng.randint(0, 1), rng.randint(0, 1)]}


def random_pattern_dict(rng: random.Random, max_panels: int = 5, max_vertices: int = 9) -> dict:
    """A random pattern JSON object that is usually valid (a curved edge can still make
    an outline cross itself): 1..max_panels panels, GarmentCode or NeuralTailor dialect."""
    dialect = rng.choice(["garmentcode", "neuraltailor"])
    units = rng.choice([100, 100, 300, 1000]) if dialect == "neuraltailor" else rng.choice([100, 100, 10])
    to_file = units / 100.0  # cm -> file units
    panels, edge_counts = {}, {}
    for p in range(rng.randint(1, max_panels)):
        k = rng.randint(3, max_vertices)
        size = rng.choice([2.0, 10.0, 30.0, 60.0])
        vertices = _polygon(rng, k, size)
        edges = []
        for i in range(k):
            j = (i + 1) % k
            edge: dict = {"endpoints": [i, j]}
            kinds = ["straight", "quadratic"] + (["cubic", "circle"] if dialect == "garmentcode" else [])
            kind = rng.choice(kinds)
            if kind != "straight":
                chord = math.dist(vertices[i], vertices[j])
                edge["curvature"] = _curvature(rng, kind, chord, dialect, 1.0 / to_file)
            if rng.random() < 0.2:
                edge["label"] = rng.choice(["hem", "waist", "side", "ε-edge", ""])
            edges.append(edge)
        if rng.random() < 0.3:  # a vertex no edge uses
            vertices.append([rng.uniform(-size, size), rng.uniform(-size, size)])
        name = rng.choice(["front", "back", "sleeve", "panel", "ärmel", "p"]) + f"_{p}"
        panels[name] = {
            "translation": [rng.uniform(-80, 80) * to_file for _ in range(3)],
            "rotation": [rng.choice([0.0, 90.0, -90.0, 180.0, rng.uniform(-180, 180)]) for _ in range(3)],
            "vertices": [[x * to_file, y * to_file] for x, y in vertices],
            "edges": edges,
        }
        if rng.random() < 0.3:
            panels[name]["label"] = rng.choice(["body", "sleeve", "collar"])
        edge_counts[name] = k
    stitches, used = [], set()
    names = list(panels)
    for _ in range(rng.randint(0, 2 * len(names) + 1)):
        a, b = rng.choice(names), rng.choice(names)
        ea, eb = rng.randrange(edge_counts[a]), rng.randrange(edge_counts[b])
        if (a, ea) in used or (b, eb) in used or (a, ea) == (b, eb):
            continue
        used.update({(a, ea), (b, eb)})
        s: list = [{"panel": a, "edge": ea}, {"panel": b, "edge": eb}]
        if rng.random() < 0.3:
            s.append("right_wrong")
        stitches.append(s)
    body: dict = {"panels": panels, "stitches": stitches}
    if dialect == "garmentcode" or rng.random() < 0.3:
        order = list(names)
        rng.shuffle(order)
        body["panel_order"] = order
    data: dict = {"pattern": body, "properties": {"curvature_coords": "relative", "units_in_meter": units,
                                                 "normalize_panel_translation": False}}
    if dialect == "neuraltailor":
        data["parameters"] = {"length": {"type": "length", "range": [0.5, 1.5], "value": 1.0,
                                         "influence": [{"panel": names[0], "edge_list": [0]}]}}
        data["parameter_order"] = ["length"]
    return data


def random_pattern_text(rng: random.Random, max_panels: int = 5) -> str:
    return json.dumps(random_pattern_dict(rng, max_panels=max_panels), indent=rng.choice([None, 2]))


# --------------------------------------------------------------------------- mutations
_RAW = "__dwnb_fuzz_raw_{}__"  # a placeholder string, replaced by raw JSON text after dumping


def _nodes(data, path=()) -> list[tuple]:
    """Every path (tuple of keys and indices) into ``data``, the root's () included."""
    out, stack = [], [(data, path)]
    while stack:
        value, p = stack.pop()
        out.append(p)
        if isinstance(value, dict):
            stack.extend((v, p + (k,)) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, p + (i,)) for i, v in enumerate(value))
    return out


def _get(data, path):
    for k in path:
        data = data[k]
    return data


def _set(data, path, value):
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _pick_path(rng: random.Random, data) -> tuple:
    nodes = _nodes(data)
    # mostly inside 'pattern' (the geometry), sometimes anywhere
    inside = [p for p in nodes if p[:1] == ("pattern",)]
    return rng.choice(inside if inside and rng.random() < 0.85 else nodes)


def _wrong_type(rng: random.Random, old):
    choices = [None, True, False, "x", "", [], {}, 0, -1, 1.5, [1, 2, 3], {"a": 1}, [[0, 0]], "0", [None]]
    return rng.choice([c for c in choices if c != old or type(c) is not type(old)] or choices)


def _m_wrong_type(rng, data, raws):
    path = _pick_path(rng, data)
    return _set(data, path, _wrong_type(rng, _get(data, path) if path else None))


def _m_huge_number(rng, data, raws):
    path = _pick_path(rng, data)
    raw = rng.choice(["1e308", "-1e308", "1e309", "1" + "0" * 5000, "-" + "9" * 400, "2e-320", "9223372036854775808",
                      "1e400", "123456789" * 30 + ".5", "1E+99999"])
    raws.append(raw)
    return _set(data, path, _RAW.format(len(raws) - 1))


def _m_non_finite(rng, data, raws):
    path = _pick_path(rng, data)
    return _set(data, path, rng.choice([math.nan, math.inf, -math.inf]))


def _m_scale_number(rng, data, raws):
    numbers = [p for p in _nodes(data) if isinstance(_get(data, p), (int, float)) and not isinstance(_get(data, p), bool)]
    if not numbers:
        return data
    path = rng.choice(numbers)
    old = _get(data, path)
    factor = rng.choice([0, -1, 1e-12, 1e-6, 1.000001, 1e3, 1e5, 1e7, 1e12])
    new = old * factor if isinstance(old, float) or rng.random() < 0.5 else int(old * factor)
    return _set(data, path, rng.choice([new, old + 1, old - 1, -old]))


def _m_deep_nesting(rng, data, raws):
    path = _pick_path(rng, data)
    depth = rng.choice([20, 63, 65, 100, 1000, 100_000])
    opener, closer = rng.choice([("[", "]"), ('{"a":', "}")])
    raws.append(opener * depth + "0" + closer * depth)
    return _set(data, path, _RAW.format(len(raws) - 1))


def _m_delete_key(rng, data, raws):
    dicts = [p for p in _nodes(data) if isinstance(_get(data, p), dict) and _get(data, p)]
    if not dicts:
        return data
    target = _get(data, rng.choice(dicts))
    del target[rng.choice(list(target))]
    return data


def _m_long_string(rng, data, raws):
    n = rng.choice([257, 10_000, 1_000_000])
    text = rng.choice(["a", "é", "\u0000", "💥", "\\"]) * n
    path = _pick_path(rng, data)
    if rng.random() < 0.4:  # a long panel name, renamed everywhere it appears
        panels = data.get("pattern", {}).get("panels") if isinstance(data.get("pattern"), dict) else None
        if isinstance(panels, dict) and panels:
            old = rng.choice(list(panels))
            panels[text] = panels.pop(old)
            return data
    return _set(data, path, text)


def _m_duplicate(rng, data, raws):
    """A duplicated panel (under a new name or the same one, as a duplicated JSON key),
    edge, stitch, vertex or panel_order entry."""
    body = data.get("pattern") if isinstance(data, dict) else None
    if not isinstance(body, dict):
        return data
    panels = body.get("panels")
    what = rng.choice(["panel", "key", "edge", "stitch", "order", "endpoints"])
    if isinstance(panels, dict) and panels and what in ("panel", "key"):
        name = rng.choice(list(panels))
        if what == "panel":
            panels[name + "_copy"] = copy.deepcopy(panels[name])
            if isinstance(body.get("panel_order"), list) and rng.random() < 0.7:
                body["panel_order"].append(name + "_copy")
        else:  # the same key twice in the text: json keeps the last one
            raws.append(json.dumps(name) + ": " + json.dumps(panels[name]) + ", " + json.dumps(name) + ": "
                        + json.dumps(_wrong_type(rng, None)))
            panels[_RAW.format(len(raws) - 1)] = None
        return data
    lists = {"edge": [p for p in _nodes(data) if p[-1:] == ("edges",) and isinstance(_get(data, p), list)],
             "stitch": [("pattern", "stitches")] if isinstance(body.get("stitches"), list) else [],
             "order": [("pattern", "panel_order")] if isinstance(body.get("panel_order"), list) else [],
             "endpoints": [p for p in _nodes(data) if p[-1:] == ("endpoints",) and isinstance(_get(data, p), list)]}
    choices = lists.get(what) or [p for p in _nodes(data) if isinstance(_get(data, p), list) and _get(data, p)]
    if not choices:
        return data
    target = _get(data, rng.choice(choices))
    if target:
        item = copy.deepcopy(rng.choice(target))
        target.insert(rng.randint(0, len(target)), item)
        if what == "endpoints" and len(target) >= 2:
            target[:] = [target[0], target[0]]
    return data


def _m_list_shape(rng, data, raws):
    """A list emptied, cut short, shuffled, reversed or made very long."""
    lists = [p for p in _nodes(data) if isinstance(_get(data, p), list)]
    if not lists:
        return data
    target = _get(data, rng.choice(lists))
    op = rng.choice(["empty", "cut", "shuffle", "reverse", "long"])
    if op == "empty":
        target.clear()
    elif op == "cut" and target:
        del target[rng.randrange(len(target)):]
    elif op == "shuffle":
        rng.shuffle(target)
    elif op == "reverse":
        target.reverse()
    elif op == "long" and target:
        n = rng.choice([300, 5000, 100_000])
        target.extend(copy.deepcopy(target[-1]) for _ in range(n if not isinstance(target[-1], dict) else n // 50))
    return data


def _m_index(rng, data, raws):
    """An endpoint, a stitch's edge id or a panel reference pointed somewhere wrong."""
    ints = [p for p in _nodes(data) if isinstance(_get(data, p), int) and not isinstance(_get(data, p), bool)
            and ("endpoints" in p or "edge" in p)]
    names = [p for p in _nodes(data) if p[-1:] == ("panel",) and isinstance(_get(data, p), str)]
    if ints and (not names or rng.random() < 0.7):
        return _set(data, rng.choice(ints), rng.choice([-1, -2, 10**6, 2**63, 2**31, 0, 1, 99]))
    if names:
        return _set(data, rng.choice(names), rng.choice(["", "nope", "front", "FRONT", " front"]))
    return data


def _m_big_file(rng, data, raws):
    """Many megabytes of padding: 17 MiB (over the file-size limit) or 3 MiB (under it)."""
    if not isinstance(data, dict):
        return data
    size = rng.choice([3, 17]) * 1024 * 1024
    data[rng.choice(["padding", "properties"])] = rng.choice(["x" * size, [0] * (size // 3)])
    return data


def _m_properties(rng, data, raws):
    if not isinstance(data, dict):
        return data
    props = data.setdefault("properties", {})
    if not isinstance(props, dict):
        return data
    key = rng.choice(["units_in_meter", "curvature_coords", "normalize_panel_translation", "design_frame"])
    props[key] = rng.choice([0, -100, 1e-300, 1e300, 3, 300, "cm", None, "absolute", "relative", True, math.nan,
                             "garmentcode", "neuraltailor", "somewhere"])
    return data


MUTATIONS = {
    "wrong_type": _m_wrong_type, "huge_number": _m_huge_number, "non_finite": _m_non_finite,
    "scale_number": _m_scale_number, "deep_nesting": _m_deep_nesting, "delete_key": _m_delete_key,
    "long_string": _m_long_string, "duplicate": _m_duplicate, "list_shape": _m_list_shape, "index": _m_index,
    "big_file": _m_big_file, "properties": _m_properties,
}
# big files are slow to write and parse: rarer than the rest
_WEIGHTS = {"big_file": 0.15, "deep_nesting": 0.5, "long_string": 0.5}


def _text_mutation(rng: random.Random, text: str) -> str:
    """A mutation of the text itself: cut short, a byte changed, a bracket dropped."""
    op = rng.choice(["truncate", "char", "drop", "insert", "empty"])
    if op == "empty" or not text:
        return rng.choice(["", " ", "null", "[]", "{}", "0", '"pattern"', "\ufeff{}"])
    i = rng.randrange(len(text))
    if op == "truncate":
        return text[:i]
    if op == "char":
        return text[:i] + rng.choice("{}[]\",:0-eE.x\\\u0000\ud800") + text[i + 1:]
    if op == "drop":
        return text[:i] + text[i + 1:]
    return text[:i] + rng.choice(["NaN", "Infinity", "-Infinity", "1e999", ",", "[", "}", "null"]) + text[i:]


def mutate_pattern_text(rng: random.Random, text: str, n_mutations: int | None = None) -> tuple[str, list[str]]:
    """``text`` (a pattern's JSON) with 1-3 random mutations; also their names."""
    data = json.loads(text)
    raws: list[str] = []
    names = []
    n = n_mutations if n_mutations is not None else rng.choice([1, 1, 1, 2, 3])
    kinds = list(MUTATIONS) + ["text"]
    weights = [_WEIGHTS.get(k, 1.0) for k in kinds]
    text_ops = 0
    for _ in range(n):
        kind = rng.choices(kinds, weights)[0]
        names.append(kind)
        if kind == "text":
            text_ops += 1
            continue
        data = MUTATIONS[kind](rng, data, raws)
    out = json.dumps(data, indent=rng.choice([None, 1]), ensure_ascii=rng.random() < 0.5)
    for i, raw in enumerate(raws):
        placeholder = json.dumps(_RAW.format(i))
        out = out.replace(placeholder + ": null", raw).replace(placeholder, raw)  # a key-value pair, or a value
    for _ in range(text_ops):
        out = _text_mutation(rng, out)
    return out, names


def pattern_case(rng: random.Random) -> tuple[str, str]:
    """One pattern case: (description, JSON text): a shipped file mutated, a random
    pattern, or a random pattern mutated."""
    roll = rng.random()
    if roll < 0.6:
        name, text = rng.choice(shipped_pattern_texts())
        mutated, names = mutate_pattern_text(rng, text)
        return f"shipped {name} + {'+'.join(names)}", mutated
    if roll < 0.9:
        return "random", random_pattern_text(rng)
    mutated, names = mutate_pattern_text(rng, random_pattern_text(rng))
    return f"random + {'+'.join(names)}", mutated
