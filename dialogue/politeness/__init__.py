"""Degree of politeness (DoP) of an utterance: `score(text) -> {"dop": float, "politeness": int}`.

Loads the committed checkpoint (models/checkpoints/politeness/) once, lazily and thread-safely;
the class comes from the thresholds in its manifest through Thresholds.classify (one place).
Any input gets a valid answer: empty or non-text input is scored as the empty utterance."""
from __future__ import annotations

import threading

import torch

from models.politeness import checkpoint
from models.politeness.checkpoint import Predictor
from models.politeness.text import clean

__all__ = ["score", "score_many", "get_scorer"]

_LOCK = threading.Lock()
_SCORER: Predictor | None = None


def get_scorer() -> Predictor:
    """The process-wide predictor, loaded on first use (double-checked under a lock)."""
    global _SCORER
    if _SCORER is None:
        with _LOCK:
            if _SCORER is None:
                torch.set_num_threads(min(torch.get_num_threads(), 2))
                _SCORER = checkpoint.load()
    return _SCORER


def score_many(texts: list[object]) -> list[dict]:
    """score() for many utterances in one batch."""
    texts = [clean(t) for t in texts]
    if not texts:
        return []
    s = get_scorer()
    with torch.no_grad():
        dops = s.dop(texts)
    out = []
    for d in dops:
        d = round(float(d), 4)
        out.append({"dop": d, "politeness": s.thresholds.classify(d)})
    return out


def score(text: object) -> dict:
    """{"dop": DoP in [-1, 1], "politeness": 1 polite | 0 neutral | -1 impolite}."""
    return score_many([text])[0]
