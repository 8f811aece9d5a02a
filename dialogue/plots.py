"""Plot the robot's internal state over an interaction (cf. the paper's Figure 6).

`python -m dialogue.plots LOG.jsonl -o FILE.png` reads a session log (`--log`) and draws, per
visitor turn: the utterance DoP and the cumulative DoP, the navigation speed (max_vel_xy), the
head pitch, the voice pitch, and the LED colour — the state the server reports in /state
right after each turn. Turns logged without a robot have no state and are left blank.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_log(path: Path) -> list[dict[str, Any]]:
    """The records of a JSON-lines log; a clear error names a broken line."""
    records = []
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip():
            continue
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}:{n}: not a JSON line ({exc.msg})") from exc
    return records


def turn_series(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-turn arrays (NaN where a turn has no robot state)."""
    turns = [r for r in records if r.get("type") == "turn"]
    if not turns:
        raise ValueError("the log has no turns to plot")

    def actuator(t: dict[str, Any], key: str) -> float:
        state = t.get("state") or {}
        value = (state.get("actuators") or {}).get(key)
        return float(value) if isinstance(value, (int, float)) else np.nan

    led = []
    for t in turns:
        rgb = ((t.get("state") or {}).get("actuators") or {}).get("led_rgb")
        led.append([float(c) for c in rgb[:3]] if isinstance(rgb, list) and len(rgb) >= 3 else [1, 1, 1])
    arrivals, seen = [], 0
    for r in records:                 # where in the turn sequence the robot reached a place
        seen += r.get("type") == "turn"
        if r.get("type") == "event" and r.get("event") in ("arrived", "aborted"):
            arrivals.append((seen - 0.5, r.get("location") or "", r["event"]))
    return {
        "arrivals": arrivals,
        "labels": [f"{i + 1}\n{t.get('act') or '?'}" for i, t in enumerate(turns)],
        "users": [t.get("user", "") for t in turns],
        "dop": np.array([float(t.get("dop") or 0.0) for t in turns]),
        "dop_sum": np.array([float((t.get("state") or {}).get("dop_sum", np.nan)) for t in turns]),
        "max_vel_xy": np.array([actuator(t, "max_vel_xy") for t in turns]),
        "head_pitch": np.array([actuator(t, "head_pitch") for t in turns]),
        "voice_pitch": np.array([actuator(t, "voice_pitch") for t in turns]),
        "led": np.clip(np.array(led, dtype=float), 0.0, 1.0),
    }


def plot(records: list[dict[str, Any]], out: Path, title: str | None = None) -> Path:
    s = turn_series(records)
    x = np.arange(len(s["labels"]))
    fig, axes = plt.subplots(5, 1, figsize=(max(7.0, 0.55 * len(x) + 3), 10), sharex=True,
                             gridspec_kw={"height_ratios": [3, 2, 2, 2, 0.8]})
    ax = axes[0]
    ax.bar(x, s["dop"], color=["tab:green" if d > 0 else "tab:red" for d in s["dop"]], alpha=0.45,
           label="utterance DoP")
    ax2 = ax.twinx()
    ax2.plot(x, s["dop_sum"], "k.-", label="cumulative DoP (server)")
    ax.set_ylabel("DoP")
    ax.set_ylim(-1.05, 1.05)
    ax2.set_ylabel("cumulative DoP")
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    for axis, key, label in ((axes[1], "max_vel_xy", "max speed (m/s)"),
                             (axes[2], "head_pitch", "head pitch (rad,\n+ = down)"),
                             (axes[3], "voice_pitch", "voice pitch")):
        axis.step(x, s[key], where="mid", color="tab:blue")
        axis.plot(x, s[key], "o", color="tab:blue", ms=3)
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    for n, (xpos, location, event) in enumerate(s["arrivals"]):
        colour = "tab:green" if event == "arrived" else "tab:red"
        for axis in axes[:4]:
            axis.axvline(xpos, color=colour, ls="--", lw=0.8)
        label = location if event == "arrived" else f"{event} {location}"
        ax.annotate(label, (xpos, 1.02 + 0.07 * (n % 2)), xycoords=("data", "axes fraction"),
                    fontsize=7, ha="center", color=colour)
    axes[4].imshow(s["led"][np.newaxis, :, :], aspect="auto",
                   extent=(-0.5, len(x) - 0.5, 0, 1))
    axes[4].set_yticks([])
    axes[4].set_ylabel("LEDs")
    axes[4].set_xticks(x)
    axes[4].set_xticklabels(s["labels"], fontsize=7)
    fig.suptitle(title or "Robot state over the interaction")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m dialogue.plots", description=__doc__.split("\n")[0])
    p.add_argument("log", type=Path, help="session log (JSON lines) written with --log")
    p.add_argument("-o", "--output", type=Path, default=None, help="PNG file (default: LOG.png)")
    p.add_argument("--title", default=None)
    args = p.parse_args(argv)
    try:
        out = plot(read_log(args.log), args.output or args.log.with_suffix(".png"), args.title)
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
