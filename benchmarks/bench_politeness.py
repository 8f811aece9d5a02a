"""Politeness: inference latency per utterance on CPU (p50/p95/p99; the shipped scorer includes the
MiniLM encoder when its manifest uses it: fresh utterances, and repeated ones served by the
encoder's LRU cache), batch throughput, load time,
and training time (one pre-training and one fine-tuning epoch measured, the recipe extrapolated;
the full run's time is in the manifest). Bounded: well under two minutes."""
from __future__ import annotations

import random
import time

import numpy as np
import torch

UTTERANCES = ["Could you please show me the education department?", "Can you show me the education department?",
              "Show me the education department.", "take me to the shop now", "thank you very much",
              "would you mind taking me to the clinic", "where is the tourism section", "hurry up!",
              "i was wondering if you could show me the retail area", "turn left"]


def _pct(xs: list[float]) -> str:
    a = np.array(xs) * 1000
    return f"p50 {np.percentile(a, 50):.2f} ms  p95 {np.percentile(a, 95):.2f} ms  p99 {np.percentile(a, 99):.2f} ms"


def main() -> int:
    torch.set_num_threads(1)
    from dialogue import politeness
    from models.politeness import corpus, pipeline, scenario
    from models.politeness.fit import Encoded, FitConfig, train
    from models.politeness.rnn import RNNConfig, Vocab
    from models import encoder
    t0 = time.perf_counter()
    pred = politeness.get_scorer()
    print(f"checkpoint load: {1000 * (time.perf_counter() - t0):.0f} ms")
    t0 = time.perf_counter()
    politeness.score("warm-up")
    uses = bool(pred.head and pred.head.emb_scale > 0)
    print(f"first score() (loads MiniLM if used: {uses}): {1000 * (time.perf_counter() - t0):.0f} ms")
    rng = random.Random(0)
    lat, fresh, rnn_lat, head_lat = [], [], [], []
    for _ in range(300):
        text = rng.choice(UTTERANCES)
        t = time.perf_counter()
        politeness.score(text)
        lat.append(time.perf_counter() - t)
    for i in range(100):
        text = f"{rng.choice(UTTERANCES)} number {i}"  # never seen: the encoder really runs
        t = time.perf_counter()
        politeness.score(text)
        fresh.append(time.perf_counter() - t)
    t = time.perf_counter()
    for i in range(50):
        encoder.encode([f"the encoder alone {i}"])
    enc = (time.perf_counter() - t) / 50
    with torch.no_grad():
        for _ in range(100):
            text = [rng.choice(UTTERANCES)]
            t = time.perf_counter()
            pred.rnn_dop(text)
            rnn_lat.append(time.perf_counter() - t)
            t = time.perf_counter()
            pred.head_dop(text)
            head_lat.append(time.perf_counter() - t)
    print(f"score(text), one fresh utterance (100 calls): {_pct(fresh)}")
    print(f"score(text), repeated utterances (300 calls, encoder cache): {_pct(lat)}")
    print(f"  MiniLM encode, one fresh utterance: mean {1000 * enc:.1f} ms")
    print(f"  RNN part: {_pct(rnn_lat)};  linear head part: {_pct(head_lat)}")
    batch = [rng.choice(UTTERANCES) for _ in range(256)]
    t = time.perf_counter()
    politeness.score_many(batch)
    print(f"score_many, batch of 256: {256 / (time.perf_counter() - t):.0f} utterances/s")

    reqs = corpus.load_corpus()
    scen, _ = scenario.train_examples()
    texts = [r.text for r in reqs] or [e.text for e in scen]
    targets = [r.dop for r in reqs] or [0.8 * e.label for e in scen]
    vocab = Vocab.build(texts)
    cfg = RNNConfig(len(vocab))
    data = Encoded.of(vocab, texts, targets)
    n_pre = min(len(texts), 800)  # a timed sample; the epoch time is scaled to the whole corpus
    t = time.perf_counter()
    model = train(Encoded.of(vocab, texts[:n_pre], targets[:n_pre]), cfg, FitConfig(epochs=1), progress=False)
    pre_epoch = (time.perf_counter() - t) * len(texts) / n_pre
    n_ft = min(len(scen), 300)
    sample = Encoded.of(vocab, [e.text for e in scen[:n_ft]], [0.8 * e.label for e in scen[:n_ft]])
    t = time.perf_counter()
    train(sample, cfg, FitConfig(epochs=1), init=model, rehearse=data, progress=False)
    ft_per_item = (time.perf_counter() - t) / max(n_ft, 1)
    est = pipeline.PRE.epochs * pre_epoch + pipeline.FINE.epochs * pipeline.MAX_SCENARIO * ft_per_item
    print(f"training: one pre-training epoch over {len(texts)} texts ~{pre_epoch:.1f} s; fine-tuning "
          f"{1000 * ft_per_item:.1f} ms per scenario example (with rehearsal); the recipe "
          f"({pipeline.PRE.epochs} + {pipeline.FINE.epochs} epochs) ~ {est:.0f} s + the linear head; "
          f"last full run: {pred.manifest.get('train_seconds', '?')} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
