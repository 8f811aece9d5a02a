"""`python -m server.check_robot` against the fake NAOqi robot: the read-only report, what to
fix, and that it changed nothing on the robot; `--verify`'s second-session check against a
robot (a relay) that refuses a second connection."""
from __future__ import annotations

import io
import platform
import subprocess
import sys
import threading
import wave

from robot_sim.fake_naoqi.field import WifiField
from robot_sim.fake_naoqi.process import FakeRobotProcess, free_port
from robot_sim.fake_naoqi.wifi import WifiRelay
from server.backends.naoqi import verify
from server.backends.naoqi.auth import parse_address
from server.check_robot import Report, _call
from tests.test_naoqi_backend import room_map
from tests.test_naoqi_field_conditions import start_deadman

READ_ONLY = {"ALVideoDevice.subscribeCamera", "ALVideoDevice.unsubscribe",   # --verify: 1 s of audio
             "ALAudioDevice.setClientPreferences", "ALAudioDevice.subscribe", "ALAudioDevice.unsubscribe"}


def room_sound(robot: FakeRobotProcess, done: threading.Event) -> None:
    """The fake's microphones stream only what is played (a robot's never stop): 0.1 s of quiet
    played every 0.5 s while --verify listens."""
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(16000)
        w.writeframes(b"\0\0" * 1600)
    import qi

    session = qi.Session()
    session.connect(robot.robot_url)
    try:
        while not done.wait(0.5):
            session.service("FakeMicrophone").play(buf.getvalue())
    finally:
        session.close()


def run_check(url: str, *extra: str) -> subprocess.CompletedProcess:
    # the depth stream's rate is measured in wall time: on a loaded test machine the fake's renders
    # are slow, so the test asks only for a stream at all (the default 3.5 of 5 in 2 s is for robots),
    # counted over 0.5 s
    return subprocess.run([sys.executable, "-m", "server.check_robot", "--robot-url", url, "--timeout", "3",
                           "--min-depth-fps", "0.5", "--depth-seconds", "0.5", *extra],
                          capture_output=True, text=True, timeout=90)


def test_report_on_a_ready_robot_then_one_with_things_to_fix(tmp_path):
    with FakeRobotProcess(map_yaml=room_map(tmp_path), start=(-0.5, 0.0, 0.0),
                          extra_args=("--depth-sensor", "stereo")) as robot:
        done = run_check(robot.url)
        assert done.returncode == 1 and "dead-man does not run on the robot" in done.stdout, done.stdout
        assert "--self-test` (NAOqi 2.5: Python 2.7)" in done.stdout
        deadman, room = start_deadman(robot), threading.Event()
        threading.Thread(target=room_sound, args=(robot, room), daemon=True).start()
        try:
            done = run_check(robot.url, "--verify")
        finally:
            room.set()
            deadman.terminate()
            deadman.wait(5)
        assert done.returncode == 0, done.stdout + done.stderr
        out = done.stdout
        for expected in (f"dead-man on the robot      running on the robot's Python {platform.python_version()}",
                         "[value, s, us] as assumed",
                         "depth frames on ALMemory's clock as assumed",
                         "CameraDepth name           answers as assumed",
                         "second qi session          accepted, ALVideoDevice answers on it as assumed",
                         "camera across sessions     a subscription is not tied to one session as assumed",
                         "(channels, samples, timeStamp, buffer) as assumed; configuration 3 at 16 kHz "
                         "gives 1 channel"):
            assert expected in out, (expected, out)
        for expected in ("NAOqi version              2.5.10.7-fake", "= Pepper", "services missing           none",
                         "90 keys answer", "320 x 240, 73 x 58 deg (1.8 stereo)", "depth stream", "0.5 s)", "battery                    80 %",
                         "collision protection       on", "Autonomous Life            solitary",
                         "Ready: nothing to fix."):
            assert expected in out, (expected, out)
        insp = robot.inspector()
        assert {c[1] for c in insp.calls()} <= READ_ONLY, insp.calls()   # it moved and set nothing
        for name, value in (("battery", 15.0), ("docked", True), ("collision_protection", False)):
            insp.setCondition(name, value)
        done = run_check(robot.url)
        assert done.returncode == 1
        fixes = done.stdout.split("To fix before a study:")[1]
        assert "battery at 15 %" in fixes and "charging station" in fixes and "collision protection" in fixes
        assert insp.condition()["collision_protection"] is False   # reported, not changed


def test_no_robot_is_one_sentence_and_status_2():
    done = run_check(f"tcp://127.0.0.1:{free_port()}")
    assert done.returncode == 2 and "cannot reach the robot at tcp://127.0.0.1" in done.stderr
    assert "Traceback" not in done.stderr


def test_verify_says_what_to_set_when_the_robot_refuses_a_second_session(tmp_path):
    """The check's own session passes the relay, the second (the backend's DepthSession) is cut
    on accept: the report says REFUSED and names depth_own_session=False, and the check's
    subscription is undone on the session that made it."""
    import qi

    with FakeRobotProcess(map_yaml=room_map(tmp_path), start=(-0.5, 0.0, 0.0)) as robot, \
            WifiRelay(robot.robot_url, WifiField(), max_connections=1) as relay:
        session = qi.Session()
        session.connect(relay.url, _async=True).value(5000)
        try:
            video, r = session.service("ALVideoDevice"), Report()
            verify.check_second_session(parse_address(relay.url), video, _call, r, timeout=2.0)
            assert video.getSubscribers() == []
        finally:
            session.close()
        out = r.text()
        assert "second qi session          REFUSED: could not open a second qi session" in out, out
        assert "camera across sessions     cannot tell (no second session)" in out, out
        assert len(r.fixes) == 1 and "depth_own_session=False" in r.fixes[0], out
        calls = [c[1:] for c in robot.inspector().calls() if c[1].startswith("ALVideoDevice")]
        assert [c[0] for c in calls] == ["ALVideoDevice.subscribeCamera", "ALVideoDevice.unsubscribe"], calls
