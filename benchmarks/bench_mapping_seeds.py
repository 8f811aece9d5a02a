"""Whole-lab exploration on several seeds (stepped sim, noise 0.03, lasers + depth) with a
setting changed: median and worst coverage, wall precision / recall and ATE. One run is
chaotic (an early wrong snap decides its ATE), so settings are compared on seeds named before
measuring, by median and worst. Not in `make test` (each seed is 4-8 CPU minutes). Run:
`python -m benchmarks.bench_mapping_seeds --seeds 0 1 2 3 4 --set loop.old_span_m=4`; with `--driven`,
the operator's driven route on those seeds instead (short: ~10 CPU s a seed)."""
from __future__ import annotations

import argparse
import sys

from benchmarks.bench_mapping import driven_runs, explore_seeds


def configured(settings: list[str]):
    """data/mapping.yaml with `section.key=value` overrides (the value's type is the default's)."""
    from server.mapping.config import MappingConfig
    cfg = MappingConfig.load()
    for item in settings:
        path, _, value = item.partition("=")
        *parents, key = path.split(".")
        obj = cfg
        for p in parents:
            obj = getattr(obj, p)
        old = getattr(obj, key)   # AttributeError names a wrong key
        setattr(obj, key, type(old)(value) if not isinstance(old, bool) else value.lower() in ("1", "true", "yes"))
    return cfg


def run(seeds: list[int], settings: list[str], max_robot_s: float = 1500.0) -> list[dict]:
    return explore_seeds(seeds, max_robot_s, configured(settings), label=" " + (" ".join(settings) or "shipped defaults"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--set", dest="settings", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ap.add_argument("--max-robot-s", type=float, default=1500.0)
    ap.add_argument("--driven", action="store_true", help="the operator's driven route on these seeds instead (74 robot s each)")
    a = ap.parse_args(argv or [])   # make bench calls main() with no arguments: the defaults
    if a.driven:
        driven_runs(a.seeds, configured(a.settings), " " + (" ".join(a.settings) or "shipped defaults"))
    else:
        run(a.seeds, a.settings, a.max_robot_s)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
