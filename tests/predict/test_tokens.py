"""Patterns as token sequences (dwnb.predict.tokens): the quantisation round trip, the
grammar, and decoding that cannot give an invalid pattern."""
from __future__ import annotations

import numpy as np
import pytest

from dwnb.drape.placement import design_frame, design_pose
from dwnb.pattern.templates import TEMPLATE_CLASSES, load_template, sample_design
from dwnb.predict.tokens import TYPES, Grammar, PatternTokenizer


@pytest.fixture(scope="module")
def tok():
    return PatternTokenizer()


def _check_round_trip(tok, pattern, garment_class):
    ids, types, pos = tok.encode(pattern, garment_class)
    assert len(ids) == len(types) == len(pos)
    d = tok.decode(ids, name="back")
    assert d.repairs == () and d.garment_class == garment_class
    q = d.pattern.validate()
    assert list(q.panels) == list(pattern.panels)
    worst_cm = worst_deg = 0.0
    for name, a in pattern.panels.items():
        b = q.panels[name]
        assert len(a.edges) == len(b.edges)
        for i in range(len(a.edges)):
            assert type(a.edges[i].curve) is type(b.edges[i].curve)
            worst_cm = max(worst_cm, np.linalg.norm(a.edge_control_points(i) - b.edge_control_points(i), axis=1).max())
        worst_cm = max(worst_cm, np.abs(a.translation - b.translation).max())
        worst_deg = max(worst_deg, np.abs((a.rotation - b.rotation + 180) % 360 - 180).max())
    assert worst_cm <= 0.3 and worst_deg <= 0.5, (worst_cm, worst_deg)
    seams = lambda p: {frozenset([(s.a.panel, s.a.edge), (s.b.panel, s.b.edge)]) for s in p.stitches}  # noqa: E731
    assert seams(q) == seams(pattern)
    # the drape places the panels, and poses the body, in the pattern's body frame: kept
    assert design_frame(q) == design_frame(pattern) == "neuraltailor" and design_pose(q) == design_pose(pattern)
    return ids, types


@pytest.mark.parametrize("garment_class", list(TEMPLATE_CLASSES))
def test_round_trip_within_0_3_cm_and_0_5_degrees(tok, garment_class):
    template = load_template(garment_class)
    _check_round_trip(tok, template, garment_class)
    for k in range(2):  # sampled designs, one of them graded up as the dataset sizes them
        design = sample_design(template, np.random.default_rng(100 + k)).pattern
        _check_round_trip(tok, design.scaled(1.4) if k == 0 else design, garment_class)


def test_a_saved_design_keeps_its_frame_through_the_tokens(tok, tmp_path):
    """The dataset saves its designs as GarmentCode JSON with the NeuralTailor frame as a
    property; the decoded pattern is in that frame too (a fresh Pattern would default
    to GarmentCode's, and the drape would place its panels elsewhere)."""
    from dwnb.pattern import load_pattern

    design = sample_design(load_template("tee_sleeveless"), np.random.default_rng(7)).pattern
    design.save(tmp_path / "p.json")
    saved = load_pattern(tmp_path / "p.json")
    assert saved.source_format == "garmentcode" and design_frame(saved) == "neuraltailor"
    _check_round_trip(tok, saved, "tee_sleeveless")
    d = tok.decode(tok.encode(saved, "tee_sleeveless")[0])
    d.pattern.save(tmp_path / "q.json")
    assert design_frame(load_pattern(tmp_path / "q.json")) == "neuraltailor"


def test_types_follow_the_grammar(tok):
    ids, types = _check_round_trip(tok, load_template("tee"), "tee")
    assert ids[0] == tok.BOS and ids[-1] == tok.EOS and TYPES[types[1]] == "class"
    g = Grammar(tok)
    for t in ids:
        assert g.allowed()[t]
        g.step(int(t))
    assert g.state == "end"
    with pytest.raises(ValueError, match="not allowed"):
        Grammar(tok).step(tok.EOS)


def test_what_the_vocabulary_cannot_hold_is_refused(tok):
    p = load_template("tee")
    with pytest.raises(ValueError, match="garment_class"):
        tok.encode(p, "cape")
    with pytest.raises(ValueError, match="outside"):
        tok.encode(p.scaled(5.0), "tee")
    q = p.copy()
    q.panels["cape"] = q.panels.pop(next(iter(q.panels)))
    with pytest.raises(ValueError, match="not in the vocabulary"):
        tok.encode(q, "tee")


def test_any_sequence_the_grammar_allows_decodes_to_a_valid_pattern(tok):
    rng = np.random.default_rng(0)
    template = tok.encode(load_template("skirt_4_panels"), "skirt_4_panels")[0]
    repaired = decoded = 0
    for trial in range(20):
        g = Grammar(tok)
        seq = []
        for k in range(250):
            m = g.allowed()
            if trial % 2 and k < len(template) and m[template[k]] and rng.uniform() < 0.9:
                t = int(template[k])  # near a real pattern: mostly its tokens, some random ones
            else:
                choices = np.flatnonzero(m)
                # end panels and the sequence now and then, as a decoder would
                if m[tok.EOS] and rng.uniform() < 0.05:
                    t = tok.EOS
                else:
                    t = int(rng.choice(choices))
            g.step(t)
            seq.append(t)
            if g.state == "end":
                break
        else:
            continue
        d = tok.decode(seq)
        decoded += 1
        repaired += bool(d.repairs)
        d.pattern.validate()  # never raises: the grammar and the repairs rule it out
        for s in d.pattern.stitches:
            assert s.a != s.b
            for ref in s.refs:
                assert 0 <= ref.edge < len(d.pattern.panels[ref.panel].edges)
    # random values cross outlines and leave seam tags unpaired: the repairs were exercised
    assert decoded >= 10 and repaired >= 3, (decoded, repaired)


def test_decode_refuses_a_sequence_that_breaks_the_grammar(tok):
    with pytest.raises(ValueError, match="not allowed"):
        tok.decode([tok.BOS, tok.EOS])
    with pytest.raises(ValueError, match="before EOS"):
        tok.decode([tok.BOS, tok.CLASS0])


@pytest.mark.parametrize("limit", [40, 97, 320])
def test_a_decoder_that_never_chooses_eos_is_stopped_within_the_limit(tok, limit):
    rng = np.random.default_rng(limit)
    for _ in range(5):
        g = Grammar(tok, limit=limit)
        seq = []
        while g.state != "end":
            m = g.allowed()
            m[tok.EOS] = m[tok.EOS] and m.sum() == 1  # EOS only when nothing else is allowed
            t = int(rng.choice(np.flatnonzero(m)))
            g.step(t)
            seq.append(t)
            assert len(seq) <= limit
        assert seq[-1] == tok.EOS and len(seq) > limit - 8  # it used the room it had
        tok.decode(seq).pattern.validate()


@pytest.mark.parametrize("garment_class", sorted(TEMPLATE_CLASSES))
def test_a_structured_grammar_keeps_the_class_templates_structure(tok, garment_class):
    rng = np.random.default_rng(len(garment_class))
    template = load_template(garment_class)
    g = Grammar(tok, limit=320, structured=True)
    seq = [tok.BOS]
    g.step(tok.BOS)
    cls = tok.CLASS0 + tok.classes.index(garment_class)
    assert g.allowed()[cls]
    g.step(cls)
    seq.append(cls)
    while g.state != "end":
        m = g.allowed()
        if m.sum() > 1:  # a value: near the template's own (random ones would cross outlines)
            ref = int(tok.skeleton(garment_class)[0][len(seq)])
            t = int(np.clip(ref + rng.integers(-3, 4), np.flatnonzero(m)[0], np.flatnonzero(m)[-1]))
        else:
            t = int(np.flatnonzero(m)[0])
        g.step(t)
        seq.append(t)
    d = tok.decode(seq)
    assert d.garment_class == garment_class and d.pattern.panel_order == template.panel_order
    assert [len(d.pattern.panel(n).edges) for n in template.panel_order] == \
        [len(template.panel(n).edges) for n in template.panel_order]
    assert len(d.pattern.stitches) == len(template.stitches) and not d.repairs
    d.pattern.validate()
