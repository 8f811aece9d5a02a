"""Numpy inference of torch's bidirectional GRU (one layer, batch of one, float32).

Why: the understanding fast path (docs/speed.md) runs the HRNN and the politeness BiGRU without
importing torch (2.5-4 s of start-up); for one short utterance a numpy loop is also quicker than
torch's per-call overhead. Same equations and gate order (r, z, n) as torch.nn.GRU, read from
the same state-dict arrays; a sequence of one utterance has no padding, so this equals torch's
packed-sequence run over the real tokens (agreement is tested, tests/test_speed_paths.py).

`BiGRU.precompute(xs)` runs many sequences in one loop over time (the batch CLI's block of lines,
dialogue/nlu/__main__.py) and keeps the results for the calls that follow: each row goes through
the same per-row matrix-vector products and element-wise functions as a single call, so the
states are bit-identical (tested), for a fraction of the per-step numpy overhead."""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

__all__ = ["BiGRU", "sigmoid"]

CACHE = 1024  # precomputed sequences kept (a block is <= 64 lines, a few sequences each)


def sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


@dataclass
class _Dir:
    w_ih: np.ndarray  # (3H, D) transposed to (D, 3H) at build
    w_hh: np.ndarray  # (H, 3H)
    b_ih: np.ndarray  # (3H,)
    b_hh: np.ndarray  # (3H,)

    def run(self, x: np.ndarray, reverse: bool) -> np.ndarray:
        """Hidden states (T, H) over x (T, D), h0 = 0."""
        T = x.shape[0]
        H = self.w_hh.shape[0]
        gi = x @ self.w_ih + self.b_ih  # all input projections at once
        h = np.zeros(H, dtype=np.float32)
        out = np.empty((T, H), dtype=np.float32)
        steps = range(T - 1, -1, -1) if reverse else range(T)
        for t in steps:
            gh = h @ self.w_hh + self.b_hh
            g = gi[t]
            rz = sigmoid(g[:2 * H] + gh[:2 * H])  # r and z in one call: the same element-wise arithmetic
            n = np.tanh(g[2 * H:] + rz[:H] * gh[2 * H:])
            z = rz[H:]
            h = (1.0 - z) * n + z * h
            out[t] = h
        return out

    def run_many(self, xs: list[np.ndarray], reverse: bool) -> list[np.ndarray]:
        """run() over many sequences at once, sorted by length (longest first), so the rows still
        running at step s are a prefix; every row's arithmetic is run()'s (matmul of a (1, H) row
        stack is one matrix-vector product per row), so each result equals its own run()."""
        H = self.w_hh.shape[0]
        lens = np.array([x.shape[0] for x in xs])
        B, T = len(xs), int(lens[0])
        gi = np.zeros((B, T, 3 * H), dtype=np.float32)
        for b, x in enumerate(xs):
            gi[b, :len(x)] = x @ self.w_ih + self.b_ih  # as run() computes it, sequence by sequence
        h = np.zeros((B, 1, H), dtype=np.float32)
        out = np.zeros((B, T, H), dtype=np.float32)
        rows = np.arange(B)
        active = [int((lens > s).sum()) for s in range(T)]
        for s in range(T):
            k = active[s]
            pos = lens[:k] - 1 - s if reverse else np.full(k, s)
            gh = h[:k] @ self.w_hh + self.b_hh
            g = gi[rows[:k], pos][:, None, :]
            r = sigmoid(g[..., :H] + gh[..., :H])
            z = sigmoid(g[..., H:2 * H] + gh[..., H:2 * H])
            n = np.tanh(g[..., 2 * H:] + r * gh[..., 2 * H:])
            hk = (1.0 - z) * n + z * h[:k]
            h[:k] = hk
            out[rows[:k], pos] = hk[:, 0]
        return [out[b, :lens[b]] for b in range(B)]


@dataclass
class BiGRU:
    fwd: _Dir
    bwd: _Dir
    _done: "OrderedDict[bytes, np.ndarray]" = field(default_factory=OrderedDict, repr=False, compare=False)

    @classmethod
    def from_state(cls, state: dict[str, np.ndarray], prefix: str) -> "BiGRU":
        """From a torch state dict (as numpy arrays) of `nn.GRU(..., bidirectional=True)` named `prefix`."""
        def d(sfx: str) -> _Dir:
            f = lambda k: np.ascontiguousarray(np.asarray(state[f"{prefix}.{k}_l0{sfx}"], dtype=np.float32))
            return _Dir(f("weight_ih").T.copy(), f("weight_hh").T.copy(), f("bias_ih"), f("bias_hh"))
        extra = [k for k in state if k.startswith(prefix + ".") and "_l0" not in k or k.startswith(prefix + ".") and "_l1" in k]
        if extra:
            raise ValueError(f"{prefix}: only a one-layer GRU is supported, found {extra[:3]}")
        return cls(d(""), d("_reverse"))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """(T, 2H): forward and backward states concatenated, like torch's output."""
        if self._done:
            hit = self._done.pop(_key(x), None)
            if hit is not None:
                return hit
        return np.concatenate([self.fwd.run(x, False), self.bwd.run(x, True)], axis=1)

    def precompute(self, xs: list[np.ndarray]) -> list[np.ndarray]:
        """__call__ of each x (same order), computed together; the next __call__ with an equal x
        (same shape and bytes) returns its result once instead of computing it again."""
        xs = [np.ascontiguousarray(x, dtype=np.float32) for x in xs]
        order = sorted((i for i, x in enumerate(xs) if x.shape[0] > 0), key=lambda i: -xs[i].shape[0])
        res: list[np.ndarray | None] = [None] * len(xs)
        if order:
            part = [xs[i] for i in order]
            for i, f, b in zip(order, self.fwd.run_many(part, False), self.bwd.run_many(part, True)):
                res[i] = np.concatenate([f, b], axis=1)
        for i, x in enumerate(xs):
            if res[i] is None:
                res[i] = self(x)
            self._done[_key(x)] = res[i]
            while len(self._done) > CACHE:
                self._done.popitem(last=False)
        return res


def _key(x: np.ndarray) -> bytes:
    return str(x.shape).encode() + x.dtype.str.encode() + x.tobytes()
