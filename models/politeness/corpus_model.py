"""The corpus model: binary logistic regression over [tf-idf unigrams | strategies | MiniLM].

Why this model: on the Wikipedia requests the three blocks are complementary (n-grams: exact
politeness markers; strategies: the 2013 paper's linguistics; MiniLM: paraphrase-level meaning),
and together they pass human agreement where the RNN stops at ~83-84 % (docs/politeness.md).
Its hyperparameters (C, the scales of the strategy and embedding blocks) are chosen by an inner
cross-validation on the training items only, never on the test fold."""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix, hstack
from sklearn.feature_extraction.text import TfidfVectorizer
from sklearn.linear_model import LogisticRegression
from threadpoolctl import threadpool_limits

from models.politeness.corpus import folds
from models.politeness.head import tfidf_rows
from models.politeness.text import tokenize

GRID_C = (0.5, 1.0)
GRID_EMB = (1.0, 1.5, 2.0)
GRID_STRAT = (0.5, 1.0)
INNER_FOLDS = 3


@dataclass(frozen=True)
class Params:
    C: float = 1.0
    emb_scale: float = 1.5
    strat_scale: float = 0.5


def _vectorizer() -> TfidfVectorizer:
    return TfidfVectorizer(tokenizer=tokenize, lowercase=False, token_pattern=None, min_df=2)


def _design(tf, s: np.ndarray, e: np.ndarray, p: Params) -> csr_matrix:
    """[tf-idf unigrams | strategies x strat_scale | MiniLM x emb_scale], the model's input."""
    return hstack([tf, csr_matrix(s * p.strat_scale), csr_matrix(e * p.emb_scale)]).tocsr()


def _fit_predict(p: Params, tr_texts: list[str], y: np.ndarray, s_tr: np.ndarray, e_tr: np.ndarray,
                 te_texts: list[str], s_te: np.ndarray, e_te: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Decision values on (train, test)."""
    vec = _vectorizer()
    a = _design(vec.fit_transform(tr_texts), s_tr, e_tr, p)
    b = _design(vec.transform(te_texts), s_te, e_te, p)
    with threadpool_limits(1):  # see head.py: OpenMP oversubscription on a shared machine
        lr = LogisticRegression(C=p.C, max_iter=3000).fit(a, y)
    return lr.decision_function(a), lr.decision_function(b)


def select(texts: list[str], y: np.ndarray, s: np.ndarray, e: np.ndarray, seed: int = 0) -> tuple[Params, float]:
    """(best params, inner accuracy) by INNER_FOLDS-fold CV over the grid; ties -> the earlier
    (smaller C, smaller embedding scale) point."""
    f = folds(len(texts), INNER_FOLDS, seed + 101)
    best, best_acc = Params(), -1.0
    for c, es, ss in itertools.product(GRID_C, GRID_EMB, GRID_STRAT):
        p, accs = Params(c, es, ss), []
        for k in range(INNER_FOLDS):
            tr, te = np.where(f != k)[0], np.where(f == k)[0]
            _, d = _fit_predict(p, [texts[i] for i in tr], y[tr], s[tr], e[tr], [texts[i] for i in te], s[te], e[te])
            accs.append(float(np.mean((d > 0) == (y[te] == 1))))
        if np.mean(accs) > best_acc + 1e-9:
            best, best_acc = p, float(np.mean(accs))
    return best, best_acc


def fit_predict_tuned(tr_texts: list[str], y: np.ndarray, s_tr: np.ndarray, e_tr: np.ndarray,
                      te_texts: list[str], s_te: np.ndarray, e_te: np.ndarray,
                      seed: int = 0) -> tuple[np.ndarray, np.ndarray, Params]:
    """Select on the training items, refit on all of them, predict the test items."""
    p, _ = select(tr_texts, y, s_tr, e_tr, seed)
    d_tr, d_te = _fit_predict(p, tr_texts, y, s_tr, e_tr, te_texts, s_te, e_te)
    return d_tr, d_te, p


@dataclass
class CorpusModel:
    """The corpus model fitted on every binary item of the corpus, as arrays (no pickle), so the
    shipped scorer can use it: DoP = 2 P(polite) - 1 = tanh(decision / 2). Features as in
    _fit_predict: l2-normalised tf-idf unigrams (min_df 2) | strategies x strat_scale | MiniLM x emb_scale."""
    vocab: dict[str, int]
    idf: np.ndarray        # (V,)
    coef: np.ndarray       # (V + n_strategies + DIM,)
    intercept: float
    params: Params

    @classmethod
    def fit(cls, texts: list[str], y: np.ndarray, s: np.ndarray, e: np.ndarray, params: Params) -> "CorpusModel":
        vec = _vectorizer()
        x = _design(vec.fit_transform(texts), s, e, params)
        with threadpool_limits(1):
            lr = LogisticRegression(C=params.C, max_iter=3000).fit(x, y)
        return cls({k: int(v) for k, v in vec.vocabulary_.items()}, vec.idf_.astype(np.float32),
                   lr.coef_[0].astype(np.float32), float(lr.intercept_[0]), params)

    @classmethod
    def fit_tuned(cls, texts: list[str], y: np.ndarray, s: np.ndarray, e: np.ndarray,
                  seed: int = 0) -> tuple["CorpusModel", float]:
        """Inner-CV selection (as in the evaluation), then the fit on all the items."""
        p, inner = select(texts, y, s, e, seed)
        return cls.fit(texts, y, s, e, p), inner

    def decision(self, texts: list[str], s: np.ndarray, e: np.ndarray) -> np.ndarray:
        tf = tfidf_rows([tokenize(t) for t in texts], self.vocab, self.idf)
        return np.asarray(_design(tf, s, e, self.params) @ self.coef).ravel() + self.intercept

    def dop(self, texts: list[str], emb: np.ndarray | None = None) -> np.ndarray:
        from models import encoder
        from models.politeness import strategies
        e = encoder.encode(texts) if emb is None else emb
        return np.tanh(self.decision(texts, strategies.matrix(texts), e) / 2.0)

    def to_state(self) -> dict:
        words = [w for w, _ in sorted(self.vocab.items(), key=lambda kv: kv[1])]
        return {"words": words, "idf": self.idf, "coef": self.coef, "intercept": self.intercept,
                "C": self.params.C, "emb_scale": self.params.emb_scale, "strat_scale": self.params.strat_scale}

    @classmethod
    def from_state(cls, st: dict) -> "CorpusModel":
        return cls({w: i for i, w in enumerate(st["words"])}, np.asarray(st["idf"], dtype=np.float32),
                   np.asarray(st["coef"], dtype=np.float32), float(st["intercept"]),
                   Params(float(st["C"]), float(st["emb_scale"]), float(st["strat_scale"])))
