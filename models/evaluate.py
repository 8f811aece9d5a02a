"""`make eval`: evaluate every model (held-out split, cross-validation) and print the tables.
Each model package has a `evaluate` module with `main(argv)`; they run in this order."""
from __future__ import annotations

import importlib
import sys

STAGES = ["models.nlu.evaluate", "models.politeness.evaluate"]


def main(argv: list[str] | None = None) -> int:
    for name in STAGES:
        print(f"== {name}", flush=True)
        rc = importlib.import_module(name).main(argv or [])
        if rc:
            return rc
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
