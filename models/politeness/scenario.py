"""The guide scenario's politeness labels: the NLU dataset (models/nlu/dataset.py) plus our
own hand-written examples (data/politeness/scenario.yaml), relabelled to scenario.md's scheme.

The NLU dataset is another engineer's module: when it is absent or broken we go on with our
own examples only (and say so), never crash."""
from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
OWN = ROOT / "data" / "politeness" / "scenario.yaml"
NATURAL = ROOT / "data" / "nlu" / "dev_natural.yaml"  # blind, independently written: REPORT only


@dataclass(frozen=True)
class Labelled:
    text: str
    label: int  # 1 polite, 0 neutral, -1 impolite
    source: str  # "nlu" | "own"


@lru_cache(maxsize=1)
def _spec() -> dict:
    return yaml.safe_load(OWN.read_text(encoding="utf-8"))


def _relabel(text: str, label: int) -> int:
    for rule in _spec().get("relabel", []):
        if label == 0 and re.search(rule["pattern"], text):
            return int(rule["to"])
    return label


def own_examples() -> list[Labelled]:
    return [Labelled(str(t), int(lab), "own") for lab, texts in _spec()["examples"].items() for t in texts]


def nlu_streams() -> str | None:
    """Which draw of the NLU train split this model trains and is measured on (`nlu_random_streams`
    in data/politeness/scenario.yaml; None = templates.yaml's own). Pinned to the draw the shipped
    checkpoint was trained on, so an NLU retrain on another draw leaves it valid: its held-out
    split stays free of its training texts (docs/politeness.md)."""
    return _spec().get("nlu_random_streams")


def nlu_examples(split: str) -> tuple[list[Labelled], str]:
    """(examples with a politeness label, a note on what happened)."""
    try:
        from models.nlu import dataset
        exs = dataset.load_examples(split, nlu_streams())
    except Exception as exc:  # noqa: BLE001 - another area's module: absent or mid-edit
        return [], f"NLU dataset unavailable ({type(exc).__name__}: {exc})"
    out = [Labelled(e.text, _relabel(e.text, int(e.politeness)), "nlu")
           for e in exs if e.politeness is not None]
    return out, f"NLU dataset {split}: {len(out)} labelled examples"


def train_examples() -> tuple[list[Labelled], str]:
    nlu, note = nlu_examples("train")
    return nlu + own_examples(), note


def heldout_examples() -> tuple[list[Labelled], str]:
    return nlu_examples("heldout")


def natural_examples() -> tuple[list[Labelled], str]:
    """The blind natural dev set (rows [text, act, slots, politeness]), never trained or tuned on:
    a visitor-set proxy for the figures and for error analysis."""
    try:
        rows = (yaml.safe_load(NATURAL.read_text(encoding="utf-8")) or {}).get("examples") or []
        out = [Labelled(str(r[0]), int(r[3]), "natural") for r in rows
               if isinstance(r, list) and len(r) >= 4 and r[3] in (-1, 0, 1)]
    except Exception as exc:  # noqa: BLE001 - another engineer's file, maybe mid-edit or absent
        return [], f"natural dev set unavailable ({type(exc).__name__}: {exc})"
    return out, f"natural dev set: {len(out)} labelled utterances"


def nlu_hash() -> str | None:
    """The NLU dataset's own hash (models.nlu.dataset.data_hash), None when unavailable."""
    try:
        from models.nlu import dataset
        return str(dataset.data_hash(nlu_streams()))
    except Exception:  # noqa: BLE001
        return None


def data_hash() -> str:
    h = hashlib.sha256(OWN.read_bytes())
    try:
        from models.nlu import dataset
        h.update(dataset.data_hash(nlu_streams()).encode())
    except Exception:  # noqa: BLE001
        h.update(b"no-nlu")
    return h.hexdigest()
