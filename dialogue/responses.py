"""Response manager: system act x politeness class -> a sentence (paper Sect. 3.4).

The wording lives in data/responses.yaml; this module only picks a variant (seeded, so a
run can be reproduced) and fills the slots in. Missing slots become empty text rather than
an exception, so an incomplete location description never silences the robot.
"""
from __future__ import annotations

import random
import re
import string
from pathlib import Path
from typing import Any

import yaml

from dialogue.flow import SystemAct

DATA = Path(__file__).resolve().parents[1] / "data"
CLASSES = {1: "polite", 0: "neutral", -1: "impolite"}


class _Blank(dict):
    def __missing__(self, key: str) -> str:
        return ""


class ResponseManager:
    """Render system acts for a visitor whose politeness class is 1 / 0 / -1."""

    def __init__(self, path: Path | None = None, seed: int | None = 0) -> None:
        raw = yaml.safe_load((path or DATA / "responses.yaml").read_text())
        if not isinstance(raw, dict):
            raise ValueError(f"{path}: expected a mapping act -> class -> variants")
        self.templates: dict[str, dict[str, list[str]]] = raw
        self.rng = random.Random(seed)
        self._last: dict[tuple[str, str], int] = {}

    @property
    def acts(self) -> list[str]:
        return sorted(self.templates)

    def variants(self, act: str, politeness: int) -> list[str]:
        by_class = self.templates.get(act)
        if by_class is None:
            raise KeyError(f"no responses for system act {act!r} in responses.yaml")
        return list(by_class.get(CLASSES.get(politeness, "neutral")) or by_class["neutral"])

    def render(self, act: SystemAct, politeness: int) -> str:
        """One sentence; the same variant twice in a row is avoided where there is a choice."""
        variants = self.variants(act.act, politeness)
        key = (act.act, CLASSES.get(politeness, "neutral"))
        choices = [i for i in range(len(variants)) if i != self._last.get(key)] or [0]
        index = self.rng.choice(choices)
        self._last[key] = index
        slots = _Blank({k: _text(v) for k, v in act.slots.items()})
        text = string.Formatter().vformat(variants[index], (), slots)
        text = re.sub(r"\s+", " ", text).strip()
        text = re.sub(r"\s+([.,?!])", r"\1", text)
        # a slot at the start of a sentence ("{next_name} next?") starts with a capital
        text = re.sub(r"([.!?]\s+)([a-z])", lambda m: m.group(1) + m.group(2).upper(), text)
        return text[:1].upper() + text[1:]

    def render_all(self, acts: list[SystemAct], politeness: int) -> list[str]:
        return [self.render(a, politeness) for a in acts]


def _text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return "" if value is None else str(value)
