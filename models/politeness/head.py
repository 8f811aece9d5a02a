"""A linear 3-class head over tf-idf word n-grams + politeness strategies (+ MiniLM embeddings).

Why: on short scenario requests the exact wording ("could you", "now", "hurry up") decides the
class, and a regularised linear model over n-grams learns that from few examples; the RNN
brings the corpus's graded notion of politeness. The shipped DoP blends the two
(see pipeline.Blend). Inference needs no pickle: the vocabulary, idf and weights are plain
arrays saved in the checkpoint. With `emb_scale > 0` the all-MiniLM-L6-v2 sentence vector
(models.encoder), times emb_scale, is a third feature block: it carries paraphrase-level meaning
that n-grams miss (+4 points on the corpus, see docs/politeness.md)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from models import encoder
from models.politeness import strategies
from models.politeness.text import nlu_words, tokenize

if TYPE_CHECKING:  # scipy / sklearn: training and the reference path only (the fast path needs neither)
    from scipy.sparse import csr_matrix

CLASSES = (-1, 0, 1)
EMB_TEXTS = ("text", "nlu_words")  # what MiniLM reads: the scored text itself, or the NLU's form of it


def encoder_texts(texts: list[str], emb_text: str) -> list[str]:
    """What MiniLM reads for `texts` in the `emb_text` form ("nlu_words": text.nlu_words, the row
    the NLU encodes for the same turn, so a turn needs one MiniLM row, not two)."""
    if emb_text not in EMB_TEXTS:
        raise ValueError(f"emb_text {emb_text!r} is not one of {EMB_TEXTS}")
    return [nlu_words(t) for t in texts] if emb_text == "nlu_words" else list(texts)


def _ngrams(tokens: list[str], n_max: int) -> list[str]:
    out = []
    for n in range(1, n_max + 1):
        out.extend(" ".join(tokens[i : i + n]) for i in range(len(tokens) - n + 1))
    return out


def tfidf_entries(terms: list[str], vocab: dict[str, int], idf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(columns, values) of one text's tf-idf row: raw counts x idf, l2-normalised."""
    counts: dict[int, int] = {}
    for g in terms:
        j = vocab.get(g)
        if j is not None:
            counts[j] = counts.get(j, 0) + 1
    if not counts:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.float32)
    js = np.fromiter(counts, dtype=np.int64)
    v = np.fromiter(counts.values(), dtype=np.float32) * idf[js]
    return js, v / np.linalg.norm(v)


def tfidf_rows(grams: list[list[str]], vocab: dict[str, int], idf: np.ndarray) -> "csr_matrix":
    """sklearn's TfidfVectorizer.transform (raw counts x idf, l2-normalised rows) from saved arrays,
    so inference needs no pickle; `grams` are each text's terms (words or n-grams)."""
    from scipy.sparse import csr_matrix
    rows, cols, vals = [], [], []
    for r, terms in enumerate(grams):
        js, v = tfidf_entries(terms, vocab, idf)
        rows.extend([r] * len(js))
        cols.extend(js.tolist())
        vals.extend(v.tolist())
    return csr_matrix((vals, (rows, cols)), shape=(len(grams), len(idf)), dtype=np.float32)


@dataclass
class LinearHead:
    vocab: dict[str, int]
    idf: np.ndarray        # (V,)
    coef: np.ndarray       # (3, V + n_strategies)
    intercept: np.ndarray  # (3,)
    n_max: int = 2
    emb_scale: float = 0.0  # weight of the MiniLM block (0: no embeddings)
    encoder_backend: str | None = None  # "onnx" / "int8" / "torch" as loaded (checkpoint.load); None: POLINAV_ENCODER
    emb_text: str = "text"  # EMB_TEXTS: the manifest's head_emb_text (checkpoint.load)

    def encoder_texts(self, texts: list[str]) -> list[str]:
        return encoder_texts(texts, self.emb_text)

    def _emb(self, texts: list[str]) -> np.ndarray:
        return encoder.encode(self.encoder_texts(texts), self.encoder_backend)

    @classmethod
    def fit(cls, texts: list[str], labels: list[int], C: float = 10.0, n_max: int = 2,
            weights: list[float] | None = None, seed: int = 13, emb_scale: float = 0.0,
            emb: np.ndarray | None = None, emb_text: str = "text") -> "LinearHead":
        """`emb`: precomputed embeddings of `texts` in the `emb_text` form (the training cache);
        encoded here if None."""
        from scipy.sparse import csr_matrix, hstack
        from sklearn.feature_extraction.text import TfidfVectorizer
        from sklearn.linear_model import LogisticRegression
        from threadpoolctl import threadpool_limits
        vec = TfidfVectorizer(tokenizer=tokenize, lowercase=False, ngram_range=(1, n_max), token_pattern=None)
        blocks = [vec.fit_transform(texts), csr_matrix(strategies.matrix(texts))]
        if emb_scale > 0:
            blocks.append(csr_matrix((encoder.encode(encoder_texts(texts, emb_text)) if emb is None else emb) * emb_scale))
        x = hstack(blocks).tocsr()
        with threadpool_limits(1):  # OpenMP in sklearn's loss: 2 busy cores oversubscribed -> 20x slower
            lr = LogisticRegression(C=C, max_iter=3000, random_state=seed).fit(x, labels, sample_weight=weights)
        order = [list(lr.classes_).index(c) for c in CLASSES]
        return cls({k: int(v) for k, v in vec.vocabulary_.items()}, vec.idf_.astype(np.float32),
                   lr.coef_[order].astype(np.float32), lr.intercept_[order].astype(np.float32), n_max,
                   float(emb_scale), emb_text=emb_text)

    def features(self, texts: list[str], emb: np.ndarray | None = None) -> "csr_matrix":
        from scipy.sparse import csr_matrix, hstack
        tf = tfidf_rows([_ngrams(tokenize(t), self.n_max) for t in texts], self.vocab, self.idf)
        blocks = [tf, csr_matrix(strategies.matrix(texts))]
        if self.emb_scale > 0:
            blocks.append(csr_matrix((self._emb(texts) if emb is None else emb) * self.emb_scale))
        return hstack(blocks).tocsr()

    def logits(self, texts: list[str], emb: np.ndarray | None = None) -> np.ndarray:
        """(N, 3) = features @ coef.T + intercept without building a sparse matrix: the fast
        path's form (no scipy import, ~10x quicker for one utterance); equal to float rounding."""
        V, S = len(self.idf), len(strategies.NAMES)
        z = np.tile(self.intercept, (len(texts), 1)).astype(np.float32)
        z += strategies.matrix(texts).astype(np.float32) @ self.coef[:, V:V + S].T
        if self.emb_scale > 0:
            e = self._emb(texts) if emb is None else emb
            z += (np.asarray(e, dtype=np.float32) * np.float32(self.emb_scale)) @ self.coef[:, V + S:].T
        for i, t in enumerate(texts):
            js, v = tfidf_entries(_ngrams(tokenize(t), self.n_max), self.vocab, self.idf)
            if len(js):
                z[i] += self.coef[:, js] @ v
        return z

    def proba(self, texts: list[str], emb: np.ndarray | None = None) -> np.ndarray:
        """(N, 3) class probabilities in CLASSES order (fast path: `logits`; reference: the
        sparse features, as trained)."""
        fast = (self.encoder_backend or encoder.backend()) != "torch"
        z = self.logits(texts, emb) if fast else self.features(texts, emb) @ self.coef.T + self.intercept
        z = np.asarray(z) - np.max(z, axis=1, keepdims=True)
        e = np.exp(z)
        return e / e.sum(axis=1, keepdims=True)

    def dop(self, texts: list[str], emb: np.ndarray | None = None) -> np.ndarray:
        """P(polite) - P(impolite): a DoP in [-1, 1]."""
        p = self.proba(texts, emb)
        return p[:, 2] - p[:, 0]

    def to_state(self) -> dict:
        words = sorted(self.vocab, key=self.vocab.get)
        return {"words": words, "idf": self.idf.tolist(), "coef": self.coef.tolist(),
                "intercept": self.intercept.tolist(), "n_max": self.n_max, "emb_scale": self.emb_scale}

    @classmethod
    def from_state(cls, s: dict) -> "LinearHead":
        return cls({w: i for i, w in enumerate(s["words"])}, np.asarray(s["idf"], np.float32),
                   np.asarray(s["coef"], np.float32), np.asarray(s["intercept"], np.float32), int(s["n_max"]),
                   float(s.get("emb_scale", 0.0)))
