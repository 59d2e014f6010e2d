"""Sewing patterns as token sequences, for the autoregressive pattern decoder.

A pattern of the 12 template classes is written panel by panel, in the order its
template lists them:

    BOS CLASS:<class>
    PANEL:<name>  rot_x rot_y rot_z  trans_x trans_y trans_z
        EDGE:straight  x y  stitch          (an edge: its start vertex, its seam tag)
        EDGE:quadratic x y  cx cy  stitch   (and the Bezier control point)
        ...
    PANEL:<name> ...
    EOS

Values are quantised to bins: vertex and control coordinates in the panel's own frame
(cm) to 0.4 cm over [-256, 256), translations (cm) to 0.4 cm over [-128, 128), XYZ
Euler angles to 0.5 degrees over [-180, 180): every value comes back within half a
bin (0.2 cm, so a point within 0.29 cm; 0.25 degrees). Edge i runs from vertex i to vertex i + 1, the last back
to vertex 0, so every outline is closed by construction. A control point is written
in the panel frame (absolute), not relative to its edge, so that its error is in cm
whatever the edge's length. The stitch tag is NO_STITCH or STITCH:k; the two edges
that carry the same k are sewn together (opposite directions, as the templates sew).

Every token has a parameter type (``TYPES``: which slot of the grammar it fills),
known from the tokens before it: the decoder embeds a token as the sum of a value, a
type and a panel-position embedding, and ``Grammar`` gives the tokens allowed next, so
that a decoder masked by it can only write sequences that ``decode`` turns into a
pattern. ``decode`` repairs what the grammar cannot rule out, by these rules: vertices
that quantise onto the previous one are merged (the edge between them dropped); a
curved edge whose control point makes the outline cross itself is straightened, and a
panel that still crosses itself or has fewer than 3 edges left is dropped; a stitch tag
carried by one edge is dropped, one carried by more than two edges sews the first two;
a panel whose outline encloses no area (its vertices on one line) is dropped. Each
repair is listed in ``Decoded.repairs``.

Every design of a class has its template's structure: the same panels in the same
order, each with the same edges (straight or quadratic) and seam tags; only the values
differ (checked on every dataset pattern and sampled design). A ``structured`` Grammar
uses it: once the CLASS token is written, every structural token is the class
template's (``PatternTokenizer.skeleton``), so the decoder writes only the class and
the values, and the pattern is sewn as its class is.
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from dwnb.pattern import Pattern
from dwnb.pattern.curves import QuadraticBezier, Straight, abs_to_rel, rel_to_abs
from dwnb.pattern.panel import Edge, Panel
from dwnb.pattern.stitch import EdgeRef, Stitch

__all__ = ["PatternTokenizer", "Decoded", "Grammar", "TYPES", "panel_names"]

# parameter types, in the order of their embedding rows
TYPES = ("special", "class", "panel", "rot", "trans", "edge", "x", "y", "cx", "cy", "stitch")


@dataclass(frozen=True)
class _Bins:
    """Uniform bins of ``step`` over [lo, hi)."""

    lo: float
    hi: float
    step: float

    @property
    def count(self) -> int:
        return int(round((self.hi - self.lo) / self.step))

    def index(self, value: float) -> int:
        return int(np.clip(np.floor((value - self.lo) / self.step), 0, self.count - 1))

    def value(self, index: int | np.ndarray) -> float | np.ndarray:
        return self.lo + (np.asarray(index) + 0.5) * self.step


LENGTH = _Bins(-256.0, 256.0, 0.4)      # cm, vertices and control points in the panel frame
TRANSLATION = _Bins(-128.0, 128.0, 0.4)  # cm
ROTATION = _Bins(-180.0, 180.0, 0.5)     # degrees
MAX_STITCHES = 64                         # seam tags per pattern
MAX_EDGES = 16                            # per panel
MAX_PANELS = 16


def panel_names() -> tuple[str, ...]:
    """Every panel name of the 12 templates, sorted: the PANEL tokens."""
    from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template

    names: set[str] = set()
    for c in TEMPLATE_CLASSES:
        names.update(load_template(c).panels)
    return tuple(sorted(names))


@dataclass(frozen=True)
class Decoded:
    """What ``decode`` made of a sequence: the pattern, the repairs it needed (one
    sentence each) and its CLASS token's class."""

    pattern: Pattern
    repairs: tuple[str, ...] = ()
    garment_class: str | None = None


_VALUE_TYPES = ("rot", "trans", "x", "y", "cx", "cy")
_STRAIGHT, _QUADRATIC, _PANEL_HEAD = 4, 6, 7  # tokens: EDGE x y stitch; EDGE x y cx cy stitch; PANEL 3 rot 3 trans


@dataclass
class Grammar:
    """The decoder's state machine: feed tokens with ``step``; ``allowed()`` is the
    boolean mask (vocab,) of the tokens that may come next. With ``limit`` (tokens in
    all, BOS and EOS included) it also keeps the sequence finishable within it: an edge
    or a panel is allowed only while the tokens left can still close it (three edges a
    panel) and write EOS, so a decoder that never chooses EOS is stopped in time."""

    tok: "PatternTokenizer"
    state: str = "start"
    panels: int = 0
    edges: int = 0
    used_panels: set = field(default_factory=set)
    left: int = 0  # value tokens still due in the current group
    group: tuple = ()
    limit: int | None = None
    written: int = 0
    structured: bool = False
    skeleton: tuple | None = None  # (tokens, types) of the chosen class's template (structured)

    def _fits(self, cost: int, edges_after: int) -> bool:
        """Whether ``cost`` more tokens, then straight edges up to three in the panel
        (four tokens each) and EOS, fit in the limit."""
        if self.limit is None:
            return True
        return self.limit - self.written >= cost + _STRAIGHT * max(0, 3 - edges_after) + 1

    def allowed(self) -> np.ndarray:
        m = self._allowed()
        if self.skeleton is not None and self.state != "end":
            tokens, types = self.skeleton
            if TYPES[types[self.written]] not in _VALUE_TYPES:  # structure: the template's own token
                only = np.zeros_like(m)
                only[tokens[self.written]] = True
                return only
        return m

    def _allowed(self) -> np.ndarray:
        t = self.tok
        m = np.zeros(t.vocab_size, bool)
        if self.state == "start":
            m[t.BOS] = True
        elif self.state == "class":
            m[t.CLASS0:t.CLASS0 + len(t.classes)] = True
        elif self.state == "values":
            kind = self.group[len(self.group) - self.left]
            m[t.range_of(kind)] = True
        elif self.state == "stitch":
            m[t.NO_STITCH] = True
            m[t.STITCH0:t.STITCH0 + MAX_STITCHES] = True
        elif self.state in ("panel_or_eos", "edge_or_next"):
            if self.state == "edge_or_next" and self.edges < MAX_EDGES:
                m[t.EDGE_STRAIGHT] = self._fits(_STRAIGHT, self.edges + 1)
                m[t.EDGE_QUADRATIC] = self._fits(_QUADRATIC, self.edges + 1)
            if self.state == "panel_or_eos" or self.edges >= 3:
                if self.panels < MAX_PANELS and self._fits(_PANEL_HEAD, 0):
                    for i, name in enumerate(t.names):
                        if name not in self.used_panels:
                            m[t.PANEL0 + i] = True
                if self.panels > 0:
                    m[t.EOS] = True
        elif self.state == "end":
            m[t.PAD] = True
        return m

    def step(self, token: int) -> None:
        t = self.tok
        if not self.allowed()[token]:
            raise ValueError(f"token {token} ({t.describe(token)}) is not allowed in state {self.state!r}")
        self.written += 1
        if self.state == "start":
            self.state = "class"
        elif self.state == "class":
            self.state = "panel_or_eos"
            if self.structured:
                self.skeleton = t.skeleton(t.classes[token - t.CLASS0])
        elif self.state == "values":
            self.left -= 1
            if self.left == 0:
                self.state = "stitch" if self.group[-1] in ("y", "cy") else "edge_or_next"
        elif self.state == "stitch":
            self.state = "edge_or_next"
        elif token == t.EOS:
            self.state = "end"
        elif t.PANEL0 <= token < t.PANEL0 + len(t.names):
            self.used_panels.add(t.names[token - t.PANEL0])
            self.panels += 1
            self.edges = 0
            self.state, self.group, self.left = "values", ("rot", "rot", "rot", "trans", "trans", "trans"), 6
        elif token in (t.EDGE_STRAIGHT, t.EDGE_QUADRATIC):
            self.edges += 1
            self.group = ("x", "y") if token == t.EDGE_STRAIGHT else ("x", "y", "cx", "cy")
            self.state, self.left = "values", len(self.group)


class PatternTokenizer:
    """Encodes patterns to token ids and back (see the module doc).

    names: the PANEL vocabulary (default ``panel_names()``: the 12 templates'); classes:
    the CLASS vocabulary (default the 12 template classes)."""

    def __init__(self, names: tuple[str, ...] | None = None, classes: tuple[str, ...] | None = None):
        from dwnb.pattern.templates import TEMPLATE_CLASSES

        self.names = tuple(names) if names is not None else panel_names()
        self.classes = tuple(classes) if classes is not None else tuple(TEMPLATE_CLASSES)
        self.PAD, self.BOS, self.EOS = 0, 1, 2
        self.CLASS0 = 3
        self.PANEL0 = self.CLASS0 + len(self.classes)
        self.EDGE_STRAIGHT = self.PANEL0 + len(self.names)
        self.EDGE_QUADRATIC = self.EDGE_STRAIGHT + 1
        self.NO_STITCH = self.EDGE_QUADRATIC + 1
        self.STITCH0 = self.NO_STITCH + 1
        self.LENGTH0 = self.STITCH0 + MAX_STITCHES
        self.TRANS0 = self.LENGTH0 + LENGTH.count
        self.ROT0 = self.TRANS0 + TRANSLATION.count
        self.vocab_size = self.ROT0 + ROTATION.count
        self._skeletons: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._frames: dict[str, str] = {}

    # --- vocabulary ------------------------------------------------------------------
    def skeleton(self, garment_class: str) -> tuple[np.ndarray, np.ndarray]:
        """(tokens, types) of ``garment_class``'s template: the structure every design of
        the class shares (its panels in order, their edges and kinds, the seam tags);
        the value tokens in it are the template's own values. A structured Grammar
        follows it, leaving the model the values."""
        if garment_class not in self._skeletons:
            from dwnb.pattern.templates import load_template

            tokens, types, _ = self.encode(load_template(garment_class), garment_class)
            self._skeletons[garment_class] = (tokens, types)
        return self._skeletons[garment_class]

    def range_of(self, kind: str) -> slice:
        """The token ids of a value type ('x', 'y', 'cx', 'cy': lengths; 'trans'; 'rot')."""
        if kind in ("x", "y", "cx", "cy"):
            return slice(self.LENGTH0, self.LENGTH0 + LENGTH.count)
        if kind == "trans":
            return slice(self.TRANS0, self.TRANS0 + TRANSLATION.count)
        if kind == "rot":
            return slice(self.ROT0, self.ROT0 + ROTATION.count)
        raise ValueError(f"kind: expected a value type, got {kind!r}")

    def bins_of(self, kind: str) -> _Bins:
        return ROTATION if kind == "rot" else TRANSLATION if kind == "trans" else LENGTH

    def value_of(self, token: int) -> float:
        """The value (cm or degrees) a value token stands for."""
        for kind, bins, start in (("x", LENGTH, self.LENGTH0), ("trans", TRANSLATION, self.TRANS0),
                                  ("rot", ROTATION, self.ROT0)):
            if start <= token < start + bins.count:
                return float(bins.value(token - start))
        raise ValueError(f"token {token} is not a value token")

    def describe(self, token: int) -> str:
        if token in (self.PAD, self.BOS, self.EOS):
            return ("PAD", "BOS", "EOS")[token]
        if self.CLASS0 <= token < self.CLASS0 + len(self.classes):
            return f"CLASS:{self.classes[token - self.CLASS0]}"
        if self.PANEL0 <= token < self.PANEL0 + len(self.names):
            return f"PANEL:{self.names[token - self.PANEL0]}"
        if token == self.EDGE_STRAIGHT:
            return "EDGE:straight"
        if token == self.EDGE_QUADRATIC:
            return "EDGE:quadratic"
        if token == self.NO_STITCH:
            return "NO_STITCH"
        if self.STITCH0 <= token < self.STITCH0 + MAX_STITCHES:
            return f"STITCH:{token - self.STITCH0}"
        if 0 <= token < self.vocab_size:
            return f"{self.value_of(token):g}"
        return f"<{token}: not a token>"

    # --- encoding --------------------------------------------------------------------
    def encode(self, pattern: Pattern, garment_class: str,
               order: list[str] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(tokens, types, panel positions), each (L,) int64: the sequence of ``pattern``
        of ``garment_class`` (panels in ``order``, default the pattern's own), each
        token's TYPES index and the index of its panel (0 for BOS and CLASS, the first
        panel's tokens 1, ...; EOS one past the last). Raises ValueError for what the
        vocabulary cannot hold: an unknown class or panel name, a curve other than straight or quadratic, more than MAX_EDGES edges
        or MAX_PANELS panels, a value outside its bins."""
        order = list(pattern.panels) if order is None else order
        if len(order) > MAX_PANELS:
            raise ValueError(f"pattern {pattern.name!r}: {len(order)} panels, the vocabulary holds {MAX_PANELS}")
        if garment_class not in self.classes:
            raise ValueError(f"garment_class: {garment_class!r} is not in the vocabulary ({', '.join(self.classes)})")
        tags = self._stitch_tags(pattern)
        toks: list[int] = [self.BOS, self.CLASS0 + self.classes.index(garment_class)]
        types: list[int] = [0, 1]
        pos: list[int] = [0, 0]

        def put(token: int, kind: str, p: int) -> None:
            toks.append(token)
            types.append(TYPES.index(kind))
            pos.append(p)

        for k, name in enumerate(order, start=1):
            if name not in self.names:
                raise ValueError(f"pattern {pattern.name!r}: panel {name!r} is not in the vocabulary")
            panel = pattern.panels[name]
            if len(panel.edges) > MAX_EDGES:
                raise ValueError(f"panel {name!r}: {len(panel.edges)} edges, the vocabulary holds {MAX_EDGES}")
            put(self.PANEL0 + self.names.index(name), "panel", k)
            for v in panel.rotation:  # angles taken modulo 360 into the bins' [-180, 180)
                put(self._value((float(v) + 180.0) % 360.0 - 180.0, "rot", name), "rot", k)
            for v in panel.translation:
                put(self._value(float(v), "trans", name), "trans", k)
            for i, edge in enumerate(self._ordered_edges(panel)):
                p0, p1 = panel.vertices[edge.start], panel.vertices[edge.end]
                if isinstance(edge.curve, Straight):
                    put(self.EDGE_STRAIGHT, "edge", k)
                    control = None
                elif isinstance(edge.curve, QuadraticBezier):
                    put(self.EDGE_QUADRATIC, "edge", k)
                    control = rel_to_abs(p0, p1, edge.curve.control)
                else:
                    raise ValueError(f"panel {name!r}, edge {i}: {type(edge.curve).__name__} edges are not in the "
                                     "vocabulary (straight and quadratic only)")
                put(self._value(float(p0[0]), "x", name), "x", k)
                put(self._value(float(p0[1]), "y", name), "y", k)
                if control is not None:
                    put(self._value(float(control[0]), "cx", name), "cx", k)
                    put(self._value(float(control[1]), "cy", name), "cy", k)
                tag = tags.get((name, i))
                put(self.NO_STITCH if tag is None else self.STITCH0 + tag, "stitch", k)
        put(self.EOS, "special", len(order) + 1)
        return np.array(toks, np.int64), np.array(types, np.int64), np.array(pos, np.int64)

    def _value(self, v: float, kind: str, panel: str) -> int:
        bins = self.bins_of(kind)
        if not bins.lo <= v < bins.hi:
            raise ValueError(f"panel {panel!r}: {kind} value {v:.4g} is outside [{bins.lo:g}, {bins.hi:g})")
        return self.range_of(kind).start + bins.index(v)

    @staticmethod
    def _ordered_edges(panel: Panel) -> list[Edge]:
        """The outline's edges from the one leaving vertex edges[0].start, each starting
        where the previous ended (the templates already are; checked)."""
        edges = panel.edges
        for a, b in zip(edges, edges[1:] + edges[:1]):
            if a.end != b.start:
                raise ValueError(f"panel {panel.name!r}: its outline is not a closed loop of consecutive edges")
        return edges

    @staticmethod
    def _stitch_tags(pattern: Pattern) -> dict[tuple[str, int], int]:
        if len(pattern.stitches) > MAX_STITCHES:
            raise ValueError(f"pattern {pattern.name!r}: {len(pattern.stitches)} stitches, the vocabulary holds "
                             f"{MAX_STITCHES}")
        tags: dict[tuple[str, int], int] = {}
        for k, s in enumerate(pattern.stitches):
            if s.right_wrong:
                raise ValueError(f"pattern {pattern.name!r}: stitch {k} is right-to-wrong, not in the vocabulary")
            for ref in s.refs:
                tags[(ref.panel, ref.edge)] = k
        return tags

    # --- decoding --------------------------------------------------------------------
    def decode(self, tokens: Iterable[int] | np.ndarray, name: str = "predicted") -> Decoded:
        """The pattern of a token sequence (BOS ... EOS, padding after EOS ignored),
        repaired as the module doc says. Raises ValueError for a sequence the grammar
        does not allow."""
        g = Grammar(self)
        panels: list[dict] = []
        cur: dict | None = None
        garment_class = None
        values: list[float] = []
        for tok in (int(x) for x in tokens):
            if g.state == "end":
                break
            state, group, left = g.state, g.group, g.left
            g.step(tok)
            if state == "values":
                values.append(self.value_of(tok))
                if g.state != "values":  # a group complete
                    assert cur is not None
                    if group[0] == "rot":
                        cur["rotation"], cur["translation"] = values[:3], values[3:]
                    else:
                        cur["edges"][-1]["values"] = list(values)
                    values = []
            elif state == "stitch":
                assert cur is not None
                cur["edges"][-1]["tag"] = None if tok == self.NO_STITCH else tok - self.STITCH0
            elif state == "class":
                garment_class = self.classes[tok - self.CLASS0]
            elif self.PANEL0 <= tok < self.PANEL0 + len(self.names):
                cur = {"name": self.names[tok - self.PANEL0], "edges": []}
                panels.append(cur)
            elif tok in (self.EDGE_STRAIGHT, self.EDGE_QUADRATIC):
                assert cur is not None
                cur["edges"].append({"quadratic": tok == self.EDGE_QUADRATIC})
        if g.state != "end":
            raise ValueError(f"the sequence ends in state {g.state!r} before EOS")
        return self._build(panels, name, garment_class)

    def _build(self, panels: list[dict], name: str, garment_class: str | None) -> Decoded:
        from dwnb.pattern.validate import outline_self_intersections

        repairs: list[str] = []
        built: dict[str, Panel] = {}
        edge_tags: dict[str, list] = {}
        for p in panels:
            pts = [np.array(e["values"][:2]) for e in p["edges"]]
            controls = [np.array(e["values"][2:4]) if e["quadratic"] else None for e in p["edges"]]
            tags = [e.get("tag") for e in p["edges"]]
            keep = [i for i in range(len(pts)) if not np.allclose(pts[i], pts[(i + 1) % len(pts)])]
            if len(keep) < len(pts):
                repairs.append(f"panel {p['name']!r}: {len(pts) - len(keep)} zero-length edges merged away")
            if len(keep) < 3:
                repairs.append(f"panel {p['name']!r}: dropped (fewer than 3 edges)")
                continue
            V = np.array([pts[i] for i in keep])
            curves: list[Straight | QuadraticBezier] = []
            for j, i in enumerate(keep):
                c = controls[i]
                p0, p1 = V[j], V[(j + 1) % len(keep)]
                if c is None:
                    curves.append(Straight())
                else:
                    rx, ry = abs_to_rel(p0, p1, c)
                    curves.append(QuadraticBezier((float(rx), float(ry))))
            panel = Panel(p["name"], V, [Edge(j, (j + 1) % len(keep), curves[j]) for j in range(len(keep))],
                          rotation=np.array(p["rotation"]), translation=np.array(p["translation"]))
            if abs(panel.signed_area(spacing=0.5)) < 1e-6:
                repairs.append(f"panel {p['name']!r}: dropped (its outline encloses no area)")
                continue
            crossings = outline_self_intersections(panel)
            if crossings:
                bad = sorted({i for pair in crossings for i in pair if not isinstance(panel.edges[i].curve, Straight)})
                for i in bad:
                    panel.edges[i] = Edge(panel.edges[i].start, panel.edges[i].end, Straight())
                if bad:
                    repairs.append(f"panel {p['name']!r}: edges {bad} straightened (the outline crossed itself)")
                if outline_self_intersections(panel):
                    repairs.append(f"panel {p['name']!r}: dropped (its outline crosses itself)")
                    continue
            built[p["name"]] = panel
            edge_tags[p["name"]] = [tags[i] for i in keep]
        by_tag: dict[int, list[EdgeRef]] = {}
        for pname, tags in edge_tags.items():
            for i, tag in enumerate(tags):
                if tag is not None:
                    by_tag.setdefault(tag, []).append(EdgeRef(pname, i))
        stitches = []
        for tag, refs in sorted(by_tag.items()):
            if len(refs) == 1:
                repairs.append(f"seam tag {tag}: on one edge only ({refs[0].panel}:{refs[0].edge}), dropped")
                continue
            if len(refs) > 2:
                repairs.append(f"seam tag {tag}: on {len(refs)} edges, the first two sewn")
            stitches.append(Stitch(refs[0], refs[1]))
        pattern = Pattern(built, stitches, name=name)
        # the values are in the class template's body frame (NeuralTailor's): the drape
        # places the panels, and poses the body, by it
        frame = self._design_frame(garment_class) if garment_class is not None else ""
        if frame:
            pattern.properties["design_frame"] = frame
        return Decoded(pattern, tuple(repairs), garment_class)

    def _design_frame(self, garment_class: str) -> str:
        """The body frame of ``garment_class``'s template ('' for a class without one)."""
        from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template

        if garment_class not in self._frames:
            template = load_template(garment_class) if garment_class in TEMPLATE_CLASSES else None
            self._frames[garment_class] = "" if template is None else str(
                template.properties.get("design_frame", template.source_format))
        return self._frames[garment_class]
