"""When an unsure transcript is still acted on ("unsure means ask", data/asr.yaml `unsure`).

Below `min_confidence` (the recogniser's confidence × the NLU's) the robot asks the visitor to say
it again. On dev (round 8, docs/speech.md) three in four of those asked-again utterances had been
understood right, and the recogniser's confidence, not the NLU's, was what fell short. So an
unsure reading is acted on when there is other evidence that it is right and a wrong one costs
no more than asking again:

* the second opinion (whisper base) heard the clip again and the NLU made the same act of both
  transcripts (two recognisers rarely mishear into the same act), and
* the act only makes the robot talk or stop (`acts`: a greeting, thanks, a goodbye, the list of
  places, a stop) — never a navigation or motion command, an accept or a reject, which stay
  "unsure means ask";
* where OutOfScope is among `acts` (not shipped: it added a wrong reply on dev in babble), an
  out-of-scope reading is only answered when it does not sound like a misheard request (no
  department named, no navigation cue of the NLU's policy, none of `request_words` such as
  "can you"): "can you like this lift" may be "can you face left".
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class AskRule:
    """Decides whether an utterance is asked again (`ask`) and says why (`why`)."""

    min_confidence: float = 0.25
    acts: frozenset[str] = frozenset()
    request_words: tuple[str, ...] = ()

    @classmethod
    def from_config(cls, config: dict[str, Any]) -> "AskRule":
        cfg = config.get("unsure") or {}
        if not isinstance(cfg, dict):
            raise ValueError("unsure: expected a mapping with `acts` and `request_words`")
        acts, words = cfg.get("acts") or [], cfg.get("request_words") or []
        if not isinstance(acts, list) or not isinstance(words, list):
            raise ValueError("unsure.acts and unsure.request_words: expected lists")
        return cls(float(config.get("min_confidence", 0.45)), frozenset(map(str, acts)),
                   tuple(str(w).lower() for w in words))

    def why(self, joint: float, act: str | None, text: str, first: dict[str, Any] | None) -> str | None:
        """None: act on it; else the reason the visitor is asked again."""
        if joint >= self.min_confidence:
            return None
        if not (first or {}).get("agreed"):
            return "unsure, and no second recogniser agreed on the act"
        if act not in self.acts:
            return f"unsure, and {act} is acted on only when sure"
        if act == "OutOfScope" and self.maybe_request(text):
            return "unsure, and out of scope may be a misheard request"
        return None

    def ask(self, joint: float, act: str | None, text: str, first: dict[str, Any] | None) -> bool:
        return self.why(joint, act, text, first) is not None

    def maybe_request(self, text: str) -> bool:
        """The transcript names a department, has a navigation cue or a request word."""
        from dialogue.nlu.policy import default_config, named_rooms
        from models.nlu.dataset import normalise_chars
        norm = f" {' '.join(re.findall(r'[a-z0-9]+', normalise_chars(text)))} "
        cues = (*default_config().request_cues, *self.request_words)
        return bool(named_rooms(norm.strip())) or any(f" {c} " in norm for c in cues)
