"""Language understanding for the guide: `understand(text) -> dict`.

`{"text", "act", "slots", "confidence", "sources": {"rnn": {...}, "snips": {...}}}` — the hierarchical
RNN and Snips NLU, both trained on the scenario dataset, fused by calibrated confidence (see
dialogue/nlu/fusion.py for the rule); a TakeToPlace without request force comes back as OutOfScope with
the room it named in `"mentions"` (dialogue/nlu/policy.py: `unasked`). The models are loaded once, lazily, under a lock, from
models/checkpoints/nlu, or nlu-int8 with POLINAV_ENCODER=int8 (override: POLINAV_NLU_DIR; the HRNN reads
the MiniLM vectors it was trained on, whatever the path); `python -m models.nlu.train` rebuilds them.
Any string is accepted: empty, very long (> max_chars in data/nlu/fusion.yaml), emoji, other scripts
and control characters give a valid result (OutOfScope); a non-string raises TypeError.
"""
from __future__ import annotations

import os
import threading
import unicodedata
from pathlib import Path
from typing import Any

CHECKPOINT_DIR = Path(__file__).resolve().parents[2] / "models" / "checkpoints" / "nlu"
INT8_DIR = CHECKPOINT_DIR.with_name("nlu-int8")  # trained on int8 MiniLM vectors (docs/speed.md)
__all__ = ["understand", "NLU", "get_nlu", "is_loaded", "CHECKPOINT_DIR", "INT8_DIR", "default_dir"]


def default_dir() -> Path:
    """POLINAV_NLU_DIR, else the checkpoints of POLINAV_ENCODER's vectors."""
    from models.encoder import vectors
    return Path(os.environ.get("POLINAV_NLU_DIR") or (INT8_DIR if vectors() == "int8" else CHECKPOINT_DIR))


class NLU:
    """Both sources + calibration + fusion config; `understand` is safe to call from many threads."""

    def __init__(self, rnn: Any, snips: Any, calibration: Any, config: Any | None = None) -> None:
        from dialogue.nlu.fusion import FusionConfig
        self.rnn = rnn
        self.snips = snips
        self.calibration = calibration
        self.config = config or FusionConfig.load()
        self._snips_lock = threading.Lock()  # the CRF tagger is not documented as thread-safe

    @classmethod
    def load(cls, ckpt_dir: Path, fast: bool | None = None) -> "NLU":
        """Both sources and the calibration from a checkpoint folder (clear error when absent).
        Fast path (POLINAV_ENCODER=onnx, the default): numpy HRNN, ONNX MiniLM, no torch import;
        the encoder, the HRNN and Snips load in parallel threads (docs/speed.md)."""
        from dialogue.nlu.fusion import Calibration
        from dialogue.nlu.rnn import RNNNLU
        from dialogue.nlu.snips_engine import SnipsNLU
        from models import encoder
        ckpt_dir = Path(ckpt_dir)
        missing = [p for p in ("hrnn/weights.pt", "snips_engine", "calibration.json") if not (ckpt_dir / p).exists()]
        if missing:
            raise FileNotFoundError(f"NLU checkpoints missing in {ckpt_dir}: {missing}; "
                                    "run `python -m models.nlu.train`")
        fast = encoder.backend() != "torch" if fast is None else fast
        if not fast:
            import torch
            torch.set_num_threads(1)
        snips_box: list[Any] = []
        errors: list[BaseException] = []

        def load_snips() -> None:
            try:
                snips_box.append(SnipsNLU.load(ckpt_dir / "snips_engine", fast=fast))
            except BaseException as e:  # noqa: BLE001 - re-raised in the caller's thread
                errors.append(e)

        worker = threading.Thread(target=load_snips, name="snips-load", daemon=True)
        worker.start()
        try:
            rnn = RNNNLU.load(ckpt_dir / "hrnn", fast=fast)
            if rnn.model.cfg.sent_dim:  # wide & deep act head: load MiniLM now, not in a visitor's turn
                encoder.load(rnn.which)
        finally:
            worker.join()
        if errors:
            raise errors[0]
        return cls(rnn, snips_box[0], Calibration.load(ckpt_dir / "calibration.json"))

    def info(self) -> dict[str, Any]:
        """Which path answers (the self-report of `python -m dialogue.nlu --info` and /health)."""
        from models import encoder
        return {"path": "fast" if self.rnn.fast else "reference",
                "hrnn": "numpy" if self.rnn.fast else "torch",
                "snips": "loaded without scikit-learn" if getattr(self.snips, "light", False) else "stock",
                "encoder": encoder.info(self.rnn.which) if self.rnn.model.cfg.sent_dim else None}

    def _english_enough(self, text: str) -> bool:
        letters = [c for c in text if c.isalpha()]
        if not letters:
            return True  # empty / digits only: the sources say OutOfScope themselves
        latin = sum(1 for c in letters if "LATIN" in unicodedata.name(c, ""))
        return latin / len(letters) >= self.config.min_latin_letter_share

    def understand(self, text: str) -> dict[str, Any]:
        from dialogue.nlu.fusion import fuse
        from dialogue.nlu.policy import unasked
        if not isinstance(text, str):
            raise TypeError(f"understand() needs a str, got {type(text).__name__}")
        clean = self._clean(text)
        if not self._parseable(clean):
            # nothing the models could parse (empty, digits/punctuation only, other scripts, a
            # wall of text): OutOfScope, and confidence 0 because no evidence supports any act
            public = {"act": "OutOfScope", "slots": {}, "confidence": 0.0}
            return {"text": text, "act": "OutOfScope", "slots": {}, "confidence": 0.0,
                    "sources": {"rnn": dict(public, slot_confidence=0.0), "snips": dict(public)}}
        group = self._group(clean, text)
        wait_work = None
        if group:
            # start MiniLM for this turn (the HRNN's text and what politeness will encode, in one
            # padded batch: 1.6x the CPU of one text instead of 2x) on the encoder's thread: ONNX
            # Runtime runs it while Snips parses here, and while the other models' MiniLM-free
            # parts (the politeness BiGRU) run before the HRNN waits for its vector (docs/speed.md)
            from models import encoder
            encoder.prefetch([group], which=self.rnn.which)
            wait_work = lambda: encoder.turn_work(text)  # noqa: E731
        with self._snips_lock:
            snips_res = self.snips.parse(clean)
        rnn_res = self.rnn.parse(clean, while_waiting=wait_work)
        fused = unasked({**fuse(rnn_res, snips_res, self.calibration, self.config), "text": clean})
        conf = fused["confidence"]
        if self.config.unknown_word_discount:
            conf = round(conf * self.known_word_share(clean), 4)
        out = {"text": text, "act": fused["act"], "slots": fused["slots"],
               "confidence": conf, "sources": fused["sources"]}
        if "mentions" in fused:
            out["mentions"] = fused["mentions"]
        return out

    @staticmethod
    def _clean(text: str) -> str:
        """Control and space characters as spaces; a foreign courtesy phrase as its English form
        ("merci beaucoup" -> "thank you", dialogue/nlu/phrases.py)."""
        from dialogue.nlu import phrases
        clean = "".join(" " if unicodedata.category(c)[0] in "CZ" else c for c in text)
        return phrases.english(clean) or clean

    def _parseable(self, clean: str) -> bool:
        from models.nlu.dataset import normalise
        return not (len(clean.strip()) > self.config.max_chars or not self._english_enough(clean)
                    or not any(c.isalpha() for c in normalise(clean)))

    def encoder_group(self, text: str) -> list[str] | None:
        """The texts understand(text) starts MiniLM on (its own + politeness's), or None when it
        starts none (reference path, no encoder, or a text the models do not parse). The batch
        CLI (dialogue/nlu/__main__.py) prefetches these for a block of lines at once."""
        clean = self._clean(text)
        return self._group(clean, text) if self._parseable(clean) else None

    def precompute(self, texts: list[str]) -> None:
        """The HRNN's BiGRU states for many utterances at once (the batch CLI's block); each
        understand() that follows uses its own, bit-identical to computing it alone."""
        cleans = [self._clean(t) for t in texts]
        self.rnn.precompute([c for c in cleans if self._parseable(c)])

    def _group(self, clean: str, text: str) -> list[str] | None:
        if not (self.rnn.fast and self.rnn.model.cfg.sent_dim):
            return None
        from dialogue.nlu.rnn import encoder_text
        from models import encoder
        return [encoder_text(self.rnn.tok, clean)] + encoder.turn_texts(text)

    def known_word_share(self, text: str) -> float:
        """(known words + 1) / (words + 1), known = in the HRNN's training vocabulary."""
        words = self.rnn.tok.words(text)
        known = sum(1 for w in words if w in self.rnn.tok.index)
        return (known + 1) / (len(words) + 1)


_instance: NLU | None = None
_lock = threading.Lock()


def get_nlu() -> NLU:
    """The process-wide NLU, loaded on first use."""
    global _instance
    if _instance is None:
        with _lock:
            if _instance is None:
                _instance = NLU.load(default_dir())
    return _instance


def is_loaded() -> bool:
    return _instance is not None


def understand(text: str) -> dict[str, Any]:
    """Dialogue act, slots and confidence of one visitor utterance."""
    return get_nlu().understand(text)
