"""Text normalisation shared by the RNN, the strategies and the baselines.

One tokenizer for everything so the vocabulary, the regex cues and the bag-of-words see the
same tokens; it never fails (control characters, emoji and other scripts become `<sym>`)."""
from __future__ import annotations

import re
import unicodedata
from functools import lru_cache

from models.apostrophes import drop_apostrophes

MAX_CHARS = 2000  # longer input is cut: a spoken request is never this long
_TOKEN = re.compile(r"<url>|[a-z]+|[0-9]+|[?!.,;:]|[^\sa-z0-9]")
_SENT_SPLIT = re.compile(r"(?<=[.!?])\s+|\n+")
# Text-speak as visitors type it, mapped to the full words so that n-grams, strategies and the
# RNN treat "can u ... pls" like "can you ... please" (only unambiguous forms: "r", "ya", "id"
# are real words or too ambiguous to map).
TEXT_SPEAK: dict[str, tuple[str, ...]] = {
    "u": ("you",), "ur": ("your",), "yu": ("you",),
    "pls": ("please",), "plz": ("please",), "plez": ("please",), "plse": ("please",),
    "pleas": ("please",), "plss": ("please",), "pleeease": ("please",), "pleease": ("please",),
    "thx": ("thanks",), "thanx": ("thanks",), "thnx": ("thanks",), "tnx": ("thanks",),
    "thks": ("thanks",), "ty": ("thank", "you"), "tyvm": ("thank", "you"), "thankyou": ("thank", "you"),
    "thanku": ("thank", "you"), "plzz": ("please",),
}


def clean(text: object) -> str:
    """A printable, bounded string for any input (None, bytes, huge strings...)."""
    if text is None:
        return ""
    if isinstance(text, bytes):
        text = text.decode("utf-8", errors="replace")
    text = str(text)[:MAX_CHARS]
    # the checks first (C speed): a turn cleans its text ~10 times, almost always printable NFKC text
    if not unicodedata.is_normalized("NFKC", text):
        text = unicodedata.normalize("NFKC", text)
    if "\u2019" in text or "\u2018" in text:
        text = text.replace("\u2019", "'").replace("\u2018", "'")
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() or ch in "\n\t" else " " for ch in text)


def nlu_words(text: str) -> str:
    """The text the NLU's HRNN gives MiniLM (dialogue.nlu.rnn.encoder_text: the NLU normaliser's
    words, cut to its MAX_WORDS; "<empty>" when none). A head whose manifest says
    `head_emb_text: nlu_words` reads MiniLM on this form, so in a chat turn the NLU and politeness
    share ONE MiniLM row (the encoder's cache is keyed by word pieces) instead of a padded pair:
    docs/speed.md, part 5. tests/test_speed_paths.py checks the two forms stay equal."""
    from models.nlu.dataset import MAX_WORDS, normalise
    return " ".join(normalise(text[:NLU_MAX_CHARS]).split()[:MAX_WORDS]) or "<empty>"


NLU_MAX_CHARS = 1000  # dialogue.nlu.snips_engine.MAX_CHARS (the NLU cuts there before normalising)


def tokenize(text: object) -> list[str]:
    """Lower-case word tokens, apostrophes dropped ("I'd" -> "id", as the NLU texts are written:
    models/apostrophes.py), text-speak spelt out (TEXT_SPEAK); punctuation kept (it carries
    politeness: '?' vs '!'). A str's tokens are memoised: a chat turn tokenises its text five times
    (the BiGRU's vocabulary, the strategies, their sentences, the head's n-grams, the sentiment)."""
    return list(_tokens(text)) if isinstance(text, str) else _tokenize(text)


@lru_cache(maxsize=4096)
def _tokens(text: str) -> tuple[str, ...]:
    return tuple(_tokenize(text))


def _tokenize(text: object) -> list[str]:
    out: list[str] = []
    for t in _TOKEN.findall(drop_apostrophes(clean(text).lower())):
        if not t.isascii():
            out.append("<sym>")
        else:
            out.extend(TEXT_SPEAK.get(t, (t,)))
    return out


def sentences(text: object) -> list[list[str]]:
    """Tokenised sentences (for the sentence-initial strategies)."""
    out = [tokenize(s) for s in _SENT_SPLIT.split(clean(text))]
    return [s for s in out if s]
