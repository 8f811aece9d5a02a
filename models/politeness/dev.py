"""Choosing the shipped scorer's free parameters on a DEV split -- never on the held-out split
(which is only reported) nor on the natural set (data/nlu/dev_natural.yaml, reported only).

The dev split is our own hand-written examples (data/politeness/scenario.yaml: typed the way
visitors write, with punctuation and capitals), scored out-of-fold: the linear head is refitted
DEV_FOLDS times, each time without one fifth of them, and scores that fifth; the RNN is
fine-tuned without them at all (train.py), so its DoPs on them are out-of-sample too. On these
out-of-fold DoPs we pick the head's MiniLM scale, the RNN blend weight, the weight c of the corpus
model (BoW + strategies + MiniLM binary LR trained on the corpus alone, so its DoPs on the own
examples are out-of-sample; c = 0 allowed) and the two class thresholds (best 3-class accuracy;
ties -> less corpus-model weight, then more RNN weight, then the smaller MiniLM scale), then the
head is refitted on everything with the chosen scale."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from models.politeness import embeddings, pipeline
from models.politeness.head import encoder_texts
from models.politeness.checkpoint import Thresholds
from models.politeness.corpus import Request
from models.politeness.scenario import Labelled

DEV_FOLDS = 5
EMB_SCALES = (0.0, 1.0, 2.0)
RNN_WEIGHTS = (0.0, 0.1, 0.25, 0.5, 0.75, 1.0)
CORPUS_WEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)


@dataclass
class Choice:
    emb_scale: float
    rnn_weight: float
    thresholds: Thresholds
    accuracy: float
    size: int
    table: dict = field(default_factory=dict)  # "scale/weight[/c]" -> dev accuracy (best thresholds each)
    corpus_weight: float = 0.0

    def describe(self) -> str:
        return (f"{DEV_FOLDS}-fold out-of-fold DoPs on the {self.size} own hand-written examples "
                "(data/politeness/scenario.yaml); not the held-out split, not dev_natural")


def split(train_ex: list[Labelled]) -> tuple[list[Labelled], list[Labelled]]:
    """(the dev examples = own hand-written ones, the rest = the NLU train split)."""
    return [e for e in train_ex if e.source == "own"], [e for e in train_ex if e.source != "own"]


def fold_ids(labels: list[int], k: int = DEV_FOLDS, seed: int = 13) -> np.ndarray:
    """Stratified, reproducible fold ids."""
    rng = np.random.default_rng(seed)
    out = np.zeros(len(labels), dtype=np.int64)
    for c in sorted(set(labels)):
        ix = np.array([i for i, y in enumerate(labels) if y == c])
        rng.shuffle(ix)
        out[ix] = np.arange(len(ix)) % k
    return out


def out_of_fold(corpus: list[Request], own: list[Labelled], rest: list[Labelled], emb_scale: float,
                seed: int = 13) -> np.ndarray:
    """The head's DoP on every own example, from a head fitted without its fold."""
    f = fold_ids([e.label for e in own], seed=seed)
    out = np.zeros(len(own))
    emb = embeddings.encode(encoder_texts([e.text for e in own], pipeline.HEAD_EMB_TEXT)) if emb_scale > 0 else None
    for k in range(DEV_FOLDS):
        ix = np.where(f == k)[0]
        head = pipeline.fit_head(corpus, rest + [e for e, g in zip(own, f) if g != k], seed=seed, emb_scale=emb_scale)
        out[ix] = head.dop([own[i].text for i in ix], emb[ix] if emb is not None else None)
    return out


def choose(corpus: list[Request], train_ex: list[Labelled], rnn_dop: Callable[[list[str]], np.ndarray] | None,
           seed: int = 13, scales: tuple[float, ...] = EMB_SCALES, progress: bool = True,
           corpus_dop: Callable[[list[str]], np.ndarray] | None = None,
           corpus_weights: tuple[float, ...] = CORPUS_WEIGHTS) -> Choice:
    own, rest = split(train_ex)
    if not own:
        return Choice(pipeline.EMB_SCALE, pipeline.DEFAULT_RNN_WEIGHT, Thresholds(), 0.0, 0)
    gold = np.array([e.label for e in own])
    rnn = rnn_dop([e.text for e in own]) if rnn_dop else None
    cdop = corpus_dop([e.text for e in own]) if corpus_dop else None
    best, best_key, table = None, None, {}
    for scale in scales:
        if progress:
            print(f"dev: out-of-fold head, MiniLM scale {scale} ({DEV_FOLDS} fits)", flush=True)
        head = out_of_fold(corpus, own, rest, scale, seed)
        for w in RNN_WEIGHTS if rnn is not None else (0.0,):
            two = w * rnn + (1 - w) * head if w > 0 else head
            for c in corpus_weights if cdop is not None else (0.0,):
                d = (1 - c) * two + c * cdop if c > 0 else two
                t = pipeline.choose_thresholds(d, gold)
                acc = pipeline.accuracy(d, gold, t)
                table[f"{scale}/{w}" + (f"/{c}" if c > 0 else "")] = round(acc, 4)
                key = (round(acc, 6), -c, w, -scale)
                if best_key is None or key > best_key:
                    best, best_key = Choice(scale, w, t, acc, len(own), corpus_weight=c), key
    best.table = table
    return best
