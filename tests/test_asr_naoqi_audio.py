"""The NAOqi robot's microphones over the real qi protocol: the fake Pepper (FakeNaoqiRobot
with the audio services of robot_sim/fake_naoqi/services/audio.py, in this process, on a loopback TCP
endpoint) and the server's NaoqiMicrophone connected as a separate qi client. ALAudioDevice
remote audio: the client registers its processRemote service, sets its preferences (16 kHz,
front microphone) and subscribes; audio played into the fake robot arrives in 170 ms buffers and
becomes one heard segment. ALSpeechRecognition word spotting: "stop" comes back as a
WordRecognized event. (On a real Pepper neither was tried: no robot here.)"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

qi = pytest.importorskip("qi")

from dialogue.asr.audio import RATE, read_wav, to_wav  # noqa: E402
from dialogue.asr.spoken import espeak  # noqa: E402
from robot_sim.fake_naoqi import FakeNaoqiRobot  # noqa: E402
from robot_sim.sim import PepperSim  # noqa: E402
from robot_sim.testing import room_mask  # noqa: E402
from server.backends.naoqi.audio import NaoqiMicrophone  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed: no audio")


@pytest.fixture(scope="module")
def robot():
    sim = PepperSim(room_mask(), 0.05, (0.0, 0.0, 0.0), start=(2.0, 2.0, 0.0))
    fake = FakeNaoqiRobot(sim)
    url = fake.listen("tcp://127.0.0.1:0")
    yield fake, url, sim
    fake.close()


def speak_and_hear(url: str, mic: NaoqiMicrophone, text: str, voice: str) -> list:
    """Play a rendered sentence (between pauses) into the fake's microphones; exactly one audio
    segment of about its length must reach `mic`. Returns the WordRecognized value."""
    speech = espeak(text, voice, 160, 50)
    silence = np.zeros(int(0.8 * RATE), np.int16)
    client = qi.Session()
    client.connect(url)
    try:
        fed, word = client.service("FakeMicrophone").play(to_wav(np.concatenate([silence[:4000], speech, silence])))
    finally:
        client.close()
    assert fed == 1 and word
    deadline = time.monotonic() + 10
    while not [s for s in mic.segments() if s.source == "audio"] and time.monotonic() < deadline:
        time.sleep(0.05)
    segs = [s for s in mic.segments() if s.source == "audio"]
    assert len(segs) == 1
    heard = read_wav(segs[0].wav())
    assert abs(len(heard) - len(speech)) / RATE < 0.9       # the utterance, not the silence
    return word


def test_remote_audio_and_word_spotting(robot):
    fake, url, sim = robot
    mic = NaoqiMicrophone(url, sim.time)
    mic.connect()
    try:
        calls = [c[1:] for c in fake.log.snapshot()]
        assert ["ALAudioDevice.setClientPreferences", ["PolinavMicrophone", 16000.0, 3.0, 0.0]] in calls
        assert any(c[0] == "ALSpeechRecognition.setVocabulary" and "stop" in c[1][0] for c in calls)
        word = speak_and_hear(url, mic, "stop", "en-gb")
        assert word[0] == "stop" and word[1] > 0.3
        assert [w[1] for w in mic.words_heard()] == ["stop"]
        assert mic.streams == ["audio", "word_spotting"] and mic.audio_way == "direct"
    finally:
        mic.close()


def test_issue_17_laptop_callback_refused_relay_on_the_robot_works():
    """NAOqi 2.5 acted out (libqi-python issue 17): ALAudioDevice cannot find a processRemote
    service registered from outside the robot. The microphone then falls back to the relay module
    (`audio_relay.py`, run "on the robot": here a separate process next to the fake) and pulls its
    audio with ordinary calls; the word spotting works from the laptop either way."""
    sim = PepperSim(room_mask(), 0.05, (0.0, 0.0, 0.0), start=(2.0, 2.0, 0.0))
    fake = FakeNaoqiRobot(sim, audio_local_clients=("PolinavAudioRelay",))
    url = fake.listen("tcp://127.0.0.1:0")
    relay, _ = _relay(url)
    mic = None
    try:
        mic = NaoqiMicrophone(url, sim.time, mode="direct")
        with pytest.raises(RuntimeError, match="Can't find service: PolinavMicrophone"):
            mic._session = qi.Session()
            mic._session.connect(url)
            mic._start_direct()
        mic.close()
        mic = NaoqiMicrophone(url, sim.time, mode="auto", relay_poll_s=0.05)
        mic.connect()
        assert mic.audio_way == "relay" and mic.streams == ["audio", "word_spotting"]
        assert any("Can't find service: PolinavMicrophone" in n for n in mic.notes)
        assert speak_and_hear(url, mic, "take me to the retail department", "en-us")[0] == "retail"
    finally:
        if mic is not None:
            mic.close()
        relay.terminate()
        relay.wait(10)
        fake.close()


def test_the_callback_listens_where_the_robot_can_reach_it():
    """qi's default listen address for a client that registers a service is 127.0.0.1, which a
    real robot cannot connect back to (issue 17's way back): towards a robot on the network the
    microphone listens on this computer's own address on that route; on loopback, qi's default."""
    from server.backends.naoqi.audio import callback_listen_url
    assert callback_listen_url("tcp://127.0.0.1:9559") is None
    url = callback_listen_url("tcp://192.0.2.10:9559")       # TEST-NET: the route is chosen, nothing sent
    if url is not None:                                       # (None only on a machine without a route)
        assert url.startswith("tcp://") and url.endswith(":0") and not url.startswith("tcp://127.")


def _relay(url: str, *extra: str) -> tuple[subprocess.Popen, str]:
    """audio_relay.py started "on the robot" (a process beside the fake): (process, its banner)."""
    proc = subprocess.Popen([sys.executable, str(ROOT / "server/backends/naoqi/audio_relay.py"), "--qi-url", url, *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            env={**os.environ, "QI_LOG_LEVEL": "warning", "PYTHONUNBUFFERED": "1"})
    lines = []
    while not lines or "relay running" not in lines[-1]:    # qi may print warnings first
        lines.append(proc.stdout.readline())
        assert lines[-1], lines                               # it ended without starting
    return proc, lines[-1]


def _advertised(url: str) -> list[str]:
    """The relay's endpoints as the robot's service directory gives them to the laptop."""
    client = qi.Session()
    client.connect(url)
    try:
        info = next(s for s in client.services() if s["name"] == "PolinavAudioRelay")
        return [e for e in info["endpoints"] if e.startswith("tcp://")]
    finally:
        client.close()


def test_the_relay_advertises_an_address_the_laptop_can_reach(robot):
    """Registered without a listen address, qi advertises the relay at 127.0.0.1 only — on a real
    robot the laptop's own loopback. It listens on every interface by default, so the directory
    also hands out the robot's network address (here this machine's), and that one accepts a
    connection; `--listen` chooses the address."""
    import socket
    from urllib.parse import urlsplit
    from server.backends.naoqi.audio import callback_listen_url
    fake, url, sim = robot
    own = callback_listen_url("tcp://192.0.2.10:9559")       # this machine's address off loopback
    if own is None:
        pytest.skip("this machine has no network address besides loopback")
    host = urlsplit(own).hostname
    proc, banner = _relay(url)
    try:
        endpoints = _advertised(url)
        outside = [e for e in endpoints if not urlsplit(e).hostname.startswith("127.")]
        assert f"tcp://{host}:" in " ".join(outside), (endpoints, banner)
        with socket.create_connection((host, urlsplit(outside[0]).port), timeout=5):
            pass
    finally:
        proc.terminate()
        proc.wait(10)
    proc, banner = _relay(url, "--listen", "tcp://127.0.0.1:0")
    try:
        assert all(urlsplit(e).hostname == "127.0.0.1" for e in _advertised(url)), banner
    finally:
        proc.terminate()
        proc.wait(10)
