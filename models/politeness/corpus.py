"""The Stanford Politeness Corpus (Wikipedia part) and the scenario's politeness labels.

The corpus is never part of the repository: it is read from a path (default
../shared/data/stanford-politeness/wikipedia.annotated.csv beside the repo, or
$POLINAV_POLITENESS_CORPUS, or --corpus)."""
from __future__ import annotations

import csv
import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_CORPUS = ROOT.parent / "shared" / "data" / "stanford-politeness" / "wikipedia.annotated.csv"


@dataclass(frozen=True)
class Request:
    text: str
    score: float  # the corpus's normalized score (mean annotator z-score)

    @property
    def dop(self) -> float:
        """The regression target in [-1, 1]: tanh keeps the order and the sign."""
        return math.tanh(self.score)


def corpus_path(path: str | os.PathLike | None = None) -> Path:
    if path:
        return Path(path)
    env = os.environ.get("POLINAV_POLITENESS_CORPUS")
    return Path(env) if env else DEFAULT_CORPUS


def load_corpus(path: str | os.PathLike | None = None) -> list[Request]:
    """All requests of the CSV, or [] (with nothing raised) when the file is absent."""
    p = corpus_path(path)
    if not p.is_file():
        return []
    with p.open(encoding="utf-8", newline="") as fh:
        return [Request(row["Request"], float(row["Normalized Score"])) for row in csv.DictReader(fh)]


def file_sha256(path: str | os.PathLike) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def binary_labels(scores: np.ndarray) -> np.ndarray:
    """The 2013 protocol: 1 at/above the 3rd quartile, 0 at/below the 1st, -1 = left out."""
    q1, q3 = np.percentile(scores, [25, 75])
    out = np.full(len(scores), -1, dtype=np.int64)
    out[scores >= q3] = 1
    out[scores <= q1] = 0
    return out


def folds(n: int, k: int, seed: int) -> np.ndarray:
    """Fold id for every item, balanced and reproducible."""
    rng = np.random.default_rng(seed)
    ids = np.arange(n) % k
    rng.shuffle(ids)
    return ids
