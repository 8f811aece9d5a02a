"""Degree of politeness (DoP) of an utterance: `score(text) -> {"dop": float, "politeness": int}`.

Loads the committed checkpoint (models/checkpoints/politeness/) once, lazily and thread-safely;
the class comes from the thresholds in its manifest through Thresholds.classify (one place).
Any input gets a valid answer: empty or non-text input is scored as the empty utterance. A foreign
courtesy phrase ("merci beaucoup") is scored as the English form the NLU reads ("thank you",
dialogue/nlu/phrases.py): the class a person would give it, and one MiniLM row a turn, not two.
Fast path by default (numpy BiGRU and head, ONNX MiniLM: no torch import); POLINAV_ENCODER=torch
is the reference path (docs/speed.md); `info()` says which one answers."""
from __future__ import annotations

import threading
from typing import Any

from models.politeness import checkpoint
from models.politeness.checkpoint import Predictor
from models.politeness.text import clean

__all__ = ["score", "score_many", "scored_text", "get_scorer", "info", "is_loaded"]

_LOCK = threading.Lock()
_SCORER: Predictor | None = None


def get_scorer() -> Predictor:
    """The process-wide predictor, loaded on first use (double-checked under a lock)."""
    global _SCORER
    if _SCORER is None:
        with _LOCK:
            if _SCORER is None:
                scorer = checkpoint.load()
                if not hasattr(scorer.rnn, "dop"):  # the torch reference model
                    import torch
                    torch.set_num_threads(min(torch.get_num_threads(), 2))
                from models import encoder
                uses_encoder = (scorer.head and scorer.head.emb_scale > 0) or scorer.corpus is not None
                if uses_encoder:  # load MiniLM now, not in a visitor's first turn
                    encoder.load(scorer.head.encoder_backend if scorer.head else None)
                    # the NLU starts these vectors at the start of a turn (encoder.prefetch)
                    encoder.register_turn_texts(_turn_texts)
                if hasattr(scorer.rnn, "dop"):  # its BiGRU runs while the NLU waits for MiniLM
                    encoder.register_turn_work(_turn_work)
                _SCORER = scorer
    return _SCORER


def scored_text(text: object) -> str:
    """The politeness form of an utterance: the English form of a foreign courtesy phrase (what
    the NLU reads too), cleaned. Measured 2026-12-25 (docs/politeness.md): on the 5 such rows of the
    wild sets 3 -> 4 classes right; the visitor's own words scored neutral (unknown words)."""
    if isinstance(text, str):
        from dialogue.nlu import phrases
        text = phrases.english(text) or text
    return clean(text)


def _turn_texts(text: object) -> list[str]:
    """The texts score(text) will give MiniLM (Predictor.encoder_texts of the cleaned text: with the
    shipped head's `nlu_words` form, the NLU's own text, so the turn's prefetch is one row)."""
    s = _SCORER
    return s.encoder_texts([scored_text(text)]) if s is not None else []


def _turn_work(text: object) -> None:
    """The BiGRU DoPs score(text) will need (memoised by the numpy RNN: same numbers)."""
    s = _SCORER
    if s is not None and s.rnn_weight > 0:
        s.rnn_dop(Predictor.scored_texts([scored_text(text)])[0])


def score_many(texts: list[object]) -> list[dict]:
    """score() for many utterances in one batch."""
    texts = [scored_text(t) for t in texts]
    if not texts:
        return []
    s = get_scorer()
    if hasattr(s.rnn, "dop"):
        dops = s.dop(texts)
    else:
        import torch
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


def is_loaded() -> bool:
    return _SCORER is not None


def info() -> dict[str, Any]:
    """Which path answers (self-report for `python -m dialogue.nlu --info` and /health)."""
    from models import encoder
    s = get_scorer()
    fast = hasattr(s.rnn, "dop")
    uses = bool((s.head and s.head.emb_scale > 0) or s.corpus is not None)
    return {"path": "fast" if fast else "reference", "rnn": "numpy" if fast else "torch",
            "encoder": encoder.info(s.head.encoder_backend if s.head else None) if uses else None,
            "head_reads": s.head.emb_text if uses and s.head else None}  # "nlu_words": the NLU's MiniLM row
