"""Heard audio -> session turns, the same for every source (files, the computer's microphone,
the robot's microphone, the web page's push-to-talk):

1. recognise (the configured engine); nothing above the silence level -> ignored, logged;
2. "stop" first: a short transcript with a stop word is a stop turn at once (the flow sends
   POST /motion/stop before anything else of the turn), also mid-navigation;
3. the robot must not hear itself: audio heard while the robot was speaking is only checked for
   "stop", and a transcript that repeats the robot's recent words is dropped;
4. unsure (the recogniser's confidence × the NLU's on the transcript below `min_confidence`)
   -> the robot asks the visitor to repeat, unless the second opinion agreed on an act that only
   makes the robot talk or stop (dialogue/asr/unsure.py);
5. otherwise an ordinary turn whose record says `"input": "heard"` with the recogniser's account.
"""
from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from dialogue.asr.audio import RATE, rms_dbfs, to_wav
from dialogue.asr.recognizer import Recognizer, default_recognizer


def word_overlap(a: str, b: str) -> float:
    """Share of a's words that are in b (0 for an empty a)."""
    wa = re.findall(r"[a-z']+", a.lower())
    wb = set(re.findall(r"[a-z']+", b.lower()))
    return sum(w in wb for w in wa) / len(wa) if wa else 0.0


class Hearing:
    """Feeds a `Session` with what was heard; `hear()` returns the record it produced."""

    def __init__(self, session: Any, recognizer: Recognizer | None = None,
                 keep_audio: Path | str | None = None) -> None:
        self.session = session
        self.rec = recognizer or default_recognizer()
        echo = self.rec.config.get("echo") or {}
        self.similarity = float(echo.get("similarity", 0.6))
        self.keep_audio = Path(keep_audio) if keep_audio else None
        if self.keep_audio:
            self.keep_audio.mkdir(parents=True, exist_ok=True)
        self._count = 0
        self._understood: dict[str, dict[str, Any] | None] = {}     # text -> the NLU's result

    def recognise(self, pcm: np.ndarray) -> dict[str, Any]:
        """The recogniser on one utterance, with this session's NLU as the judge of its second
        opinion (data/asr.yaml `second_opinion`)."""
        return self.rec.transcribe(pcm, judge=self._judge)

    def _understand(self, text: str) -> dict[str, Any] | None:
        """The session's NLU on a transcript, kept until this utterance is done: the second
        opinion's judge and the ask-again rule read the same result, and the turn reuses it."""
        if text not in self._understood:
            nlu = getattr(self.session, "nlu", None)
            if len(self._understood) >= 16:       # the n-best choice reads up to 11
                self._understood.pop(next(iter(self._understood)))
            self._understood[text] = nlu(text) if callable(nlu) else None
        return self._understood[text]

    def _judge(self, text: str) -> dict[str, Any] | None:
        if self.rec.nlu_weight <= 0 or not callable(getattr(self.session, "nlu", None)):
            return None
        return self._understand(str(text).strip())

    def hear(self, pcm: np.ndarray, source: str, file: str | None = None,
             speech_end: float | None = None, robot_said: list[str] | None = None,
             extra: dict[str, Any] | None = None, recognised: dict[str, Any] | None = None) -> dict[str, Any]:
        """One utterance (int16 mono 16 kHz). `speech_end`: time.monotonic() when it ended (for
        the end-of-speech -> robot-command timing); `robot_said`: what the robot was saying
        while it was heard (empty or None: the robot was quiet); `recognised`: a transcript
        made already (the robot's own word spotting), used instead of this recogniser's."""
        robot_speaking = bool(robot_said)
        speech_end = time.monotonic() if speech_end is None else speech_end
        res = recognised if recognised is not None else self.recognise(pcm)
        self._count += 1
        heard = {"source": source, "text": res["text"], "confidence": res["confidence"],
                 "alternatives": res["alternatives"], "audio_s": round(len(pcm) / RATE, 3),
                 "level_dbfs": round(rms_dbfs(pcm), 1) if len(pcm) else None, "asr_ms": res["ms"],
                 "engine": res.get("engine", self.rec.engine_name), "path": res.get("path", "full"),
                 **({"stages_ms": res["stages_ms"]} if res.get("stages_ms") else {}),
                 **({"speculated": True} if res.get("speculated") else {}),
                 **({"first": res["first"]} if res.get("first") else {}), **(extra or {})}
        if file:
            heard["file"] = file
        if self.keep_audio is not None:
            path = self.keep_audio / f"heard-{int(time.time())}-{self._count:04d}.wav"
            path.write_bytes(to_wav(pcm))
            heard["audio_file"] = str(path)
        text = res["text"]
        if self.rec.is_stop_text(text) and not (robot_speaking and self._sounds_like_stop(robot_said)):
            record = self.session.turn("stop", heard=self._timed(heard, speech_end))
        elif not text:
            record = self._ignored(heard, "no speech heard", speech_end)
        elif robot_speaking:
            record = self._ignored({**heard, "robot_said": list(robot_said or [])},
                                   "the robot was speaking (only 'stop' is listened for)", speech_end)
        elif self._is_own_voice(text):
            record = self._ignored(heard, "the robot's own words", speech_end)
        else:
            text = self._choose(heard, text, res["alternatives"])
            unsure, understood = self._unsure(heard, text, res["confidence"])
            if unsure:
                record = self.session.ask_repeat(self._timed(heard, speech_end))
            else:       # the NLU result the joint confidence came from: not computed twice
                record = self.session.turn(text, heard=self._timed(heard, speech_end), nlu=understood)
        heard["end_to_done_ms"] = round((time.monotonic() - speech_end) * 1000.0, 1)
        self._understood.clear()        # the NLU may read the dialogue's state: per utterance only
        return record

    def _choose(self, heard: dict[str, Any], text: str, alternatives: list[str]) -> str:
        """The n-best hypothesis the session's NLU is surest of, when it is unsure of the best
        (data/asr.yaml `nbest`, dialogue/asr/nbest.py); the recogniser's best is kept in the
        record as `nbest_from`."""
        if self._judge(text) is None:
            return text
        chosen, _ = self.rec.nbest.choose(text, list(alternatives or []), self._judge)
        if chosen != text:
            heard["nbest_from"], heard["text"] = text, chosen
        return chosen

    def _unsure(self, heard: dict[str, Any], text: str,
                confidence: float) -> tuple[bool, dict[str, Any] | None]:
        """Below `min_confidence` by the joint confidence (recogniser × the session's NLU,
        data/asr.yaml) and not settled by the ask rule (dialogue/asr/unsure.py); the joint
        confidence and the rule's reason go into the heard record; also the
        NLU result it used (None when the NLU was not asked), for the turn to reuse."""
        understood = nlu_conf = None
        if self.rec.nlu_weight > 0 and callable(getattr(self.session, "nlu", None)):
            understood = self._understand(str(text).strip())
            nlu_conf = (understood or {}).get("confidence")
            heard["nlu_confidence"] = nlu_conf
        heard["joint_confidence"] = joint = self.rec.joint_confidence(confidence, nlu_conf)
        why = self.rec.ask_rule.why(joint, (understood or {}).get("act"), text, heard.get("first"))
        if why:
            heard["asked_because"] = why
        elif joint < self.rec.min_confidence:   # unsure, but two recognisers agree on a harmless act
            heard["acted_unsure"] = True
        return why is not None, understood

    @staticmethod
    def _timed(heard: dict[str, Any], speech_end: float) -> dict[str, Any]:
        heard["end_to_turn_ms"] = round((time.monotonic() - speech_end) * 1000.0, 1)
        return heard

    def _ignored(self, heard: dict[str, Any], why: str, speech_end: float) -> dict[str, Any]:
        record = {"type": "heard", "ignored": why, "heard": self._timed(heard, speech_end)}
        self.session.note(record)
        return record

    def _recent_robot_words(self) -> Iterable[str]:
        return list(getattr(self.session, "said", []) or [])

    def _sounds_like_stop(self, texts: list[str] | None) -> bool:
        """What the robot was saying sounds like a stop ("Stopped.", "I am stopping"): a stop
        heard over it is taken for its own voice (the robot has just stopped anyway)."""
        stems = "|".join(re.escape(w[:4]) for w in self.rec.stop_words)
        return any(re.search(rf"\b({stems})", t.lower()) for t in texts or [])

    def _is_own_voice(self, text: str) -> bool:
        if len(text.split()) < 3:
            return False
        # both ways: the visitor reusing some of the robot's words ("take me to ...") is not an echo
        return any(min(word_overlap(text, said), word_overlap(said, text)) >= self.similarity
                   for said in self._recent_robot_words())
