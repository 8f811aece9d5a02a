"""Record the example interaction logs of data/examples/ from real runs against the sim.

    python -m scripts.record_dialogue_examples [--time-scale 20] [--only polite]

Starts `python -m server` on a free loopback port, plays each scripted visitor of
data/examples/visitors.yaml through a real Session (real NLU and politeness models), writes
data/examples/<name>_tour.jsonl and draws <name>_tour.png with dialogue.plots.
"""
from __future__ import annotations

import argparse
import queue
import subprocess
import sys
import time
from pathlib import Path

import yaml

from dialogue.plots import plot, read_log
from dialogue.robot_client import RobotClient
from dialogue.session import Session
from scripts.run import HOST, ROOT, free_port, stop, wait_health

EXAMPLES = ROOT / "data" / "examples"


def record(url: str, name: str, spec: dict, seed: int, wait_s: float) -> Path:
    events: "queue.Queue[dict]" = queue.Queue()
    log = EXAMPLES / f"{name}_tour.jsonl"
    session = Session(RobotClient(url, timeout=10), seed=seed, log=log, on_event=events.put)
    try:
        for step in spec["steps"]:
            if step.get("after"):
                deadline = time.monotonic() + wait_s
                while (e := events.get(timeout=max(0.1, deadline - time.monotonic())))["event"] != step["after"]:
                    if e["event"] in ("aborted", "connection_lost"):
                        raise RuntimeError(f"{name}: {e['event']} while waiting for {step['after']}: {e}")
            turn = session.turn(step["say"])
            print(f"[{name}] you> {turn['user']}  ({turn['act']}, dop {turn['dop']:+.2f})")
            for text in turn["responses"]:
                print(f"[{name}] pepper> {text}")
        session.wait_idle(wait_s)
    finally:
        session.close()
    plot(read_log(log), log.with_suffix(".png"), spec.get("title"))
    return log


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--time-scale", type=float, default=20.0)
    p.add_argument("--only", default=None)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args(argv)
    visitors = yaml.safe_load((EXAMPLES / "visitors.yaml").read_text())
    for name, spec in visitors.items():
        if args.only not in (None, name):
            continue
        port = free_port()          # a fresh server per visitor: each tour starts at the entrance
        url = f"http://{HOST}:{port}/api/v1"
        proc = subprocess.Popen([sys.executable, "-m", "server", "--host", HOST, "--port", str(port),
                                 "--time-scale", str(args.time_scale)], cwd=ROOT,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            if not wait_health(url, proc, 120):
                print("the server did not come up", file=sys.stderr)
                return 1
            print(record(url, name, spec, args.seed, 300))
        finally:
            stop(proc)
    return 0

if __name__ == "__main__":
    sys.exit(main())
