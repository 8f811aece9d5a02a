"""Fusing the hierarchical RNN and Snips NLU by calibrated confidence.

The rule (also in docs/nlu.md):
1. Calibrate: each source's act distribution p is temperature-scaled, p_i^(1/T) / sum_j p_j^(1/T)
   (= softmax(logits / T) for the RNN). T per source is fitted by `models.nlu.train` to minimise
   the negative log-likelihood on a calibration split of the training data held out from fitting.
2. Pool: q(a) = (p_rnn(a) + p_snips(a)) / 2, the mean of the two calibrated distributions (a
   linear opinion pool: a mixture of calibrated forecasts stays a probability, and it is never
   more confident than the more confident source).
3. Act: both calibrated top confidences below `low_confidence` -> OutOfScope ("both-low");
   the same top act -> that act ("agree"); otherwise the act of the source with the higher
   calibrated confidence ("disagree-rnn" / "disagree-snips").
4. Confidence = q(act), the pooled probability of the chosen act, in every case: agreement of two
   sure sources gives ~their mean, disagreement or a spread distribution gives less, and both-low
   OutOfScope gets q(OutOfScope), which is low. Input with nothing to parse (empty, no letters,
   not English, too long: `NLU.understand`) is OutOfScope with confidence 0. With
   `unknown_word_discount`, `NLU.understand` multiplies q(act) by (known words + 1) / (words + 1)
   (known = in the HRNN's training vocabulary): words no model has seen are no evidence for any
   act, so gibberish gets a low confidence whatever the act.
5. Slots: only for acts that take one (TakeToPlace: room, MoveRobot/TurnRobot: direction). Taken
   from the sources in `slot_preference` order among those that agree with the final act, then
   from the other source when its value is valid for the act (a slot missing from one source
   may come from the other). The RNN's value is used only when its value-layer probability is
   at least `rnn_value_threshold` or Snips found a span of that slot (its entities match words
   actually said): an RNN never invents a room for "take me to a department". An act without
   its slot gets no slot (the flow asks for it).
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

from dialogue.nlu.snips_engine import SourceResult
from models.nlu.dataset import ACT_SLOT, ACTS, DATA_DIR

FUSION_CONFIG = DATA_DIR / "fusion.yaml"


@dataclass
class FusionConfig:
    low_confidence: float = 0.5
    rnn_value_threshold: float = 0.9
    unknown_word_discount: bool = True
    slot_preference: tuple[str, ...] = ("snips", "rnn")
    min_latin_letter_share: float = 0.5
    max_chars: int = 500

    @classmethod
    def load(cls, path: Path = FUSION_CONFIG) -> "FusionConfig":
        with Path(path).open(encoding="utf-8") as fh:
            raw = yaml.safe_load(fh) or {}
        cfg = cls(**{k: raw[k] for k in ("low_confidence", "rnn_value_threshold", "unknown_word_discount",
                                             "min_latin_letter_share", "max_chars")
                     if k in raw})
        if "slot_preference" in raw:
            cfg.slot_preference = tuple(raw["slot_preference"])
        return cfg


@dataclass
class Calibration:
    """Per-source temperatures (1.0 = uncalibrated)."""
    rnn: float = 1.0
    snips: float = 1.0

    def save(self, path: Path) -> None:
        Path(path).write_text(json.dumps(asdict(self), indent=2))

    @classmethod
    def load(cls, path: Path) -> "Calibration":
        return cls(**json.loads(Path(path).read_text()))


def calibrate(probs: dict[str, float], temperature: float) -> dict[str, float]:
    """Temperature-scale a distribution over ACTS (missing acts count as probability 0)."""
    logs = {a: math.log(max(probs.get(a, 0.0), 1e-12)) / temperature for a in ACTS}
    top = max(logs.values())
    exp = {a: math.exp(v - top) for a, v in logs.items()}
    z = sum(exp.values())
    return {a: v / z for a, v in exp.items()}


def fit_temperature(dists: list[dict[str, float]], labels: list[str]) -> float:
    """The temperature on a log grid (0.1 .. 10) with the lowest NLL of the true labels."""
    best_t, best_nll = 1.0, float("inf")
    for k in range(-20, 21):
        t = 10 ** (k / 20)
        nll = -sum(math.log(max(calibrate(d, t)[y], 1e-12)) for d, y in zip(dists, labels))
        if nll < best_nll:
            best_t, best_nll = t, nll
    return best_t


def _valid_slot(act: str, slots: dict[str, str]) -> dict[str, str]:
    name = ACT_SLOT.get(act)
    if not name or name not in slots:
        return {}
    allowed = ("left", "right") if act == "TurnRobot" else None
    if allowed and slots[name] not in allowed:
        return {}
    if name == "room" and slots[name] not in ("retail", "education", "tourism", "healthcare"):
        return {}
    return {name: slots[name]}


def pool(pr: dict[str, float], ps: dict[str, float]) -> dict[str, float]:
    """Linear opinion pool of two calibrated act distributions."""
    return {a: (pr.get(a, 0.0) + ps.get(a, 0.0)) / 2.0 for a in ACTS}


def _rnn_slot_usable(rnn: SourceResult, snips: SourceResult, act: str, cfg: FusionConfig) -> bool:
    """An RNN value counts if its value layer is sure enough or Snips saw a span of that slot."""
    name = ACT_SLOT.get(act)
    return rnn.slot_confidence >= cfg.rnn_value_threshold or bool(name and name in snips.slots)


def fuse(rnn: SourceResult, snips: SourceResult, cal: Calibration, cfg: FusionConfig) -> dict[str, Any]:
    """Final act, slots and confidence from both sources (see the module docstring)."""
    pr = calibrate(rnn.probs, cal.rnn)
    ps = calibrate(snips.probs, cal.snips)
    q = pool(pr, ps)
    ar, as_ = max(pr, key=pr.__getitem__), max(ps, key=ps.__getitem__)
    cr, cs = pr[ar], ps[as_]
    if cr < cfg.low_confidence and cs < cfg.low_confidence:
        act, rule = "OutOfScope", "both-low"
    elif ar == as_:
        act, rule = ar, "agree"
    else:
        act = ar if cr >= cs else as_
        rule = "disagree-" + ("rnn" if cr >= cs else "snips")
    by_name = {"rnn": (rnn, ar), "snips": (snips, as_)}
    ordered = [n for n in cfg.slot_preference if by_name[n][1] == act]
    ordered += [n for n in cfg.slot_preference if n not in ordered]
    slots: dict[str, str] = {}
    for name in ordered:
        if name == "rnn" and not _rnn_slot_usable(rnn, snips, act, cfg):
            continue
        slots = _valid_slot(act, by_name[name][0].slots)
        if slots:
            break
    sources = {
        "rnn": {"act": ar, "slots": dict(rnn.slots), "confidence": round(cr, 4),
                "slot_confidence": round(float(rnn.slot_confidence), 4)},
        "snips": {"act": as_, "slots": dict(snips.slots), "confidence": round(cs, 4)},
    }
    return {"act": act, "slots": slots, "confidence": round(float(q[act]), 4), "rule": rule, "sources": sources}
