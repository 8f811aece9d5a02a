"""Hierarchical-RNN inference: text -> SourceResult (raw act distribution, slot, value).

Two forward passes over the same checkpoint (docs/speed.md): the torch HRNN (the reference,
POLINAV_ENCODER=torch) and the numpy one of dialogue/nlu/rnn_np.py (the fast path, default),
which needs no torch import. Both give logits as numpy arrays; the decoding below is shared."""
from __future__ import annotations

import threading
from pathlib import Path
from typing import Any, Callable

import numpy as np

from dialogue.nlu.snips_engine import MAX_CHARS, SourceResult
from models.nlu.dataset import ACT_SLOT, ACTS, SLOT_VALUES, normalise
from models.nlu.tokenizer import NO_VALUE, SLOTS, VALUES, Tokenizer


def _softmax(x: np.ndarray) -> np.ndarray:
    e = np.exp(x - x.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


class RNNNLU:
    """Wraps a trained HRNN (torch or numpy) + tokenizer. Stateless at inference: thread-safe."""

    def __init__(self, model: Any, tok: Tokenizer, trained_on: str | None = None) -> None:
        from models.encoder import for_vectors
        self.model = model.eval() if hasattr(model, "eval") else model
        self.tok = tok
        self.fast = not hasattr(model, "state_dict")  # the numpy forward (rnn_np.NumpyHRNN)
        # the encoder backend of its MiniLM rows: the vectors it was trained on ("int8" / "fp32";
        # None, a model being trained: POLINAV_ENCODER's), read by ONNX (fast) or torch (reference)
        self.which = for_vectors(trained_on, self.fast)

    @classmethod
    def load(cls, path: Path, fast: bool = False) -> "RNNNLU":
        if fast:
            from dialogue.nlu import rnn_np
            return cls(*rnn_np.load(path), trained_on(path))
        from models.nlu import hrnn
        return cls(*hrnn.load(path), trained_on(path))

    def logits(self, texts: list[str], while_waiting: Callable[[], None] | None = None) -> dict[str, np.ndarray]:
        """{"act": [B, A], "slot": [B, S], "value_raw": [B, V]} float32 arrays. `while_waiting`
        (fast path): run after the BiGRU layers, before waiting for MiniLM's vector."""
        texts = [t[:MAX_CHARS] for t in texts]
        if self.fast:
            # the BiGRU layers first: they do not read MiniLM's vector, which a turn's prefetch is
            # still computing on the encoder's thread; then wait for it and run the heads
            states = [self.model.states(self.tok, t) for t in texts]
            if while_waiting is not None:
                while_waiting()
            sent = sentence_arrays(self.model, self.tok, texts, self.which)
            outs = [self.model.heads(s, None if sent is None else sent[i]) for i, s in enumerate(states)]
            return {k: np.stack([o[k] for o in outs]) for k in ("act", "slot", "value_raw")}
        sent = sentence_arrays(self.model, self.tok, texts, self.which)
        import torch
        with torch.no_grad():
            out = self.model(*self.tok.encode(texts), sent=None if sent is None else torch.from_numpy(sent))
        return {k: out[k].numpy() for k in ("act", "slot", "value_raw")}

    def precompute(self, texts: list[str]) -> None:
        """The BiGRU states of many texts in one loop over time per layer (models.npgru
        precompute, bit-identical), kept for the parse() of each text that follows (the batch CLI)."""
        if not self.fast or not texts:
            return
        m = self.model
        reps = m.rnn1.precompute([m.embed(self.tok, self.tok.words(t[:MAX_CHARS])) for t in texts])
        m.rnn3.precompute(m.rnn2.precompute(reps))

    def parse_batch(self, texts: list[str], temperature: float = 1.0,
                    while_waiting: Callable[[], None] | None = None) -> list[SourceResult]:
        """Act probabilities (softmax of logits / temperature) and, for an act that takes a slot
        (TakeToPlace: room, Move/TurnRobot: direction; Turn: left/right), the value layer's
        softmax over that act's values *and* "none". A value is reported only when the slot head
        finds a slot and the value layer's best is not "none"; its probability is
        `slot_confidence`, which the fusion thresholds (data/nlu/fusion.yaml)."""
        if not texts:
            return []
        out = self.logits(texts, while_waiting)
        act_p = _softmax(out["act"] / temperature)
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
                allowed = [i for i, v in enumerate(VALUES) if v in hrnn_values(act) or v == NO_VALUE]
                p = _softmax(value_raw[b, allowed])
                k = int(p.argmax())
                value = VALUES[allowed[k]]
                if value != NO_VALUE and SLOTS[int(slot_idx[b])] != "none":
                    slots[name] = value
                    slot_conf = float(p[k])
            results.append(SourceResult(act, slots, probs[act], probs, slot_conf))
        return results

    def parse(self, text: str, temperature: float = 1.0, while_waiting: Callable[[], None] | None = None) -> SourceResult:
        return self.parse_batch([text], temperature, while_waiting)[0]


def trained_on(path: Path) -> str:
    """"int8" or "fp32": the MiniLM vectors the HRNN checkpoint in `path` was trained on
    (models.nlu.hrnn.save records it; absent: fp32, the checkpoints from before int8)."""
    import json
    return json.loads((Path(path) / "tokenizer.json").read_text()).get("encoder_vectors", "fp32")


# (encoder backend, text) -> vector; filled only by training / evaluation (prime), never by user input
_PRIMED: dict[tuple[str, str], np.ndarray] = {}
_PRIMED_LOCK = threading.Lock()


def encoder_text(tok: Tokenizer, text: str) -> str:
    """What the sentence encoder reads: the words the RNN reads (normalised, cut to MAX_TOKENS)."""
    return " ".join(tok.words(text[:MAX_CHARS]))


def prime(tok: Tokenizer, texts: list[str], which: str | None = None) -> None:
    """Encode a corpus in large batches once (training, cross-validation): ~2 ms per text instead
    of one model call per utterance. `which`: encoder backend (default POLINAV_ENCODER)."""
    from models.encoder import backend, encode
    which = which or backend()
    with _PRIMED_LOCK:
        todo = list(dict.fromkeys(k for k in (encoder_text(tok, t) for t in texts) if (which, k) not in _PRIMED))
    if todo:
        vecs = encode(todo, which)
        with _PRIMED_LOCK:
            _PRIMED.update(((which, k), v) for k, v in zip(todo, vecs))


def sentence_vectors(model: Any, tok: Tokenizer, texts: list[str]):
    """sentence_arrays as a torch tensor (training: models.nlu.fit), or None."""
    rows = sentence_arrays(model, tok, texts)
    if rows is None:
        return None
    import torch
    return torch.from_numpy(rows)


def sentence_arrays(model: Any, tok: Tokenizer, texts: list[str], which: str | None = None) -> np.ndarray | None:
    """MiniLM embeddings [B, 384] float32 for a wide & deep checkpoint; None for a plain one
    (then the encoder is never loaded). `which`: the encoder backend (default POLINAV_ENCODER)."""
    if not model.cfg.sent_dim:
        return None
    from models.encoder import backend, encode
    which = which or backend()
    keys = [encoder_text(tok, t) for t in texts]
    with _PRIMED_LOCK:
        rows = [_PRIMED.get((which, k)) for k in keys]
    missing = [k for k, r in zip(keys, rows) if r is None]
    if missing:
        fresh = iter(encode(missing, which))
        rows = [r if r is not None else next(fresh) for r in rows]
    return np.stack(rows).astype(np.float32)


def hrnn_values(act: str) -> tuple[str, ...]:
    """Values an act may take: the slot switch, narrowed for TurnRobot (no forward/backward turn)."""
    if act == "TurnRobot":
        return ("left", "right")
    name = ACT_SLOT.get(act)
    return SLOT_VALUES[name] if name else ()
