"""The fusion rule on constructed disagreements, and temperature calibration (real functions)."""
from __future__ import annotations

import random

import pytest

from dialogue.nlu.fusion import Calibration, FusionConfig, calibrate, fit_temperature, fuse
from dialogue.nlu.snips_engine import SourceResult
from models.nlu.dataset import ACTS

CFG = FusionConfig.load()
CAL = Calibration()  # identity temperatures: the rule alone


def src(act: str, p: float, slots: dict[str, str] | None = None, second: str = "OutOfScope",
        slot_conf: float = 1.0) -> SourceResult:
    probs = {a: 0.0 for a in ACTS}
    probs[act] = p
    if second != act:
        probs[second] = 1.0 - p
    return SourceResult(act, slots or {}, p, probs, slot_conf)


def test_agreement_confidence_is_the_pooled_probability_not_a_noisy_or() -> None:
    r = fuse(src("Greeting", 0.7), src("Greeting", 0.8), CAL, CFG)
    assert r["act"] == "Greeting" and r["rule"] == "agree"
    assert r["confidence"] == pytest.approx(0.75, abs=1e-4)      # (0.7 + 0.8) / 2, not 0.94
    sure = fuse(src("Greeting", 0.99), src("Greeting", 0.98), CAL, CFG)["confidence"]
    unsure = fuse(src("Greeting", 0.55), src("Greeting", 0.6), CAL, CFG)["confidence"]
    assert unsure < 0.6 < 0.98 < sure                              # the spread survives fusion


def test_disagreement_goes_to_the_more_confident_source_with_lower_confidence() -> None:
    r = fuse(src("TakeToPlace", 0.9, {"room": "retail"}), src("ListPlaces", 0.6), CAL, CFG)
    assert r["act"] == "TakeToPlace" and r["slots"] == {"room": "retail"}
    assert r["confidence"] == pytest.approx(0.45, abs=1e-4)       # (0.9 + 0) / 2
    r = fuse(src("ListPlaces", 0.55), src("Accept", 0.95), CAL, CFG)
    assert r["act"] == "Accept" and r["rule"] == "disagree-snips"


def test_unsure_rnn_room_is_dropped_unless_snips_saw_a_room() -> None:
    low = CFG.rnn_value_threshold - 0.2
    r = fuse(src("TakeToPlace", 0.97, {"room": "education"}, slot_conf=low), src("TakeToPlace", 0.9), CAL, CFG)
    assert r["act"] == "TakeToPlace" and r["slots"] == {}           # "take me to a department"
    r = fuse(src("TakeToPlace", 0.97, {"room": "education"}, slot_conf=CFG.rnn_value_threshold),
             src("TakeToPlace", 0.9), CAL, CFG)
    assert r["slots"] == {"room": "education"}                     # "take me to the edukation area"
    r = fuse(src("TakeToPlace", 0.97, {"room": "education"}, slot_conf=low),
             src("ListPlaces", 0.6, {"room": "education"}), CAL, CFG)
    assert r["slots"] == {"room": "education"}                     # a span grounds it


def test_both_low_is_out_of_scope() -> None:
    spread_r = SourceResult("Greeting", {}, 0.4, {"Greeting": 0.4, "Thanking": 0.3, "Goodbye": 0.3})
    spread_s = SourceResult("Goodbye", {}, 0.45, {"Goodbye": 0.45, "Accept": 0.3, "Reject": 0.25})
    r = fuse(spread_r, spread_s, CAL, CFG)
    assert r["act"] == "OutOfScope" and r["slots"] == {}
    assert r["rule"] == "both-low" and r["confidence"] < 0.1         # nobody said OutOfScope


def test_slot_missing_from_one_source_comes_from_the_other() -> None:
    r = fuse(src("TakeToPlace", 0.9, {"room": "tourism"}), src("TakeToPlace", 0.8, {}), CAL, CFG)
    assert r["slots"] == {"room": "tourism"}
    r = fuse(src("TakeToPlace", 0.9, {}), src("ListPlaces", 0.6, {}), CAL, CFG)
    assert r["act"] == "TakeToPlace" and r["slots"] == {}  # the flow will ask which department


def test_slot_invalid_for_the_act_is_dropped() -> None:
    r = fuse(src("TurnRobot", 0.9, {"direction": "forward"}), src("MoveRobot", 0.6, {"direction": "forward"}),
             CAL, CFG)
    assert r["act"] == "TurnRobot" and r["slots"] == {}
    r = fuse(src("Greeting", 0.9, {"room": "retail"}), src("Greeting", 0.9, {"room": "retail"}), CAL, CFG)
    assert r["slots"] == {}


def test_calibration_changes_the_winner_when_one_source_is_overconfident() -> None:
    rnn, snips = src("Accept", 0.9), src("Reject", 0.85)
    assert fuse(rnn, snips, CAL, CFG)["act"] == "Accept"
    assert fuse(rnn, snips, Calibration(rnn=4.0, snips=1.0), CFG)["act"] == "Reject"


def test_calibrate_keeps_argmax_and_normalises() -> None:
    d = {"Greeting": 0.6, "Goodbye": 0.3, "Thanking": 0.1}
    for t in (0.3, 1.0, 3.0):
        c = calibrate(d, t)
        assert abs(sum(c.values()) - 1.0) < 1e-9
        assert max(c, key=c.__getitem__) == "Greeting"
    assert calibrate(d, 3.0)["Greeting"] < 0.6 < calibrate(d, 0.3)["Greeting"]


def test_fit_temperature_softens_an_overconfident_source() -> None:
    rng = random.Random(0)
    dists, labels = [], []
    for _ in range(400):  # says 0.99 but is right only 70 % of the time
        right = rng.random() < 0.7
        dists.append({"Greeting": 0.99, "Goodbye": 0.01})
        labels.append("Greeting" if right else "Goodbye")
    assert fit_temperature(dists, labels) > 2.0
    honest = [{"Greeting": 0.7, "Goodbye": 0.3}] * 400
    assert 0.7 < fit_temperature(honest, labels) < 1.4
