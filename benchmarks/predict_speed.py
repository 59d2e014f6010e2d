"""How long one prediction takes on the CPU: the fusion transformer (each config's
size, untrained weights unless --model is given: decoding time depends on the size and
on the sequence length, which the grammar bounds) against the retrieval baseline, on
the bundled demo photo's garment.

    python benchmarks/predict_speed.py [--model DIR] [--configs cpu,paper] [--repeats 3] [--threads 2]

Prints seconds per prediction (features and decoding apart), the tokens decoded and
the ratio to retrieval; the counts (tokens, parameters) are machine-independent.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def demo_query():
    import dwnb
    from dwnb.stages import PredictInput

    pipe = dwnb.Pipeline(drape=False)
    res = pipe.run(ROOT / "dwnb" / "data" / "demo" / "person.png")
    g = res.garments[0]
    return PredictInput(canonical=res.canonical.image, canonical_mask=g.canonical_mask,
                        canonical_landmarks=res.canonical.target_landmarks, photo=res.image, photo_mask=g.mask,
                        photo_landmarks=res.pose.landmarks, pose=res.pose), res.body


def untrained(config: str, folder: Path) -> Path:
    import torch

    from dwnb.predict.model import CONFIGS, FusionTransformer
    from dwnb.predict.train import TrainConfig, _save

    torch.manual_seed(0)
    folder.mkdir(parents=True, exist_ok=True)
    _save(FusionTransformer(CONFIGS[config]), folder, TrainConfig(model=config))
    return folder


def time_one(predictor, query, body, repeats: int) -> dict:
    predictor(query, body)  # warm-up: the backbone's first call loads it
    runs, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        p = predictor(query, body)
        runs.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    # CPU seconds (all threads of this process) depend less on what else runs on the machine
    out = {"seconds": min(runs), "cpu_seconds": min(cpu), "class": p.garment_class,
           "projected": bool((p.info.get("projection") or {}).get("applied"))}
    if "confidence" in p.info:
        out |= {"tokens": p.info["confidence"]["tokens"], "features_seconds": p.info["seconds_features"]}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", type=Path, default=None)
    ap.add_argument("--configs", default="cpu,paper")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--shipped", action="store_true", help="the shipped model (its defaults: 3 candidates, "
                    "projection auto, alternatives made only when asked for)")
    args = ap.parse_args()
    import torch

    from dwnb.predict.retrieval import RetrievalPredictor
    from dwnb.predict.transformer import TransformerPredictor

    torch.set_num_threads(args.threads)
    query, body = demo_query()
    rows = {"retrieval": time_one(RetrievalPredictor(), query, body, args.repeats)}
    with tempfile.TemporaryDirectory() as tmp:
        folders = {"given": args.model} if args.model else {
            c: untrained(c, Path(tmp) / c) for c in args.configs.split(",")}
        if args.shipped:
            folders = {"shipped": None}
        for name, folder in folders.items():
            pred = TransformerPredictor(folder)
            params = sum(p.numel() for p in pred.model.parameters())
            rows[f"transformer ({name})"] = time_one(pred, query, body, args.repeats) | {"parameters": params}
    base = rows["retrieval"]["seconds"]
    for name, r in rows.items():
        extra = f", {r['tokens']} tokens, {r['parameters'] / 1e6:.1f} M parameters" if "tokens" in r else ""
        print(f"{name}: {r['seconds']:.3f} s per prediction, {r['cpu_seconds']:.3f} CPU-s "
              f"({r['seconds'] / base:.1f}x retrieval){extra}")
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
