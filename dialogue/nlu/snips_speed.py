"""Exact speed-ups for parsing with a loaded Snips engine (docs/speed.md): memoisation only, the
parse results are unchanged (tests/test_speed_paths.py compares them with the stock engine).

Why: profiling `SnipsNLUEngine.parse` on the held-out split showed half of its time in the
lookup intent parser re-cleaning the SAME text for every entity combination and intent (~25
`_preprocess_text` calls and ~180 `normalize` FFI calls an utterance), each time also
rebuilding the intent's stop-word set. All three are pure functions of their arguments once
the engine is fitted, so they are cached (bounded: arbitrary visitor input must not grow them
without limit)."""
from __future__ import annotations

import threading
from functools import lru_cache
from typing import Any

_lock = threading.Lock()
_normalize_patched = False
MAX_TEXTS = 4096


def _patch_normalize() -> None:
    """The lookup parser's `normalize` and `tokenize_light` (pure FFI string functions) through
    LRU caches. `_preprocess_text(text, intent)` tokenises the same text once per intent (only the
    stop words differ by intent): ~11 FFI tokenisations a fresh turn, ~3 distinct texts."""
    global _normalize_patched
    with _lock:
        if _normalize_patched:
            return
        from snips_nlu.intent_parser import lookup_intent_parser as lip
        lip.normalize = lru_cache(maxsize=50_000)(lip.normalize)
        lip.tokenize_light = _tuple_cache(lip.tokenize_light)
        _normalize_patched = True


def _tuple_cache(tokenize_light: Any) -> Any:
    """tokenize_light(string, language) memoised; a tuple, so no caller can change a cached value
    (the lookup parser only iterates and joins it)."""
    @lru_cache(maxsize=MAX_TEXTS)
    def cached(string: str, language: str) -> tuple[str, ...]:
        return tuple(tokenize_light(string, language))
    cached.uncached = tokenize_light  # type: ignore[attr-defined]
    return cached


def _patch_lookup(parser: Any) -> None:
    if getattr(parser, "_polinav_fast", False):
        return
    stop_cache: dict[str, frozenset] = {}
    text_cache: dict[tuple[str, str], str] = {}
    get_stop = parser._get_intent_stop_words
    preprocess = parser._preprocess_text

    def stop_words(intent: str) -> frozenset:
        hit = stop_cache.get(intent)
        if hit is None:
            hit = stop_cache[intent] = frozenset(get_stop(intent))
        return hit

    def preprocess_text(txt: str, intent: str) -> str:
        key = (txt, intent)
        hit = text_cache.get(key)
        if hit is None:
            hit = preprocess(txt, intent)
            if len(text_cache) >= MAX_TEXTS:
                text_cache.clear()
            text_cache[key] = hit
        return hit

    parser._get_intent_stop_words = stop_words
    parser._preprocess_text = preprocess_text
    parser._polinav_fast = True


def apply(engine: Any) -> Any:
    """Patch a fitted/loaded SnipsNLUEngine in place (idempotent); returns it."""
    from snips_nlu.intent_parser.lookup_intent_parser import LookupIntentParser
    _patch_normalize()
    for parser in getattr(engine, "intent_parsers", []):
        if isinstance(parser, LookupIntentParser):
            _patch_lookup(parser)
    return engine
