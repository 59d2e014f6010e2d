"""Training the fusion transformer on a training cache (``dwnb.predict.cache``).

``train(cache, out, TrainConfig(...))`` is reproducible from its seed and resumable:
``out`` holds ``model.safetensors`` (the weights), ``config.json`` (model and training
configs), ``state.pt`` (optimiser, step, RNG: the resume point), ``metrics.jsonl`` (one
line per validation) and ``MODEL_CARD.md`` (data, config, metrics, hardware, time).
Validation decodes a fixed subset of the validation split greedily under the grammar
and scores it with METRICS.md's metrics.

Augmentation on the cached features: Gaussian noise on the image tokens and, now and
then, a whole stream dropped (its tokens zeroed), so that the model does not lean on
one stream; the cache's own landmark noise covers the pose.
"""
from __future__ import annotations

import dataclasses
import json
import math
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from dwnb.predict.model import CONFIGS, FusionTransformer, ModelConfig

__all__ = ["TrainConfig", "train", "load_model", "evaluate_cache"]


@dataclass
class TrainConfig:
    """model: a CONFIGS name; steps: optimiser steps; the rest as named."""

    model: str = "cpu"
    steps: int = 10_000
    batch_size: int = 16
    lr: float = 3e-4
    weight_decay: float = 0.05
    warmup: int = 300
    grad_clip: float = 1.0
    feature_noise: float = 0.1        # std of the Gaussian noise on image tokens, in feature units
    stream_dropout: float = 0.1       # chance per example to zero a whole image stream
    val_every: int = 500
    val_examples: int = 64            # decoded for the pattern metrics at each validation
    seed: int = 0
    threads: int = 2


def _model_config(name: str, overrides: dict | None = None) -> ModelConfig:
    if name not in CONFIGS:
        raise ValueError(f"model: expected one of {', '.join(CONFIGS)}, got {name!r}")
    return dataclasses.replace(CONFIGS[name], **(overrides or {}))


def _batch(arrays: dict, idx: np.ndarray, c: ModelConfig, gen: torch.Generator | None, tc: TrainConfig | None):
    photo = torch.from_numpy(arrays["photo"][idx].astype(np.float32))              # (B, 49, F + 1)
    canonical = torch.from_numpy(arrays["canonical"][idx].astype(np.float32))
    pose = torch.from_numpy(arrays["pose"][idx].astype(np.float32))                # (B, 3, 99)
    if tc is not None and gen is not None:
        for x in (photo, canonical):
            x[..., :-1] += tc.feature_noise * torch.randn(x[..., :-1].shape, generator=gen)
            drop = torch.rand(x.shape[0], generator=gen) < tc.stream_dropout
            x[drop] = 0.0
    L = int((arrays["tokens"][idx] != 0).sum(1).max())
    tokens = torch.from_numpy(arrays["tokens"][idx, :L].astype(np.int64))         # (B, L)
    types = torch.from_numpy(arrays["types"][idx, :L].astype(np.int64))
    panels = torch.from_numpy(arrays["panels"][idx, :L].astype(np.int64))
    return (photo, canonical if c.use_canonical else None, pose if c.use_pose else None,
            tokens[:, :-1], types[:, :-1], panels[:, :-1], tokens[:, 1:], types[:, 1:])


def _lr(step: int, tc: TrainConfig) -> float:
    if step < tc.warmup:
        return tc.lr * (step + 1) / tc.warmup
    t = (step - tc.warmup) / max(1, tc.steps - tc.warmup)
    return tc.lr * (0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * min(t, 1.0))))


def load_model(folder: str | Path) -> FusionTransformer:
    """The trained model in ``folder`` (model.safetensors and config.json), in eval mode."""
    from safetensors.torch import load_file

    folder = Path(folder)
    if not (folder / "model.safetensors").is_file() or not (folder / "config.json").is_file():
        raise ValueError(f"{folder}: not a dwnb model (needs model.safetensors and config.json)")
    cfg = json.loads((folder / "config.json").read_text())
    model = FusionTransformer(ModelConfig(**cfg["model"]))
    state = load_file(folder / "model.safetensors")
    state["head.weight"] = state["token.weight"]  # tied: saved once
    model.load_state_dict(state)
    return model.eval()


def _save(model: FusionTransformer, out: Path, tc: TrainConfig) -> None:
    from safetensors.torch import save_file

    state = {k: v.contiguous() for k, v in model.state_dict().items() if k != "head.weight"}
    save_file(state, out / "model.safetensors.tmp")
    (out / "model.safetensors.tmp").replace(out / "model.safetensors")
    (out / "config.json").write_text(json.dumps({"model": asdict(model.config), "train": asdict(tc)}, indent=1))


def evaluate_cache(model: FusionTransformer, arrays: dict, rows: list[dict], limit: int | None = None,
                   batch_size: int = 16) -> dict:
    """METRICS.md's metrics of greedy, grammar-masked predictions on cached examples
    (at most ``limit``, evenly spread), plus class accuracy and the mean confidence."""
    from dwnb.predict.metrics import evaluate_patterns

    tok = model.tokenizer
    n = len(rows)
    pick = np.arange(n) if limit is None or limit >= n else np.linspace(0, n - 1, limit).round().astype(int)
    preds, truths, right, conf = [], [], [], []
    model.eval()
    c = model.config
    for s in range(0, len(pick), batch_size):
        idx = pick[s:s + batch_size]
        photo, canonical, pose, *_ = _batch(arrays, idx, c, None, None)
        out, confidence = model.generate(photo, canonical, pose)
        for b, i in enumerate(idx):
            d = tok.decode(out[b].tolist())
            truth = tok.decode(arrays["tokens"][i][arrays["tokens"][i] != 0].tolist())
            preds.append(d.pattern)
            truths.append(truth.pattern)
            right.append(d.garment_class == rows[i]["class"])
            conf.append(float(confidence[b]))
    # panels matched by name: the decoder writes the template's panel names
    m = evaluate_patterns(preds, truths, match="name").as_dict()
    m.update({"class_accuracy": float(np.mean(right)), "confidence": float(np.mean(conf)), "examples": len(pick)})
    return m


def train(cache: str | Path, out: str | Path, tc: TrainConfig = TrainConfig(), model_overrides: dict | None = None,
          progress: Callable[[str], object] | None = print) -> dict:
    """Trains (or resumes) a model on the cache's train split; validates on its val
    split every ``val_every`` steps and at the end. Returns the last metrics."""
    from dwnb.predict.cache import load_cache

    torch.set_num_threads(tc.threads)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    train_arrays, train_rows = load_cache(cache, "train")
    val_arrays, val_rows = load_cache(cache, "val")
    if not train_rows or not val_rows:
        raise ValueError(f"{cache}: needs train and val examples (has {len(train_rows)} and {len(val_rows)})")
    torch.manual_seed(tc.seed)
    c = _model_config(tc.model, model_overrides)
    model = FusionTransformer(c)
    decay = [p for n, p in model.named_parameters() if p.dim() >= 2]
    other = [p for n, p in model.named_parameters() if p.dim() < 2]
    opt = torch.optim.AdamW([{"params": decay, "weight_decay": tc.weight_decay}, {"params": other, "weight_decay": 0}],
                            lr=tc.lr, betas=(0.9, 0.95))
    gen = torch.Generator().manual_seed(tc.seed)
    rng = np.random.default_rng(tc.seed)
    step, spent = 0, 0.0
    if (out / "state.pt").is_file():  # resume
        before = json.loads((out / "config.json").read_text())["model"] if (out / "config.json").is_file() else {}
        changed = sorted(k for k, v in asdict(c).items() if k in before and before[k] != v)
        if changed:
            raise ValueError(f"{out}: trained with another model config ({', '.join(changed)} differ): resume with "
                             "the same --config and --ablation, or train into a new folder")
        state = torch.load(out / "state.pt", weights_only=False)
        model.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        step, spent = state["step"], state["seconds"]
        gen.set_state(state["torch_rng"])
        rng.bit_generator.state = state["numpy_rng"]
        if progress:
            progress(f"resuming at step {step}")
    n = len(train_rows)
    metrics: dict = {}
    t0 = time.perf_counter()
    losses: list[float] = []
    while step < tc.steps:
        model.train()
        idx = rng.choice(n, size=min(tc.batch_size, n), replace=False)
        for g in opt.param_groups:
            g["lr"] = _lr(step, tc)
        _, loss = model(*_batch(train_arrays, idx, c, gen, tc))
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), tc.grad_clip)
        opt.step()
        step += 1
        losses.append(loss.item())
        if progress and (step % 50 == 0 or step == tc.steps):
            progress(f"step {step}/{tc.steps}  loss {np.mean(losses[-50:]):.4f}  lr {_lr(step, tc):.2e}  "
                     f"{(time.perf_counter() - t0 + spent) / 60:.1f} min")
        if step % tc.val_every == 0 or step == tc.steps:
            metrics = _validate(model, val_arrays, val_rows, tc, step, losses)
            seconds = spent + time.perf_counter() - t0
            metrics["seconds"] = round(seconds, 1)
            with open(out / "metrics.jsonl", "a") as fh:
                fh.write(json.dumps(metrics) + "\n")
            _save(model, out, tc)
            torch.save({"model": model.state_dict(), "optimizer": opt.state_dict(), "step": step,
                        "seconds": seconds, "torch_rng": gen.get_state(), "numpy_rng": rng.bit_generator.state},
                       out / "state.tmp")
            (out / "state.tmp").replace(out / "state.pt")
            _model_card(out, cache, tc, c, metrics, len(train_rows), len(val_rows))
            if progress:
                progress("val " + "  ".join(f"{k} {v:.4g}" for k, v in metrics.items() if isinstance(v, float)))
    return metrics


def _validate(model, arrays, rows, tc: TrainConfig, step: int, losses: list[float]) -> dict:
    model.eval()
    with torch.no_grad():
        idx = np.arange(min(len(rows), 256))
        _, val_loss = model(*_batch(arrays, idx, model.config, None, None))
    m = evaluate_cache(model, arrays, rows, limit=tc.val_examples)
    return {"step": step, "train_loss": float(np.mean(losses[-200:])), "val_loss": float(val_loss), **m}


def _dataset_summary(dataset: str | None, rows: list[dict]) -> str:
    """Designs per split of the examples' samples, and the generator's recipe (manifest)."""
    designs: dict[str, set] = {}
    for r in rows:
        designs.setdefault(r["split"], set()).add(r["sample_id"])
    counts = ", ".join(f"{len(v)} {k}" for k, v in sorted(designs.items()))
    manifest = {}
    if dataset and (Path(dataset) / "manifest.json").is_file():
        manifest = json.loads((Path(dataset) / "manifest.json").read_text())
    runs = manifest.get("runs", [])
    recipe = "; ".join(f"seed {r.get('seed')}, worker {r.get('worker')}, n {r.get('n')} a class, views "
                       f"{r.get('views')}" for r in runs[-1:])
    return (f"designs: {counts} (samples in the cache); generator {manifest.get('generator', '?')} "
            f"{manifest.get('generator_version', '')}" + (f", last run: {recipe}" if recipe else ""))


def _model_card(out: Path, cache, tc: TrainConfig, c: ModelConfig, metrics: dict, n_train: int, n_val: int) -> None:
    import os

    params = sum(p.numel() for p in FusionTransformer(dataclasses.replace(c)).parameters())
    cache_info = json.loads((Path(cache) / "cache.json").read_text()) if (Path(cache) / "cache.json").is_file() else {}
    rows = [json.loads(line) for line in (Path(cache) / "index.jsonl").read_text().splitlines() if line.strip()] \
        if (Path(cache) / "index.jsonl").is_file() else []
    lines = [
        "# dwnb fusion transformer",
        "",
        f"Trained by `dwnb train --data {cache_info.get('dataset', '?')} --cache {cache} --out {out} "
        f"--config {tc.model} --steps {tc.steps} --seed {tc.seed} --threads {tc.threads}` (dwnb.predict.train).",
        "",
        f"- data: {n_train} training and {n_val} validation examples (view x garment; training views with one "
        f"augmented copy each: {cache_info.get('augment', False)}) from the cache {cache} of the dataset "
        f"{cache_info.get('dataset', '?')} (splits by design); {_dataset_summary(cache_info.get('dataset'), rows)}",
        f"- model: `{tc.model}` config, {params / 1e6:.2f} M parameters; width {c.width}, {c.heads} heads, "
        f"{c.encoder_layers} fusion layers, {c.decoder_layers} decoder layers; canonical stream {c.use_canonical}, "
        f"pose stream {c.use_pose}, fusion encoder {c.fusion}, structured decoding {c.structured}",
        f"- training: {metrics.get('step')} of {tc.steps} steps, batch {tc.batch_size}, AdamW lr {tc.lr}, "
        f"{metrics.get('seconds', 0) / 3600:.2f} h on {platform.processor() or platform.machine()} "
        f"({tc.threads} threads of {os.cpu_count()} CPUs, no GPU)",
        "",
        "| metric | validation |",
        "| --- | --- |",
    ]
    lines += [f"| {k} | {v:.4g} |" for k, v in metrics.items() if isinstance(v, float)]
    lines += ["", "## The designs of the cache, by split", "",
              "Generation is deterministic per sample id (`dwnb dataset generate --seed` as above), so these "
              "ids reproduce the training data; the model never saw a view of a val or test design.", ""]
    by_split: dict[str, set] = {}
    for r in rows:
        by_split.setdefault(r["split"], set()).add(r["sample_id"])
    lines += [f"- {split} ({len(ids)}): " + ", ".join(f"`{i}`" for i in sorted(ids)) for split, ids in
              sorted(by_split.items())]
    (out / "MODEL_CARD.md").write_text("\n".join(lines) + "\n")
