"""`python -m models.politeness.train`: rebuild the shipped politeness checkpoint.

Pre-trains the BiGRU (+ strategies) on the Stanford Politeness Corpus when it is there, fine-tunes
on the scenario's train split (rehearsing the corpus), picks the class thresholds on the held-out
scenario split, and writes models/checkpoints/politeness/{model.pt, manifest.json}."""
from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch

from models.politeness import checkpoint, corpus, pipeline, scenario


def parse(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m models.politeness.train", description=__doc__)
    ap.add_argument("--corpus", default=None, help="wikipedia.annotated.csv (default: "
                    "$POLINAV_POLITENESS_CORPUS or ../shared/data/stanford-politeness/...)")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--out", type=Path, default=checkpoint.CKPT_DIR, help="checkpoint folder")
    ap.add_argument("--threads", type=int, default=1, help="torch CPU threads (the machine is shared)")
    ap.add_argument("--quiet", action="store_true", help="no progress bars")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(list(argv or []))
    torch.set_num_threads(max(1, args.threads))
    t0 = time.perf_counter()
    cpath = corpus.corpus_path(args.corpus)
    reqs = corpus.load_corpus(cpath)
    if reqs:
        print(f"corpus: {len(reqs)} requests from {cpath}")
    else:
        print(f"corpus not found at {cpath}: training on the scenario data alone "
              "(pass --corpus or set POLINAV_POLITENESS_CORPUS to pre-train on it)")
    train_ex, note = scenario.train_examples()
    held, held_note = scenario.heldout_examples()
    print(f"scenario: {note}; +{len(scenario.own_examples())} own examples; {held_note}")
    if not reqs and not train_ex:
        print("error: no training data at all", file=sys.stderr)
        return 2
    built = pipeline.build(reqs, train_ex, seed=args.seed, progress=not args.quiet)
    metrics: dict = {}
    thr = checkpoint.Thresholds()
    if held:
        d = pipeline.dops(built.model, built.vocab, [e.text for e in held])
        gold = np.array([e.label for e in held])
        thr = pipeline.choose_thresholds(d, gold)
        default_acc = float(np.mean([checkpoint.Thresholds().classify(x) == y for x, y in zip(d, gold)]))
        acc = float(np.mean([thr.classify(x) == y for x, y in zip(d, gold)]))
        metrics["heldout_3class_accuracy"] = round(acc, 4)
        metrics["heldout_3class_accuracy_default_thresholds"] = round(default_acc, 4)
        metrics["heldout_size"] = len(held)
        print(f"held-out scenario: {len(held)} utterances, 3-class accuracy {acc:.3f} with thresholds "
              f"({thr.low:+.2f}, {thr.high:+.2f}); {default_acc:.3f} with the default (-1/3, +1/3)")
    else:
        print("no held-out scenario split: default thresholds (-1/3, +1/3)")
    manifest = {
        "model": "BiGRU + attention pooling, politeness strategies concatenated (wide & deep)",
        "config": built.model.cfg.__dict__,
        "seed": args.seed,
        "thresholds": {"low": thr.low, "high": thr.high,
                       "chosen_on": "held-out scenario split" if held else "default"},
        "data": {
            "corpus": {"path_name": cpath.name, "sha256": corpus.file_sha256(cpath) if reqs else None,
                       "size": len(reqs), "license": "CC BY 4.0, Danescu-Niculescu-Mizil et al. 2013"},
            "scenario_sha256": scenario.data_hash(), "scenario_train_size": len(train_ex),
        },
        "recipe": {"pretrain": pipeline.PRE.__dict__, "finetune": pipeline.FINE.__dict__,
                   "scenario_target": pipeline.SCENARIO_TARGET},
        "metrics": metrics,
        "train_seconds": round(time.perf_counter() - t0, 1),
        "torch": torch.__version__, "python": platform.python_version(),
    }
    path = checkpoint.save(built.model, built.vocab, manifest, args.out)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB) in {manifest['train_seconds']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
