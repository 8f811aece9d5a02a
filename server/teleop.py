"""`python -m server.teleop [--server URL] [--token T] [--speed 0.6]`: keyboard teleoperation,
like the paper's. Arrow keys or W/S (forward/back) and A/D (turn), Z/C strafe, space stops,
q quits. While a key is held (the terminal's auto-repeat), move_toward is sent at ~5 Hz; when
no key arrives for 0.6 s (longer than the auto-repeat delay) the robot is told to stop, and
the server's dead-man stops it anyway if this program dies."""
from __future__ import annotations

import argparse
import os
import select
import sys
import time
from dataclasses import dataclass

import requests

KEYS = {  # key -> (vx, vy, wz) fractions before --speed scaling
    "w": (1.0, 0.0, 0.0), "\x1b[A": (1.0, 0.0, 0.0),
    "s": (-1.0, 0.0, 0.0), "\x1b[B": (-1.0, 0.0, 0.0),
    "a": (0.0, 0.0, 1.0), "\x1b[D": (0.0, 0.0, 1.0),
    "d": (0.0, 0.0, -1.0), "\x1b[C": (0.0, 0.0, -1.0),
    "z": (0.0, 1.0, 0.0), "c": (0.0, -1.0, 0.0),  # strafe left / right (Pepper is holonomic)
}
HELP = "arrows/WASD drive, z/c strafe, space stop, q quit"


@dataclass
class Teleop:
    server: str
    token: str | None = None
    speed: float = 0.6
    rate_hz: float = 5.0
    release_s: float = 0.6   # > a terminal's auto-repeat delay (~0.5 s)

    def __post_init__(self) -> None:
        self.http = requests.Session()
        if self.token:
            self.http.headers["Authorization"] = f"Bearer {self.token}"

    def send(self, path: str, body: dict) -> str:
        try:
            r = self.http.post(f"{self.server}{path}", json=body, timeout=2)
        except requests.RequestException as exc:
            return f"server unreachable: {type(exc).__name__}"
        if r.status_code >= 400:
            try:
                return r.json()["error"]["message"]
            except (ValueError, KeyError, TypeError):
                return f"HTTP {r.status_code}"
        return ""

    def command(self, key: str) -> tuple[float, float, float] | None:
        base = KEYS.get(key.lower() if len(key) == 1 else key)
        return None if base is None else tuple(self.speed * v for v in base)

    def run(self, fd: int) -> None:
        current: tuple[float, float, float] | None = None
        last_key = last_send = 0.0
        period = 1.0 / self.rate_hz
        print(f"teleop on {self.server} — {HELP}\r", flush=True)
        while True:
            ready, _, _ = select.select([fd], [], [], period / 2)
            now = time.monotonic()
            if ready:
                key = os.read(fd, 16).decode(errors="ignore")
                if key in ("q", "Q", "\x03"):
                    break
                if key == " ":
                    current = None
                    self._status(self.send("/motion/stop", {}) or "stopped")
                    continue
                cmd = self.command(key)
                if cmd is not None:
                    if cmd != current:
                        last_send = 0.0
                    current, last_key = cmd, now
            if current is not None and now - last_key > self.release_s:
                current = None
                self._status(self.send("/motion/stop", {}) or "released: stopped")
            if current is not None and now - last_send >= period:
                vx, vy, wz = current
                self._status(self.send("/motion/move_toward", {"vx": vx, "vy": vy, "wz": wz})
                             or f"vx {vx:+.2f} vy {vy:+.2f} wz {wz:+.2f}")
                last_send = now
        self.send("/motion/stop", {})

    @staticmethod
    def _status(text: str) -> None:
        sys.stdout.write(f"\r\x1b[K{text}")
        sys.stdout.flush()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m server.teleop", description=f"keyboard teleop: {HELP}")
    p.add_argument("--server", default="http://127.0.0.1:5000/api/v1")
    p.add_argument("--token", default=os.environ.get("POLINAV_TOKEN"))
    p.add_argument("--speed", type=float, default=0.6, help="fraction of max velocity, 0..1")
    a = p.parse_args(argv)
    if not 0.0 < a.speed <= 1.0:
        print("server.teleop: --speed must be in (0, 1]", file=sys.stderr)
        return 2
    if not sys.stdin.isatty():
        print("server.teleop: needs an interactive terminal (stdin is not a tty); "
              "use POST /motion/move_toward for scripted driving", file=sys.stderr)
        return 2
    import termios
    import tty
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    tele = Teleop(a.server.rstrip("/"), a.token, a.speed)
    try:
        tty.setraw(fd)
        tele.run(fd)
    except KeyboardInterrupt:
        tele.send("/motion/stop", {})
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
