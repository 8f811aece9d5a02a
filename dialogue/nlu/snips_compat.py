"""Make snips-nlu 0.20.2 (unmaintained since 2020) run on Python 3.11 + scikit-learn >= 1.3.

Call `apply()` before any snips engine is fitted or loaded (snips_engine does). Three fixes, each
small and idempotent (docs/snips-nlu.md says how snips is installed on 3.11 and why):

1. `LOG_REG_ARGS["loss"]` is "log", which SGDClassifier dropped in scikit-learn 1.3: use "log_loss".
2. `sklearn.utils.compute_class_weight` became keyword-only and wants arrays; snips calls it
   positionally with a range.
3. snips' TfidfVectorizer relies on the private `TfidfTransformer._idf_diag` (gone since ~1.5):
   `limit_vocabulary` must restrict the public `idf_` (and `n_features_in_`), and `from_path` must
   rebuild `idf_` when a persisted engine is loaded.

Language resources never come from `snips-nlu download` (no network): `load_resources()` reads
the project's own folder data/snips_resources/en with `load_resources_from_dir`.
"""
from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

RESOURCES_DIR = Path(__file__).resolve().parents[2] / "data" / "snips_resources" / "en"
_lock = threading.Lock()
_applied = False


def _fix_log_loss() -> None:
    from snips_nlu.intent_classifier import log_reg_classifier
    if log_reg_classifier.LOG_REG_ARGS.get("loss") == "log":
        log_reg_classifier.LOG_REG_ARGS["loss"] = "log_loss"


def _fix_class_weight() -> None:
    import sklearn.utils
    original = sklearn.utils.compute_class_weight
    if getattr(original, "_polinav_compat", False):
        return

    def compute_class_weight(class_weight: Any, *args: Any, **kwargs: Any) -> Any:
        import numpy as np
        if args:  # snips: compute_class_weight("balanced", range(n), classes)
            kwargs.update(zip(("classes", "y"), args))
        kwargs = {k: np.asarray(list(v)) if k in ("classes", "y") else v for k, v in kwargs.items()}
        return original(class_weight, **kwargs)

    compute_class_weight._polinav_compat = True  # type: ignore[attr-defined]
    sklearn.utils.compute_class_weight = compute_class_weight


def _set_idf(transformer: Any, idf: Any) -> None:
    import numpy as np
    idf = np.asarray(idf, dtype=np.float64)
    transformer.idf_ = idf
    transformer.n_features_in_ = len(idf)


def _fix_tfidf() -> None:
    from snips_nlu.intent_classifier.featurizer import TfidfVectorizer
    if getattr(TfidfVectorizer, "_polinav_compat", False):
        return
    original_from_path = TfidfVectorizer.from_path.__func__

    def limit_vocabulary(self: Any, ngrams: Any) -> Any:
        """As snips' own, but restricting `idf_` rather than the removed `_idf_diag`."""
        ngrams = set(ngrams)
        vocab = self.vocabulary
        extra = ngrams - set(vocab)
        if extra:
            raise ValueError(f"Invalid ngrams {sorted(extra)}, expected values in word_pairs")
        new_ngrams, new_index = zip(*sorted((ng, vocab[ng]) for ng in ngrams))
        vec = self._tfidf_vectorizer
        idf = vec._tfidf.idf_[list(new_index)]
        vec.vocabulary_ = {ng: i for i, ng in enumerate(new_ngrams)}
        _set_idf(vec._tfidf, idf)
        return self

    def from_path(cls: Any, path: Any, **shared: Any) -> Any:
        """As snips' own, then rebuild `idf_` from the `_idf_diag` it sets."""
        vectorizer = original_from_path(cls, path, **shared)
        vec = vectorizer._tfidf_vectorizer
        if vec is not None:
            _set_idf(vec._tfidf, vec._tfidf._idf_diag.diagonal())
        return vectorizer

    TfidfVectorizer.limit_vocabulary = limit_vocabulary
    TfidfVectorizer.from_path = classmethod(from_path)
    TfidfVectorizer._polinav_compat = True


def apply() -> None:
    """Install the three fixes once (thread-safe, idempotent)."""
    global _applied
    with _lock:
        if _applied:
            return
        _fix_log_loss()
        _fix_class_weight()
        _fix_tfidf()
        _applied = True


def load_resources(path: Path = RESOURCES_DIR) -> dict[str, Any]:
    """The project's English resources (stop words, noise), read without pkg_resources."""
    from snips_nlu.resources import load_resources_from_dir
    return load_resources_from_dir(Path(path))
