"""Politeness as a registered feature: {"dop": float in [-1, 1], "politeness": 1 | 0 | -1}."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Politeness:
    name: str = "politeness"

    def analyse(self, text: str) -> dict[str, Any]:
        from dialogue.politeness import score  # lazy: the checkpoint loads on first use
        return score(text)


FEATURE = Politeness()
