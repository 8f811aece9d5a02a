"""End to end: real NLU + politeness models, the session, and the real server with the pybullet
sim on loopback at a high time scale. Visitors talk in plain text; we check what the robot did
(GET /robot, /state) and what it said."""
from __future__ import annotations

import math
import queue
import time
from pathlib import Path
from typing import Any, Iterator

import pytest

from dialogue.robot_client import RobotClient
from dialogue.session import Session
from tests.test_dialogue_client import start_server

EVENT_WAIT_WALL_S = 150.0


def models() -> tuple[Any, Any]:
    """The real NLU and politeness features, or a skip naming what is missing."""
    try:
        from dialogue.features import analyse
        from dialogue.nlu import understand
        understand("hello")
        analyse("hello")
    except (ImportError, FileNotFoundError, OSError) as exc:
        pytest.skip(f"waits for the trained NLU / politeness models ({type(exc).__name__}: {exc})")
    return understand, analyse


class Visitor:
    """A session plus the events it emitted, so a test can wait for 'arrived'."""

    def __init__(self, url: str | None, log: Path | None = None, seed: int = 0) -> None:
        understand, analyse = models()
        self.events: "queue.Queue[dict]" = queue.Queue()
        robot = RobotClient(url, timeout=10) if url else None
        self.session = Session(robot, understand, analyse, seed=seed, log=log, on_event=self._on)
        self.said: list[str] = []

    def _on(self, record: dict) -> None:
        if record["event"] != "progress" or record.get("distance_remaining") is not None:
            self.events.put(record)
        self.said += record["responses"]

    def say(self, text: str) -> dict:
        turn = self.session.turn(text)
        self.said += turn["responses"]
        return turn

    def wait(self, *names: str, timeout: float = EVENT_WAIT_WALL_S) -> dict:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                event = self.events.get(timeout=max(0.01, deadline - time.monotonic()))
            except queue.Empty:
                break
            if event["event"] in names:
                return event
        raise AssertionError(f"no {names} event within {timeout} s")


@pytest.fixture(scope="module")
def live() -> Iterator:
    srv = start_server(time_scale=20)
    yield srv
    srv.close()


@pytest.fixture
def fresh(live):
    """Each test starts neutral, standing still."""
    live.post("/motion/stop")
    live.post("/state/reset")
    return live


def near(live, location_id: str, tol: float = 0.5) -> bool:
    pose = live.get("/robot").json()["pose"]
    loc = live.get(f"/locations/{location_id}").json()
    return math.hypot(pose["x"] - loc["x"], pose["y"] - loc["y"]) <= tol


def tour(live, visitor: Visitor, first: str, accept: list[str], last: list[str]) -> tuple[list[str], dict]:
    """Ask for the first place, accept proposals with the given utterances, then `last`."""
    visitor.say(first)
    visited = []
    for answer in [*accept, None]:
        arrived = visitor.wait("arrived", "aborted")
        assert arrived["event"] == "arrived", arrived
        visited.append(arrived["location"])
        assert near(live, arrived["location"]), f"robot not at {arrived['location']}"
        if answer is None or arrived["system_acts"] != ["FinishedOne"]:
            break
        turn = visitor.say(answer)
        assert turn["act"] == "Accept" and turn["system_acts"] == ["LeadTo"], turn
    turns = [visitor.say(text) for text in last]
    return visited, turns[-1] if turns else {}


@pytest.mark.slow
def test_polite_and_impatient_tours(fresh, tmp_path: Path) -> None:
    polite = Visitor(fresh.url, log=tmp_path / "polite.jsonl", seed=1)
    greet = polite.say("Hello, how are you?")
    assert greet["act"] == "Greeting" and greet["responses"]
    visited, end = tour(fresh, polite, "Could you please show me the retail department?",
                        ["Yes please, I would love to.", "Yes, that would be lovely, thank you.",
                         "Yes please."], ["No thank you, that is all.", "Thank you very much, goodbye!"])
    assert sorted(visited) == ["education", "healthcare", "retail", "tourism"]
    assert end["act"] in ("Goodbye", "Thanking")
    polite_state = fresh.get("/state").json()
    polite.session.close()

    fresh.post("/state/reset")
    rude = Visitor(fresh.url, log=tmp_path / "rude.jsonl", seed=1)
    visited_rude, end = tour(fresh, rude, "Take me to the tourism department now.",
                             ["yes hurry up", "yes come on"], ["no"])
    assert len(visited_rude) == 3 and visited_rude[0] == "tourism"
    assert end["system_acts"] == ["TourDeclined"]
    rude_state = fresh.get("/state").json()
    rude.session.close()

    assert polite_state["dop_sum"] > 0 > rude_state["dop_sum"]
    assert rude_state["actuators"]["max_vel_xy"] > polite_state["actuators"]["max_vel_xy"]
    assert set(polite.said).isdisjoint(rude.said)
    # the warmer guide talks more
    assert sum(map(len, polite.said)) / len(polite.said) > sum(map(len, rude.said)) / len(rude.said)
    # the logs plot
    from dialogue.plots import plot, read_log
    png = plot(read_log(tmp_path / "polite.jsonl"), tmp_path / "polite.png")
    assert png.stat().st_size > 10_000


@pytest.mark.slow
def test_stop_mid_navigation_keeps_the_robot_still(fresh) -> None:
    v = Visitor(fresh.url)
    here = fresh.get("/robot").json()["pose"]
    locs = fresh.get("/locations").json()["locations"]
    far = max(locs, key=lambda l: math.hypot(l["x"] - here["x"], l["y"] - here["y"]))
    v.say(f"Could you take me to the {far['id']} department please?")
    v.wait("progress")
    turn = v.say("stop")
    assert turn["act"] == "AbortRobot" and turn["system_acts"] == ["Stopped"]
    time.sleep(0.5 / fresh.time_scale)             # 0.5 s of simulated time
    robot = fresh.get("/robot").json()
    p1 = robot["pose"]
    time.sleep(1.0 / fresh.time_scale)
    p2 = fresh.get("/robot").json()["pose"]
    assert math.hypot(p2["x"] - p1["x"], p2["y"] - p1["y"]) < 0.02
    assert not fresh.get("/robot").json()["moving"]
    assert fresh.get("/navigation/goals/current").status_code == 404
    assert not near(fresh, far["id"])
    v.session.close()


@pytest.mark.slow
def test_server_killed_mid_tour_and_client_recovers(fresh) -> None:
    v = Visitor(fresh.url)
    v.say("Could you show me the healthcare department please?")
    v.wait("progress")
    fresh.kill()
    v.wait("connection_lost")
    offline = v.say("Could you take me to the education department please?")
    assert offline["connected"] is False and "NotConnected" in offline["system_acts"]
    assert offline["responses"]
    fresh.start()
    back = v.wait("reconnected", timeout=60)
    assert back["responses"]
    turn = v.say("Could you take me to the education department please?")
    assert turn["connected"] and turn["system_acts"] == ["LeadTo"]
    assert v.wait("arrived")["location"] == "education"
    assert near(fresh, "education")
    # the restarted server got the visitor's politeness history back
    assert fresh.get("/state").json()["dop_sum"] > 0
    v.session.close()


def test_no_robot_session() -> None:
    v = Visitor(None)
    assert v.session.connected is False
    hello = v.say("hi")
    assert hello["act"] == "Greeting" and hello["state"] is None
    go = v.say("could you take me to the retail department")
    assert go["act"] == "TakeToPlace" and go["system_acts"] == ["NotConnected"]
    stop = v.say("stop")
    assert stop["system_acts"] == ["NotConnected"]
    assert v.say("what is the weather like")["system_acts"] == ["OutOfScope"]
    v.session.close()
