"""`make run`: the robot server on the simulated Pepper in the background, then the chat.

    python -m scripts.run [--port 5000] [--time-scale 1] [--server-arg ARG ...] [chat options]

Starts `python -m server` (loopback only), waits for GET /health, says where it is, opens the
chat (`python -m dialogue --server URL`, any further options go to the chat), and stops the
server when the chat ends, also on Ctrl-C. If the port is taken it says so and uses a free one.
"""
from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import requests

ROOT = Path(__file__).resolve().parents[1]
HOST = "127.0.0.1"


def port_free(port: int) -> bool:
    with socket.socket() as sock:
        try:
            sock.bind((HOST, port))
        except OSError:
            return False
    return True


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind((HOST, 0))
        return sock.getsockname()[1]


def wait_health(url: str, proc: subprocess.Popen, timeout_s: float) -> bool:
    """Poll /health until it answers "ok" (or the server died, or time ran out)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        try:
            if requests.get(f"{url}/health", timeout=1.0).json().get("status") == "ok":
                return True
        except (requests.RequestException, ValueError):
            pass
        time.sleep(0.3)
    return False


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="make run", description=__doc__.split("\n")[0])
    p.add_argument("--port", type=int, default=5000)
    p.add_argument("--time-scale", type=float, default=1.0)
    p.add_argument("--startup-timeout", type=float, default=120.0, help="wall seconds to wait for the server")
    p.add_argument("--server-arg", action="append", default=[], help="extra option for python -m server")
    args, chat_args = p.parse_known_args(argv)
    port = args.port
    if not port_free(port):
        port = free_port()
        print(f"Port {args.port} on {HOST} is taken (another server?); using port {port} instead.")
    url = f"http://{HOST}:{port}/api/v1"
    log = tempfile.NamedTemporaryFile(prefix="polinav-server-", suffix=".log", delete=False)
    cmd = [sys.executable, "-m", "server", "--host", HOST, "--port", str(port),
           "--time-scale", str(args.time_scale), *args.server_arg]
    print(f"Starting the robot server on the simulated Pepper: {' '.join(cmd[1:])}")
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        if not wait_health(url, proc, args.startup_timeout):
            log.flush()
            tail = Path(log.name).read_text(errors="replace")[-3000:]
            print(f"The server did not come up (log {log.name}):\n{tail}", file=sys.stderr)
            return 1
        print(f"Robot server ready at {url} (map: {url}/map.png, server log: {log.name}).")
        chat = subprocess.run([sys.executable, "-m", "dialogue", "--server", url, *chat_args], cwd=ROOT)
        return chat.returncode
    except KeyboardInterrupt:
        return 130
    finally:
        stop(proc)
        print("Robot server stopped.")


if __name__ == "__main__":
    sys.exit(main())
