"""What a web page needs besides JSON: the robot's utterances as audio (the sim's espeak-ng
voice, `robot_sim/voice.py`) and the bare occupancy grid as an image to draw the live map on.

A backend with a `voice` attribute (SimBackend) lists every utterance and renders it off the
request thread; any other backend (a real Pepper speaks aloud itself) is text-only here.
"""
from __future__ import annotations

import io
from typing import Any

import numpy as np
from flask import Blueprint, Response

from server.errors import ApiError
from server.routes import PREFIX, answer, parse_query, runtime
from server.schemas import SpeechRecentQuery, SpeechRecentResponse

bp = Blueprint("media", __name__, url_prefix=PREFIX)
WAIT_S = 10.0   # wall seconds a WAV request waits for its rendering


def _voice(backend: Any) -> Any | None:
    return getattr(backend, "voice", None)


def clip_url(clip: Any) -> str | None:
    return f"{PREFIX}/speech/{clip.id}.wav" if clip.future is not None else None


def audio_url_of_last_say(backend: Any) -> str | None:
    """The audio URL of the utterance this thread's backend.say() just made (or None)."""
    voice = _voice(backend)
    if voice is None or not voice.available:
        return None
    clip_id = voice.last_clip_id()
    return f"{PREFIX}/speech/{clip_id}.wav" if clip_id is not None else None


@bp.get("/speech/recent")
def recent_speech():
    query = parse_query(SpeechRecentQuery)
    voice = _voice(runtime().backend)
    clips = voice.clips(query.after) if voice is not None else []
    return answer(SpeechRecentResponse, {
        "voice": voice.mode if voice is not None else "text-only",
        "utterances": [{"id": c.id, "text": c.text, "voice_pitch": c.pitch_shift, "espeak_pitch": c.espeak_pitch,
                        "duration_s": c.duration_s, "start": c.start, "audio_url": clip_url(c), "ready": c.ready,
                        "audio_duration_s": c.audio_duration_s()} for c in clips]})


def _wav(clip_id: int | None) -> Response:
    voice = _voice(runtime().backend)
    if voice is None or not voice.available:
        raise ApiError(503, "voice_unavailable", "This robot's voice is text-only on the server "
                       "(a sim without espeak-ng, or a real robot that speaks aloud itself).")
    if clip_id is None:
        raise ApiError(404, "unknown_clip", "Nothing has been said yet.")
    from robot_sim.voice import VoiceUnavailable
    try:
        data = voice.wav(clip_id, WAIT_S)
    except KeyError:
        raise ApiError(404, "unknown_clip", f"There is no utterance {clip_id} (old ones are dropped).") from None
    except VoiceUnavailable as exc:
        raise ApiError(503, "voice_unavailable", f"No audio for utterance {clip_id}: {exc}.") from None
    response = Response(data, mimetype="audio/wav")
    response.headers["Cache-Control"] = "private, max-age=3600"
    return response


@bp.get("/speech/latest.wav")
def latest_wav():
    voice = _voice(runtime().backend)
    return _wav(voice.latest_id() if voice is not None else None)


@bp.get("/speech/<clip_id>.wav")
def clip_wav(clip_id: str):
    if not clip_id.isdigit() or len(clip_id) > 15:
        raise ApiError(404, "unknown_clip", f"There is no utterance '{clip_id[:32]}'.")
    return _wav(int(clip_id))


@bp.get("/map/grid.png")
def grid_png():
    """Free white, occupied black, unknown grey; row 0 of the image is the map's top (max y), so
    pixel (u, v) is cell (col u, row height-1-v): x = origin_x + (u + 0.5) * resolution."""
    grid = runtime().grid
    if grid is None:
        raise ApiError(404, "no_map", "This server runs without a map.")
    from PIL import Image
    data = grid.data.astype(np.int16)
    img = np.where(data >= 0, 254 - np.clip(data, 0, 100) * 254 // 100, 205).astype(np.uint8)
    img[grid.occupied] = 0
    buf = io.BytesIO()
    Image.fromarray(np.flipud(img)).save(buf, format="PNG", optimize=False)
    response = Response(buf.getvalue(), mimetype="image/png")
    response.headers["Cache-Control"] = "private, max-age=60"
    return response
