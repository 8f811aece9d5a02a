"""Hierarchical-RNN inference: text -> SourceResult (raw act distribution, slot, value)."""
from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import torch

from dialogue.nlu.snips_engine import MAX_CHARS, SourceResult
from models.nlu import hrnn
from models.nlu.dataset import ACT_SLOT, ACTS, normalise


class RNNNLU:
    """Wraps a trained HRNN + tokenizer. Stateless at inference, so safe to share across threads."""

    def __init__(self, model: hrnn.HRNN, tok: hrnn.Tokenizer) -> None:
        self.model = model.eval()
        self.tok = tok

    @classmethod
    def load(cls, path: Path) -> "RNNNLU":
        return cls(*hrnn.load(path))

    @torch.no_grad()
    def logits(self, texts: list[str]) -> dict[str, torch.Tensor]:
        texts = [t[:MAX_CHARS] for t in texts]
        return self.model(*self.tok.encode(texts), sent=sentence_vectors(self.model, self.tok, texts))

    def parse_batch(self, texts: list[str], temperature: float = 1.0) -> list[SourceResult]:
        """Act probabilities (softmax of logits / temperature) and, for an act that takes a slot
        (TakeToPlace: room, Move/TurnRobot: direction; Turn: left/right), the value layer's
        softmax over that act's values *and* "none". A value is reported only when the slot head
        finds a slot and the value layer's best is not "none"; its probability is
        `slot_confidence`, which the fusion thresholds (data/nlu/fusion.yaml)."""
        if not texts:
            return []
        out = self.logits(texts)
        act_p = (out["act"] / temperature).softmax(-1)
        slot_idx = out["slot"].argmax(-1)
        value_raw = out["value_raw"]
        results = []
        for b, text in enumerate(texts):
            probs = {a: float(act_p[b, i]) for i, a in enumerate(ACTS)}
            act = max(probs, key=probs.__getitem__)
            if not normalise(text[:MAX_CHARS]):
                results.append(SourceResult("OutOfScope", {}, 1.0, {"OutOfScope": 1.0}))
                continue
            slots: dict[str, str] = {}
            slot_conf = 0.0
            name = ACT_SLOT.get(act)
            if name:
                # the act's slot decides the allowed values (a mismatched slot head defers to it)
                allowed = [i for i, v in enumerate(hrnn.VALUES) if v in hrnn_values(act) or v == hrnn.NO_VALUE]
                p = value_raw[b, allowed].softmax(-1)
                k = int(p.argmax())
                value = hrnn.VALUES[allowed[k]]
                if value != hrnn.NO_VALUE and hrnn.SLOTS[int(slot_idx[b])] != "none":
                    slots[name] = value
                    slot_conf = float(p[k])
            results.append(SourceResult(act, slots, probs[act], probs, slot_conf))
        return results

    def parse(self, text: str, temperature: float = 1.0) -> SourceResult:
        return self.parse_batch([text], temperature)[0]


_PRIMED: dict[str, np.ndarray] = {}  # filled only by training / evaluation (prime), never by user input
_PRIMED_LOCK = threading.Lock()


def encoder_text(tok: hrnn.Tokenizer, text: str) -> str:
    """What the sentence encoder reads: the words the RNN reads (normalised, cut to MAX_TOKENS)."""
    return " ".join(tok.words(text[:MAX_CHARS]))


def prime(tok: hrnn.Tokenizer, texts: list[str]) -> None:
    """Encode a corpus in large batches once (training, cross-validation): ~2 ms per text instead
    of one model call per utterance."""
    from models.encoder import encode
    with _PRIMED_LOCK:
        todo = list(dict.fromkeys(k for k in (encoder_text(tok, t) for t in texts) if k not in _PRIMED))
    if todo:
        vecs = encode(todo)
        with _PRIMED_LOCK:
            _PRIMED.update(zip(todo, vecs))


def sentence_vectors(model: hrnn.HRNN, tok: hrnn.Tokenizer, texts: list[str]) -> torch.Tensor | None:
    """MiniLM embeddings [B, 384] for a wide & deep checkpoint; None for a plain one (then the
    encoder is never loaded)."""
    if not model.cfg.sent_dim:
        return None
    from models.encoder import encode
    keys = [encoder_text(tok, t) for t in texts]
    with _PRIMED_LOCK:
        rows = [_PRIMED.get(k) for k in keys]
    missing = [k for k, r in zip(keys, rows) if r is None]
    if missing:
        fresh = iter(encode(missing))
        rows = [r if r is not None else next(fresh) for r in rows]
    return torch.from_numpy(np.stack(rows).astype(np.float32))


def hrnn_values(act: str) -> tuple[str, ...]:
    """Values an act may take: the slot switch, narrowed for TurnRobot (no forward/backward turn)."""
    if act == "TurnRobot":
        return ("left", "right")
    name = ACT_SLOT.get(act)
    return hrnn.SLOT_VALUES[name] if name else ()
