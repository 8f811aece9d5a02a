"""Connection life cycle of NaoqiBackend over the real qi protocol: a dead endpoint, a peer that
accepts TCP but never speaks qi, and the fake robot killed mid-motion and brought back."""
from __future__ import annotations

import os
import signal
import socket
import threading

import pytest

from robot_sim.fake_naoqi.process import FakeRobotProcess, free_port
from server.backends.base import BackendUnavailable
from server.backends.naoqi import NaoqiBackend
from tests.test_naoqi_backend import SCALE, room_map, wait_until


def test_dead_endpoint_is_a_clear_error_not_a_hang():
    url = f"tcp://127.0.0.1:{free_port()}"
    backend = NaoqiBackend(url, connect_timeout=1.0)
    with pytest.raises(BackendUnavailable, match="cannot reach the robot at " + url):
        backend.start()
    health = backend.health()
    assert health.status == "disconnected" and "refused" in health.reason
    with pytest.raises(BackendUnavailable):
        backend.move_toward(0.2, 0.0, 0.0)
    backend.shutdown()


def test_silent_peer_times_out_within_the_connect_timeout():
    """A host that accepts TCP but never answers (wrong service on 9559, a hung robot)."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(4)
    held: list[socket.socket] = []
    threading.Thread(target=lambda: held.append(listener.accept()[0]), daemon=True).start()
    try:
        backend = NaoqiBackend(f"tcp://127.0.0.1:{listener.getsockname()[1]}", connect_timeout=1.0)
        with pytest.raises(BackendUnavailable, match="no answer within 1.0 s"):
            backend.start()
        backend.shutdown()
    finally:
        for s in held:
            s.close()
        listener.close()


@pytest.mark.parametrize("url", ["tcp://no-such-pepper.invalid:9559", "tcp://127.0.0.1:99999"])
def test_unusable_address_is_reported(url):
    with pytest.raises(BackendUnavailable, match="cannot reach the robot"):
        NaoqiBackend(url, connect_timeout=1.0).start()


def test_missing_address_is_refused_at_construction():
    with pytest.raises(ValueError, match="--robot-url"):
        NaoqiBackend(None)


def test_unknown_options_are_refused_and_sim_options_named_in_a_warning(caplog):
    with pytest.raises(ValueError, match="unknown naoqi backend option.*call_timout"):
        NaoqiBackend("tcp://127.0.0.1:9", call_timout=1.0)
    with caplog.at_level("WARNING", logger="server.backends.naoqi"):
        NaoqiBackend("tcp://127.0.0.1:9", map_yaml="lab.yaml", odom_noise=0.1)
    (warning,) = [r for r in caplog.records if r.levelname == "WARNING"]
    assert "map_yaml" in warning.getMessage() and "odom_noise" in warning.getMessage()


def test_robot_killed_mid_motion_then_back(tmp_path):
    proc = FakeRobotProcess(map_yaml=room_map(tmp_path), start=(-0.5, 0.0, 0.0), time_scale=SCALE)
    with proc:
        backend = NaoqiBackend(proc.url, start=proc.start_pose, time_scale=SCALE,
                               connect_timeout=2.0, reconnect_backoff=(0.2, 1.0))
        backend.start()
        try:
            backend.move_to(1.0, 0.0, 0.0)
            wait_until(lambda: backend.get_robot_velocity().vx > 0.05, what="the robot to move")
            proc.kill()  # the robot vanishes without a goodbye
            wait_until(lambda: backend.health().status == "disconnected", what="the loss to be noticed")
            assert proc.url in backend.health().reason
            for call in (lambda: backend.move_toward(0.5, 0.0, 0.0), backend.stop_move,
                         backend.get_robot_position, lambda: backend.move_to(0.1, 0.0, 0.0),
                         lambda: backend.say("hello")):
                with pytest.raises(BackendUnavailable, match="robot at " + proc.url):
                    call()
            proc.launch()  # same port, a fresh robot
            wait_until(lambda: backend.health().status == "ok", timeout=60.0, what="the reconnection")
            assert backend.health().details["reconnects"] == 1
            backend.move_to(0.2, 0.0, 0.0)
            wait_until(lambda: not backend.move_is_active(), what="a moveTo after reconnecting")
            received = [c[1] for c in proc.inspector().calls()]
            assert received.count("ALMotion.moveTo") == 1  # the new robot got only the new command
            pose = backend.get_robot_position()
            assert pose.x == pytest.approx(-0.3, abs=0.02)  # fresh robot: start pose + 0.2 m
        finally:
            backend.shutdown()


def _state(pid: int, tid: str) -> str:
    """A thread's scheduler state from /proc ("T" = stopped)."""
    with open(f"/proc/{pid}/task/{tid}/stat") as f:
        return f.read().rsplit(")", 1)[1].split()[0]


def _catch(into: list[BaseException], fn) -> None:
    try:
        fn()
    except BaseException as exc:  # noqa: BLE001 - the test reads what it was
        into.append(exc)


def test_frozen_robot_counts_as_lost_and_heals_when_it_resumes(tmp_path):
    """SIGSTOP: TCP stays up but nothing answers (a hung NAOqi, a Wi-Fi black hole)."""
    proc = FakeRobotProcess(map_yaml=room_map(tmp_path), start=(-0.5, 0.0, 0.0), time_scale=SCALE)
    with proc:
        backend = NaoqiBackend(proc.url, start=proc.start_pose, time_scale=SCALE, call_timeout=0.5,
                               connect_timeout=1.0, reconnect_backoff=(0.2, 1.0))
        backend.start()
        try:
            os.kill(proc.proc.pid, signal.SIGSTOP)
            try:  # signal delivery is asynchronous: wait until every thread of the robot is stopped
                pid = proc.proc.pid
                wait_until(lambda: all(_state(pid, t) == "T" for t in os.listdir(f"/proc/{pid}/task")),
                           what="the robot process to stop")
                # a call that waits longer than the link takes to give up: closing the session fails
                # it with qi's words, which must come out as the backend's one sentence
                in_flight: list[BaseException] = []
                waiter = threading.Thread(target=lambda: _catch(in_flight, lambda: backend._call(
                    "ALMotion", "getRobotPosition", True, timeout=20.0)), daemon=True)
                waiter.start()
                # each call gives up after its timeout; the backend's own watcher times out beside
                # them, so by the third call the link may already be declared lost, and a call still
                # on its way when the session is closed is reported in the backend's words, not qi's
                for _ in range(3):
                    with pytest.raises(BackendUnavailable, match="did not answer ALMotion.getRobotPosition"
                                       "|stopped answering") as caught:
                        backend.get_robot_position()
                    assert "Session closed" not in str(caught.value) and "Socket" not in str(caught.value)
                health = backend.health()
                assert health.status == "disconnected" and "stopped answering" in health.reason
                waiter.join(timeout=15.0)
                assert [str(e) for e in in_flight] == [f"the robot at {proc.url} stopped answering while "
                                                       "ALMotion.getRobotPosition was on its way; reconnecting"]
                with pytest.raises(BackendUnavailable):
                    backend.move_toward(0.2, 0.0, 0.0)
            finally:
                os.kill(proc.proc.pid, signal.SIGCONT)
            wait_until(lambda: backend.health().status == "ok", timeout=60.0, what="the reconnection")
            assert backend.get_robot_position().x == pytest.approx(-0.5, abs=0.01)
        finally:
            backend.shutdown()


def test_server_refuses_to_start_without_its_robot_in_one_sentence():
    import subprocess
    import sys

    from tests.support.live_server import ROOT

    url = f"tcp://127.0.0.1:{free_port()}"
    out = subprocess.run([sys.executable, "-m", "server", "--port", str(free_port()), "--backend", "naoqi",
                          "--robot-url", url], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert f"cannot reach the robot at {url}" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr


def _loaded_by(imports: str, forbidden: tuple[str, ...]) -> list[str]:
    """Top-level packages in `forbidden` that importing `imports` loads (in a fresh interpreter)."""
    import subprocess
    import sys

    code = (f"import sys, {imports}; print(sorted({{m.split('.')[0] for m in sys.modules}} & {set(forbidden)!r}))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr[-2000:]
    return eval(done.stdout.strip().splitlines()[-1])


def test_imports_run_one_way():
    """The naoqi server path loads no pybullet/robot_sim; robot_sim's library loads no server."""
    assert _loaded_by("server, server.routes.media, server.routes.system, server.routes.state, "
                      "server.backends.naoqi", ("pybullet", "robot_sim")) == []
    assert _loaded_by("robot_sim.sim, robot_sim.voice, robot_sim.fake_naoqi.process, "
                      "robot_sim.fake_naoqi.services", ("server",)) == []


def _imported_packages(path) -> set[str]:
    """Top-level packages a file imports anywhere (also inside functions)."""
    import ast

    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def test_no_lazy_import_crosses_the_layers():
    """Only the sim adapter imports robot_sim; robot_sim imports server only in the fake robot's
    CLI (`python -m robot_sim.fake_naoqi` reads the map with server.navigation.map_io)."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    allowed = {root / "server" / "backends" / "sim.py", root / "robot_sim" / "fake_naoqi" / "__main__.py"}
    crossing = [str(p.relative_to(root)) for pkg, other in (("server", "robot_sim"), ("robot_sim", "server"))
                for p in sorted((root / pkg).rglob("*.py")) if p not in allowed and other in _imported_packages(p)]
    assert crossing == []
