"""Training loops: pre-training on the corpus, fine-tuning on the scenario without forgetting.

Forgetting is held off two ways at once: every fine-tuning step also takes a corpus batch
(rehearsal), and the weights are pulled towards the pre-trained ones (L2-SP, Li et al. 2018)."""
from __future__ import annotations

import random
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from models.politeness import strategies
from models.politeness.rnn import PolitenessRNN, RNNConfig, Vocab


@dataclass
class Encoded:
    """Texts turned into ids and strategy vectors once (not once per epoch)."""
    ids: list[list[int]]
    strat: np.ndarray
    y: np.ndarray

    @classmethod
    def of(cls, vocab: Vocab, texts: list[str], targets: list[float]) -> "Encoded":
        return cls([vocab.encode(t) for t in texts], strategies.matrix(texts),
                   np.asarray(targets, dtype=np.float32))

    def __len__(self) -> int:
        return len(self.ids)

    def tensors(self, idx: list[int]) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        seqs = [self.ids[i] for i in idx]
        ids = torch.zeros(len(seqs), max(len(s) for s in seqs), dtype=torch.long)
        for j, s in enumerate(seqs):
            ids[j, : len(s)] = torch.tensor(s)
        return ids, torch.from_numpy(self.strat[idx]), torch.from_numpy(self.y[idx])


@dataclass(frozen=True)
class FitConfig:
    epochs: int = 8
    batch: int = 32
    lr: float = 3e-3
    weight_decay: float = 1e-5
    mix_weight: float = 0.5   # corpus rehearsal loss weight during fine-tuning
    l2sp: float = 1e-3        # pull towards the pre-trained weights during fine-tuning
    seed: int = 13


def _batches(n: int, size: int, rng: random.Random, lengths: list[int]) -> list[list[int]]:
    """Shuffled batches of similar length (less padding, faster GRU on CPU)."""
    order = sorted(range(n), key=lambda i: (lengths[i], rng.random()))
    chunks = [order[i : i + size] for i in range(0, n, size)]
    rng.shuffle(chunks)
    return chunks


def seed_all(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def train(data: Encoded, cfg: RNNConfig, fc: FitConfig, init: PolitenessRNN | None = None,
          rehearse: Encoded | None = None, desc: str = "train", progress: bool = True) -> PolitenessRNN:
    """Fit a model on `data` (from scratch, or fine-tune `init` while rehearsing `rehearse`)."""
    seed_all(fc.seed)
    model = PolitenessRNN(cfg)
    anchor: list[torch.Tensor] = []
    if init is not None:
        model.load_state_dict(init.state_dict())
        anchor = [p.detach().clone() for p in model.parameters()]
    opt = torch.optim.Adam(model.parameters(), lr=fc.lr, weight_decay=fc.weight_decay)
    rng = random.Random(fc.seed)
    lengths = [len(s) for s in data.ids]
    mse = nn.MSELoss()
    for _ in tqdm(range(fc.epochs), desc=desc, disable=not progress, leave=False):
        model.train()
        for idx in _batches(len(data), fc.batch, rng, lengths):
            ids, strat, y = data.tensors(idx)
            loss = mse(model(ids, strat), y)
            if rehearse is not None and len(rehearse):
                ridx = rng.sample(range(len(rehearse)), min(fc.batch, len(rehearse)))
                rids, rstrat, ry = rehearse.tensors(ridx)
                loss = loss + fc.mix_weight * mse(model(rids, rstrat), ry)
            if anchor:
                loss = loss + fc.l2sp * sum(((p - a) ** 2).sum() for p, a in zip(model.parameters(), anchor))
            opt.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
    model.eval()
    return model


@torch.no_grad()
def predict_encoded(model: PolitenessRNN, data: Encoded, bs: int = 256) -> np.ndarray:
    model.eval()
    out = []
    for i in range(0, len(data), bs):
        ids, strat, _ = data.tensors(list(range(i, min(i + bs, len(data)))))
        out.append(model(ids, strat).numpy())
    return np.concatenate(out) if out else np.zeros(0, np.float32)
