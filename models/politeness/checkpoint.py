"""The shipped checkpoint: RNN weights + vocabulary + the linear head in model.pt, and
manifest.json with data hashes, seed, metrics, the blend weight and the discretisation
thresholds (their ONE home). `Predictor` is the shipped scorer built from them."""
from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass
from pathlib import Path

from typing import TYPE_CHECKING, Any

import numpy as np

from models.politeness import strategies
from models.politeness.head import EMB_TEXTS, LinearHead
from models.politeness.vocab import Vocab

if TYPE_CHECKING:  # torch, sklearn: imported only by the reference path (the fast one needs neither)
    import torch
    from models.politeness.corpus_model import CorpusModel
    from models.politeness.rnn import PolitenessRNN

FP32_DIR = Path(__file__).resolve().parents[1] / "checkpoints" / "politeness"
INT8_DIR = FP32_DIR.with_name("politeness-int8")  # the head trained on int8 MiniLM vectors (docs/speed.md)


def default_dir() -> Path:
    """POLINAV_POLITENESS_DIR (another checkpoint folder: evaluating a candidate before it is
    committed), else the checkpoint of POLINAV_ENCODER's vectors."""
    from models.encoder import vectors
    return Path(os.environ.get("POLINAV_POLITENESS_DIR") or (INT8_DIR if vectors() == "int8" else FP32_DIR))


CKPT_DIR = default_dir()  # at import (the command-line defaults); load() asks again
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


@dataclass
class Predictor:
    """DoP = (1 - c) * (w * RNN + (1 - w) * head) + c * corpus model (w = `rnn_weight`, w = 1 is
    the RNN alone; c = `corpus_weight`, 0 or no corpus model: the two-part blend)."""
    rnn: "PolitenessRNN | Any"  # torch, or models.politeness.rnn_np.NumpyPolitenessRNN (fast path)
    vocab: Vocab
    head: LinearHead | None
    rnn_weight: float
    thresholds: Thresholds
    manifest: dict
    corpus: "CorpusModel | None" = None
    corpus_weight: float = 0.0

    def rnn_dop(self, texts: list[str]) -> np.ndarray:
        if hasattr(self.rnn, "dop"):  # the numpy forward
            return np.asarray(self.rnn.dop(self.vocab, texts), dtype=np.float64)
        from models.politeness.rnn import predict
        return np.asarray(predict(self.rnn, self.vocab, texts), dtype=np.float64)

    def head_dop(self, texts: list[str]) -> np.ndarray:
        return self.head.dop(texts).astype(np.float64) if self.head else self.rnn_dop(texts)

    def corpus_dop(self, texts: list[str]) -> np.ndarray:
        return self.corpus.dop(texts).astype(np.float64) if self.corpus else np.zeros(len(texts))

    def raw_dop(self, texts: list[str]) -> np.ndarray:
        w = self.rnn_weight if self.head else 1.0
        d = w * self.rnn_dop(texts) if w > 0 else np.zeros(len(texts))
        if w < 1:
            d = d + (1 - w) * self.head_dop(texts)
        c = self.corpus_weight if self.corpus else 0.0
        if c > 0:
            d = (1 - c) * d + c * self.corpus_dop(texts)
        return np.clip(d, -1.0, 1.0)

    def dop(self, texts: list[str]) -> np.ndarray:
        """raw_dop with a monotonicity guard: an utterance with urgency markers ("now", "hurry",
        "!") never scores above the same utterance without them. The sentence embedding alone
        does not guarantee that ("can you go back now!" sits near enthusiastic, polite texts)."""
        scored, ix = self.scored_texts(texts)
        d = self.raw_dop(scored)
        out = d[: len(texts)].copy()
        for j, i in enumerate(ix):
            out[i] = min(out[i], d[len(texts) + j])
        return out


    @staticmethod
    def scored_texts(texts: list[str]) -> tuple[list[str], list[int]]:
        """What dop() scores: the texts, then the urgency-free variant of those that have one
        (their indices); the fast path prefetches their MiniLM vectors at the start of a turn."""
        plain = [strategies.without_urgency(t) for t in texts]
        ix = [i for i, p in enumerate(plain) if p is not None]
        return list(texts) + [plain[i] for i in ix], ix

    def encoder_texts(self, texts: list[str]) -> list[str]:
        """The texts dop(texts) gives MiniLM (none when the head reads no embedding)."""
        if not (self.head and self.head.emb_scale > 0):
            return []
        return list(dict.fromkeys(self.head.encoder_texts(self.scored_texts(texts)[0])))


def _half(t: "torch.Tensor") -> "torch.Tensor":
    return t.half() if t.is_floating_point() else t


def save(model: "PolitenessRNN", vocab: Vocab, head: LinearHead | None, manifest: dict,
         directory: Path = CKPT_DIR, corpus_model: "CorpusModel | None" = None) -> Path:
    import torch
    if not hasattr(model, "state_dict"):
        raise TypeError("checkpoint.save needs the torch PolitenessRNN; load with checkpoint.load(fast=False) to re-save")
    directory.mkdir(parents=True, exist_ok=True)
    # fp16 halves the file; inference runs in fp32 (the rounding is far below the class margins)
    blob = {"config": dataclasses.asdict(model.cfg), "vocab": vocab.itos,
            "state": {k: _half(v) for k, v in model.state_dict().items()}}
    if head is not None:
        s = head.to_state()
        blob["head"] = {"words": s["words"], "n_max": s["n_max"], "emb_scale": s["emb_scale"],
                        **{k: _half(torch.tensor(s[k])) for k in ("idf", "coef", "intercept")}}
    if corpus_model is not None:
        c = corpus_model.to_state()
        blob["corpus_model"] = {"words": c["words"], "intercept": c["intercept"], "C": c["C"],
                                "emb_scale": c["emb_scale"], "strat_scale": c["strat_scale"],
                                **{k: _half(torch.tensor(c[k])) for k in ("idf", "coef")}}
    torch.save(blob, directory / "model.pt")
    (directory / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return directory / "model.pt"


def load(directory: Path | None = None, fast: bool | None = None) -> Predictor:
    """The shipped scorer (default: default_dir()). `fast` (default: POLINAV_ENCODER is not torch,
    docs/speed.md): the same arrays read without torch (models.ptread) and the BiGRU run in numpy;
    otherwise the torch model. The head reads the MiniLM vectors its manifest says it was trained on."""
    from models.encoder import backend, for_vectors
    directory = Path(directory or default_dir())
    if fast is None:
        fast = backend() != "torch"
    if fast:
        from models import ptread
        from models.politeness.rnn_np import NumpyPolitenessRNN
        blob = ptread.load(directory / "model.pt")
        arr = lambda v: np.asarray(v, dtype=np.float32)
        model: Any = NumpyPolitenessRNN.from_state(blob["config"], blob["state"])
    else:
        import torch
        from models.politeness.rnn import PolitenessRNN, RNNConfig
        blob = torch.load(directory / "model.pt", map_location="cpu", weights_only=True)
        arr = lambda v: v.float().numpy()
        model = PolitenessRNN(RNNConfig(**blob["config"]))
        model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in blob["state"].items()})
        model.eval()
    head = None
    if "head" in blob:
        h = blob["head"]
        head = LinearHead.from_state({"words": h["words"], "n_max": h["n_max"], "emb_scale": h.get("emb_scale", 0.0),
                                      **{k: arr(h[k]) for k in ("idf", "coef", "intercept")}})
    manifest = json.loads((directory / "manifest.json").read_text())
    if head is not None:
        head.encoder_backend = for_vectors(manifest.get("encoder_vectors", "fp32"), fast)
    if head is not None:
        head.emb_text = manifest.get("head_emb_text", "text")
        if head.emb_text not in EMB_TEXTS:
            raise ValueError(f"{directory / 'manifest.json'}: head_emb_text {head.emb_text!r} is not one of {EMB_TEXTS}")
    cm = None
    if blob.get("corpus_model") is not None:
        from models.politeness.corpus_model import CorpusModel
        c = blob["corpus_model"]
        cm = CorpusModel.from_state({**c, **{k: arr(c[k]) for k in ("idf", "coef")}})
    return Predictor(model, Vocab(list(blob["vocab"])), head, float(manifest.get("rnn_weight", 1.0)),
                     thresholds_of(manifest), manifest, cm, float(manifest.get("corpus_weight", 0.0)))


def thresholds_of(manifest: dict) -> Thresholds:
    t = manifest.get("thresholds") or {}
    return Thresholds(float(t.get("low", DEFAULT_THRESHOLDS[0])), float(t.get("high", DEFAULT_THRESHOLDS[1])))
