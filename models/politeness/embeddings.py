"""MiniLM sentence embeddings for training and evaluation, cached on disk outside the repository.

Why: the corpus and the scenario data are ~12,000 texts, ~8 minutes of encoding on this CPU;
every training run and every CV fold needs them again. Vectors are keyed by the SHA-1 of the
text (and the encoder's name), stored in append-only shards in $POLINAV_CACHE or
~/.cache/polinav/minilm, and written atomically (parallel CV workers each write their own shard).
Inference (dialogue.politeness) does not use this: it encodes with models.encoder directly.

Reproducibility: every text is encoded alone (models.encoder.encode_each: no batch padding, one
thread), so its cached vector does not depend on which other texts were missing from the cache
in the same call. Before (shards "v2-"), misses were encoded in batches, a text's vector
differed by float noise (<= 3e-7) with its batch-mates, and a retrain's linear head depended on
the cache's history (up to 0.16 in a weight, dev-table cells moved by one example). The "v3-"
shards and the key's "/each" suffix keep those batched vectors out."""
from __future__ import annotations

import hashlib
import os
import uuid
from pathlib import Path

import numpy as np

from models import encoder

NAME = "all-MiniLM-L6-v2@gt-0.1.0/each"  # "/each": encoded alone (see above); "/int8" added for int8 vectors
PREFIX = "v3-"  # shard names; "v2-" shards held batch-dependent vectors and are ignored


def cache_dir() -> Path:
    base = os.environ.get("POLINAV_CACHE") or (Path.home() / ".cache" / "polinav")
    return Path(base) / "minilm"


def _name() -> str:
    """The cache's encoder name: the vectors of POLINAV_ENCODER (fp32: torch; int8: the int8 file)."""
    return NAME + "/int8" if encoder.vectors() == "int8" else NAME


def _key(text: str, name: str = NAME) -> bytes:
    # hex, not the raw digest: numpy "S" arrays drop trailing NUL bytes
    return hashlib.sha1(f"{name}\0{text}".encode("utf-8", "replace")).hexdigest().encode()


_MEM: dict[bytes, np.ndarray] = {}
_LOADED: set[str] = set()


def _load_shards(d: Path) -> None:
    if not d.is_dir():
        return
    for p in sorted(d.glob(f"{PREFIX}*.npz")):
        if p.name in _LOADED:
            continue
        try:
            with np.load(p) as z:
                keys, vecs = z["keys"], z["vecs"]
        except Exception:  # noqa: BLE001 - a torn or foreign file: ignore it, re-encode instead
            continue
        for k, v in zip(keys, vecs):
            _MEM[bytes(k)] = v
        _LOADED.add(p.name)


def encode(texts: list[str], progress: bool = False, desc: str = "MiniLM embeddings") -> np.ndarray:
    """(n, DIM) float32, from the cache where possible; misses are encoded and stored."""
    d = cache_dir()
    _load_shards(d)
    enc_name = _name()
    keys = [_key(t, enc_name) for t in texts]
    miss = list(dict.fromkeys(t for t, k in zip(texts, keys) if k not in _MEM))
    if miss:
        chunks = [miss[i : i + 256] for i in range(0, len(miss), 256)]
        if progress:
            from tqdm import tqdm
            chunks = tqdm(chunks, desc=f"{desc} ({len(miss)} new, cached in {d})", unit="x256")
        d.mkdir(parents=True, exist_ok=True)
        for chunk in chunks:
            vecs = encoder.encode_each(chunk, encoder.vectors())  # canonical: alone, not in a batch
            ks = np.array([_key(t, enc_name) for t in chunk], dtype="S40")
            name = f"{PREFIX}{uuid.uuid4().hex}.npz"
            tmp = d / f".tmp-{name}"
            with open(tmp, "wb") as fh:
                np.savez(fh, keys=ks, vecs=vecs)
            os.replace(tmp, d / name)
            _LOADED.add(name)
            for k, v in zip(ks, vecs):
                _MEM[bytes(k)] = v
    out = np.zeros((len(texts), encoder.DIM), dtype=np.float32)
    for i, k in enumerate(keys):
        out[i] = _MEM[k]
    return out
