"""The shipped checkpoint: weights + vocabulary + config in model.pt, and manifest.json with
data hashes, seed, metrics and the discretisation thresholds (their ONE home)."""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import torch

from models.politeness.rnn import PolitenessRNN, RNNConfig, Vocab

CKPT_DIR = Path(__file__).resolve().parents[1] / "checkpoints" / "politeness"
DEFAULT_THRESHOLDS = (-1 / 3, 1 / 3)


@dataclass(frozen=True)
class Thresholds:
    """DoP < low -> impolite (-1); DoP >= high -> polite (1); otherwise neutral (0)."""
    low: float = DEFAULT_THRESHOLDS[0]
    high: float = DEFAULT_THRESHOLDS[1]

    def classify(self, dop: float) -> int:
        """The one DoP -> class function used everywhere (score(), evaluation, tests)."""
        if dop >= self.high:
            return 1
        if dop < self.low:
            return -1
        return 0


def save(model: PolitenessRNN, vocab: Vocab, manifest: dict, directory: Path = CKPT_DIR) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    # fp16 halves the file; the scorer runs in fp32 (the rounding is far below the class margins)
    state = {k: v.half() if v.is_floating_point() else v for k, v in model.state_dict().items()}
    torch.save({"config": dataclasses.asdict(model.cfg), "vocab": vocab.itos, "state": state},
               directory / "model.pt")
    (directory / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return directory / "model.pt"


def load(directory: Path = CKPT_DIR) -> tuple[PolitenessRNN, Vocab, dict]:
    blob = torch.load(directory / "model.pt", map_location="cpu", weights_only=True)
    model = PolitenessRNN(RNNConfig(**blob["config"]))
    model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in blob["state"].items()})
    model.eval()
    manifest = json.loads((directory / "manifest.json").read_text())
    return model, Vocab(list(blob["vocab"])), manifest


def thresholds_of(manifest: dict) -> Thresholds:
    t = manifest.get("thresholds") or {}
    return Thresholds(float(t.get("low", DEFAULT_THRESHOLDS[0])), float(t.get("high", DEFAULT_THRESHOLDS[1])))
