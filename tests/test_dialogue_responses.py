"""Response manager over the real data/responses.yaml."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from dialogue.flow import SystemAct
from dialogue.responses import CLASSES, ResponseManager

ROOT = Path(__file__).resolve().parents[1]


def flow_acts() -> set[str]:
    """Every system act the flow and the session can produce (SystemAct("Name" in the code)."""
    acts: set[str] = set()
    for name in ("flow.py", "session.py"):
        acts |= set(re.findall(r'SystemAct\(\s*"(\w+)"', (ROOT / "dialogue" / name).read_text()))
    acts |= set(re.findall(r'"(\w+)" if event == "connection_lost" else "(\w+)"',
                           (ROOT / "dialogue" / "flow.py").read_text())[0])
    acts |= {"Greeting", "Thanking", "Goodbye", "OutOfScope", "ListPlaces"}
    return acts


def test_every_act_has_every_class() -> None:
    rm = ResponseManager()
    missing = [(act, cls) for act in flow_acts() for cls in CLASSES.values()
               if not rm.templates.get(act, {}).get(cls)]
    assert not missing, f"responses.yaml lacks {missing}"
    for act, by_class in rm.templates.items():
        assert set(by_class) == set(CLASSES.values()), act


def test_slots_filled_and_nothing_left_in_braces() -> None:
    rm = ResponseManager(seed=3)
    slots = {"name": "tourism department", "next_name": "retail department",
             "description": "Travel.", "places": "a, b and c", "room": "tourism",
             "direction": "left", "reason": "Blocked.", "unknown": "zoo", "distance": 0.5}
    for act in rm.acts:
        for cls in CLASSES:
            for _ in range(3):
                text = rm.render(SystemAct(act, slots), cls)
                assert text and "{" not in text and "}" not in text, (act, cls, text)


def test_finished_one_mentions_place_and_proposal() -> None:
    rm = ResponseManager(seed=1)
    act = SystemAct("FinishedOne", {"name": "retail department", "description": "Shops.",
                                    "next_name": "tourism department"})
    for cls in CLASSES:
        text = rm.render(act, cls)
        assert "retail department" in text.lower() and "tourism department" in text.lower()


def test_missing_slot_is_blank_not_an_error() -> None:
    text = ResponseManager(seed=0).render(SystemAct("Arrived", {"name": "retail department"}), 0)
    assert "retail department" in text and "  " not in text


def test_seeded_choice_is_reproducible_and_seeds_differ() -> None:
    acts = [SystemAct(a, {"places": "x and y", "name": "n"}) for a in ("Greeting", "LeadTo", "Stopped")] * 4

    def run(seed: int) -> list[str]:
        rm = ResponseManager(seed=seed)
        return [rm.render(a, c) for a in acts for c in CLASSES]

    assert run(7) == run(7)
    assert any(run(s) != run(7) for s in range(8))


def test_wording_differs_by_politeness() -> None:
    rm = ResponseManager()
    for act in ("LeadTo", "FinishedOne", "Greeting", "TourDone"):
        polite, impolite = set(rm.variants(act, 1)), set(rm.variants(act, -1))
        assert not polite & impolite
        # warmer and more patient: the polite variants are longer on average
        mean = lambda vs: sum(len(v) for v in vs) / len(vs)  # noqa: E731
        assert mean(polite) > mean(impolite), act


def test_unknown_act_is_a_clear_error() -> None:
    with pytest.raises(KeyError, match="NoSuchAct"):
        ResponseManager().render(SystemAct("NoSuchAct"), 0)


def test_bad_yaml_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "r.yaml"
    path.write_text("- just a list\n")
    with pytest.raises(ValueError, match="mapping"):
        ResponseManager(path)


def test_sentences_start_with_a_capital() -> None:
    act = SystemAct("FinishedOne", {"name": "retail department", "description": "shops.",
                                    "next_name": "education department"})
    rm = ResponseManager(seed=0)
    for _ in range(6):
        text = rm.render(act, -1)
        assert all(s[0].isupper() for s in re.split(r"(?<=[.?!])\s+", text) if s), text
