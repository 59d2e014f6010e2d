"""The fusion transformer (dwnb.predict.model): shapes, the loss, learning, and
generation under the grammar."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from dwnb.pattern.templates import load_template
from dwnb.predict.model import CONFIGS, FusionTransformer
from dwnb.predict.tokens import PatternTokenizer


@pytest.fixture(scope="module")
def tok():
    return PatternTokenizer()


def _batch(tok, c, classes=("skirt_2_panels", "tee_sleeveless"), seed=0):
    g = torch.Generator().manual_seed(seed)
    seqs = [tok.encode(load_template(k), k) for k in classes]
    T = max(len(s[0]) for s in seqs)
    pad = lambda a: np.pad(a, (0, T - len(a)))  # noqa: E731  (PAD = 0)
    ids = torch.tensor(np.stack([pad(s[0]) for s in seqs]))
    types = torch.tensor(np.stack([pad(s[1]) for s in seqs]))
    panels = torch.tensor(np.stack([pad(s[2]) for s in seqs]))
    B = len(classes)
    photo = torch.randn(B, c.image_tokens, c.image_features + 1, generator=g)
    canonical = torch.randn(B, c.image_tokens, c.image_features + 1, generator=g)
    pose = torch.randn(B, c.pose_tokens, c.pose_features, generator=g)
    return photo, canonical, pose, ids, types, panels


def test_forward_shapes_and_loss(tok):
    c = dataclasses.replace(CONFIGS["tiny"])
    model = FusionTransformer(c, tok)
    photo, canonical, pose, ids, types, panels = _batch(tok, c)
    logits, loss = model(photo, canonical, pose, ids[:, :-1], types[:, :-1], panels[:, :-1], ids[:, 1:], types[:, 1:])
    assert logits.shape == (2, ids.shape[1] - 1, tok.vocab_size)
    assert torch.isfinite(loss) and loss.item() > 0
    loss.backward()
    assert model.encoder.photo.weight.grad is not None and model.token.weight.grad is not None


def test_it_learns_two_patterns_apart_by_their_inputs(tok):
    torch.manual_seed(0)
    c = dataclasses.replace(CONFIGS["tiny"], width=64, heads=2)
    model = FusionTransformer(c, tok)
    photo, canonical, pose, ids, types, panels = _batch(tok, c)
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3)
    first = None
    for step in range(150):
        _, loss = model(photo, canonical, pose, ids[:, :-1], types[:, :-1], panels[:, :-1], ids[:, 1:], types[:, 1:])
        opt.zero_grad()
        loss.backward()
        opt.step()
        first = first if first is not None else loss.item()
    assert loss.item() < 0.2 * first, (first, loss.item())
    model.eval()
    out, confidence = model.generate(photo, canonical, pose)
    assert out.shape[0] == 2 and confidence.shape == (2,) and (confidence <= 0).all()
    for b, k in enumerate(("skirt_2_panels", "tee_sleeveless")):
        d = tok.decode(out[b].tolist())
        d.pattern.validate()
        assert d.garment_class == k
        assert list(d.pattern.panels) == list(load_template(k).panels)


@pytest.mark.parametrize("ablation", [{"use_canonical": False}, {"use_pose": False}, {"fusion": False}])
def test_the_papers_ablations_run(tok, ablation):
    c = dataclasses.replace(CONFIGS["tiny"], **ablation)
    model = FusionTransformer(c, tok)
    photo, canonical, pose, ids, types, panels = _batch(tok, c)
    _, loss = model(photo, canonical if c.use_canonical else None, pose if c.use_pose else None,
                    ids[:, :-1], types[:, :-1], panels[:, :-1], ids[:, 1:], types[:, 1:])
    assert torch.isfinite(loss)


def test_one_step_of_the_paper_config_runs_on_the_cpu(tok):
    c = dataclasses.replace(CONFIGS["paper"])
    model = FusionTransformer(c, tok)
    photo, canonical, pose, ids, types, panels = _batch(tok, c, classes=("skirt_2_panels",))
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
    _, loss = model(photo, canonical, pose, ids[:, :-1], types[:, :-1], panels[:, :-1], ids[:, 1:], types[:, 1:])
    loss.backward()
    opt.step()
    assert torch.isfinite(loss)
    assert sum(p.numel() for p in model.parameters()) > 50_000_000  # the paper's size, not the CPU one


def test_bad_configs_are_refused(tok):
    with pytest.raises(ValueError, match="multiple of heads"):
        FusionTransformer(dataclasses.replace(CONFIGS["tiny"], width=33, heads=2), tok)
    with pytest.raises(ValueError, match="vocab_size"):
        FusionTransformer(dataclasses.replace(CONFIGS["tiny"], vocab_size=7), tok)


def test_cached_decoding_matches_the_full_decoder(tok):
    c = dataclasses.replace(CONFIGS["tiny"], width=64, heads=4, decoder_layers=2)
    torch.manual_seed(1)
    model = FusionTransformer(c, tok).eval()
    photo, canonical, pose, ids, types, panels = _batch(tok, c)
    with torch.no_grad():
        memory = model.encoder(photo, canonical, pose)
        full = model.decode_hidden(memory, ids[:, :40], types[:, :40], panels[:, :40])   # (B, 40, W)
        caches = [{} for _ in model.blocks]
        steps = [model.decode_step(memory, ids[:, k], types[:, k], panels[:, k], k, caches) for k in range(40)]
    assert torch.allclose(torch.stack(steps, 1), full, atol=1e-5)
    with pytest.raises(ValueError, match="max_len"):
        model.decode_step(memory, ids[:, 0], types[:, 0], panels[:, 0], c.max_len, caches)


def test_forced_class_decodes_that_classes_pattern_and_the_class_distribution(tok):
    torch.manual_seed(0)
    c = dataclasses.replace(CONFIGS["tiny"])
    model = FusionTransformer(c, tok).eval()
    photo, canonical, pose, *_ = _batch(tok, c)
    probs = model.class_probabilities(photo, canonical, pose)
    assert probs.shape == (2, len(tok.classes)) and torch.allclose(probs.sum(1), torch.ones(2))
    forced = torch.tensor([[tok.CLASS0 + tok.classes.index("skirt_4_panels")],
                           [tok.CLASS0 + tok.classes.index("wb_pants_straight")]])
    with torch.no_grad():
        out, scores = model.generate_scored(photo, canonical, pose, forced=forced)
    for b, k in enumerate(("skirt_4_panels", "wb_pants_straight")):
        d = tok.decode(out[b].tolist())
        d.pattern.validate()
        # untrained values: the decoder may drop a crossing panel (a stated repair); the rest is the class's
        assert d.garment_class == k and set(d.pattern.panels) <= set(load_template(k).panels)
        assert len(d.pattern.panels) + sum("dropped" in r for r in d.repairs) >= len(load_template(k).panels)
        # the forced token is scored as the model rates it
        assert np.isclose(float(scores[b, 0].exp()), float(probs[b, tok.classes.index(k)]), rtol=1e-4)
    with pytest.raises(ValueError, match="grammar does not allow"):
        model.generate_scored(photo, canonical, pose, forced=torch.tensor([[tok.EOS], [tok.EOS]]))


def test_the_class_token_has_its_own_loss_term(tok):
    """class_weight adds the CLASS token's cross-entropy (a mean over sequences) to the loss."""
    torch.manual_seed(0)
    c = dataclasses.replace(CONFIGS["tiny"], dropout=0.0)
    model = FusionTransformer(c, tok).eval()
    photo, canonical, pose, ids, types, panels = _batch(tok, c)
    args = (photo, canonical, pose, ids[:, :-1], types[:, :-1], panels[:, :-1], ids[:, 1:], types[:, 1:])
    logits, with_class = model(*args)
    model.config.class_weight = 0.0
    _, without = model(*args)
    model.config.class_weight = 1.0
    # the CLASS token is the first target (after BOS)
    expected = torch.nn.functional.cross_entropy(logits[:, 0], ids[:, 1])
    assert torch.isclose(with_class - without, expected, rtol=1e-5)
