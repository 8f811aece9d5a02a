"""Unsure means ask, round 8 (dialogue/asr/unsure.py, data/asr.yaml `unsure`): an unsure reading is
acted on only when the second recogniser made the same act of the clip and that act only makes the
robot talk or stop; commands, accept / reject (and, where OutOfScope is added to the acts, an
out-of-scope reading that may be a misheard request) are still asked again. Driven through the real session, NLU and flow."""
from __future__ import annotations

import numpy as np
import pytest

from dialogue.asr.hearing import Hearing
from dialogue.asr.recognizer import Recognizer, load_config
from dialogue.asr.unsure import AskRule


@pytest.fixture(scope="module")
def hearing():
    from dialogue.session import Session
    session = Session(None, seed=0)
    yield Hearing(session, Recognizer(config=load_config()))
    session.close()


def _heard(hearing: Hearing, text: str, confidence: float, agreed_act: str | None) -> dict:
    """A transcript as the recogniser returns it after a second opinion (`first`: tiny.en's)."""
    first = None if agreed_act is None else {"text": text, "confidence": confidence,
                                             "act": agreed_act, "agreed": True}
    res = {"text": text, "confidence": confidence, "alternatives": [], "ms": 0.0, "path": "second",
           **({"first": first} if first else {})}
    return hearing.hear(np.zeros(0, np.int16), "file", recognised=res)


def test_an_unsure_reading_both_recognisers_agree_on_is_answered_when_harmless(hearing):
    thanks = _heard(hearing, "okay thank you", 0.1, "Thanking")
    assert thanks["act"] == "Thanking" and thanks["system_acts"] != ["AskRepeat"]
    assert thanks["heard"]["joint_confidence"] < 0.25 and thanks["heard"]["acted_unsure"] is True
    chat = _heard(hearing, "whats your favorite color", 0.1, "OutOfScope")   # shipped: OutOfScope is asked
    assert chat["system_acts"] == ["AskRepeat"] and "OutOfScope is acted on only when sure" in chat["heard"]["asked_because"]


def test_out_of_scope_in_the_acts_is_answered_unless_it_may_be_a_misheard_request(hearing):
    config = load_config()
    config["unsure"] = {**config["unsure"], "acts": [*config["unsure"]["acts"], "OutOfScope"]}
    with_oos = Hearing(hearing.session, Recognizer(config=config))
    chat = _heard(with_oos, "whats your favorite color", 0.1, "OutOfScope")
    assert chat["act"] == "OutOfScope" and chat["system_acts"] != ["AskRepeat"]
    for text in ("from can you like this lift", "is the clinic a real hospital"):
        maybe = _heard(with_oos, text, 0.1, "OutOfScope")
        assert maybe["system_acts"] == ["AskRepeat"], text
        assert "misheard request" in maybe["heard"]["asked_because"], text


def test_commands_and_readings_no_second_recogniser_agreed_on_are_still_asked(hearing):
    go = _heard(hearing, "could you take me to the shop", 0.1, "TakeToPlace")
    assert go["system_acts"] == ["AskRepeat"] and go["act"] is None
    assert "TakeToPlace is acted on only when sure" in go["heard"]["asked_because"]
    alone = _heard(hearing, "okay thank you", 0.1, None)        # no second opinion agreed
    assert alone["system_acts"] == ["AskRepeat"] and "no second recogniser" in alone["heard"]["asked_because"]
    sure = _heard(hearing, "could you take me to the shop", 0.95, None)
    assert sure["act"] == "TakeToPlace" and "asked_because" not in sure["heard"]


def test_a_bad_unsure_setting_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"^unsure: expected a mapping"):
        AskRule.from_config({"unsure": ["Thanking"]})
    with pytest.raises(ValueError, match=r"unsure.acts and unsure.request_words: expected lists"):
        AskRule.from_config({"unsure": {"acts": "Thanking"}})
    assert AskRule.from_config({"min_confidence": 0.3}).acts == frozenset()     # off: always ask


def test_the_nbest_hypothesis_the_nlu_is_surest_of_replaces_an_unsure_reading(hearing):
    """data/asr.yaml `nbest` with the real NLU: only a reading the NLU is unsure of is replaced,
    and only by a hypothesis it is surer of by the margin; the record keeps what was heard first."""
    from dialogue.nlu import understand
    rule = hearing.rec.nbest
    assert rule.below > 0 and rule.margin > 0
    best, alt = "could you please give me an overview of the department", \
        "could you please give me an overview of the departments"
    c_best, c_alt = understand(best)["confidence"], understand(alt)["confidence"]
    assert c_best < rule.below and c_alt >= c_best + rule.margin, (c_best, c_alt)   # this NLU's view
    res = {"text": best, "confidence": 0.9, "alternatives": [alt, "zork blat"], "ms": 0.0, "path": "full"}
    record = hearing.hear(np.zeros(0, np.int16), "file", recognised=res)
    assert record["heard"]["text"] == alt and record["heard"]["nbest_from"] == best
    assert record["act"] == understand(alt)["act"]
    sure = "could you take me to the shop"
    assert understand(sure)["confidence"] >= rule.below
    assert rule.choose(sure, [alt], lambda t: understand(t)) == (sure, understand(sure))
    assert rule.choose(best, ["zork blat quux"], lambda t: understand(t))[0] == best   # nothing surer
    with pytest.raises(ValueError, match=r"^nbest: `below`"):
        type(rule).from_config({"nbest": {"below": "half"}})
