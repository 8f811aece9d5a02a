"""`python -m server.plots behaviour -o behaviour.png`: the behaviour model (data/behaviour.yaml)
drawn like Figure 3 of Bothe et al. 2018 — every actuator against the cumulative DoP."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from server.config import DATA, ConfigError
from server.state_manager import BehaviourModel, load_behaviour


def plot_behaviour(model: BehaviourModel, out: str | Path) -> Path:
    """Four panels over the saturating cumulative DoP sum; returns the PNG path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo, hi = model.sum_range
    s = np.linspace(lo - 1, hi + 1, 400)
    clamped = np.clip(s, lo, hi)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax = axes[0, 0]
    rgb = np.array([[model.led_rgb(v, k) for k in "rgb"] for v in clamped])
    for i, (k, colour) in enumerate(zip("rgb", ("tab:red", "tab:green", "tab:blue"))):
        ax.plot(s, rgb[:, i], color=colour, label=k)
    ax.imshow(rgb[None, :, :], extent=(s[0], s[-1], -0.25, -0.05), aspect="auto")
    ax.set_ylim(-0.3, 1.05)
    ax.set_title("LED colour (face, shoulders)")
    ax.legend(loc="center right", fontsize=8)
    panels = ((axes[0, 1], model.head_pitch, "head pitch (rad, + = down)"),
              (axes[1, 0], model.voice_pitch, "voice pitch (pitchShift)"),
              (axes[1, 1], model.max_vel_xy, "navigation speed (m/s)"))
    for ax, curve, title in panels:
        ax.plot(s, [curve(v) for v in clamped], color="black")
        ax.scatter(curve.x, curve.ys["y"], color="tab:orange", zorder=3, s=15)
        ax.set_title(title)
    for ax in axes.flat:
        ax.axvspan(s[0], lo, color="0.9", zorder=0)
        ax.axvspan(hi, s[-1], color="0.9", zorder=0)
        ax.axvline(0, color="0.6", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("cumulative DoP (impolite  <-  0  ->  polite); grey: saturated")
    fig.suptitle("polinav behaviour model (data/behaviour.yaml)")
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m server.plots")
    p.add_argument("what", choices=["behaviour"])
    p.add_argument("-o", "--output", default="behaviour.png")
    p.add_argument("--behaviour", default=str(DATA / "behaviour.yaml"))
    a = p.parse_args(argv)
    try:
        path = plot_behaviour(load_behaviour(a.behaviour), a.output)
    except ConfigError as exc:
        print(f"server.plots: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
