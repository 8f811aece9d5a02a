"""The recogniser the dialogue uses: the engine named in data/asr.yaml (loaded once, lazily),
a level gate in front of it (silence is not sent to a model that would hallucinate words), the
domain post-correction after it, and the "stop" keyword path beside it.
"""
from __future__ import annotations

import re
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from dialogue.asr.audio import RATE, rms_dbfs
from dialogue.asr.engines import ENGINES, Engine, Hypothesis, words_only
from dialogue.asr.nbest import NBestChoice
from dialogue.asr.unsure import AskRule

DATA = Path(__file__).resolve().parents[2] / "data"
CONFIG = DATA / "asr.yaml"
CORRECTIONS = DATA / "asr_corrections.yaml"
SILENCE_DBFS = -55.0        # quieter than this is no speech (espeak-ng speech is ~ -20 dBFS)


def load_config(path: Path = CONFIG) -> dict[str, Any]:
    return yaml.safe_load(path.read_text()) or {}


def load_preferences(path: Path = CORRECTIONS) -> list[tuple[str, str]]:
    """`prefer:` pairs of data/asr_corrections.yaml: (plain, polite) phrasings that the n-best
    rescoring may swap when the beam holds both (whisper_ct2.py)."""
    raw = (yaml.safe_load(path.read_text()) or {}).get("prefer") or [] if path.exists() else []
    return [(re.escape(str(a)), str(b)) for a, b in raw]


@dataclass
class Corrector:
    """Phrase -> phrase rewrites of frequent, unambiguous mishearings of the scenario's words
    (data/asr_corrections.yaml), applied on word boundaries, longest phrase first."""

    rules: list[tuple[re.Pattern[str], str]] = field(default_factory=list)

    @classmethod
    def load(cls, path: Path = CORRECTIONS) -> "Corrector":
        raw = (yaml.safe_load(path.read_text()) or {}).get("corrections") or {} if path.exists() else {}
        pairs = sorted(((str(k), str(v)) for k, v in raw.items()), key=lambda kv: -len(kv[0]))
        return cls([(re.compile(rf"\b{re.escape(k)}\b"), v) for k, v in pairs])

    def __call__(self, text: str) -> str:
        for pattern, repl in self.rules:
            text = pattern.sub(repl, text)
        return re.sub(r"\s+", " ", text).strip()


class StopSpotter:
    """pocketsphinx key-phrase spotting of "stop": ~20-40 ms per utterance, so a stop is sent
    before the full recogniser has even started."""

    def __init__(self, cfg: dict[str, Any]) -> None:
        self.cfg = cfg
        self._decoder: Any = None
        self._lock = threading.Lock()

    def _load(self) -> Any:
        from pocketsphinx import Decoder
        return Decoder(samprate=RATE, keyphrase=str(self.cfg.get("keyphrase", "stop")),
                       kws_threshold=float(self.cfg.get("threshold", 1e-20)), loglevel="FATAL")

    def load(self) -> None:
        with self._lock:
            if self._decoder is None and self.cfg.get("enabled", True):
                self._decoder = self._load()

    def __call__(self, pcm: np.ndarray) -> bool:
        if not self.cfg.get("enabled", True) or len(pcm) == 0:
            return False
        self.load()
        with self._lock:
            d = self._decoder
            d.start_utt()
            d.process_raw(pcm.astype(np.int16).tobytes(), full_utt=True)
            d.end_utt()
            return d.hyp() is not None


def looped(text: str, times: int = 3) -> bool:
    """A decoder loop: the transcript is one phrase said `times` times or more ("turn right turn
    right turn right ...", what whisper base makes of noise after the scenario prompt)."""
    words = text.split()
    for n in range(1, len(words) // times + 1):
        if all(w == words[i % n] for i, w in enumerate(words)) and len(words) >= times * n:
            return True
    return False


Judge = Callable[[str], "dict[str, Any] | None"]      # transcript -> the NLU's {"act", "confidence", ...}


class Recognizer:
    """`transcribe(pcm16_mono_16k) -> {"text", "confidence", "alternatives", "ms"}`."""

    def __init__(self, config: dict[str, Any] | None = None, engine: str | None = None,
                 **engine_options: Any) -> None:
        self.config = config if config is not None else load_config()
        self.engine_name = engine or str(self.config.get("engine", "whisper"))
        if self.engine_name not in ENGINES:
            raise ValueError(f"unknown ASR engine {self.engine_name!r}; known: {sorted(ENGINES)}")
        options = dict((self.config.get("engines") or {}).get(self.engine_name) or {}) | engine_options
        self.correct = bool(options.pop("correct", True))
        self.engine: Engine = ENGINES[self.engine_name](**options)
        self.corrector = Corrector.load() if self.correct else Corrector()
        self.stop = StopSpotter(self.config.get("stop") or {})
        self.stop_words = set((self.config.get("stop") or {}).get("words") or ["stop"])
        self.quick = dict((self.config.get("stop") or {}).get("quick") or {})
        self.bare_stop = bool(self.quick.get("bare_check", True))
        self.bare_max_words = int(self.quick.get("bare_check_max_words", 0))
        self.stop_like = set(map(str, self.quick.get("like_words") or []))
        self.min_confidence = float(self.config.get("min_confidence", 0.45))
        self.ask_rule = AskRule.from_config(self.config)
        self.nbest = NBestChoice.from_config(self.config)
        self.nlu_weight = float(self.config.get("nlu_confidence_weight", 0.0))
        self.max_audio_s = float(self.config.get("max_audio_s", 30))
        self.second, self.second_below = self._second_opinion(options)
        self.load_s: float | None = None

    def _second_opinion(self, first: dict[str, Any]) -> tuple[Engine | None, float]:
        """`second_opinion` of data/asr.yaml: a larger whisper that hears a clip again when the
        first transcript's joint confidence is below `below` (docs/speech.md: on the dev
        renderings tiny.en then base beat either alone). Its options: the first engine's, with
        `options` over them (e.g. `model: base`)."""
        cfg = dict(self.config.get("second_opinion") or {})
        if not cfg.get("enabled", False):
            return None, 0.0
        name = str(cfg.get("engine", self.engine_name))
        if name not in ENGINES:
            raise ValueError(f"second_opinion.engine: unknown ASR engine {name!r}; known: {sorted(ENGINES)}")
        base = dict((self.config.get("engines") or {}).get(name) or {}) if name != self.engine_name else dict(first)
        options = {**base, **dict(cfg.get("options") or {})}
        options.pop("correct", None)
        return ENGINES[name](**options), float(cfg.get("below", self.min_confidence))

    def load(self) -> float:
        """Load the engine and the stop spotter now (seconds taken); else the first call does."""
        t0 = time.perf_counter()
        self.engine.load()
        if self.second is not None:
            self.second.load()
        self.stop.load()
        self.load_s = time.perf_counter() - t0
        return self.load_s

    def transcribe(self, pcm: np.ndarray, judge: Judge | None = None) -> dict[str, Any]:
        """`judge(text)`: the NLU's result on a transcript (its "act" and "confidence"), which the
        second opinion needs (without a judge, e.g. `python -m dialogue.asr`, there is none)."""
        t0 = time.perf_counter()
        pcm = np.asarray(pcm, np.int16)[: int(self.max_audio_s * RATE)]
        path, quick_stages = "full", {}
        if len(pcm) < RATE // 10 or rms_dbfs(pcm) < SILENCE_DBFS:
            hyp, path = Hypothesis("", 0.0), "silence"
        else:
            t_quick, cpu_quick = time.perf_counter(), time.process_time()
            quick = self._quick_pass(pcm)
            if quick is not None and self.is_stop_text(quick.text):
                hyp, path = quick, "quick"
            elif quick is None:
                hyp = self.engine.transcribe(pcm)
            else:       # a short clip, not a stop by the quick pass: the full pass checks again
                quick_stages = {"quick pass": round((time.perf_counter() - t_quick) * 1000.0, 1),
                                "quick pass cpu": round((time.process_time() - cpu_quick) * 1000.0, 1)}
                hyp = self.engine.transcribe(pcm, stop_check=self.is_stop_text if self.bare_stop else None,
                                             bare_max_words=self.bare_max_words)
                path = "bare" if hyp.source == "bare" else path
        text = self.corrector(hyp.text) if hyp.text else ""
        first = None
        understood = judge(text) if judge is not None and path == "full" and text else None
        if path == "full" and judge is not None and not self._stop_like(text, pcm) and \
                self._needs_second(text, hyp.confidence, understood):
            joint = self.joint_confidence(hyp.confidence, (understood or {}).get("confidence"))
            first = {"text": text, "confidence": hyp.confidence, "act": (understood or {}).get("act")}
            hyp = self._second(pcm, hyp)
            if hyp.source != "second":  # the second heard nothing usable: the first stands
                first = None
            else:
                path, text = "second", self.corrector(hyp.text)
                first["agreed"] = self._agreed(first, judge(text) if text else None)
                if not first["agreed"]:     # the two disagree on what the visitor wants: stay as unsure
                    hyp.confidence = min(hyp.confidence, joint)     # joint <= this x the NLU's: below
        heard_as = None
        if path in ("full", "second") and self._stop_like(text, pcm):
            heard_as, text, path = text, "stop", "stop-like"
        alternatives: list[str] = [heard_as] if heard_as else []
        for a in map(self.corrector, hyp.alternatives):    # corrected variants may coincide
            if a and a != text and a not in alternatives:
                alternatives.append(a)
        return {"text": text, "confidence": hyp.confidence, "alternatives": alternatives,
                "ms": round((time.perf_counter() - t0) * 1000.0, 1), "path": path,
                "stages_ms": {**quick_stages, **hyp.stages_ms}, **({"first": first} if first else {})}

    def _stop_like(self, text: str, pcm: np.ndarray) -> bool:
        """`stop.quick.like_words`: a clip short enough for the quick stop pass whose transcript
        is at most four words with one of these ("lets start", "on top of mine") is a stop whose
        /s/ or vowel the noise masked (the prompt pulls it towards a request): acted on as one."""
        words = words_only(text).split()
        return bool(self.stop_like) and 0 < len(words) <= 4 and bool(set(words) & self.stop_like) and \
            len(pcm) <= float(self.quick.get("max_audio_s", 1.6)) * RATE

    def _needs_second(self, text: str, confidence: float, understood: dict[str, Any] | None) -> bool:
        """A second opinion for a transcript the session would ask again about (never for a
        stop: that is acted on at once, and never for no speech)."""
        if self.second is None or not text or self.is_stop_text(text):
            return False
        return self.joint_confidence(confidence, (understood or {}).get("confidence")) < self.second_below

    @staticmethod
    def _agreed(first: dict[str, Any], understood: dict[str, Any] | None) -> bool:
        """The second transcript is acted on only when the NLU makes the same act of both: whisper
        base is sure of what it hallucinates in noise ("turn right turn right ..." for "are you
        single lol": docs/speech.md); tiny.en and base rarely hallucinate the same act."""
        return understood is not None and understood.get("act") == first.get("act")

    def _second(self, pcm: np.ndarray, first: Hypothesis) -> Hypothesis:
        """The second engine's transcript (the first's alternatives after its own; source
        "second"), or the first again when the second heard nothing or looped; the first's
        stages are kept, the second's prefixed "second "."""
        t, cpu = time.perf_counter(), time.process_time()
        hyp = self.second.transcribe(pcm)
        if looped(hyp.text):        # base repeats the prompt's "turn right" into noise: no answer
            hyp = Hypothesis("", 0.0, stages_ms=hyp.stages_ms)
        stages = {**first.stages_ms, **{f"second {k}": v for k, v in hyp.stages_ms.items()},
                  "second": round((time.perf_counter() - t) * 1000.0, 1),
                  "second cpu": round((time.process_time() - cpu) * 1000.0, 1)}
        if not hyp.text:
            return Hypothesis(first.text, first.confidence, first.alternatives, stages, first.source)
        alts = [a for a in [*hyp.alternatives, first.text, *first.alternatives] if a != hyp.text]
        return Hypothesis(hyp.text, hyp.confidence, list(dict.fromkeys(alts)), stages, "second")

    def _quick_pass(self, pcm: np.ndarray) -> Hypothesis | None:
        """The fast "stop" path: a short clip goes first through the engine's cheap pass (a
        short encoder window, greedy, a few tokens); when that is a stop, it is the answer and
        the full recognition is skipped. None: the pass did not run (off, no such pass in this
        engine, or a clip too long for it)."""
        quick = getattr(self.engine, "quick", None)
        if quick is None or not self.quick.get("enabled", False) or \
                len(pcm) > float(self.quick.get("max_audio_s", 1.6)) * RATE:
            return None
        return quick(pcm, float(self.quick.get("window_s", 3.0)))

    def joint_confidence(self, confidence: float, nlu_confidence: float | None) -> float:
        """What "unsure means ask" compares with `min_confidence`: the recogniser's confidence ×
        the NLU's confidence in what it made of the transcript ^ `nlu_confidence_weight` (0: the
        recogniser's alone). A clear transcript the NLU cannot place is as unsure as a mumble."""
        if self.nlu_weight <= 0 or nlu_confidence is None:
            return float(confidence)
        return round(float(confidence) * max(0.0, min(1.0, float(nlu_confidence))) ** self.nlu_weight, 4)

    def is_stop_text(self, text: str) -> bool:
        """A transcript that is a stop command by itself ("stop", "stop please", "halt now")."""
        words = words_only(text).split()
        return 0 < len(words) <= 4 and bool(set(words) & self.stop_words)

    def spot_stop(self, pcm: np.ndarray) -> tuple[bool, float]:
        """The keyword path: (heard "stop", ms)."""
        t0 = time.perf_counter()
        pcm = np.asarray(pcm, np.int16)[: int(self.max_audio_s * RATE)]
        hit = rms_dbfs(pcm) >= SILENCE_DBFS and self.stop(pcm)
        return hit, round((time.perf_counter() - t0) * 1000.0, 1)


_DEFAULT: Recognizer | None = None
_DEFAULT_LOCK = threading.Lock()


def default_recognizer() -> Recognizer:
    """The process-wide recogniser of data/asr.yaml (built on first use)."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        if _DEFAULT is None:
            _DEFAULT = Recognizer()
        return _DEFAULT
