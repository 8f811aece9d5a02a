"""What a web page needs besides JSON: the robot's utterances as audio and the bare occupancy
grid as an image to draw the live map on.

Audio comes through the backend interface (`voice_status`, `speech_clips`, `speech_audio`):
the sim's backend renders every utterance with espeak-ng off the request thread; a backend
without audio (a real Pepper speaks aloud itself) is text-only here.
"""
from __future__ import annotations

import io

import numpy as np
from flask import Blueprint, Response

from server.backends.base import RobotBackend, SpeechAudioUnavailable, SpeechClip
from server.errors import ApiError
from server.routes import PREFIX, answer, parse_query, runtime
from server.schemas import SpeechRecentQuery, SpeechRecentResponse

bp = Blueprint("media", __name__, url_prefix=PREFIX)
WAIT_S = 10.0   # wall seconds a WAV request waits for its rendering


def clip_url(clip: SpeechClip) -> str | None:
    return f"{PREFIX}/speech/{clip.id}.wav" if clip.has_audio else None


def audio_url_of_last_say(backend: RobotBackend) -> str | None:
    """The audio URL of the utterance this thread's backend.say() just made (or None)."""
    if backend.voice_status() == "text-only":
        return None
    clip_id = backend.speech_clip_id(this_thread=True)
    return f"{PREFIX}/speech/{clip_id}.wav" if clip_id is not None else None


@bp.get("/speech/recent")
def recent_speech():
    query = parse_query(SpeechRecentQuery)
    backend = runtime().backend
    return answer(SpeechRecentResponse, {
        "voice": backend.voice_status(),
        "utterances": [{"id": c.id, "text": c.text, "voice_pitch": c.pitch_shift, "espeak_pitch": c.espeak_pitch,
                        "duration_s": c.duration_s, "start": c.start, "audio_url": clip_url(c), "ready": c.ready,
                        "audio_duration_s": c.audio_duration_s} for c in backend.speech_clips(query.after)]})


def _text_only() -> ApiError:
    return ApiError(503, "voice_unavailable", "This robot's voice is text-only on the server "
                    "(a sim without espeak-ng, or a real robot that speaks aloud itself).")


def _wav(clip_id: int | None) -> Response:
    backend = runtime().backend
    if backend.voice_status() == "text-only":
        raise _text_only()
    if clip_id is None:
        raise ApiError(404, "unknown_clip", "Nothing has been said yet.")
    try:
        data = backend.speech_audio(clip_id, WAIT_S)
    except KeyError:
        raise ApiError(404, "unknown_clip", f"There is no utterance {clip_id} (old ones are dropped).") from None
    except SpeechAudioUnavailable as exc:
        raise ApiError(503, "voice_unavailable", f"No audio for utterance {clip_id}: {exc}.") from None
    if data is None:
        raise _text_only()
    response = Response(data, mimetype="audio/wav")
    response.headers["Cache-Control"] = "private, max-age=3600"
    return response


@bp.get("/speech/latest.wav")
def latest_wav():
    return _wav(runtime().backend.speech_clip_id())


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
