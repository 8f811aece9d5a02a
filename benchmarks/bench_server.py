"""Robot-server latency on this machine: GET /robot and POST /motion/move_toward against a live
`python -m server` on the lab map while the sim runs (time-scale 1, the real pace), plus the
cold start (process spawn -> GET /health ok). Prints medians and p95/p99 in milliseconds."""
from __future__ import annotations

import statistics
import time

N_REQUESTS = 400
N_STARTS = 3


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100 * (len(ordered) - 1))))]


def _report(name: str, ms: list[float]) -> None:
    print(f"{name:<34} n={len(ms):<4} p50 {statistics.median(ms):7.2f} ms   p95 {_pct(ms, 95):7.2f} ms   "
          f"p99 {_pct(ms, 99):7.2f} ms   max {max(ms):7.2f} ms", flush=True)


def _timed(fn, n: int, before=None) -> list[float]:
    """Wall ms of n calls of fn (an untimed `before` call precedes each)."""
    out = []
    for _ in range(n):
        if before is not None:
            before()
        t0 = time.perf_counter()
        r = fn()
        out.append((time.perf_counter() - t0) * 1000)
        if r.status_code >= 400:
            raise RuntimeError(f"request failed: {r.status_code} {r.text[:200]}")
    return out


def main() -> int:
    from tests.support.live_server import LiveServer

    starts = []
    for _ in range(N_STARTS):
        srv = LiveServer(time_scale=1.0)
        try:
            srv.start()
            starts.append(srv.startup_s * 1000)
        finally:
            srv.close()
    _report("cold start (spawn -> /health ok)", starts)

    with LiveServer(time_scale=1.0) as srv:
        srv.get("/robot")  # warm the connection
        _report("GET /robot (idle)", _timed(lambda: srv.get("/robot"), N_REQUESTS))
        teleop = {"vx": 0.0, "vy": 0.0, "wz": 0.2}   # turn on the spot: stays clear of walls
        _report("POST /motion/move_toward", _timed(lambda: srv.post("/motion/move_toward", json=teleop), N_REQUESTS))
        _report("GET /robot (while turning)", _timed(lambda: srv.get("/robot"), N_REQUESTS // 2,
                                                     before=lambda: srv.post("/motion/move_toward", json=teleop)))
        srv.post("/motion/stop")
        goal = srv.post("/navigation/goals", json={"location_id": "retail"})
        if goal.status_code == 202:
            _report("GET /robot (while navigating)", _timed(lambda: srv.get("/robot"), N_REQUESTS // 2))
            srv.post("/motion/stop")
        _report("POST /state/politeness", _timed(lambda: srv.post("/state/politeness", json={"dop": 1}), 100))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
