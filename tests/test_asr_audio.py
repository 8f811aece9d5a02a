"""dialogue/asr without a model: WAV conversion (rates, widths, channels, float, extensible,
streamed headers), clear errors for broken files, the VAD segmenter on synthetic audio,
the post-correction, word overlap (the robot's own words), WER, and the --listen sentence
when there is no audio device (this machine has none)."""
from __future__ import annotations

import io
import shutil
import struct
import subprocess
import sys
import wave

import numpy as np
import pytest

from dialogue.asr.audio import RATE, AudioError, read_wav, to_wav
from dialogue.asr.evaluate import wer_counts
from dialogue.asr.hearing import word_overlap
from dialogue.asr.recognizer import Corrector, Recognizer
from dialogue.asr.sources import NO_DEVICE, MicrophoneUnavailable, open_input
from dialogue.asr.vad import Segmenter, VadConfig
from tests.support.live_server import ROOT


def tone(seconds: float, rate: int, freq: float = 440.0, amp: float = 0.5) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    return amp * np.sin(2 * np.pi * freq * t)


def pcm_wav(x: np.ndarray, rate: int, channels: int = 1, width: int = 2) -> bytes:
    buf = io.BytesIO()
    frames = np.repeat(x[:, None], channels, axis=1).reshape(-1)
    if width == 1:
        raw = np.round(frames * 127 + 128).astype(np.uint8).tobytes()
    elif width == 2:
        raw = np.round(frames * 32767).astype("<i2").tobytes()
    elif width == 3:
        v = np.round(frames * (2 ** 23 - 1)).astype("<i4")
        raw = b"".join(int(s).to_bytes(4, "little", signed=True)[:3] for s in v)
    else:
        raw = np.round(frames * (2 ** 31 - 1)).astype("<i4").tobytes()
    with wave.open(buf, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(rate)
        w.writeframes(raw)
    return buf.getvalue()


def float_wav(x: np.ndarray, rate: int, extensible: bool = False) -> bytes:
    data = x.astype("<f4").tobytes()
    if extensible:
        fmt = struct.pack("<HHIIHHHHI16s", 0xFFFE, 1, rate, rate * 4, 4, 32, 22, 32, 4,
                          struct.pack("<H", 3) + b"\x00\x00\x00\x00\x10\x00\x80\x00\x00\xaa\x00\x38\x9b\x71")
    else:
        fmt = struct.pack("<HHIIHH", 3, 1, rate, rate * 4, 4, 32)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


def dominant_hz(pcm: np.ndarray) -> float:
    spec = np.abs(np.fft.rfft(pcm.astype(np.float64)))
    return float(np.argmax(spec) * RATE / len(pcm))


@pytest.mark.parametrize("rate,channels,width", [(16000, 1, 2), (8000, 1, 1), (22050, 2, 2), (44100, 2, 3),
                                                 (48000, 1, 4), (11025, 6, 2)])
def test_any_pcm_wav_becomes_16k_mono(rate, channels, width):
    pcm = read_wav(pcm_wav(tone(0.5, rate), rate, channels, width))
    assert pcm.dtype == np.int16 and len(pcm) == pytest.approx(0.5 * RATE, abs=2)
    assert dominant_hz(pcm) == pytest.approx(440, abs=5)
    assert np.abs(pcm).max() == pytest.approx(0.5 * 32767, rel=0.1)


@pytest.mark.parametrize("extensible", [False, True])
def test_float_and_extensible_wavs(extensible):
    pcm = read_wav(float_wav(tone(0.3, 32000, 300), 32000, extensible))
    assert len(pcm) == pytest.approx(0.3 * RATE, abs=2) and dominant_hz(pcm) == pytest.approx(300, abs=5)


def test_streamed_header_and_round_trip():
    data = bytearray(to_wav((tone(0.2, RATE) * 32767).astype(np.int16)))
    data[40:44] = (0x7FFFFFFF).to_bytes(4, "little")     # espeak-ng --stdout / browsers
    assert len(read_wav(bytes(data))) == int(0.2 * RATE)
    assert len(read_wav(bytes(data), max_s=0.1)) == int(0.1 * RATE)


@pytest.mark.parametrize("data,words", [
    (b"", "empty"), (b"hello world, no audio", "not a WAV"), (b"RIFF\x00\x00\x00\x00WAVE", "no format"),
    (b"RIFF\x00\x00\x00\x00WAVEfmt \x04\x00\x00\x00abcd", "too short"),
    (pcm_wav(tone(0.0005, 16000), 16000), "too short to hold speech"),
    (b"RIFF\x24\x00\x00\x00WAVEfmt \x10\x00\x00\x00" + struct.pack("<HHIIHH", 2, 1, 8000, 4000, 1, 4)
     + b"data\x04\x00\x00\x00abcd", "unsupported WAV encoding"),
])
def test_broken_files_say_why(data, words):
    with pytest.raises(AudioError, match=words):
        read_wav(data)


def test_vad_finds_each_utterance():
    """Two bursts of speech-like sound (a harmonic tone, amplitude-modulated like syllables) in
    silence with a little noise -> two utterances, each about as long as its burst."""
    rng = np.random.default_rng(0)

    def burst(s: float) -> np.ndarray:
        t = np.arange(int(s * RATE)) / RATE
        voiced = sum(np.sin(2 * np.pi * f * t) / k for k, f in enumerate((150, 300, 450, 600, 900), 1))
        return 0.3 * voiced * (0.6 + 0.4 * np.sin(2 * np.pi * 4 * t))

    quiet = lambda s: 0.001 * rng.standard_normal(int(s * RATE))   # noqa: E731
    x = np.concatenate([quiet(0.6), burst(1.0), quiet(1.0), burst(0.6), quiet(0.8)])
    pcm = np.round(x * 32767).astype(np.int16)
    seg = Segmenter(VadConfig())
    utts = []
    for i in range(0, len(pcm), 1600):             # 100 ms chunks, as a stream
        utts += list(seg.feed(pcm[i:i + 1600]))
    tail = seg.flush()
    utts += [tail] if tail is not None else []
    assert seg.kind == "webrtcvad"
    assert len(utts) == 2, [len(u) / RATE for u in utts]
    assert 1.0 <= len(utts[0]) / RATE <= 1.8 and 0.6 <= len(utts[1]) / RATE <= 1.4


def test_silence_makes_no_utterance():
    seg = Segmenter(VadConfig())
    assert list(seg.feed(np.zeros(3 * RATE, np.int16))) == [] and seg.flush() is None


def test_corrections_and_stop_words_and_overlap():
    fix = Corrector.load()
    assert fix("take me to health care please") == "take me to healthcare please"
    assert fix("the healthcare one") == "the healthcare one"
    rec = Recognizer.__new__(Recognizer)
    rec.stop_words = {"stop", "halt", "freeze"}
    assert rec.is_stop_text("stop") and rec.is_stop_text("please stop now") and rec.is_stop_text("halt")
    assert not rec.is_stop_text("") and not rec.is_stop_text("take me to the bus stop by the shop please")
    assert word_overlap("certainly please come with me", "Certainly! Please come with me, I will take you.") == 1.0
    assert word_overlap("take me to the shop", "Certainly! Please come with me.") < 0.3
    from dialogue.asr.hearing import Hearing
    h = Hearing.__new__(Hearing)
    h.similarity = 0.6
    h.session = type("S", (), {"said": ["Certainly! Please come with me, I will take you to the tourism department."]})()
    assert h._is_own_voice("certainly please come with me i will take you to the tourism department")
    assert not h._is_own_voice("take me to the shop now")
    h.rec = rec
    assert h._sounds_like_stop(["Okay, stopped."]) and not h._sounds_like_stop(["Please follow me."])


def test_wer_counts():
    assert wer_counts("take me to the shop", "take me to the shop") == (0, 5)
    assert wer_counts("take me to the shop", "take meat on the shop") == (2, 5)
    assert wer_counts("stop", "") == (1, 1)


def test_no_audio_device_is_one_clear_sentence():
    with pytest.raises(MicrophoneUnavailable) as exc:
        open_input(None)
    assert str(exc.value).startswith(NO_DEVICE)
    done = subprocess.run([sys.executable, "-m", "dialogue", "--no-robot", "--listen"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"error: {NO_DEVICE}"), done.stderr
    done = subprocess.run([sys.executable, "-m", "dialogue", "--no-robot", "--audio", "x.wav", "--engine", "nope"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "unknown ASR engine 'nope'" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed: no audio")
def test_unsure_means_ask_to_repeat_worded_by_politeness():
    """The real recogniser on a rendered request with the threshold above any confidence: the
    robot asks to repeat (no act, no command), in the wording of the visitor's trend."""
    from dialogue.asr.hearing import Hearing
    from dialogue.asr.recognizer import load_config
    from dialogue.asr.spoken import espeak
    from dialogue.session import Session

    rec = Recognizer(config={**load_config(), "min_confidence": 1.01})
    session = Session(None, seed=0)
    try:
        pcm = espeak("could you please take me to the shop", "en-us", 160, 50)
        record = Hearing(session, rec).hear(pcm, "file")
        assert record["type"] == "turn" and record["input"] == "heard"
        assert record["system_acts"] == ["AskRepeat"] and record["act"] is None
        assert record["heard"]["text"] == "could you please take me to the shop"
        assert record["responses"][0] in session.responses.variants("AskRepeat", 0)
        session.context.user("Greeting", {}, 0.9, 1)      # a polite visitor so far -> the polite wording
        again = Hearing(session, rec).hear(pcm, "file")
        assert again["responses"][0] in session.responses.variants("AskRepeat", 1)
        silent = Hearing(session, rec).hear(np.zeros(RATE, np.int16), "file")
        assert silent == {"type": "heard", "ignored": "no speech heard", "heard": silent["heard"]}
        # the joint rule (data/asr.yaml): a confidently heard transcript the real NLU cannot
        # place is asked again too; a clear request at the same recogniser confidence is acted on
        joint = Hearing(session, Recognizer(config={**load_config(), "min_confidence": 0.25,
                                                    "nlu_confidence_weight": 1.0}))
        heard = {"confidence": 0.9, "alternatives": [], "ms": 0.0}
        salad = joint.hear(np.zeros(0, np.int16), "robot", recognised={**heard, "text": "zork blat quux flim"})
        assert salad["system_acts"] == ["AskRepeat"] and salad["heard"]["joint_confidence"] < 0.25
        clear = joint.hear(np.zeros(0, np.int16), "robot", recognised={**heard, "text": "could you take me to the shop"})
        assert clear["act"] == "TakeToPlace" and clear["heard"]["joint_confidence"] >= 0.25
    finally:
        session.close()
