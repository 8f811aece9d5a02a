"""The scenario dataset: deterministic, complete, labels valid, held-out split never in train."""
from __future__ import annotations

from collections import Counter

from models.nlu import dataset
from models.nlu.dataset import ACT_SLOT, ACTS, SLOT_VALUES, load_examples


def test_generation_is_deterministic() -> None:
    spec = dataset._load_yaml(dataset.TEMPLATES)
    a = [g.example for g in dataset._Generator(spec).generate()]
    b = [g.example for g in dataset._Generator(spec).generate()]
    assert a == b and len(a) > 1000


def test_heldout_never_in_train() -> None:
    train = {e.text for e in load_examples("train")}
    held = load_examples("heldout")
    assert len(held) >= 150
    assert not train & {e.text for e in held}
    assert len(load_examples("all")) == len(train) + len(held)


def test_every_act_value_and_politeness_class_is_covered() -> None:
    for split, minimum in (("train", 50), ("heldout", 5)):
        exs = load_examples(split)
        acts = Counter(e.act for e in exs)
        assert set(acts) == set(ACTS) and min(acts.values()) >= minimum, (split, acts)
        rooms = {e.slots.get("room") for e in exs if e.act == "TakeToPlace"}
        assert set(SLOT_VALUES["room"]) <= rooms
        assert {e.slots.get("direction") for e in exs if e.act == "MoveRobot"} >= set(SLOT_VALUES["direction"])
        assert {e.politeness for e in exs} >= {1, 0, -1}


def test_labels_are_valid_and_text_normalised() -> None:
    for e in load_examples("all"):
        assert e.act in ACTS
        assert e.politeness in (1, 0, -1, None)
        assert e.text == dataset.normalise(e.text) and e.text
        for name, value in e.slots.items():
            assert ACT_SLOT.get(e.act) == name and value in SLOT_VALUES[name], e
        if e.act == "TurnRobot" and e.slots:
            assert e.slots["direction"] in ("left", "right")


def test_everyday_words_map_to_departments() -> None:
    texts = {(e.text, e.slots.get("room")) for e in load_examples("train") if e.act == "TakeToPlace"}
    for word, room in (("the shop", "retail"), ("the store", "retail"), ("the classroom", "education"),
                       ("the travel agency", "tourism"), ("the clinic", "healthcare"), ("holidays", "tourism")):
        assert (word, room) in texts, word


def test_noise_present_fillers_textspeak_typos() -> None:
    words = Counter(w for e in load_examples("train") for w in e.text.split())
    assert words["um"] and words["pls"] and words["u"]
    assert words["retial"] + words["reatil"] + words["retai"] + words["rtail"] + words["retaill"] > 0


def test_gerund() -> None:
    assert dataset.gerund("take me to x") == "taking me to x"
    assert dataset.gerund("stop") == "stopping"
    assert dataset.gerund("go ahead") == "going ahead"
    assert dataset.gerund("dont move") == "not moving"
    assert dataset.gerund("be careful") == "being careful"
