"""Degree of politeness (DoP) of an utterance: `score(text) -> {"dop": float, "politeness": int}`.

Loads the committed checkpoint (models/checkpoints/politeness/) once, lazily and thread-safely;
the class comes from the thresholds in its manifest through Thresholds.classify (one place).
Any input gets a valid answer: empty or non-text input is scored as the empty utterance."""
from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path

import torch

from models.politeness import checkpoint
from models.politeness.rnn import PolitenessRNN, Vocab, batch
from models.politeness.text import clean

__all__ = ["score", "score_many", "Scorer", "get_scorer"]


@dataclass
class Scorer:
    """A loaded checkpoint; cheap to call from many threads (inference only, no state)."""
    model: PolitenessRNN
    vocab: Vocab
    thresholds: checkpoint.Thresholds
    manifest: dict

    @classmethod
    def load(cls, directory: Path = checkpoint.CKPT_DIR) -> "Scorer":
        model, vocab, manifest = checkpoint.load(directory)
        return cls(model, vocab, checkpoint.thresholds_of(manifest), manifest)

    @torch.no_grad()
    def score_many(self, texts: list[object]) -> list[dict]:
        if not texts:
            return []
        cleaned = [clean(t) for t in texts]
        ids, strat = batch(self.vocab, cleaned, self.model.cfg.use_strategies)
        out = []
        for dop in self.model(ids, strat).tolist():
            dop = max(-1.0, min(1.0, float(dop)))
            out.append({"dop": round(dop, 4), "politeness": self.thresholds.classify(dop)})
        return out

    def score(self, text: object) -> dict:
        return self.score_many([text])[0]


_LOCK = threading.Lock()
_SCORER: Scorer | None = None


def get_scorer() -> Scorer:
    """The process-wide scorer, loaded on first use (double-checked under a lock)."""
    global _SCORER
    if _SCORER is None:
        with _LOCK:
            if _SCORER is None:
                torch.set_num_threads(min(torch.get_num_threads(), 2))
                _SCORER = Scorer.load()
    return _SCORER


def score(text: object) -> dict:
    """{"dop": DoP in [-1, 1], "politeness": 1 polite | 0 neutral | -1 impolite}."""
    return get_scorer().score(text)


def score_many(texts: list[object]) -> list[dict]:
    return get_scorer().score_many(list(texts))
