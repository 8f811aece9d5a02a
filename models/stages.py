"""Runs the per-model stages of `make train` / `make eval`: each named module has
`main(argv) -> int`; they run in order and the first failure stops the run."""
from __future__ import annotations

import importlib


def run_stages(modules: list[str], argv: list[str]) -> int:
    for name in modules:
        print(f"== {name}", flush=True)
        rc = importlib.import_module(name).main(argv)
        if rc:
            return rc
    return 0
