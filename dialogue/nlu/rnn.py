"""Hierarchical-RNN inference: text -> SourceResult (raw act distribution, slot, value)."""
from __future__ import annotations

from pathlib import Path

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
        return self.model(*self.tok.encode([t[:MAX_CHARS] for t in texts]))

    def parse_batch(self, texts: list[str], temperature: float = 1.0) -> list[SourceResult]:
        """Act probabilities (softmax of logits / temperature); the slot value is kept only when
        the act takes that slot (TakeToPlace: room, Move/TurnRobot: direction; Turn: left/right)."""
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
            name = ACT_SLOT.get(act)
            if name and hrnn.SLOTS[int(slot_idx[b])] != "none":
                # the act's slot decides the allowed values (a mismatched slot head defers to it)
                allowed = [i for i, v in enumerate(hrnn.VALUES) if v in hrnn_values(act)]
                best = max(allowed, key=lambda i: float(value_raw[b, i]))
                slots[name] = hrnn.VALUES[best]
            results.append(SourceResult(act, slots, probs[act], probs))
        return results

    def parse(self, text: str, temperature: float = 1.0) -> SourceResult:
        return self.parse_batch([text], temperature)[0]


def hrnn_values(act: str) -> tuple[str, ...]:
    """Values an act may take: the slot switch, narrowed for TurnRobot (no forward/backward turn)."""
    if act == "TurnRobot":
        return ("left", "right")
    name = ACT_SLOT.get(act)
    return hrnn.SLOT_VALUES[name] if name else ()
