"""`make train`: rebuild every model from data/ (and ../shared where present), reproducibly.
Each model package has a `train` module with `main(argv)`; they run in this order."""
from __future__ import annotations

import importlib
import sys

STAGES = ["models.nlu.train", "models.politeness.train"]


def main(argv: list[str] | None = None) -> int:
    for name in STAGES:
        print(f"== {name}", flush=True)
        rc = importlib.import_module(name).main(argv or [])
        if rc:
            return rc
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
