"""The scenario dataset: labelled utterances for NLU (act + slots) and politeness.

Two sources, both reviewable YAML under data/nlu/:
* templates.yaml -> the *train* split, expanded deterministically by models/nlu/generator.py (one
  seeded random stream per template, fixed iteration order) from politeness wrappers x request
  phrases x everyday slot words, plus noisy copies (fillers, text-speak, typos), so the same file
  always yields the same examples and an edited template changes only its own.
* heldout.yaml -> the *heldout* split: hand-written natural utterances, not generated from the
  templates, never used by any training (NLU or politeness). A hand-written text that the
  generator also produces is in train, so it is left out of heldout: the split stays clean.
* dev_natural.yaml -> the *dev* split: a blind set written from scenario.md only by someone who
  never saw the templates (capitals, punctuation, fillers kept in the YAML; normalised here). Never
  trained on; like heldout, a text the generator also produces is left out.

Politeness: 1 polite, 0 neutral, -1 impolite, None where it does not apply (scenario.md).
"""
from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator

import yaml

from models.apostrophes import drop_apostrophes
from models.nlu.spelling import SPELLING, correct

DATA_DIR = Path(__file__).resolve().parents[2] / "data" / "nlu"
TEMPLATES = DATA_DIR / "templates.yaml"
HELDOUT = DATA_DIR / "heldout.yaml"
DEV = DATA_DIR / "dev_natural.yaml"

ACTS: tuple[str, ...] = ("Greeting", "Thanking", "Goodbye", "TakeToPlace", "MoveRobot", "TurnRobot",
                         "Accept", "Reject", "AbortRobot", "ListPlaces", "OutOfScope")
SLOT_VALUES: dict[str, tuple[str, ...]] = {
    "room": ("retail", "education", "tourism", "healthcare"),
    "direction": ("forward", "backward", "left", "right"),
}
MAX_WORDS = 40  # an utterance is cut here by both sources: longer turns are not requests to a guide
ACT_SLOT: dict[str, str] = {"TakeToPlace": "room", "MoveRobot": "direction", "TurnRobot": "direction"}
_VOWELS = set("aeiou")


@dataclass(frozen=True)
class Example:
    """One labelled utterance. `slots` maps slot name -> canonical value (e.g. room -> retail)."""
    text: str
    act: str
    slots: dict[str, str]
    politeness: int | None  # 1 polite, 0 neutral, -1 impolite, None n/a


@dataclass(frozen=True)
class Grouped:
    """An example with the template it came from, so cross-validation can hold out whole phrasings."""
    example: Example
    group: str


def normalise_chars(text: str) -> str:
    """Lower case, apostrophes dropped (models/apostrophes.py), other punctuation -> space, one space between words."""
    text = drop_apostrophes(text.lower())
    text = re.sub(r"[^\w\s]|_", " ", text)
    return " ".join(text.split())


@lru_cache(maxsize=4096)
def normalise(text: str) -> str:
    """The text form every model sees: `normalise_chars`, then room and direction words spelt
    right (models/nlu/spelling.py: "retial" -> "retail"). Training keeps its noisy copies' typos
    (the models stay robust where the speller cannot help); inference corrects them. Memoised
    (a pure function of the text): one chat turn normalises the same text ~14 times (the phrase
    table, Snips, the HRNN, politeness's MiniLM form, the policy), docs/speed.md part 7."""
    return correct(normalise_chars(text))


def gerund(vp: str) -> str:
    """'take me to x' -> 'taking me to x' (for 'would you mind ...'); simple English spelling rules."""
    words = vp.split()
    if words[0] == "dont":
        return "not " + gerund(" ".join(words[1:]))
    w = words[0]
    special = {"be": "being", "see": "seeing", "lie": "lying"}
    if w in special:
        g = special[w]
    elif w.endswith("e") and not w.endswith("ee") and len(w) > 2:
        g = w[:-1] + "ing"
    elif (len(w) <= 4 and len(w) >= 3 and w[-1] not in _VOWELS | set("wxy") and w[-2] in _VOWELS
          and w[-3] not in _VOWELS and w[0] not in _VOWELS):
        g = w + w[-1] + "ing"
    else:
        g = w + "ing"
    return " ".join([g] + words[1:])


def room_heads(spec: dict[str, Any], value: str) -> list[str]:
    """A department's head words alone and with "the" ("boutique", "the pharmacy"): bare answers,
    and Snips' entity synonyms (all composed words would make Snips' fit take minutes; a head
    inside "the checkout demo" is matched all the same)."""
    heads = (spec.get("room_compose") or {}).get("heads", {}).get(value, [])
    return list(dict.fromkeys(normalise(w) for h in heads for w in (h, f"the {h}")))


def composed_rooms(spec: dict[str, Any]) -> dict[str, list[str]]:
    """Room value -> words made from `room_compose`: every head alone, with "the", and with every
    tail ("boutique", "the pharmacy", "the checkout demo"), in a fixed order."""
    comp = spec.get("room_compose") or {}
    out: dict[str, list[str]] = {}
    for value, heads in (comp.get("heads") or {}).items():
        words: list[str] = []
        for h in heads:
            words += [h, f"the {h}"] + [f"the {h} {t}" for t in comp.get("tails", [])]
        out[value] = list(dict.fromkeys(normalise(w) for w in words))
    return out


def one_edit_typos(word: str) -> list[str]:
    """Swaps, drops and doubled letters inside a word (first and last letter kept), as `_typo`."""
    out = []
    for j in range(1, len(word) - 1):
        out += [word[:j] + word[j + 1] + word[j] + word[j + 2:], word[:j] + word[j + 1:],
                word[:j] + word[j] + word[j:]]
    return [w for w in dict.fromkeys(out) if w != word and " " not in w.strip()]


def _load_yaml(path: Path) -> Any:
    with path.open(encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def hand_written(path: Path) -> tuple[Example, ...]:
    """Rows [text, act, slots or null, politeness] of a hand-written YAML split, validated."""
    out = []
    for row in _load_yaml(path)["examples"]:
        text, act, slots, pol = row
        if not isinstance(text, str):  # YAML reads bare no/yes/on as booleans: quote them
            raise ValueError(f"{path.name}: text {text!r} is not a string; quote it")
        if act not in ACTS:
            raise ValueError(f"{path.name}: unknown act {act!r} in {text!r}")
        out.append(Example(normalise(str(text)), act, dict(slots or {}),
                           None if pol is None else int(pol)))
    return tuple(out)


@lru_cache(maxsize=4)
def _hand_split(path: Path, streams: str | None = None) -> tuple[Example, ...]:
    """Hand-written examples whose text the generator does not also produce (those are not held out:
    the deployed models should know "hello" and "stop"), so no held-out text is ever trained on."""
    train = {g.example.text for g in _train_grouped(streams)}
    return tuple(e for e in hand_written(path) if e.text not in train)


def generate_train(spec: dict[str, Any]) -> tuple[Grouped, ...]:
    """The train split of a templates spec: generated, empty and repeated texts dropped (the first
    label wins for a duplicate text)."""
    from models.nlu.generator import Generator  # it builds on this module's helpers
    seen: set[str] = set()
    out = []
    for g in Generator(spec).generate():
        t = g.example.text
        if not t or t in seen:
            continue
        seen.add(t)
        out.append(g)
    return tuple(out)


@lru_cache(maxsize=2)
def _train_grouped(streams: str | None = None) -> tuple[Grouped, ...]:
    """`streams`: templates.yaml's `random_streams` (None) or another mode ("single"), for a model
    that keeps the draw it was trained on (the politeness checkpoint, data/politeness/scenario.yaml)."""
    spec = _load_yaml(TEMPLATES)
    return generate_train(spec if streams is None else dict(spec, random_streams=streams))


def load_grouped(split: str = "train") -> list[Grouped]:
    """Train examples with their template group (for grouped cross-validation)."""
    if split != "train":
        raise ValueError("only the train split has template groups")
    return list(_train_grouped())


def load_examples(split: str = "train", streams: str | None = None) -> list[Example]:
    """Examples of one split: "train" (generated), "heldout" (hand-written), "dev" (blind,
    hand-written from scenario.md) or "all" (the three). `streams` overrides templates.yaml's
    `random_streams` (which draw of the train split, and so which hand-written texts leave theirs)."""
    if split == "train":
        return [g.example for g in _train_grouped(streams)]
    if split == "heldout":
        return list(_hand_split(HELDOUT, streams))
    if split == "dev":
        return list(_hand_split(DEV, streams))
    if split == "all":
        return load_examples("train", streams) + load_examples("heldout", streams) + load_examples("dev", streams)
    raise ValueError(f"unknown split {split!r}: use 'train', 'heldout', 'dev' or 'all'")


@lru_cache(maxsize=1)
def entity_surfaces() -> dict[str, dict[str, tuple[str, ...]]]:
    """Entity -> canonical value -> normalised surface words (with gerunds and fixed phrases), for
    Snips' entity synonyms. Entities: room (TakeToPlace), direction (MoveRobot), turn (TurnRobot)."""
    spec = _load_yaml(TEMPLATES)
    out: dict[str, dict[str, tuple[str, ...]]] = {}
    for entity in ("room", "direction", "turn"):
        values: dict[str, set[str]] = {}
        for value, surfaces in spec["entities"][entity].items():
            forms = {normalise(x) for x in surfaces} | set(room_heads(spec, value) if entity == "room" else [])
            if entity != "room":
                forms |= {gerund(x) for x in forms}
            values[value] = forms
        out[entity] = {v: tuple(sorted(f)) for v, f in values.items()}
    return out


ACT_ENTITY: dict[str, str] = {"TakeToPlace": "room", "MoveRobot": "direction", "TurnRobot": "turn"}


@lru_cache(maxsize=1)
def department_words() -> dict[str, frozenset[str]]:
    """Department -> the words that name only it ("clinic", "boutique"; not "the", "area")."""
    per = {v: {f.removeprefix("the ") for f in forms if len(f.removeprefix("the ").split()) == 1}
           for v, forms in entity_surfaces()["room"].items()}   # one-word names: "clinic", "shop"
    tails = {normalise(t) for t in (_load_yaml(TEMPLATES).get("room_compose") or {}).get("tails", [])}
    shared = {w for a in per for b in per if a < b for w in per[a] & per[b]}
    everyday = {"till", "course", "care"}   # "wait till", "of course", "i dont care"
    return {v: frozenset(ws - shared - tails - everyday) for v, ws in per.items()}


@lru_cache(maxsize=1)
def room_words() -> frozenset[str]:
    """Every word visitors use to name a department (entity words, heads and tails of
    room_compose): what is left of an utterance without them says what the visitor wants."""
    spec = _load_yaml(TEMPLATES)
    words = {w for forms in entity_surfaces()["room"].values() for f in forms for w in f.split()}
    words |= {w for t in (spec.get("room_compose") or {}).get("tails", []) for w in normalise(t).split()}
    return frozenset(words)


def data_hash(streams: str | None = None) -> str:
    """SHA-256 of the data the models are trained and measured on (every generated train row, the
    hand-written splits, the Snips entity words, the speller's table), recorded in the checkpoint
    manifest: a change of code that leaves the data as it was keeps the hash."""
    h = hashlib.sha256()
    rows = [(g.group, e.text, e.act, sorted(e.slots.items()), e.politeness)
            for g in _train_grouped(streams) for e in [g.example]]
    hand = [(e.text, e.act, sorted(e.slots.items()), e.politeness) for p in (HELDOUT, DEV) for e in hand_written(p)]
    h.update(repr((rows, hand, entity_surfaces())).encode())
    h.update(SPELLING.read_bytes())
    return h.hexdigest()


if __name__ == "__main__":
    from collections import Counter
    for split in ("train", "heldout", "dev"):
        exs = load_examples(split)
        print(split, len(exs), dict(Counter(e.act for e in exs)),
              dict(Counter(e.politeness for e in exs)))
