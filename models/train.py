"""`make train`: rebuild every model from data/ (and ../shared where present), reproducibly."""
from __future__ import annotations

import sys

from models.stages import run_stages

STAGES = ["models.nlu.train", "models.politeness.train"]

if __name__ == "__main__":
    sys.exit(run_stages(STAGES, sys.argv[1:]))
