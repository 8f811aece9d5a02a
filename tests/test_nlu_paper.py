"""The paper's Table 1 examples and everyday variants decode as the paper says (committed models)."""
from __future__ import annotations

import pytest

from dialogue.nlu import understand

TABLE_1 = [
    ("could you please show me the retail department", "TakeToPlace", {"room": "retail"}),
    ("please go ahead", "MoveRobot", {"direction": "forward"}),
    ("can you turn right", "TurnRobot", {"direction": "right"}),
    ("stop", "AbortRobot", {}),
    ("yes i would like to visit", "Accept", {}),
    ("no thanks", "Reject", {}),
    ("hello", "Greeting", {}),
    ("thank you very much", "Thanking", {}),
    ("bye see you", "Goodbye", {}),
    ("what can you show me", "ListPlaces", {}),
]

EVERYDAY = [
    ("Could you show me the education department?", "TakeToPlace", {"room": "education"}),
    ("Take me to the shop!", "TakeToPlace", {"room": "retail"}),
    ("um where is the clinic", "TakeToPlace", {"room": "healthcare"}),
    ("i want to see the travel agency", "TakeToPlace", {"room": "tourism"}),
    ("retail", "TakeToPlace", {"room": "retail"}),
    ("the clinic", "TakeToPlace", {"room": "healthcare"}),
    ("Go back, please.", "MoveRobot", {"direction": "backward"}),
    ("turn left", "TurnRobot", {"direction": "left"}),
    ("wait", "AbortRobot", {}),
    ("be careful", "AbortRobot", {}),
]


@pytest.mark.parametrize("text,act,slots", TABLE_1 + EVERYDAY)
def test_decodes_as_the_paper_says(text: str, act: str, slots: dict[str, str]) -> None:
    r = understand(text)
    assert (r["act"], r["slots"]) == (act, slots), r
    assert r["text"] == text
    assert 0.5 <= r["confidence"] <= 1.0


@pytest.mark.parametrize("text", ["what is the weather like today", "tell me a joke",
                                  "where can i get a pizza", "take me to the airport",
                                  "can you make me a coffee", "zorp blargh fnord"])
def test_unrelated_requests_are_out_of_scope(text: str) -> None:
    assert understand(text)["act"] == "OutOfScope"


def test_typos_and_text_speak_still_understood() -> None:
    r = understand("could u take me 2 the helthcare department pls")
    assert (r["act"], r["slots"]) == ("TakeToPlace", {"room": "healthcare"}), r
