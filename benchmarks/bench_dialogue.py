"""Dialogue client latencies on this machine: the flow + response manager alone, the full
session turn (NLU + politeness + flow + HTTP to the real server + sim), and the time from
"stop" to a robot that stands still, in wall and simulated seconds."""
from __future__ import annotations

import math
import statistics
import time
from typing import Any, Callable

from dialogue.flow import DialogueFlow, FlowConfig
from dialogue.responses import ResponseManager
from dialogue.robot_client import RobotClient

UTTERANCES = ["Could you please show me the retail department?", "Take me to the shop now.",
              "yes please", "no thanks", "what can you show me", "stop", "hello", "thank you"]


def pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(math.ceil(q / 100 * len(values))) - 1)]


def report(name: str, ms: list[float]) -> None:
    print(f"{name:<44} n={len(ms):4d}  median {statistics.median(ms):8.2f} ms  "
          f"p95 {pct(ms, 95):8.2f} ms  p99 {pct(ms, 99):8.2f} ms", flush=True)


def timed(fn: Callable[[], Any], n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t0) * 1000)
    return out


def bench_flow() -> None:
    flow = DialogueFlow(FlowConfig.load())
    flow.set_locations([{"id": r, "name": f"{r} department", "description": "A place."}
                        for r in ("retail", "education", "tourism", "healthcare")])
    rm = ResponseManager(seed=0)
    acts = [{"text": "", "act": "TakeToPlace", "slots": {"room": "retail"}},
            {"text": "", "act": "Accept", "slots": {}}, {"text": "", "act": "ListPlaces", "slots": {}},
            {"text": "", "act": "AbortRobot", "slots": {}}]
    i = iter(range(10**9))
    report("flow.on_user + render (no models, no HTTP)",
           timed(lambda: rm.render_all(flow.on_user(acts[next(i) % 4]).acts, 1), 2000))


def bench_session() -> None:
    try:
        from dialogue.features import analyse
        from dialogue.nlu import understand
        understand("hello")
    except (ImportError, OSError) as exc:
        print(f"session turn: skipped (models not available: {exc})")
        return
    from dialogue.session import Session
    from tests.support.live_server import LiveServer
    with LiveServer(time_scale=20) as srv:
        s = Session(RobotClient(srv.url, timeout=10), understand, analyse)
        j = iter(range(10**9))
        # each turn: NLU, politeness, POST /state/politeness, flow, robot command, POST /speech, GET /state
        report("session.turn (models + HTTP + sim)", timed(lambda: s.turn(UTTERANCES[next(j) % 8]), 40))
        stop_wall, stop_sim = [], []
        c = RobotClient(srv.url, timeout=10)
        for room in ("tourism", "retail", "healthcare", "education", "tourism"):
            s.turn(f"could you take me to the {room} department")
            deadline = time.monotonic() + 10
            while not c.robot()["moving"] and time.monotonic() < deadline:
                time.sleep(0.02)
            t0 = time.perf_counter()
            s.turn("stop")
            while c.robot()["moving"]:
                time.sleep(0.005)
            wall = time.perf_counter() - t0
            stop_wall.append(wall * 1000)
            stop_sim.append(wall * srv.time_scale * 1000)
        report("'stop' turn -> robot not moving (wall)", stop_wall)
        report("'stop' turn -> robot not moving (in sim s at x20)", stop_sim)
        s.close()


def main() -> int:
    bench_flow()
    bench_session()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
