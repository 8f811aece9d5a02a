"""The simulated Pepper's voice: each utterance (a `SpeechEvent` from `PepperSim.say`, through
its `speech_hook`) is rendered to a WAV by espeak-ng with a pitch that follows NAOqi's
`pitchShift`, so a visitor hears the state manager's voice pitch as they would on the robot.

espeak-ng runs in a subprocess with a timeout on one worker thread (never on the request
thread); the clips are kept in a bounded cache (count and bytes), newest last. Without the
`espeak-ng` program (or with env `POLINAV_VOICE=off`) the voice is text-only: utterances are
still listed, with no audio.

Pitch: espeak-ng's `-p` (0-99) raises the fundamental frequency roughly exponentially
(measured here with en-us: F0 ~70 Hz at 0, ~103 Hz at 50, ~170 Hz at 99), so pitchShift s maps
to p = neutral_pitch + pitch_per_log_shift * ln(s), clipped to 0-99: pitchShift 1.0 is the
neutral 50, 1.25 -> 75 (F0 x1.27), 1.15 -> 66.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import threading
import wave
from collections import OrderedDict
from concurrent.futures import CancelledError, Future, ThreadPoolExecutor
from dataclasses import dataclass, fields
from io import BytesIO
from pathlib import Path
from typing import Any

import yaml

from .speech import SpeechEvent

CONFIG = Path(__file__).with_name("pepper.yaml")


@dataclass
class VoiceConfig:
    """How utterances become audio; defaults overridden by the `voice:` section of pepper.yaml."""

    executable: str = "espeak-ng"
    voice: str = "en-us"
    words_per_minute: int = 160          # Pepper at speed 100 says ~2.6 words/s
    amplitude: int = 100                 # espeak-ng -a, 0-200
    neutral_pitch: float = 50.0          # espeak-ng -p for pitchShift 1.0
    pitch_per_log_shift: float = 111.0   # calibrated: F0(p) ~ exp(0.009 p)
    timeout_s: float = 10.0              # wall seconds per rendering
    max_clips: int = 64
    max_bytes: int = 16 * 1024 * 1024

    @classmethod
    def load(cls, path: Path = CONFIG, **overrides: Any) -> "VoiceConfig":
        doc = (yaml.safe_load(path.read_text()) or {}).get("voice") or {} if path.exists() else {}
        known = {f.name for f in fields(cls)}
        unknown = set(doc) - known
        if unknown:
            raise ValueError(f"{path}: unknown voice key(s) {sorted(unknown)}; known: {sorted(known)}")
        return cls(**{**doc, **overrides})


@dataclass
class Clip:
    """One utterance and, when espeak-ng is there, its rendering (a Future of WAV bytes)."""

    id: int
    text: str
    pitch_shift: float
    espeak_pitch: int | None
    duration_s: float                    # the sim's estimate (what /speech answered)
    start: float                         # sim time
    future: Future | None = None
    error: str | None = None

    @property
    def ready(self) -> bool:
        f = self.future
        return f is not None and f.done() and not f.cancelled() and f.exception() is None

    def audio_duration_s(self) -> float | None:
        if not self.ready:
            return None
        with wave.open(BytesIO(self.future.result())) as w:
            return round(w.getnframes() / float(w.getframerate()), 3)


class VoiceUnavailable(RuntimeError):
    """No audio for this clip: text-only voice, or espeak-ng failed (the message says which)."""


def espeak_pitch(pitch_shift: float, cfg: VoiceConfig) -> int:
    """NAOqi pitchShift (0 = off = neutral, 0.5-4.0) -> espeak-ng -p 0-99."""
    if not math.isfinite(pitch_shift) or pitch_shift <= 0:
        return int(round(cfg.neutral_pitch))
    p = cfg.neutral_pitch + cfg.pitch_per_log_shift * math.log(pitch_shift)
    return int(min(99, max(0, round(p))))


def render_wav(text: str, pitch: int, cfg: VoiceConfig) -> bytes:
    """espeak-ng -> WAV bytes (raises VoiceUnavailable with the reason). The text goes on stdin,
    so nothing in it can be read as an option."""
    cmd = [cfg.executable, "-v", cfg.voice, "-p", str(int(pitch)), "-s", str(int(cfg.words_per_minute)),
           "-a", str(int(cfg.amplitude)), "--stdout", "--stdin"]
    try:
        done = subprocess.run(cmd, input=text.encode("utf-8"), capture_output=True, timeout=cfg.timeout_s,
                              check=False)
    except subprocess.TimeoutExpired:
        raise VoiceUnavailable(f"espeak-ng took longer than {cfg.timeout_s:g} s") from None
    except OSError as exc:
        raise VoiceUnavailable(f"espeak-ng could not be run: {exc}") from None
    if done.returncode != 0 or not done.stdout.startswith(b"RIFF"):
        err = done.stderr.decode("utf-8", "replace").strip()[:200]
        raise VoiceUnavailable(f"espeak-ng failed (status {done.returncode}): {err or 'no audio'}")
    return fix_wav_sizes(done.stdout)


def fix_wav_sizes(data: bytes) -> bytes:
    """espeak-ng --stdout streams, so its header claims a huge length; write the real sizes
    (players show the right duration and can seek)."""
    at = data.find(b"data", 12)
    if at < 0:
        raise VoiceUnavailable("espeak-ng wrote a WAV without a data chunk")
    out = bytearray(data)
    out[4:8] = (len(data) - 8).to_bytes(4, "little")
    out[at + 4:at + 8] = (len(data) - at - 8).to_bytes(4, "little")
    return bytes(out)


class EspeakVoice:
    """The sim's voice; `on_speech` is PepperSim's speech_hook. Thread-safe."""

    def __init__(self, config: VoiceConfig | None = None, enabled: bool | None = None) -> None:
        self.cfg = config or VoiceConfig.load()
        if enabled is None:
            enabled = os.environ.get("POLINAV_VOICE", "").strip().lower() not in ("off", "0", "none", "text")
        self.executable = shutil.which(self.cfg.executable) if enabled else None
        self._clips: OrderedDict[int, Clip] = OrderedDict()
        self._bytes: dict[int, int] = {}
        self._next = 1
        self._lock = threading.Lock()
        self._local = threading.local()
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="espeak") if self.executable else None

    @property
    def available(self) -> bool:
        return self._pool is not None

    @property
    def mode(self) -> str:
        """What /health reports: 'espeak-ng' (audio) or 'text-only'."""
        return "espeak-ng" if self.available else "text-only"

    # -- the hook ---------------------------------------------------------------------------
    def on_speech(self, ev: SpeechEvent) -> None:
        """Called by PepperSim.say on the caller's thread: list the clip, render it off-thread."""
        pitch = espeak_pitch(ev.pitch_shift, self.cfg) if self.available else None
        with self._lock:
            clip = Clip(self._next, ev.text, ev.pitch_shift, pitch, ev.duration, ev.start)
            self._next += 1
            self._clips[clip.id] = clip
            if self._pool is not None:
                cfg = self.cfg
                clip.future = self._pool.submit(render_wav, ev.text, pitch, cfg)
                clip.future.add_done_callback(lambda f, cid=clip.id: self._rendered(cid, f))
            self._evict()
        self._local.last = clip.id

    def last_clip_id(self) -> int | None:
        """The clip the calling thread's last say() made (so /speech can name its own clip)."""
        return getattr(self._local, "last", None)

    def _rendered(self, clip_id: int, future: Future) -> None:
        with self._lock:
            if not future.cancelled() and future.exception() is None and clip_id in self._clips:
                self._bytes[clip_id] = len(future.result())
            self._evict()

    def _evict(self) -> None:
        while len(self._clips) > self.cfg.max_clips or (
                len(self._clips) > 1 and sum(self._bytes.values()) > self.cfg.max_bytes):
            old, _ = self._clips.popitem(last=False)
            self._bytes.pop(old, None)

    # -- reading ----------------------------------------------------------------------------
    def clips(self, after: int = 0) -> list[Clip]:
        with self._lock:
            return [c for c in self._clips.values() if c.id > after]

    def latest_id(self) -> int | None:
        with self._lock:
            return next(reversed(self._clips), None)

    def wav(self, clip_id: int, wait_s: float = 10.0) -> bytes:
        """The clip's WAV, waiting (wall time) for its rendering. KeyError: unknown or evicted;
        VoiceUnavailable: text-only voice or a failed rendering (the reason)."""
        with self._lock:
            clip = self._clips[clip_id]
        if clip.future is None:
            raise VoiceUnavailable("this robot's voice is text-only (espeak-ng is not installed)")
        try:
            return clip.future.result(timeout=wait_s)
        except CancelledError:
            raise VoiceUnavailable("the voice was shut down before the clip was rendered") from None
        except TimeoutError:
            raise VoiceUnavailable(f"the clip was not rendered within {wait_s:g} s") from None

    def shutdown(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
