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


def hrnn_values(act: str) -> tuple[str, ...]:
    """Values an act may take: the slot switch, narrowed for TurnRobot (no forward/backward turn)."""
    if act == "TurnRobot":
        return ("left", "right")
    name = ACT_SLOT.get(act)
    return hrnn.SLOT_VALUES[name] if name else ()
