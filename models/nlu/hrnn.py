"""The hierarchical RNN of Bothe et al. (ICSR 2018), Figure 2, in PyTorch.

Layer 1: a bidirectional GRU over the tokens; its hidden states are `utt_rep1` (pooled -> dialogue act).
Layer 2: a GRU over the sequence of layer-1 states; pooled `utt_rep2` -> slot (none, room, direction).
Layer 3: a GRU over the layer-2 states; pooled -> slot value, where the detected slot is the switch
that masks which values are allowed (a room slot can only yield a room, ...). "none" is a value too:
"take me somewhere" is TakeToPlace whose room value is none, so the model need not invent a room.

Wide & deep act head (optional, `sent_dim` > 0): the frozen all-MiniLM-L6-v2 sentence embedding of
the utterance (models/encoder.py) is concatenated with layer 1's pooled utt_rep1 before the act
classifier, so phrasings far from the templates still land near their act; the three RNN layers
are unchanged and are still what decode the slot and its value.

Tokens are embedded as word vector + mean of hashed character 3-grams (fastText style), so typos
and unseen words ("retial", "healthcre") still land near the words they resemble; training uses word
dropout so the model learns to lean on the n-grams. Empty input is a single <empty> token.
"""
from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import torch
from torch import nn

from models.nlu.dataset import ACT_SLOT, ACTS, SLOT_VALUES
# the tokenizer and label constants live in a torch-free module (the fast path reads them): re-exported
from models.nlu.tokenizer import (EMPTY, MAX_TOKENS, NO_VALUE, PAD, SLOTS, UNK, VALUES,  # noqa: F401
                                  HRNNConfig, Tokenizer)


def _pool(states: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Max over valid time steps concatenated with the mean: robust for 1- to 40-word inputs."""
    m = mask.unsqueeze(-1)
    mx = states.masked_fill(~m, -1e4).max(dim=1).values
    mean = (states * m).sum(1) / m.sum(1).clamp(min=1)
    return torch.cat([mx, mean], dim=-1)


class HRNN(nn.Module):
    """Three stacked RNN layers, each with its own head (act, slot, value)."""

    def __init__(self, vocab_size: int, cfg: HRNNConfig) -> None:
        super().__init__()
        self.cfg = cfg
        h = cfg.hidden
        self.word = nn.Embedding(vocab_size, cfg.emb_dim, padding_idx=0)
        self.grams = nn.EmbeddingBag(cfg.ngram_buckets, cfg.emb_dim, mode="mean", padding_idx=0)
        self.drop = nn.Dropout(cfg.dropout)
        self.rnn1 = nn.GRU(cfg.emb_dim, h, batch_first=True, bidirectional=True)
        self.rnn2 = nn.GRU(2 * h, h, batch_first=True, bidirectional=True)
        self.rnn3 = nn.GRU(2 * h, h, batch_first=True, bidirectional=True)
        self.act_head = nn.Linear(4 * h + cfg.sent_dim, len(ACTS))
        self.slot_head = nn.Linear(4 * h + len(ACTS), len(SLOTS))
        self.value_head = nn.Linear(4 * h, len(VALUES))
        # value mask per slot: the switch of layer 3
        mask = torch.zeros(len(SLOTS), len(VALUES), dtype=torch.bool)
        for s, name in enumerate(SLOTS):
            for v, value in enumerate(VALUES):
                mask[s, v] = value == NO_VALUE or (name != "none" and value in SLOT_VALUES[name])
        self.register_buffer("value_mask", mask)

    def _run(self, rnn: nn.GRU, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        packed = nn.utils.rnn.pack_padded_sequence(x, lengths, batch_first=True, enforce_sorted=False)
        out, _ = rnn(packed)
        out, _ = nn.utils.rnn.pad_packed_sequence(out, batch_first=True, total_length=x.shape[1])
        return out

    def forward(self, ids: torch.Tensor, grams: torch.Tensor, lengths: torch.Tensor,
                slot: torch.Tensor | None = None, sent: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
        """Logits for act, slot and value. `slot` (teacher forcing: the slot type the gold act
        takes) picks the value mask in training; at inference the predicted slot does. `sent`
        [B, sent_dim] is the sentence embedding the wide & deep act head needs (when sent_dim > 0)."""
        B, T = ids.shape
        g = self.grams(grams.view(B * T, -1)).view(B, T, -1)
        x = self.drop(self.word(ids) + g)
        mask = torch.arange(T).unsqueeze(0) < lengths.unsqueeze(1)
        utt_rep1 = self._run(self.rnn1, x, lengths)
        pooled1 = _pool(utt_rep1, mask)
        if self.cfg.sent_dim:
            if sent is None or sent.shape != (B, self.cfg.sent_dim):
                raise ValueError(f"this HRNN needs sentence embeddings [B, {self.cfg.sent_dim}]")
            pooled1 = torch.cat([pooled1, sent], dim=-1)
        act = self.act_head(self.drop(pooled1))
        utt_rep2 = self._run(self.rnn2, self.drop(utt_rep1), lengths)
        slot_logits = self.slot_head(torch.cat([self.drop(_pool(utt_rep2, mask)),
                                                act.softmax(-1).detach()], dim=-1))
        rep3 = self._run(self.rnn3, self.drop(utt_rep2), lengths)
        raw = self.value_head(self.drop(_pool(rep3, mask)))
        switch = slot if slot is not None else slot_logits.argmax(-1)
        value = raw.masked_fill(~self.value_mask[switch], -1e4)
        return {"act": act, "slot": slot_logits, "value": value, "value_raw": raw}


def slot_target(act: str, slots: dict[str, str]) -> tuple[int, int, int]:
    """(slot index, value-mask switch, value index or -100 = ignore) for one example.

    The slot head learns whether a value is present (none for "take me somewhere"); the value head
    is switched by the slot type the act takes and learns the value *or* "none", so an act that
    names no value trains the value layer to say so."""
    name = ACT_SLOT.get(act)
    if not name:
        return 0, 0, -100
    if name not in slots:
        return 0, SLOTS.index(name), VALUES.index(NO_VALUE)
    return SLOTS.index(name), SLOTS.index(name), VALUES.index(slots[name])


def save(model: HRNN, tok: Tokenizer, path: Path) -> None:
    """weights.pt (state dict) + tokenizer.json (vocabulary and config) in one folder."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    torch.save(model.state_dict(), path / "weights.pt")
    from models.encoder import vectors
    meta = {"vocab": tok.vocab, "config": asdict(model.cfg), "acts": list(ACTS), "slots": list(SLOTS),
            "values": list(VALUES)}
    if model.cfg.sent_dim:  # which MiniLM vectors it was trained on (absent: fp32, before int8 existed)
        meta["encoder_vectors"] = vectors()
    (path / "tokenizer.json").write_text(json.dumps(meta))


def load(path: Path) -> tuple[HRNN, Tokenizer]:
    path = Path(path)
    meta = json.loads((path / "tokenizer.json").read_text())
    if meta["acts"] != list(ACTS) or meta["values"] != list(VALUES):
        raise ValueError(f"checkpoint {path} was trained for other labels; run python -m models.nlu.train")
    cfg = HRNNConfig(**meta["config"])
    tok = Tokenizer(meta["vocab"], cfg)
    model = HRNN(len(tok.vocab), cfg)
    model.load_state_dict(torch.load(path / "weights.pt", map_location="cpu", weights_only=True))
    model.eval()
    return model, tok
