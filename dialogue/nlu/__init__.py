"""Language understanding for the guide: `understand(text) -> dict`.

`{"text", "act", "slots", "confidence", "sources": {"rnn": {...}, "snips": {...}}}` — the hierarchical
RNN and Snips NLU, both trained on the scenario dataset, fused by calibrated confidence (see
dialogue/nlu/fusion.py for the rule). The models are loaded once, lazily, under a lock, from
models/checkpoints/nlu (override: POLINAV_NLU_DIR); `python -m models.nlu.train` rebuilds them.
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
__all__ = ["understand", "NLU", "get_nlu", "CHECKPOINT_DIR"]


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
    def load(cls, ckpt_dir: Path) -> "NLU":
        """Both sources and the calibration from a checkpoint folder (clear error when absent)."""
        from dialogue.nlu.fusion import Calibration
        from dialogue.nlu.rnn import RNNNLU
        from dialogue.nlu.snips_engine import SnipsNLU
        ckpt_dir = Path(ckpt_dir)
        missing = [p for p in ("hrnn/weights.pt", "snips_engine", "calibration.json") if not (ckpt_dir / p).exists()]
        if missing:
            raise FileNotFoundError(f"NLU checkpoints missing in {ckpt_dir}: {missing}; "
                                    "run `python -m models.nlu.train`")
        import torch
        torch.set_num_threads(1)
        return cls(RNNNLU.load(ckpt_dir / "hrnn"), SnipsNLU.load(ckpt_dir / "snips_engine"),
                   Calibration.load(ckpt_dir / "calibration.json"))

    def _english_enough(self, text: str) -> bool:
        letters = [c for c in text if c.isalpha()]
        if not letters:
            return True  # empty / digits only: the sources say OutOfScope themselves
        latin = sum(1 for c in letters if "LATIN" in unicodedata.name(c, ""))
        return latin / len(letters) >= self.config.min_latin_letter_share

    def understand(self, text: str) -> dict[str, Any]:
        from dialogue.nlu.fusion import fuse
        from dialogue.nlu.snips_engine import SourceResult
        if not isinstance(text, str):
            raise TypeError(f"understand() needs a str, got {type(text).__name__}")
        clean = "".join(" " if unicodedata.category(c)[0] in "CZ" else c for c in text)
        if len(clean.strip()) > self.config.max_chars or not self._english_enough(clean):
            oos = SourceResult("OutOfScope", {}, 1.0, {"OutOfScope": 1.0})
            rnn_res = snips_res = oos
        else:
            rnn_res = self.rnn.parse(clean)
            with self._snips_lock:
                snips_res = self.snips.parse(clean)
        fused = fuse(rnn_res, snips_res, self.calibration, self.config)
        return {"text": text, "act": fused["act"], "slots": fused["slots"],
                "confidence": fused["confidence"], "sources": fused["sources"]}


_instance: NLU | None = None
_lock = threading.Lock()


def get_nlu() -> NLU:
    """The process-wide NLU, loaded on first use."""
    global _instance
    if _instance is None:
        with _lock:
            if _instance is None:
                _instance = NLU.load(Path(os.environ.get("POLINAV_NLU_DIR", CHECKPOINT_DIR)))
    return _instance


def understand(text: str) -> dict[str, Any]:
    """Dialogue act, slots and confidence of one visitor utterance."""
    return get_nlu().understand(text)
