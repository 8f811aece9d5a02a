"""Load figures of the robot server on this machine: requests per second and p50/p99 latency of
GET /robot and POST /motion/move_toward at 1, 10 and 50 concurrent keep-alive clients, against a
live `python -m server` on the lab map with the sim running at the real pace (time-scale 1);
then the latency of POST /motion/stop while 50 clients hammer GET /robot (what a stop waits for
under load). The clients are threads of this process (the server is its own process), so at 50
clients the figures include the clients' own share of the 2 cores."""
from __future__ import annotations

import statistics
import threading
import time

import requests

SECONDS = 3.0                 # per run
CONCURRENCY = (1, 10, 50)
TELEOP = {"vx": 0.0, "vy": 0.0, "wz": 0.2}   # turn on the spot: stays clear of walls


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100 * (len(ordered) - 1))))]


def _load(url: str, method: str, path: str, body: dict | None, clients: int, seconds: float,
          token_headers: dict | None = None) -> tuple[list[float], int, float]:
    """(latencies ms, failed requests, wall s) of `clients` threads looping one request."""
    latencies: list[float] = []
    failed = [0]
    lock = threading.Lock()
    start = threading.Barrier(clients + 1)
    end_at = [0.0]

    def client() -> None:
        mine: list[float] = []
        bad = 0
        with requests.Session() as http:
            http.request(method, url + path, json=body, timeout=30)      # connect before timing
            start.wait()
            while time.perf_counter() < end_at[0]:
                t0 = time.perf_counter()
                r = http.request(method, url + path, json=body, timeout=30)
                mine.append((time.perf_counter() - t0) * 1000)
                bad += r.status_code >= 400
        with lock:
            latencies.extend(mine)
            failed[0] += bad

    threads = [threading.Thread(target=client, daemon=True) for _ in range(clients)]
    for t in threads:
        t.start()
    end_at[0] = time.perf_counter() + 3600     # set for real once everyone is connected
    time.sleep(0.2)
    t_start = time.perf_counter()
    end_at[0] = t_start + seconds
    start.wait()
    for t in threads:
        t.join(seconds + 60)
    return latencies, failed[0], time.perf_counter() - t_start


def _row(name: str, clients: int, ms: list[float], failed: int, wall: float) -> None:
    print(f"{name:<26} clients {clients:>2}   {len(ms) / wall:7.0f} req/s   p50 {statistics.median(ms):7.2f} ms   "
          f"p99 {_pct(ms, 99):7.2f} ms   n={len(ms):<6} failed={failed}", flush=True)


def _stop_under_load(srv, clients: int, seconds: float) -> list[float]:
    """Wall ms of POST /motion/stop (after a teleop command) while `clients` hammer GET /robot."""
    stops: list[float] = []
    done = threading.Event()

    def stopper() -> None:
        with requests.Session() as http:
            while not done.is_set():
                http.post(f"{srv.url}/motion/move_toward", json=TELEOP, timeout=30)
                time.sleep(0.1)
                t0 = time.perf_counter()
                r = http.post(f"{srv.url}/motion/stop", json={}, timeout=30)
                stops.append((time.perf_counter() - t0) * 1000)
                assert r.status_code == 200, r.text
                time.sleep(0.1)

    th = threading.Thread(target=stopper, daemon=True)
    th.start()
    _load(srv.url, "GET", "/robot", None, clients, seconds)
    done.set()
    th.join(30)
    return stops


def main() -> int:
    from tests.support.live_server import LiveServer

    with LiveServer(time_scale=1.0) as srv:
        for name, method, path, body in (("GET /robot", "GET", "/robot", None),
                                         ("POST /motion/move_toward", "POST", "/motion/move_toward", TELEOP)):
            for clients in CONCURRENCY:
                ms, failed, wall = _load(srv.url, method, path, body, clients, SECONDS)
                _row(name, clients, ms, failed, wall)
                srv.post("/motion/stop")
        stops = _stop_under_load(srv, 50, SECONDS * 2)
        print(f"{'POST /motion/stop':<26} under 50 clients of GET /robot: n={len(stops)}   "
              f"p50 {statistics.median(stops):7.2f} ms   p99 {_pct(stops, 99):7.2f} ms   max {max(stops):7.2f} ms",
              flush=True)
        srv.post("/motion/stop")
        if "Traceback" in srv.log_text():
            print("the server logged a traceback:\n" + srv.log_text()[-2000:])
            return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
