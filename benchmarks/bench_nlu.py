"""NLU latency per utterance (RNN, Snips, fusion end-to-end), model load time, training time.

Training time is measured on a bounded subset (a quarter of the train split, 3 HRNN epochs) so
the benchmark stays under ~2 minutes; the full `python -m models.nlu.train` figures are in the
checkpoint manifest and printed here too.
"""
from __future__ import annotations

import json
import statistics
import time
import warnings

import numpy as np


def _stats(xs_s: list[float]) -> str:
    ms = np.array(xs_s) * 1000.0
    return (f"p50 {np.percentile(ms, 50):7.2f} ms  p95 {np.percentile(ms, 95):7.2f} ms  "
            f"p99 {np.percentile(ms, 99):7.2f} ms  (n={len(ms)})")


def main() -> int:
    warnings.filterwarnings("ignore")
    import torch
    torch.set_num_threads(1)
    from dialogue.nlu import CHECKPOINT_DIR, NLU
    from dialogue.nlu.snips_engine import SnipsNLU
    from models.nlu.dataset import load_examples
    from models.nlu.fit import FitConfig, fit_rnn

    t0 = time.perf_counter()
    nlu = NLU.load(CHECKPOINT_DIR)
    print(f"load (HRNN + Snips + calibration): {time.perf_counter() - t0:.2f} s")
    # distinct held-out + dev texts: the sentence encoder caches repeated utterances, so each text
    # is first encoded cold (what a visitor's turn costs), then the rest runs on the cached vector
    texts = list(dict.fromkeys(e.text for e in load_examples("heldout") + load_examples("dev")))
    wide = bool(nlu.rnn.model.cfg.sent_dim)
    for _ in range(10):  # warm-up
        nlu.understand(texts[0])
    timings: dict[str, list[float]] = {"MiniLM encode (cold)": [], "rnn (vector cached)": [], "snips": [],
                                       "fusion (understand)": []}
    if not wide:
        del timings["MiniLM encode (cold)"]
    for text in texts:
        enc = 0.0
        if wide:
            from dialogue.nlu.rnn import encoder_text
            from models.encoder import encode
            t = time.perf_counter()
            encode([encoder_text(nlu.rnn.tok, text)])
            enc = time.perf_counter() - t
            timings["MiniLM encode (cold)"].append(enc)
        t = time.perf_counter()
        nlu.understand(text)
        timings["fusion (understand)"].append(time.perf_counter() - t + enc)  # end to end, cold
        t = time.perf_counter()
        nlu.rnn.parse(text)
        timings["rnn (vector cached)"].append(time.perf_counter() - t)
        t = time.perf_counter()
        nlu.snips.parse(text)
        timings["snips"].append(time.perf_counter() - t)
    for name, xs in timings.items():
        print(f"{name:<22} {_stats(xs)}")
    long_text = "could you please take me to the retail department " * 9
    xs = []
    for _ in range(30):
        t = time.perf_counter()
        nlu.understand(long_text[:450])
        xs.append(time.perf_counter() - t)
    print(f"{'fusion, 450 chars':<22} {_stats(xs)}  (encoder cached after the first)")

    train = load_examples("train")
    subset = train[::4]
    t = time.perf_counter()
    fit_rnn(subset, FitConfig(epochs=3), progress=False)
    rnn_s = time.perf_counter() - t
    t = time.perf_counter()
    SnipsNLU.train(subset)
    snips_s = time.perf_counter() - t
    per_ex_epoch = rnn_s / (len(subset) * 3)
    print(f"train HRNN on {len(subset)} examples x 3 epochs: {rnn_s:.1f} s "
          f"({per_ex_epoch * 1e3:.2f} ms per example-epoch; the full set batches by length better)")
    print(f"train Snips on {len(subset)} examples: {snips_s:.1f} s")
    manifest = json.loads((CHECKPOINT_DIR / "manifest.json").read_text())
    print(f"last full training (manifest): {manifest['train_seconds']}  "
          f"median per-utterance fusion {statistics.median(timings['fusion (understand)']) * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
