"""`python -m models.politeness.evaluate`: the politeness figures.

1. The corpus's binary protocol (top vs bottom quartile), k-fold cross-validation: accuracy of
   the bag-of-words and strategies baselines, the paper's RNN, the RNN with strategies before and
   after fine-tuning on the scenario (forgetting), the linear head and the shipped blend; Pearson r
   of the DoP with the normalized score on the held-out folds.
2. The shipped checkpoint on the held-out scenario split: 3-class accuracy and confusion matrix.
The linear baselines always run on every fold; the neural models on --rnn-folds of them (3 by
default; each fold trains two RNNs and a head: ~3 minutes per fold on a free core)."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from models.politeness import checkpoint, corpus, cv, pipeline, scenario
from models.politeness.fit import FitConfig

ANCHORS = "Danescu et al. 2013 (leave-one-out): BoW SVM 79.8 %, strategies SVM 83.8 %, human agreement 86.7 %"
NAMES = {"bow_lr": "bag-of-words LR", "strategies_lr": "strategies LR", "bow_strategies_lr": "BoW + strategies LR",
         "rnn": "BiGRU (paper's RNN, corpus only)", "rnn_strategies": "BiGRU + strategies, pre-trained",
         "rnn_strategies_finetuned": "  ... after scenario fine-tuning", "head": "linear head (n-grams + strategies)",
         "blend": "shipped blend (manifest RNN weight)", "blend_half": "blend, RNN weight 0.5"}


def parse(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m models.politeness.evaluate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--corpus", default=None, help="wikipedia.annotated.csv (default as in train)")
    ap.add_argument("--folds", type=int, default=10)
    ap.add_argument("--rnn-folds", type=int, default=3, help="neural models on the first N folds (default 3, "
                    "a bounded `make eval`; 10 for the published figures)")
    ap.add_argument("--no-neural", action="store_true", help="linear baselines only (seconds)")
    ap.add_argument("--workers", type=int, default=2, help="folds in parallel processes (1 thread each)")
    ap.add_argument("--subset", type=int, default=None, help="use N corpus requests (smoke runs)")
    ap.add_argument("--quick", action="store_true", help="tiny epochs (checks the code runs, not the figures)")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures here")
    ap.add_argument("--checkpoint", type=Path, default=checkpoint.CKPT_DIR)
    return ap.parse_args(argv)


def corpus_figures(args: argparse.Namespace, reqs: list[corpus.Request]) -> dict:
    train_ex, _ = scenario.train_examples()
    weight = checkpoint.load(args.checkpoint).rnn_weight if (args.checkpoint / "model.pt").is_file() else 0.5
    setup = cv.CVSetup(reqs, train_ex, k=args.folds, neural=False, alpha=weight)
    if args.quick:
        setup.pre, setup.fine, setup.max_scenario = FitConfig(epochs=1), FitConfig(epochs=1), 200
    t0 = time.perf_counter()
    out = {"linear": cv.cross_validate(setup)}
    print(f"linear baselines, {args.folds}-fold: {time.perf_counter() - t0:.0f} s", flush=True)
    if not args.no_neural:
        setup.neural = True
        n = min(args.rnn_folds or args.folds, args.folds)
        out["neural"] = cv.cross_validate(setup, list(range(n)), workers=args.workers,
                                          progress=lambda it, total=n: tqdm(it, total=total, desc="CV folds"))
    return out


def print_corpus(fig: dict) -> None:
    print(f"\nStanford Politeness Corpus (Wikipedia), binary protocol; {ANCHORS}")
    print(f"{'model':40s} {'accuracy':>10s} {'± sd':>6s} {'Pearson r':>10s} {'folds':>6s}")
    rows = {**fig["linear"], **{k: v for k, v in fig.get("neural", {}).items() if k not in cv.LINEAR}}
    for key, r in rows.items():
        print(f"{NAMES.get(key, key):40s} {100 * r['accuracy']:9.1f}% {100 * r['accuracy_std']:5.1f} "
              f"{r['pearson']:10.3f} {r['folds']:6d}")


def scenario_figures(directory: Path) -> dict | None:
    held, note = scenario.heldout_examples()
    if not held or not (directory / "model.pt").is_file():
        print(f"\nheld-out scenario: not evaluated ({note}; checkpoint at {directory})")
        return None
    pred = checkpoint.load(directory)
    texts, gold = [e.text for e in held], np.array([e.label for e in held])
    with torch.no_grad():
        parts = {"shipped blend (manifest thresholds)": (pred.dop(texts), pred.thresholds),
                 "RNN alone": (pred.rnn_dop(texts), None), "linear head alone": (pred.head_dop(texts), None)}
    out = {}
    print(f"\nheld-out scenario split: {len(held)} hand-written utterances (never trained on; "
          "thresholds and blend weight were chosen on it)")
    for name, (d, t) in parts.items():
        t = t or pipeline.choose_thresholds(d, gold)
        pred_cls = [t.classify(float(x)) for x in d]
        acc = float(np.mean(np.array(pred_cls) == gold))
        out[name] = {"accuracy": acc, "confusion": pipeline.confusion(pred_cls, gold.tolist()),
                     "thresholds": [t.low, t.high]}
        print(f"  {name:38s} 3-class accuracy {100 * acc:5.1f}%  (thresholds {t.low:+.2f}/{t.high:+.2f})")
    m = out["shipped blend (manifest thresholds)"]["confusion"]
    print("  confusion of the shipped blend (rows gold, columns predicted; -1 impolite, 0 neutral, 1 polite):")
    print("           " + "".join(f"{c:>8d}" for c in (-1, 0, 1)))
    for g, row in zip((-1, 0, 1), m):
        print(f"  gold {g:+d}  " + "".join(f"{v:8d}" for v in row))
    return out


def main(argv: list[str] | None = None) -> int:
    args = parse(list(argv or []))
    torch.set_num_threads(1)
    results: dict = {}
    reqs = corpus.load_corpus(args.corpus)
    if reqs:
        if args.subset:
            rng = np.random.default_rng(0)
            reqs = [reqs[i] for i in sorted(rng.choice(len(reqs), min(args.subset, len(reqs)), replace=False))]
        results["corpus"] = corpus_figures(args, reqs)
        print_corpus(results["corpus"])
    else:
        print(f"corpus not found at {corpus.corpus_path(args.corpus)}: corpus figures skipped")
    results["scenario"] = scenario_figures(args.checkpoint)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
