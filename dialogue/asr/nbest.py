"""The recogniser's n-best list joined with the NLU (data/asr.yaml `nbest`).

The recogniser ranks its hypotheses by sound and the scenario LM; it does not know which one
the dialogue can use. When the NLU is unsure of the best transcript (its confidence below
`below`), the hypothesis the NLU is most sure of is taken instead, if it is surer by at least
`margin`: "could you please give me an overview of the department" (OutOfScope, 0.36) gives way
to "... of the departments" (ListPlaces, 0.96) from the same beam. A sure reading is never replaced, so the rule can only move an
utterance the NLU would have guessed at. Round 8, chosen on the dev renderings (docs/speech.md).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

Understand = Callable[[str], "dict[str, Any] | None"]


@dataclass(frozen=True)
class NBestChoice:
    """`choose(text, alternatives, understand)` -> (the text to use, the NLU's result on it)."""

    below: float = 0.0          # 0: off
    margin: float = 0.2
    max_alternatives: int = 10  # the NLU costs ~10-20 ms a hypothesis

    @classmethod
    def from_config(cls, config: dict[str, Any]) -> "NBestChoice":
        cfg = config.get("nbest") or {}
        if not isinstance(cfg, dict):
            raise ValueError("nbest: expected a mapping with `below` and `margin`")
        try:
            return cls(float(cfg.get("below", 0.0)), float(cfg.get("margin", 0.2)),
                       int(cfg.get("max_alternatives", 10)))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"nbest: `below`, `margin` and `max_alternatives` must be numbers ({exc})") from exc

    def choose(self, text: str, alternatives: list[str], understand: Understand) -> tuple[str, dict[str, Any] | None]:
        best = understand(text)
        conf = float((best or {}).get("confidence") or 0.0)
        if self.below <= 0 or best is None or conf >= self.below:
            return text, best
        chosen, chosen_nlu, chosen_conf = text, best, conf
        for alt in alternatives[: self.max_alternatives]:
            nlu = understand(alt)
            c = float((nlu or {}).get("confidence") or 0.0)
            if nlu is not None and c > chosen_conf:
                chosen, chosen_nlu, chosen_conf = alt, nlu, c
        if chosen_conf >= conf + self.margin:
            return chosen, chosen_nlu
        return text, best
