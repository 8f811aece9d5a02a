"""Figures of the operator page on this machine: p50/p95/p99 of `GET /web/live` (the page's one
round trip per redraw: six robot-API calls through the page's server) against a live robot
server (sim, time scale 1, a robot token) and a live `python -m dialogue.web --no-chat` with a
page token; the same with `scan=0`; and the time espeak-ng takes to render a sentence, at the
neutral and the highest behaviour pitch. Bounded: about 30 s."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time

import requests

N_LIVE = 200                  # requests per variant
N_VOICE = 15                  # renderings per pitch
ROBOT_TOKEN = "bench-web-robot-token"
PAGE_TOKEN = "bench-web-page-token-0123"
SENTENCE = "Hello, please follow me to the retail department, it is right this way."


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100 * (len(ordered) - 1))))]


def _summary(name: str, ms: list[float]) -> str:
    return (f"{name:<46} n={len(ms):<4} p50 {_pct(ms, 50):6.1f} ms  p95 {_pct(ms, 95):6.1f} ms  "
            f"p99 {_pct(ms, 99):6.1f} ms")


def _start_web(server_url: str, port: int) -> subprocess.Popen:
    from tests.support.live_server import ROOT
    env = {**os.environ, "POLINAV_TOKEN": ROBOT_TOKEN, "POLINAV_WEB_TOKEN": PAGE_TOKEN}
    proc = subprocess.Popen([sys.executable, "-m", "dialogue.web", "--server", server_url, "--port", str(port),
                             "--no-chat"], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            requests.get(f"http://127.0.0.1:{port}/web/config", timeout=1)
            return proc
        except requests.RequestException:
            time.sleep(0.2)
    proc.kill()
    raise RuntimeError("the web page server did not start")


def bench_live() -> list[str]:
    from tests.support.live_server import LiveServer, free_port
    lines = []
    with LiveServer(time_scale=1.0, token=ROBOT_TOKEN) as srv:
        port = free_port()
        web = _start_web(srv.url, port)
        try:
            with requests.Session() as http:
                http.headers["Authorization"] = f"Bearer {PAGE_TOKEN}"
                url = f"http://127.0.0.1:{port}/web/live"
                for label, query in (("GET /web/live (6 robot calls)", "?speech_after=0"),
                                     ("GET /web/live?scan=0 (5 robot calls)", "?speech_after=0&scan=0")):
                    for _ in range(10):                                   # warm up: connections, caches
                        http.get(url + query, timeout=10)
                    ms = []
                    for _ in range(N_LIVE):
                        t0 = time.perf_counter()
                        r = http.get(url + query, timeout=10)
                        ms.append((time.perf_counter() - t0) * 1000)
                        if r.status_code != 200 or not r.json().get("connected"):
                            raise RuntimeError(f"/web/live failed: {r.status_code} {r.text[:200]}")
                    lines.append(_summary(label, ms))
                r = requests.get(url, timeout=10)
                lines.append(f"{'without the page token':<46} HTTP {r.status_code}")
        finally:
            web.terminate()
            web.wait(10)
    return lines


def bench_voice() -> list[str]:
    if shutil.which("espeak-ng") is None:
        return ["espeak-ng is not installed: no voice figures (apt-get install espeak-ng)"]
    from robot_sim.voice import VoiceConfig, espeak_pitch, render_wav
    cfg = VoiceConfig.load()
    lines = []
    for shift in (1.0, 1.25):
        pitch = espeak_pitch(shift, cfg)
        render_wav(SENTENCE, pitch, cfg)                                 # warm the page cache
        ms = []
        for _ in range(N_VOICE):
            t0 = time.perf_counter()
            render_wav(SENTENCE, pitch, cfg)
            ms.append((time.perf_counter() - t0) * 1000)
        lines.append(_summary(f"espeak-ng, 13 words, pitchShift {shift} (-p {pitch})", ms))
    return lines


def main() -> int:
    for line in bench_live() + bench_voice():
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
