"""Sim figures on this machine: steps per second with lasers on (and the real-time factor at
dt = 10 ms), one laser scan, one depth (virtual laser) scan, world build time (lab, warehouse)."""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from robot_sim import PepperSim

ROOT = Path(__file__).resolve().parents[1]
WAREHOUSE = ROOT.parent / "shared" / "data" / "maps" / "nav2" / "warehouse.yaml"


def _stats(name: str, xs: list[float], unit: str = "ms", scale: float = 1e3) -> None:
    a = np.asarray(xs) * scale
    print(f"{name:<38} median {np.median(a):8.3f} {unit}  p95 {np.percentile(a, 95):8.3f}  "
          f"p99 {np.percentile(a, 99):8.3f}  (n={len(a)})")


def _load(path: Path):
    from server.navigation.map_io import load_map
    g = load_map(path)
    return g, g.occupied | g.unknown


def _build(path: Path, repeats: int) -> PepperSim:
    g, walls = _load(path)
    times, sim = [], None
    for _ in range(repeats):
        if sim is not None:
            sim.shutdown()
        t0 = time.perf_counter()
        sim = PepperSim(walls, g.resolution, g.origin, start=_free_start(g))
        times.append(time.perf_counter() - t0)
    _stats(f"world build {path.stem} ({len(sim.world.rects)} rects)", times)
    return sim


def _free_start(g) -> tuple[float, float, float]:
    if g.name == "lab":
        return (2.5, 2.5, math.pi / 2)
    free = np.argwhere(g.data == 0)
    r, c = free[len(free) // 2]
    x, y = g.cell_to_world(r, c)
    return (x, y, 0.0)


def main() -> int:
    lab = _build(ROOT / "data" / "maps" / "lab.yaml", 5)
    # stepping while driving (collision checks every step, lasers at 10 Hz)
    lab.move_toward(0.0, 0.0, 0.5)
    lab.move(0.2, 0.0, 0.3)
    per_step = []
    for _ in range(2000):
        t0 = time.perf_counter()
        lab.step()
        per_step.append(time.perf_counter() - t0)
    _stats("sim step (driving, lasers 10 Hz)", per_step)
    sps = len(per_step) / float(np.sum(per_step))   # mean: includes the laser steps
    print(f"{'steps per second (mean step)':<38} {sps:8.0f}  real-time factor at dt=10 ms: {sps * lab.dt:6.1f}x")
    _stats("laser scan (45 rays)", [_timed(lab.scan_now) for _ in range(300)])
    _stats("depth scan 160x120 (render + convert)", [_timed(lab.get_depth_scan) for _ in range(40)])
    lab.shutdown()
    # threaded: how much sim time passes per wall second when asked for time_scale N
    g, walls = _load(ROOT / "data" / "maps" / "lab.yaml")
    for scale in (1.0, 20.0, 100.0):
        sim = PepperSim(walls, g.resolution, g.origin, start=_free_start(g), time_scale=scale)
        sim.move(0.2, 0.0, 0.3)
        sim.start()
        t0, s0 = time.perf_counter(), sim.time()
        time.sleep(1.5)
        rate = (sim.time() - s0) / (time.perf_counter() - t0)
        print(f"{f'threaded sim, time_scale {scale:g}':<38} {rate:8.1f} sim s per wall s")
        sim.shutdown()
    if WAREHOUSE.exists():
        wh = _build(WAREHOUSE, 2)
        wh.move(0.3, 0.0, 0.2)
        _stats("warehouse sim step (driving)", [_timed(wh.step) for _ in range(500)])
        _stats("warehouse depth scan", [_timed(wh.get_depth_scan) for _ in range(20)])
        wh.shutdown()
    else:
        print(f"(warehouse map not found at {WAREHOUSE}: skipped)")
    return 0


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    raise SystemExit(main())
