"""The simulated Pepper's voice: /speech renders espeak-ng audio whose fundamental frequency
follows the state manager's voice pitch (measured on the WAV), and without espeak-ng the
server says it is text-only. Real app (real sim, real espeak-ng subprocess), no mocks."""
from __future__ import annotations

import io
import shutil
import wave

import numpy as np
import pytest

from robot_sim.speech import SpeechEvent
from robot_sim.voice import EspeakVoice, VoiceConfig, espeak_pitch
from tests.support.live_server import in_process_app

API = "/api/v1"
HAS_ESPEAK = shutil.which("espeak-ng") is not None
needs_espeak = pytest.mark.skipif(not HAS_ESPEAK, reason="espeak-ng is not installed (apt-get install espeak-ng)")
SENTENCE = "Hello, please follow me to the retail department, it is right this way."


def fundamental_hz(wav_bytes: bytes) -> float:
    """Median F0 over voiced frames: normalised autocorrelation of 40 ms frames, the peak lag in
    60-400 Hz, kept when its correlation is above 0.5 and the frame is not silence."""
    with wave.open(io.BytesIO(wav_bytes)) as w:
        assert w.getsampwidth() == 2 and w.getnchannels() == 1
        sr = w.getframerate()
        x = np.frombuffer(w.readframes(w.getnframes()), dtype=np.int16).astype(np.float64)
    frame, hop = int(0.04 * sr), int(0.02 * sr)
    starts = range(0, len(x) - frame, hop)
    energy = np.array([np.sum(x[i:i + frame] ** 2) for i in starts])
    loud = 0.1 * np.median(np.sort(energy)[len(energy) // 2:])
    lo, hi = int(sr / 400), int(sr / 60)
    f0s = []
    for i, e in zip(starts, energy):
        if e < loud:
            continue
        seg = x[i:i + frame] - x[i:i + frame].mean()
        ac = np.correlate(seg, seg, "full")[frame - 1:]
        if ac[0] <= 0:
            continue
        ac /= ac[0]
        lag = lo + int(np.argmax(ac[lo:hi]))
        if ac[lag] > 0.5:
            f0s.append(sr / lag)
    assert len(f0s) >= 10, "too few voiced frames to measure a pitch"
    return float(np.median(f0s))


def test_pitch_mapping_is_monotonic_and_neutral_at_one():
    cfg = VoiceConfig.load()
    assert espeak_pitch(1.0, cfg) == round(cfg.neutral_pitch)
    shifts = [0.5, 0.8, 1.0, 1.1, 1.15, 1.25, 1.5, 4.0]
    pitches = [espeak_pitch(s, cfg) for s in shifts]
    assert pitches == sorted(pitches) and len(set(pitches)) >= 6
    assert all(0 <= p <= 99 for p in pitches)
    assert espeak_pitch(0.0, cfg) == round(cfg.neutral_pitch)   # 0 = NAOqi's "off": neutral


def test_unknown_voice_key_is_refused(tmp_path):
    bad = tmp_path / "pepper.yaml"
    bad.write_text("voice:\n  pich: 3\n")
    with pytest.raises(ValueError, match="pich"):
        VoiceConfig.load(bad)


@needs_espeak
def test_higher_pitch_shift_gives_a_higher_fundamental():
    voice = EspeakVoice()
    try:
        f0 = {}
        for shift in (1.0, 1.15, 1.25):
            voice.on_speech(SpeechEvent(SENTENCE, shift, 3.0, 0.0, 3.0))
            f0[shift] = fundamental_hz(voice.wav(voice.last_clip_id()))
    finally:
        voice.shutdown()
    assert f0[1.0] < f0[1.15] < f0[1.25]
    # the mapping is calibrated so F0 follows pitchShift roughly proportionally
    assert 1.1 < f0[1.25] / f0[1.0] < 1.45


@needs_espeak
def test_cache_is_bounded():
    voice = EspeakVoice(VoiceConfig.load(max_clips=3))
    try:
        for i in range(5):
            voice.on_speech(SpeechEvent(f"number {i}", 1.0, 1.0, 0.0, 1.0))
        ids = [c.id for c in voice.clips()]
        assert ids == [3, 4, 5]
        with pytest.raises(KeyError):
            voice.wav(1)
        assert voice.wav(5).startswith(b"RIFF")
    finally:
        voice.shutdown()


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with in_process_app(tmp_path_factory.mktemp("voice")) as app:
        yield app.test_client()


def _say(client, text: str) -> dict:
    r = client.post(f"{API}/speech", json={"text": text})
    assert r.status_code == 200, r.get_data(as_text=True)
    return r.get_json()


@needs_espeak
def test_speech_audio_follows_the_state_voice_pitch(client):
    assert client.get(f"{API}/health").get_json()["voice"] == "espeak-ng"
    client.post(f"{API}/state/reset")
    neutral = _say(client, SENTENCE)
    assert neutral["voice_pitch"] == pytest.approx(1.0) and neutral["audio_url"].endswith(".wav")
    for _ in range(5):
        state = client.post(f"{API}/state/politeness", json={"dop": -1}).get_json()
    assert state["actuators"]["voice_pitch"] > 1.2
    rude = _say(client, SENTENCE)
    assert rude["voice_pitch"] == pytest.approx(state["actuators"]["voice_pitch"])
    wavs = []
    for said in (neutral, rude):
        r = client.get(said["audio_url"])
        assert r.status_code == 200 and r.mimetype == "audio/wav"
        wavs.append(r.data)
    assert fundamental_hz(wavs[1]) > 1.1 * fundamental_hz(wavs[0])
    with wave.open(io.BytesIO(wavs[0])) as w:     # the header holds the real length
        assert 1.0 < w.getnframes() / w.getframerate() < 10.0

    first_id = int(neutral["audio_url"].rsplit("/", 1)[1].removesuffix(".wav"))
    recent = client.get(f"{API}/speech/recent?after={first_id - 1}").get_json()
    assert [u["text"] for u in recent["utterances"]] == [SENTENCE, SENTENCE]
    assert recent["utterances"][1]["espeak_pitch"] > recent["utterances"][0]["espeak_pitch"]
    assert all(u["ready"] and u["audio_duration_s"] > 1.0 for u in recent["utterances"])
    assert client.get(f"{API}/speech/latest.wav").data == wavs[1]
    client.post(f"{API}/state/reset")


def test_speech_audio_errors_are_clear(client):
    for path, code in (("/speech/999999.wav", 404), ("/speech/abc.wav", 404), ("/speech/recent?after=-1", 400),
                       ("/speech/recent?after=x", 400)):
        r = client.get(API + path)
        assert r.status_code == code if HAS_ESPEAK or code == 400 else r.status_code in (404, 503)
        assert r.get_json()["error"]["code"]


def test_grid_png_is_one_pixel_per_cell(client):
    from PIL import Image
    meta = client.get(f"{API}/map").get_json()
    img = Image.open(io.BytesIO(client.get(f"{API}/map/grid.png").data))
    assert img.size == (meta["width"], meta["height"])
    pixels = np.asarray(img)
    assert pixels[0, 0] == 0 and pixels[meta["height"] // 2, meta["width"] // 4] == 254   # wall corner, free room


def test_text_only_without_espeak(tmp_path, monkeypatch):
    monkeypatch.setenv("POLINAV_VOICE", "off")
    with in_process_app(tmp_path) as app:
        c = app.test_client()
        assert c.get(f"{API}/health").get_json()["voice"] == "text-only"
        said = _say(c, "Hello there.")
        assert said["audio_url"] is None and said["duration_s"] > 0
        recent = c.get(f"{API}/speech/recent").get_json()
        assert recent["voice"] == "text-only" and recent["utterances"][-1]["text"] == "Hello there."
        assert recent["utterances"][-1]["audio_url"] is None
        r = c.get(f"{API}/speech/latest.wav")
        assert r.status_code == 503 and r.get_json()["error"]["code"] == "voice_unavailable"
