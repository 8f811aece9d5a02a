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
from models.politeness.fit import FitConfig


def parse(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m models.politeness.train", description=__doc__)
    ap.add_argument("--corpus", default=None, help="wikipedia.annotated.csv (default: "
                    "$POLINAV_POLITENESS_CORPUS or ../shared/data/stanford-politeness/...)")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--out", type=Path, default=checkpoint.CKPT_DIR, help="checkpoint folder")
    ap.add_argument("--threads", type=int, default=1, help="torch CPU threads (the machine is shared)")
    ap.add_argument("--quiet", action="store_true", help="no progress bars")
    ap.add_argument("--quick", action="store_true", help="one epoch on a small sample: checks the code, "
                    "not a model to ship (use with --out)")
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
    if args.quick:
        reqs, train_ex = reqs[:300], train_ex[:: max(1, len(train_ex) // 300)]
    quick = {"pre": FitConfig(epochs=1), "fine": FitConfig(epochs=1)} if args.quick else {}
    built = pipeline.build(reqs, train_ex, seed=args.seed, progress=not args.quiet, **quick)
    print("fitting the linear head (n-grams + strategies)", flush=True)
    head = pipeline.fit_head(reqs, train_ex, seed=args.seed)
    metrics: dict = {}
    thr, weight = checkpoint.Thresholds(), pipeline.DEFAULT_RNN_WEIGHT
    if held:
        texts, gold = [e.text for e in held], np.array([e.label for e in held])
        rnn_d = pipeline.dops(built.model, built.vocab, texts)
        head_d = head.dop(texts)
        weight, thr, acc = pipeline.choose_blend(rnn_d, head_d, gold)
        default = pipeline.accuracy(pipeline.DEFAULT_RNN_WEIGHT * rnn_d + (1 - pipeline.DEFAULT_RNN_WEIGHT) * head_d,
                                    gold, checkpoint.Thresholds())
        metrics.update(heldout_size=len(held), heldout_3class_accuracy=round(acc, 4),
                       heldout_3class_accuracy_untuned=round(default, 4),
                       heldout_rnn_alone=round(pipeline.accuracy(rnn_d, gold, pipeline.choose_thresholds(rnn_d, gold)), 4),
                       heldout_head_alone=round(pipeline.accuracy(head_d, gold, pipeline.choose_thresholds(head_d, gold)), 4))
        print(f"held-out scenario: {len(held)} utterances, 3-class accuracy {acc:.3f} (RNN weight {weight}, "
              f"thresholds {thr.low:+.2f}/{thr.high:+.2f}); untuned (weight "
              f"{pipeline.DEFAULT_RNN_WEIGHT}, -1/3, +1/3): {default:.3f}")
    else:
        print("no held-out scenario split: default thresholds (-1/3, +1/3)")
    manifest = {
        "model": "DoP = w * BiGRU/attention (+ strategies) + (1 - w) * linear head (n-grams + strategies)",
        "config": built.model.cfg.__dict__,
        "seed": args.seed,
        "rnn_weight": weight,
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
    path = checkpoint.save(built.model, built.vocab, head, manifest, args.out)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB) in {manifest['train_seconds']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
