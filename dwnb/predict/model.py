"""The DressWild fusion transformer: three feature streams, a fusion encoder, and an
autoregressive pattern decoder with cross-attention (the paper's Sec. 3; the decoder
after DressCode's SewingGPT).

Read top to bottom: the config, the attention and MLP blocks, the encoder over the
streams, the decoder over pattern tokens (``dwnb.predict.tokens``), the model with its
loss and its grammar-masked generation.

Streams, each its own linear projection to the shared width, plus a learned stream
embedding and a position embedding within the stream:
- photo: the segmented input photo's spatial features from the frozen image backbone
  (#P tokens, e.g. EfficientNet-Lite0's 7 x 7 grid), each with the garment mask's
  coverage of its cell appended (which garment to predict);
- canonical: the same for the canonical image;
- pose: one token per pose feature group (landmarks, joint rotations, shape).
The fusion encoder runs over their concatenation (``fusion=False``: the streams are only
concatenated, the paper's ablation); the decoder cross-attends to the result.

Loss: cross-entropy on the next token plus ``value_weight`` times the squared error of
each value token's expected value under the softmax over its own bins (in units of
``value_scale``: cm or degrees over 10), which the cross-entropy alone does not see
(a bin off by one costs as much as one off by a hundred), plus ``class_weight`` times
the cross-entropy of the CLASS token alone (a mean over the sequences): it decides every
structural token after it, but is one of ~150 tokens in the mean, and a model trained
without this term learned the values and ignored the image for the class (it answered
the commonest class for every example, training ones included; docs/accuracy.md).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from dwnb.predict.tokens import LENGTH, MAX_PANELS, ROTATION, TRANSLATION, TYPES, Grammar, PatternTokenizer

__all__ = ["ModelConfig", "FusionTransformer", "CONFIGS"]


@dataclass
class ModelConfig:
    """Sizes of the model. The defaults are the CPU size (trains in hours on 2 cores);
    ``CONFIGS["paper"]`` is the paper's (a 24-layer, 8-head decoder)."""

    vocab_size: int = 0              # set from the tokenizer
    n_types: int = len(TYPES)
    max_len: int = 320               # tokens of the longest pattern (the 12 classes: 283)
    max_panels: int = MAX_PANELS + 2
    width: int = 192
    heads: int = 4
    encoder_layers: int = 2
    decoder_layers: int = 4
    dropout: float = 0.1
    image_features: int = 256        # backbone feature width after its fixed projection
    image_tokens: int = 49           # 7 x 7
    pose_features: int = 99          # per pose token (mediapipe: 33 x 3)
    pose_tokens: int = 3             # landmarks, joint rotations, shape (each padded to pose_features)
    use_canonical: bool = True
    use_pose: bool = True
    fusion: bool = True
    value_weight: float = 0.1        # lambda (module doc); see docs/accuracy.md for how it was chosen
    value_scale: float = 10.0        # cm / degrees per unit of the value loss
    class_weight: float = 1.0        # weight of the CLASS token's own cross-entropy (module doc)
    structured: bool = True          # decode under the class template's structure (tokens.py)


CONFIGS = {
    # measured on 2 cores (docs/benchmarks.md): 1.0 s a step at batch 16, so its
    # 10,000 steps take about 3 hours; the first sketch (width 192, 4 decoder layers,
    # 4.0 M parameters) took 2.0 s at batch 16 and 4.7 s at 32
    "cpu": ModelConfig(width=128, heads=4, encoder_layers=2, decoder_layers=3),
    "paper": ModelConfig(width=512, heads=8, encoder_layers=6, decoder_layers=24),
    "tiny": ModelConfig(width=32, heads=2, encoder_layers=1, decoder_layers=1, dropout=0.0),
}


class SelfAttention(nn.Module):
    def __init__(self, c: ModelConfig, causal: bool):
        super().__init__()
        self.qkv = nn.Linear(c.width, 3 * c.width)
        self.out = nn.Linear(c.width, c.width)
        self.heads, self.causal, self.dropout = c.heads, causal, c.dropout

    def forward(self, x: torch.Tensor, pad: torch.Tensor | None = None) -> torch.Tensor:
        B, T, C = x.shape
        q, k, v = self.qkv(x).split(C, dim=2)                                      # (B, T, C) each
        q, k, v = (t.view(B, T, self.heads, C // self.heads).transpose(1, 2) for t in (q, k, v))  # (B, H, T, C/H)
        mask = None
        if pad is not None:                                                         # (B, T) True where padding
            mask = ~pad[:, None, None, :]                                           # (B, 1, 1, T) keys to attend
            if self.causal:
                mask = mask & torch.ones(T, T, dtype=torch.bool, device=x.device).tril()
        y = F.scaled_dot_product_attention(q, k, v, attn_mask=mask, dropout_p=self.dropout if self.training else 0.0,
                                           is_causal=self.causal and mask is None)  # (B, H, T, C/H)
        return self.out(y.transpose(1, 2).reshape(B, T, C))

    def step(self, x: torch.Tensor, cache: dict) -> torch.Tensor:
        """One new position x (B, 1, C) attending to itself and the positions before it,
        whose keys and values ``cache`` holds (and gains this one's): decoding in O(T)."""
        B, _, C = x.shape
        q, k, v = (t.view(B, 1, self.heads, C // self.heads).transpose(1, 2) for t in self.qkv(x).split(C, dim=2))
        if "k" in cache:
            k, v = torch.cat([cache["k"], k], dim=2), torch.cat([cache["v"], v], dim=2)
        cache["k"], cache["v"] = k, v
        y = F.scaled_dot_product_attention(q, k, v)                                 # (B, H, 1, C/H)
        return self.out(y.transpose(1, 2).reshape(B, 1, C))


class CrossAttention(nn.Module):
    def __init__(self, c: ModelConfig):
        super().__init__()
        self.q = nn.Linear(c.width, c.width)
        self.kv = nn.Linear(c.width, 2 * c.width)
        self.out = nn.Linear(c.width, c.width)
        self.heads, self.dropout = c.heads, c.dropout

    def forward(self, x: torch.Tensor, memory: torch.Tensor) -> torch.Tensor:
        B, T, C = x.shape
        S = memory.shape[1]
        q = self.q(x).view(B, T, self.heads, C // self.heads).transpose(1, 2)      # (B, H, T, C/H)
        k, v = self.kv(memory).split(C, dim=2)
        k, v = (t.view(B, S, self.heads, C // self.heads).transpose(1, 2) for t in (k, v))  # (B, H, S, C/H)
        y = F.scaled_dot_product_attention(q, k, v, dropout_p=self.dropout if self.training else 0.0)
        return self.out(y.transpose(1, 2).reshape(B, T, C))

    def step(self, x: torch.Tensor, memory: torch.Tensor, cache: dict) -> torch.Tensor:
        """As forward, with the memory's keys and values computed once into ``cache``."""
        B, T, C = x.shape
        if "k" not in cache:
            S = memory.shape[1]
            k, v = self.kv(memory).split(C, dim=2)
            cache["k"], cache["v"] = (t.view(B, S, self.heads, C // self.heads).transpose(1, 2) for t in (k, v))
        q = self.q(x).view(B, T, self.heads, C // self.heads).transpose(1, 2)
        y = F.scaled_dot_product_attention(q, cache["k"], cache["v"])
        return self.out(y.transpose(1, 2).reshape(B, T, C))


class MLP(nn.Module):
    def __init__(self, c: ModelConfig):
        super().__init__()
        self.fc = nn.Linear(c.width, 4 * c.width)
        self.proj = nn.Linear(4 * c.width, c.width)
        self.drop = nn.Dropout(c.dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.drop(self.proj(F.gelu(self.fc(x))))


class EncoderBlock(nn.Module):
    def __init__(self, c: ModelConfig):
        super().__init__()
        self.ln1, self.attn = nn.LayerNorm(c.width), SelfAttention(c, causal=False)
        self.ln2, self.mlp = nn.LayerNorm(c.width), MLP(c)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x + self.attn(self.ln1(x))
        return x + self.mlp(self.ln2(x))


class DecoderBlock(nn.Module):
    def __init__(self, c: ModelConfig):
        super().__init__()
        self.ln1, self.attn = nn.LayerNorm(c.width), SelfAttention(c, causal=True)
        self.ln2, self.cross = nn.LayerNorm(c.width), CrossAttention(c)
        self.ln3, self.mlp = nn.LayerNorm(c.width), MLP(c)

    def forward(self, x: torch.Tensor, memory: torch.Tensor, pad: torch.Tensor | None) -> torch.Tensor:
        x = x + self.attn(self.ln1(x), pad)
        x = x + self.cross(self.ln2(x), memory)
        return x + self.mlp(self.ln3(x))

    def step(self, x: torch.Tensor, memory: torch.Tensor, cache: dict) -> torch.Tensor:
        """forward for one new position (B, 1, W), with its self- and cross-attention caches."""
        x = x + self.attn.step(self.ln1(x), cache.setdefault("self", {}))
        x = x + self.cross.step(self.ln2(x), memory, cache.setdefault("cross", {}))
        return x + self.mlp(self.ln3(x))


class StreamEncoder(nn.Module):
    """The three streams projected to the width, tagged, concatenated, fused."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        self.c = c
        self.photo = nn.Linear(c.image_features + 1, c.width)       # features + mask coverage
        self.canonical = nn.Linear(c.image_features + 1, c.width)
        self.pose = nn.Linear(c.pose_features, c.width)
        self.stream = nn.Embedding(3, c.width)
        self.image_pos = nn.Embedding(c.image_tokens, c.width)
        self.pose_pos = nn.Embedding(c.pose_tokens, c.width)
        self.blocks = nn.ModuleList([EncoderBlock(c) for _ in range(c.encoder_layers)]) if c.fusion else None
        self.ln = nn.LayerNorm(c.width)

    def forward(self, photo: torch.Tensor, canonical: torch.Tensor | None, pose: torch.Tensor | None) -> torch.Tensor:
        """photo, canonical (B, image_tokens, image_features + 1); pose (B, pose_tokens,
        pose_features) -> memory (B, S, width)."""
        ip = self.image_pos.weight[None]                                            # (1, P, W)
        parts = [self.photo(photo) + ip + self.stream.weight[0]]                    # (B, P, W)
        if self.c.use_canonical:
            assert canonical is not None, "this model has a canonical stream: pass the canonical features"
            parts.append(self.canonical(canonical) + ip + self.stream.weight[1])
        if self.c.use_pose:
            assert pose is not None, "this model has a pose stream: pass the pose features"
            parts.append(self.pose(pose) + self.pose_pos.weight[None] + self.stream.weight[2])
        x = torch.cat(parts, dim=1)                                                 # (B, S, W)
        for block in self.blocks or ():
            x = block(x)
        return self.ln(x)


class FusionTransformer(nn.Module):
    """forward(streams..., tokens, types, panels, targets=None) -> (logits, loss);
    generate(...) -> token ids, under the tokenizer's grammar."""

    def __init__(self, c: ModelConfig, tokenizer: PatternTokenizer | None = None):
        super().__init__()
        self.tokenizer = tokenizer or PatternTokenizer()
        if not c.vocab_size:
            c.vocab_size = self.tokenizer.vocab_size
        if c.vocab_size != self.tokenizer.vocab_size:
            raise ValueError(f"config.vocab_size {c.vocab_size} does not match the tokenizer's "
                             f"{self.tokenizer.vocab_size}")
        if c.width % c.heads:
            raise ValueError(f"config: width {c.width} must be a multiple of heads {c.heads}")
        self.config = c
        self.encoder = StreamEncoder(c)
        self.token = nn.Embedding(c.vocab_size, c.width)
        self.kind = nn.Embedding(c.n_types, c.width)       # the parameter type (nn.Module has .type())
        self.panel = nn.Embedding(c.max_panels, c.width)
        self.position = nn.Embedding(c.max_len, c.width)
        self.drop = nn.Dropout(c.dropout)
        self.blocks = nn.ModuleList([DecoderBlock(c) for _ in range(c.decoder_layers)])
        self.ln = nn.LayerNorm(c.width)
        self.head = nn.Linear(c.width, c.vocab_size, bias=False)
        self.head.weight = self.token.weight                                        # tied, as nanoGPT
        self.apply(self._init)
        self._values = self._value_table()

    @staticmethod
    def _init(m: nn.Module) -> None:
        if isinstance(m, nn.Linear):
            nn.init.normal_(m.weight, 0.0, 0.02)
            if m.bias is not None:
                nn.init.zeros_(m.bias)
        elif isinstance(m, nn.Embedding):
            nn.init.normal_(m.weight, 0.0, 0.02)

    def _value_table(self) -> dict[str, tuple[slice, torch.Tensor]]:
        t = self.tokenizer
        out = {}
        for kind, bins in (("x", LENGTH), ("trans", TRANSLATION), ("rot", ROTATION)):
            out[kind] = (t.range_of(kind), torch.as_tensor(bins.value(np.arange(bins.count)), dtype=torch.float32))
        return out

    def decode_hidden(self, memory: torch.Tensor, tokens: torch.Tensor, types: torch.Tensor, panels: torch.Tensor,
                      pad: torch.Tensor | None = None) -> torch.Tensor:
        """(B, T, width) hidden states of the decoder over tokens/types/panels (B, T)."""
        T = tokens.shape[1]
        if T > self.config.max_len:
            raise ValueError(f"tokens: {T} is longer than the model's max_len {self.config.max_len}")
        pos = torch.arange(T, device=tokens.device)
        x = self.token(tokens) + self.kind(types) + self.panel(panels.clamp(max=self.config.max_panels - 1)) \
            + self.position(pos)[None]                                              # (B, T, W)
        x = self.drop(x)
        for block in self.blocks:
            x = block(x, memory, pad)
        return self.ln(x)

    def decode_step(self, memory: torch.Tensor, token: torch.Tensor, kind: torch.Tensor, panel: torch.Tensor,
                    position: int, caches: list[dict]) -> torch.Tensor:
        """(B, width) hidden state of position ``position`` given its token, type and panel
        (B,) and the per-block caches of the positions before it (``decode_hidden``'s last
        row, in O(T) instead of O(T^2) a step)."""
        if position >= self.config.max_len:
            raise ValueError(f"position {position}: the model's max_len is {self.config.max_len}")
        x = self.token(token) + self.kind(kind) + self.panel(panel.clamp(max=self.config.max_panels - 1)) \
            + self.position.weight[position]                                        # (B, W)
        x = x[:, None]
        for block, cache in zip(self.blocks, caches):
            assert isinstance(block, DecoderBlock)
            x = block.step(x, memory, cache)
        return self.ln(x[:, 0])

    def forward(self, photo: torch.Tensor, canonical: torch.Tensor | None, pose: torch.Tensor | None,
                tokens: torch.Tensor, types: torch.Tensor, panels: torch.Tensor, targets: torch.Tensor | None = None,
                target_types: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor | None]:
        """tokens, types, panels (B, T) the input sequence (BOS first); targets (B, T)
        the next tokens (PAD = ignored) and target_types (B, T) their TYPES indices.
        Returns (logits (B, T, vocab), loss or None)."""
        memory = self.encoder(photo, canonical, pose)                               # (B, S, W)
        pad = tokens == self.tokenizer.PAD                                          # (B, T)
        h = self.decode_hidden(memory, tokens, types, panels, pad)
        logits = self.head(h)                                                       # (B, T, V)
        if targets is None:
            return logits, None
        if target_types is None:
            raise ValueError("target_types: needed with targets (the value loss needs each target's type)")
        ce = F.cross_entropy(logits.reshape(-1, logits.shape[-1]), targets.reshape(-1),
                             ignore_index=self.tokenizer.PAD)
        loss = ce + self.config.value_weight * self._value_loss(logits, targets, target_types)
        is_class = target_types == TYPES.index("class")
        if self.config.class_weight and bool(is_class.any()):
            loss = loss + self.config.class_weight * F.cross_entropy(logits[is_class], targets[is_class])
        return logits, loss

    def _value_loss(self, logits: torch.Tensor, targets: torch.Tensor, target_types: torch.Tensor) -> torch.Tensor:
        """Mean squared error, in value_scale units, of each value target's expected value
        under the softmax over its type's bins."""
        total, count = logits.new_zeros(()), 0
        groups = {"x": ("x", "y", "cx", "cy"), "trans": ("trans",), "rot": ("rot",)}
        for kind, names in groups.items():
            sl, values = self._values[kind]
            sel = torch.zeros_like(targets, dtype=torch.bool)
            for n in names:
                sel |= target_types == TYPES.index(n)
            if not sel.any():
                continue
            p = F.softmax(logits[sel][:, sl], dim=-1)                               # (N, bins)
            v = values.to(logits.device)
            expected = p @ v                                                        # (N,)
            true = v[(targets[sel] - sl.start).clamp(0, len(v) - 1)]
            total = total + (((expected - true) / self.config.value_scale) ** 2).sum()
            count += int(sel.sum())
        return total / max(count, 1)

    @torch.no_grad()
    def class_probabilities(self, photo: torch.Tensor, canonical: torch.Tensor | None,
                            pose: torch.Tensor | None) -> torch.Tensor:
        """(B, classes): the probability of each CLASS token after BOS, in the
        tokenizer's class order (the grammar allows only CLASS tokens there)."""
        t = self.tokenizer
        memory = self.encoder(photo, canonical, pose)
        B = memory.shape[0]
        zeros = torch.zeros(B, dtype=torch.long, device=memory.device)
        h = self.decode_step(memory, torch.full((B,), t.BOS, dtype=torch.long, device=memory.device), zeros, zeros, 0,
                             [{} for _ in self.blocks])
        logits = self.head(h)[:, t.CLASS0:t.CLASS0 + len(t.classes)]
        return F.softmax(logits, dim=-1)

    @torch.no_grad()
    def generate(self, photo: torch.Tensor, canonical: torch.Tensor | None, pose: torch.Tensor | None,
                 max_len: int | None = None, temperature: float = 0.0) -> tuple[torch.Tensor, torch.Tensor]:
        """Token ids (B, L) for a batch, each sequence built under the tokenizer's
        grammar (masked logits: every sequence decodes to a pattern), greedy at
        temperature 0; finished sequences are padded. Also returns the mean log-
        probability of each sequence's chosen tokens (B,): the prediction's confidence."""
        tokens, scores = self.generate_scored(photo, canonical, pose, max_len, temperature)
        seen = torch.isfinite(scores)
        return tokens, torch.where(seen, scores, 0.0).sum(1) / seen.sum(1).clamp(min=1)

    def generate_scored(self, photo: torch.Tensor, canonical: torch.Tensor | None, pose: torch.Tensor | None,
                        max_len: int | None = None, temperature: float = 0.0,
                        forced: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """As ``generate``, with the log-probability of every chosen token (B, L - 1)
        instead of their mean (NaN after a sequence's end): token k + 1's in column k.
        ``forced`` (B, k): the first k tokens after BOS are these (e.g. a CLASS token, to
        decode the best pattern of a given class), each scored as the model rates it;
        a forced token the grammar does not allow there raises ValueError."""
        t = self.tokenizer
        max_len = max_len or self.config.max_len
        memory = self.encoder(photo, canonical, pose)
        B = memory.shape[0]
        # every sequence ends by max_len; structured: the class fixes panels, edges and seams
        grammars = [Grammar(t, limit=max_len, structured=self.config.structured) for _ in range(B)]
        for g in grammars:
            g.step(t.BOS)
        tokens = torch.full((B, 1), t.BOS, dtype=torch.long, device=memory.device)
        types = torch.zeros((B, 1), dtype=torch.long, device=memory.device)
        panels = torch.zeros((B, 1), dtype=torch.long, device=memory.device)
        scores: list[torch.Tensor] = []
        caches: list[dict] = [{} for _ in self.blocks]
        for position in range(max_len - 1):
            if all(g.state == "end" for g in grammars):
                break
            h = self.decode_step(memory, tokens[:, -1], types[:, -1], panels[:, -1], position, caches)
            logits = self.head(h)                                                   # (B, V)
            mask = torch.as_tensor(np.stack([g.allowed() for g in grammars]), device=logits.device)
            logits = logits.masked_fill(~mask, -math.inf)
            lp = F.log_softmax(logits, dim=-1)
            nxt = lp.argmax(-1) if temperature <= 0 else torch.multinomial(F.softmax(logits / temperature, -1), 1)[:, 0]
            if forced is not None and position < forced.shape[1]:
                nxt = forced[:, position].to(nxt)
                if not bool(mask[torch.arange(B), nxt].all()):
                    raise ValueError(f"forced: a token at position {position + 1} that the grammar does not allow")
            step = torch.full((B,), math.nan)
            new_types, new_panels = [], []
            for b, g in enumerate(grammars):
                tok = int(nxt[b])
                if g.state != "end":
                    step[b] = lp[b, tok]
                kind = _type_of(g, tok)
                g.step(tok)
                new_types.append(TYPES.index(kind))
                new_panels.append(g.panels + (1 if g.state == "end" else 0))
            scores.append(step)
            tokens = torch.cat([tokens, nxt[:, None]], dim=1)
            types = torch.cat([types, torch.tensor(new_types)[:, None]], dim=1)
            panels = torch.cat([panels, torch.tensor(new_panels)[:, None]], dim=1)
        return tokens, torch.stack(scores, 1) if scores else torch.zeros((B, 0))

    def config_dict(self) -> dict:
        return asdict(self.config)


def _type_of(g: Grammar, token: int) -> str:
    """The TYPES name of ``token`` written in grammar state ``g`` (before stepping)."""
    t = g.tok
    if g.state == "values":
        return g.group[len(g.group) - g.left]
    if g.state == "class":
        return "class"
    if g.state == "stitch":
        return "stitch"
    if t.PANEL0 <= token < t.PANEL0 + len(t.names):
        return "panel"
    if token in (t.EDGE_STRAIGHT, t.EDGE_QUADRATIC):
        return "edge"
    return "special"
