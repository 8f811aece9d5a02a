"""Fusing the hierarchical RNN and Snips NLU by calibrated confidence.

The rule (also in docs/nlu.md):
1. Calibrate: each source's act distribution p is temperature-scaled, p_i^(1/T) / sum_j p_j^(1/T)
   (= softmax(logits / T) for the RNN). T per source is fitted by `models.nlu.train` to minimise
   the negative log-likelihood on a calibration split of the training data held out from fitting.
2. Both low: if both calibrated top confidences are below `low_confidence` -> OutOfScope,
   confidence 1 - max(c_rnn, c_snips).
3. Agreement (same top act): that act; confidence = 1 - (1 - c_rnn)(1 - c_snips) (noisy-OR),
   so agreement raises confidence above either source alone.
4. Disagreement: the act of the source with the higher calibrated confidence; confidence =
   mean of both sources' calibrated probabilities for that act, so disagreement lowers it.
5. Slots: only for acts that take one (TakeToPlace: room, MoveRobot/TurnRobot: direction). Taken
   from the sources in `slot_preference` order among those that agree with the final act, then
   from the other source when its value is valid for the act (a slot missing from one source
   may come from the other). An act without its slot gets no slot (the flow asks for it).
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
    slot_preference: tuple[str, ...] = ("snips", "rnn")
    min_latin_letter_share: float = 0.5
    max_chars: int = 500

    @classmethod
    def load(cls, path: Path = FUSION_CONFIG) -> "FusionConfig":
        with Path(path).open(encoding="utf-8") as fh:
            raw = yaml.safe_load(fh) or {}
        cfg = cls(**{k: raw[k] for k in ("low_confidence", "min_latin_letter_share", "max_chars")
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


def fuse(rnn: SourceResult, snips: SourceResult, cal: Calibration, cfg: FusionConfig) -> dict[str, Any]:
    """Final act, slots and confidence from both sources (see the module docstring)."""
    pr = calibrate(rnn.probs, cal.rnn)
    ps = calibrate(snips.probs, cal.snips)
    ar, as_ = max(pr, key=pr.__getitem__), max(ps, key=ps.__getitem__)
    cr, cs = pr[ar], ps[as_]
    if cr < cfg.low_confidence and cs < cfg.low_confidence:
        act, conf, rule = "OutOfScope", 1.0 - max(cr, cs), "both-low"
    elif ar == as_:
        act, conf, rule = ar, 1.0 - (1.0 - cr) * (1.0 - cs), "agree"
    else:
        act = ar if cr >= cs else as_
        conf, rule = (pr[act] + ps[act]) / 2.0, "disagree-" + ("rnn" if cr >= cs else "snips")
    by_name = {"rnn": (rnn, ar), "snips": (snips, as_)}
    ordered = [n for n in cfg.slot_preference if by_name[n][1] == act]
    ordered += [n for n in cfg.slot_preference if n not in ordered]
    slots: dict[str, str] = {}
    for name in ordered:
        slots = _valid_slot(act, by_name[name][0].slots)
        if slots:
            break
    sources = {
        "rnn": {"act": ar, "slots": dict(rnn.slots), "confidence": round(cr, 4)},
        "snips": {"act": as_, "slots": dict(snips.slots), "confidence": round(cs, 4)},
    }
    return {"act": act, "slots": slots, "confidence": round(float(conf), 4), "rule": rule, "sources": sources}
