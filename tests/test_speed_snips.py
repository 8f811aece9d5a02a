"""Snips' parse-time memoisation (dialogue/nlu/snips_speed.py) against the same loaded engine with
every patch undone: the same intent probabilities (exactly) and slots on held-out, dev and odd
texts. The memos are pure-function caches; this is what makes "exact" a checked claim."""
from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import pytest

from dialogue.nlu import CHECKPOINT_DIR


@contextmanager
def stock(engine) -> Iterator[None]:
    """The engine's lookup parser with snips_speed's patches removed for the duration."""
    from snips_nlu.intent_parser import lookup_intent_parser as lip
    from snips_nlu.intent_parser.lookup_intent_parser import LookupIntentParser
    saved = (lip.normalize, lip.tokenize_light)
    parsers = [p for p in engine.intent_parsers if isinstance(p, LookupIntentParser)]
    patched = [{k: p.__dict__.pop(k) for k in ("_get_intent_stop_words", "_preprocess_text")} for p in parsers]
    lip.normalize, lip.tokenize_light = lip.normalize.__wrapped__, lip.tokenize_light.uncached
    try:
        yield
    finally:
        lip.normalize, lip.tokenize_light = saved
        for p, attrs in zip(parsers, patched):
            p.__dict__.update(attrs)


def test_memoised_parse_equals_the_unpatched_engine() -> None:
    from dialogue.nlu.snips_engine import SnipsNLU
    from models.nlu.dataset import load_examples
    if not (CHECKPOINT_DIR / "snips_engine").exists():
        pytest.skip("no committed Snips engine")
    nlu = SnipsNLU.load(CHECKPOINT_DIR / "snips_engine", fast=True)
    texts = list(dict.fromkeys(e.text for e in load_examples("heldout") + load_examples("dev")))
    texts += ["take me to the the shop shop", "where is tourism and the lab", "robotics robotics", "x" * 300, "?"]
    with stock(nlu.engine):
        want = [nlu.parse(t) for t in texts]
    got = [nlu.parse(t) for t in texts]
    again = [nlu.parse(t) for t in texts]  # now from the memos
    for t, w, g, a in zip(texts, want, got, again):
        assert (g.act, g.slots, g.probs) == (w.act, w.slots, w.probs) == (a.act, a.slots, a.probs), t
    assert sum(1 for w in want if w.slots) > 50  # the slot path (get_slots) was exercised too
