"""The session's robot link against the real server + sim, with the real NLU and politeness
models: a tour with a missing room, "stop" mid-navigation, the server killed mid-tour and
restarted. Only the unreachable-place test gives the NLU's output directly (no NLU knows a
"storage" room: that test is about the server's 409 reaching the visitor)."""
from __future__ import annotations

import math
import time
from pathlib import Path

import yaml

import pytest

from tests.test_dialogue_client import start_server
from tests.test_dialogue_e2e import Visitor, fresh, live, near  # noqa: F401  (fixtures)

ROOT = Path(__file__).resolve().parents[1]


def storage_nlu(text: str) -> dict:
    """What an NLU trained with a storage room would say: a room the server cannot reach."""
    return {"text": text, "act": "TakeToPlace", "slots": {"room": "storage"}, "confidence": 1.0,
            "sources": {}}


def test_tour_with_a_missing_room_and_a_turn(fresh) -> None:
    v = Visitor(fresh.url)
    ask = v.say("Could you show me around please?")
    assert (ask["act"], ask["slots"], ask["system_acts"]) == ("TakeToPlace", {}, ["AskRoom"]), ask
    go = v.say("retail")
    assert go["act"] == "TakeToPlace" and go["system_acts"] == ["LeadTo"], go
    assert go["state"]["dop_sum"] > 0
    arrived = v.wait("arrived")
    assert arrived["location"] == "retail" and arrived["system_acts"] == ["FinishedOne"]
    assert near(fresh, "retail")
    theta0 = fresh.get("/robot").json()["pose"]["theta"]
    assert v.say("Could you turn left please?")["system_acts"] == ["Turning"]
    assert v.wait("moved")["system_acts"] == ["MotionDone"]
    theta1 = fresh.get("/robot").json()["pose"]["theta"]
    assert math.remainder(theta1 - theta0, math.tau) == pytest.approx(math.pi / 2, abs=0.15)
    v.session.close()


def test_stop_mid_navigation_keeps_the_robot_still(fresh) -> None:
    v = Visitor(fresh.url)
    v.say("Could you please take me to the tourism department?")
    v.wait("progress")
    turn = v.say("stop")
    assert turn["system_acts"] == ["Stopped"]
    time.sleep(0.5 / fresh.time_scale)             # 0.5 s of simulated time
    p1 = fresh.get("/robot").json()["pose"]
    time.sleep(1.0 / fresh.time_scale)
    robot = fresh.get("/robot").json()
    p2 = robot["pose"]
    assert math.hypot(p2["x"] - p1["x"], p2["y"] - p1["y"]) < 0.02
    assert not robot["moving"]
    assert fresh.get("/navigation/goals/current").status_code == 404
    assert not near(fresh, "tourism")
    assert v.session.wait_idle(10)
    # the canceled goal is not news: no arrival, no "aborted" told to the visitor
    assert {e["event"] for e in list(v.events.queue)} <= {"progress"}
    v.session.close()


def test_server_killed_mid_tour_and_client_recovers(fresh) -> None:
    v = Visitor(fresh.url)
    v.say("Could you please take me to the healthcare department?")
    v.wait("progress")
    fresh.kill()
    lost = v.wait("connection_lost")
    assert lost["system_acts"] == ["ConnectionLost"] and lost["responses"]
    offline = v.say("Could you please take me to the education department?")
    assert offline["connected"] is False and offline["system_acts"] == ["NotConnected"]
    fresh.start()
    back = v.wait("reconnected", timeout=60)
    assert back["responses"]
    turn = v.say("Could you please take me to the education department?")
    assert turn["connected"] and turn["system_acts"] == ["LeadTo"]
    assert v.wait("arrived")["location"] == "education"
    assert near(fresh, "education")
    # the restarted server got the visitor's politeness history back
    state = fresh.get("/state").json()
    assert state["dop_sum"] > 0 and state["turns"] >= 3
    v.session.close()


def test_unreachable_place_is_told_with_the_servers_reason(tmp_path: Path) -> None:
    """A location inside an obstacle of the lab map: the planner's 409 no_path reaches the visitor."""
    raw = yaml.safe_load((ROOT / "data" / "locations.yaml").read_text())
    raw["locations"].append({"id": "storage", "name": "Storage room", "x": 7.0, "y": 7.0,
                             "theta": 0.0, "description": "Behind the wall."})
    path = tmp_path / "locations.yaml"
    path.write_text(yaml.safe_dump(raw))
    srv = start_server("--locations", str(path))
    try:
        v = Visitor(srv.url, nlu=storage_nlu)
        turn = v.say("Could you please take me to the storage room?")
        assert turn["system_acts"] == ["NoPath"]
        assert "storage room" in turn["responses"][0] and "wall" in turn["responses"][0]
        assert srv.get("/navigation/goals/current").status_code == 404
        v.session.close()
    finally:
        srv.close()
