"""`make eval`: evaluate every model (held-out split, cross-validation) and print the tables."""
from __future__ import annotations

import sys

from models.stages import run_stages

STAGES = ["models.nlu.evaluate", "models.politeness.evaluate"]

if __name__ == "__main__":
    sys.exit(run_stages(STAGES, sys.argv[1:]))
