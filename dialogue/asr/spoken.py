"""Spoken sets: the NLU's held-out and dev splits (and "stop") rendered with espeak-ng in several
voices, rates and pitches, clean and with white or babble noise at 20 and 10 dB SNR, into a
gitignored folder (artifacts/speech/ by default). Deterministic: the same files every time.

`python -m dialogue.asr.spoken [--out DIR] [--splits heldout dev] [--variants 1]`
writes DIR/<split>/<condition>/NNNN.wav and DIR/<split>/manifest.jsonl (text, labels, voice).
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from dialogue.asr.audio import RATE, read_wav, to_wav

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "artifacts" / "speech"
VOICES = ("en-us", "en-gb", "en-029", "en-gb-scotland")
RATES = (130, 160, 190)
PITCHES = (35, 50, 70)
CONDITIONS = ("clean", "white20", "white10", "babble20", "babble10")
STOP_PHRASES = ("stop", "stop!", "stop please", "please stop", "stop now", "stop it")
SEED = 20181105


@dataclass(frozen=True)
class Item:
    """One rendering of one utterance."""

    id: str
    text: str
    act: str | None
    slots: dict[str, str]
    politeness: int | None
    voice: str
    rate: int
    pitch: int


def espeak(text: str, voice: str, rate: int, pitch: int) -> np.ndarray:
    """espeak-ng -> int16 mono 16 kHz (raises RuntimeError without espeak-ng)."""
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise RuntimeError("espeak-ng is not installed (apt-get install espeak-ng)")
    done = subprocess.run([exe, "-v", voice, "-s", str(rate), "-p", str(pitch), "--stdout", "--stdin"],
                          input=text.encode(), capture_output=True, timeout=30, check=True)
    return read_wav(done.stdout)


def variant(i: int, k: int = 0, voices: tuple[str, ...] = VOICES) -> tuple[str, int, int]:
    """Voice, rate and pitch of rendering k of utterance i: every combination is used evenly."""
    n = i * 7 + k * 13
    return voices[n % len(voices)], RATES[(n // len(voices)) % len(RATES)], PITCHES[(n // 12) % len(PITCHES)]


def set_items(path: Path, variants: int = 1, voices: tuple[str, ...] = VOICES) -> list[Item]:
    """Every row of a YAML text set in the hand-written splits' format (`examples: [[text, act,
    slots, politeness], ...]`, e.g. a sealed blind set), validated by the NLU's own reader (a bad
    row raises ValueError naming it); all rows, also those the generator produces."""
    from models.nlu.dataset import hand_written
    unknown = sorted(set(voices) - set(VOICES))
    if unknown or not voices:
        raise ValueError(f"--voices: unknown espeak-ng voice(s) {unknown}; known: {list(VOICES)}")
    return [Item(f"{i:04d}" + (f"_{k}" if variants > 1 else ""), ex.text, ex.act, dict(ex.slots),
                 ex.politeness, *variant(i, k, voices))
            for i, ex in enumerate(hand_written(Path(path))) for k in range(variants)]


def split_items(split: str, variants: int = 1) -> list[Item]:
    """heldout / dev from models.nlu.dataset (the NLU's own split definitions), or "stop"."""
    if split == "stop":
        rows = [(p, "AbortRobot", {}, None) for p in STOP_PHRASES]
        combos = [(v, r, p) for v in VOICES for r in RATES for p in PITCHES]
        return [Item(f"stop{j:02d}_{n:02d}", t, a, s, pol, *c)
                for j, (t, a, s, pol) in enumerate(rows) for n, c in enumerate(combos)
                if j == 0 or n % len(rows) == j]     # "stop" in all 36 variants, the others in 6
    from models.nlu.dataset import load_examples
    items = []
    for i, ex in enumerate(load_examples(split)):
        for k in range(variants):
            items.append(Item(f"{i:04d}" + (f"_{k}" if variants > 1 else ""), ex.text, ex.act,
                              dict(ex.slots), ex.politeness, *variant(i, k)))
    return items


def babble_bank(seconds: float = 60.0) -> np.ndarray:
    """Babble: six espeak-ng talkers saying scenario sentences at once (seeded), normalised."""
    from models.nlu.dataset import load_examples
    rng = np.random.default_rng(SEED)
    texts = sorted({e.text for e in load_examples("train") if len(e.text.split()) > 4})
    out = np.zeros(int(seconds * RATE), np.float64)
    for talker in range(6):
        pos = int(rng.integers(0, RATE))
        while pos < len(out):
            t = texts[int(rng.integers(len(texts)))]
            v, r, p = variant(int(rng.integers(1000)), talker)
            x = espeak(t, v, r, p).astype(np.float64)
            n = min(len(x), len(out) - pos)
            out[pos:pos + n] += x[:n]
            pos += n + int(rng.integers(0, RATE // 4))
    return out / (np.sqrt(np.mean(out ** 2)) + 1e-9)


def add_noise(clean: np.ndarray, kind: str, snr_db: float, rng: np.random.Generator,
              babble: np.ndarray | None = None) -> np.ndarray:
    """Mix unit-power noise at `snr_db` relative to the speech's power over its active part."""
    x = clean.astype(np.float64)
    active = np.abs(x) > 0.02 * (np.abs(x).max() + 1e-9)
    p_speech = np.mean(x[active] ** 2) if active.any() else np.mean(x ** 2)
    if kind == "white":
        noise = rng.standard_normal(len(x))
    else:
        start = int(rng.integers(0, max(1, len(babble) - len(x))))
        noise = np.resize(babble[start:start + len(x)], len(x))
    y = x + noise * np.sqrt(p_speech / 10 ** (snr_db / 10.0))
    peak = np.abs(y).max()
    if peak > 32767:
        y *= 32767 / peak
    return np.round(y).astype(np.int16)


def render(out: Path, splits: list[str], variants: int = 1, conditions: tuple[str, ...] = CONDITIONS,
           items_of: dict[str, list[Item]] | None = None) -> dict[str, int]:
    """Write every split's WAVs and manifest; returns the count per split. `items_of`: a split's
    items given (a text set from a file) instead of the NLU's split of that name."""
    babble = babble_bank() if any(c.startswith("babble") for c in conditions) else None
    counts = {}
    for split in splits:
        items = (items_of or {}).get(split) or split_items(split, variants)
        base = out / split
        for cond in conditions:
            (base / cond).mkdir(parents=True, exist_ok=True)
        rng = np.random.default_rng(SEED + len(split))
        with open(base / "manifest.jsonl", "w", encoding="utf-8") as fh:
            for item in items:
                clean = espeak(item.text, item.voice, item.rate, item.pitch)
                for cond in conditions:
                    pcm = clean if cond == "clean" else add_noise(
                        clean, cond.rstrip("0123456789"), float(cond[-2:]), rng, babble)
                    (base / cond / f"{item.id}.wav").write_bytes(to_wav(pcm))
                fh.write(json.dumps(asdict(item)) + "\n")
        counts[split] = len(items)
    (out / "README.txt").write_text("Rendered by python -m dialogue.asr.spoken; not committed (artifacts/).\n")
    return counts


def load_manifest(out: Path, split: str) -> Iterator[dict[str, Any]]:
    with open(out / split / "manifest.jsonl", encoding="utf-8") as fh:
        for line in fh:
            yield json.loads(line)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m dialogue.asr.spoken", description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=OUT)
    p.add_argument("--splits", nargs="+", default=["heldout", "dev", "stop"])
    p.add_argument("--variants", type=int, default=1, help="renderings per utterance (voice/rate/pitch)")
    args = p.parse_args(argv)
    try:
        counts = render(args.out, args.splits, args.variants)
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps({"out": str(args.out), "items": counts, "conditions": list(CONDITIONS)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
