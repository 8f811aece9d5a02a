"""ALTextToSpeech stand-in: records what was said with which pitch and how long it takes.
Audio (espeak-ng) can be plugged in through `PepperSim(speech_hook=...)`."""
from __future__ import annotations

import math
import re
from dataclasses import dataclass


@dataclass(frozen=True)
class SpeechEvent:
    text: str
    pitch_shift: float
    duration: float   # estimated, simulated seconds
    start: float      # sim time the robot started speaking
    end: float


def estimate_duration(text: str, words_per_second: float, pause_s: float) -> float:
    """Pepper speaks about 2.6 words a second at speed 100; digits and long words take longer."""
    words = re.findall(r"[\w']+", text)
    if not words:
        return 0.0
    syllable_words = sum(max(1.0, len(w) / 6.0) for w in words)
    return round(pause_s + syllable_words / words_per_second, 3)


def check_speech(text: str, pitch_shift: float, pitch_range: tuple[float, float]) -> None:
    if not isinstance(text, str):
        raise ValueError(f"text must be a string, got {type(text).__name__}")
    if len(text) > 5000:
        raise ValueError("text is longer than 5000 characters")
    lo, hi = pitch_range
    if not isinstance(pitch_shift, (int, float)) or not math.isfinite(pitch_shift) \
            or not (lo <= pitch_shift <= hi or pitch_shift == 0):
        raise ValueError(f"pitch_shift must be 0 (off) or in [{lo}, {hi}], got {pitch_shift!r}")
