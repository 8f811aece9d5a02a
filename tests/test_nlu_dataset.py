"""The scenario dataset: deterministic, complete, labels valid, held-out split never in train."""
from __future__ import annotations

from collections import Counter

import pytest

from models.nlu import dataset
from models.nlu.dataset import ACT_SLOT, ACTS, SLOT_VALUES, load_examples


def test_generation_is_deterministic() -> None:
    """A fresh generator gives the train split the models load (cached once per process: the
    same draw as every earlier generation here; across processes: test_nlu_generator)."""
    spec = dataset._load_yaml(dataset.TEMPLATES)
    a = dataset.generate_train(spec)
    assert a == dataset._train_grouped() and len(a) > 1000


def test_heldout_and_dev_never_in_train() -> None:
    train = {e.text for e in load_examples("train")}
    held, dev = load_examples("heldout"), load_examples("dev")
    assert len(held) >= 150 and len(dev) >= 120
    assert not train & {e.text for e in held} and not train & {e.text for e in dev}
    assert len(load_examples("all")) == len(train) + len(held) + len(dev)


def test_dev_rows_keep_the_writers_text_normalised() -> None:
    """The blind set is written as people type (capitals, punctuation, apostrophes): the loader
    normalises it the way the models see every input, and validates its labels."""
    rows = dataset.hand_written(dataset.DEV)
    assert len(rows) >= 180
    raw = dataset._load_yaml(dataset.DEV)["examples"]
    assert any(any(c.isupper() for c in r[0]) for r in raw) and any("?" in r[0] for r in raw)
    assert all(e.text == dataset.normalise(e.text) for e in rows)
    with pytest.raises(ValueError, match="unknown split"):
        load_examples("test")


def test_every_act_value_and_politeness_class_is_covered() -> None:
    for split, minimum in (("train", 50), ("heldout", 5), ("dev", 4)):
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
        # normalised characters; noisy copies keep their typos on purpose (inference corrects them)
        assert e.text == dataset.normalise_chars(e.text) and e.text
        assert dataset.normalise(e.text) == dataset.normalise(dataset.normalise(e.text))
        for name, value in e.slots.items():
            assert ACT_SLOT.get(e.act) == name and value in SLOT_VALUES[name], e
        if e.act == "TurnRobot" and e.slots:
            assert e.slots["direction"] in ("left", "right")


def test_everyday_words_map_to_departments() -> None:
    texts = {(e.text, e.slots.get("room")) for e in load_examples("train") if e.act == "TakeToPlace"}
    for word, room in (("the shop", "retail"), ("the store", "retail"), ("the classroom", "education"),
                       ("the travel agency", "tourism"), ("the clinic", "healthcare"), ("holidays", "tourism"),
                       ("boutique", "retail"), ("the checkout", "retail"), ("the lecture hall", "education"),
                       ("the tourist info", "tourism"), ("pharmacy", "healthcare"), ("first aid", "healthcare")):
        assert (word, room) in texts, word
    surfaces = dataset.entity_surfaces()["room"]  # head words are Snips synonyms too
    assert "the pharmacy" in surfaces["healthcare"] and "boutique" in surfaces["retail"]
    tails = dataset._load_yaml(dataset.TEMPLATES)["room_compose"]["tails"]   # head + tail words
    assert any(e.text.endswith(f"the checkout {t}") for e in load_examples("train") for t in tails)


def test_could_and_would_you_are_polite() -> None:
    """scenario.md: *could/would you* and *please* inside a question soften a request (polite, 1);
    a plain *can you* question is neutral (0)."""
    exs = [e for e in load_examples("train") if e.act in ("TakeToPlace", "MoveRobot", "TurnRobot")]
    could = [e for e in exs if e.text.startswith(("could you ", "would you "))]
    can = [e for e in exs if e.text.startswith("can you ")
           and not any(w.startswith(("pl", "pel", "ple")) for w in e.text.split())]  # please, pls, typos
    assert len(could) > 100 and len(can) > 50
    assert all(e.politeness == 1 for e in could), [e for e in could if e.politeness != 1][:5]
    assert all(e.politeness == 0 for e in can), [e for e in can if e.politeness != 0][:5]


def test_noise_present_fillers_textspeak_typos() -> None:
    words = Counter(w for e in load_examples("train") for w in e.text.split())
    assert words["um"] and words["pls"] and words["u"]
    assert words["retial"] + words["reatil"] + words["retai"] + words["rtail"] + words["retaill"] > 0
    bare = {e.text for e in load_examples("train") if e.act == "TakeToPlace" and e.slots == {"room": "retail"}}
    typos = {t for t in bare if len(t.split()) == 1 and t != "retail" and len(set(t) ^ set("retail")) <= 1
             and abs(len(t) - 6) <= 1}
    assert len(typos) >= 1, "bare typo'd department words are trained as that department"


def test_gerund() -> None:
    assert dataset.gerund("take me to x") == "taking me to x"
    assert dataset.gerund("stop") == "stopping"
    assert dataset.gerund("go ahead") == "going ahead"
    assert dataset.gerund("dont move") == "not moving"
    assert dataset.gerund("be careful") == "being careful"


def test_no_training_or_hand_written_text_is_a_foreign_courtesy_phrase() -> None:
    """dialogue/nlu/phrases.py is inference only: the trained models (and the data hash) are the
    same with or without its table."""
    from dialogue.nlu.phrases import english
    for split in ("train", "heldout", "dev"):
        assert not [e.text for e in load_examples(split) if english(e.text)]


def test_the_generated_requests_keep_their_request_force() -> None:
    """understand() turns a TakeToPlace without request force into OutOfScope (dialogue/nlu/policy.py):
    the training data's own requests, typos and text-speak included, must nearly all keep it."""
    from dialogue.nlu.policy import default_config, has_request_force
    cfg = default_config()
    rows = [e.text for e in load_examples("train") if e.act == "TakeToPlace"]
    lost = [t for t in rows if not has_request_force(t, cfg)]
    assert len(lost) <= 0.01 * len(rows), lost[:20]
