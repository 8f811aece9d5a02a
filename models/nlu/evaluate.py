"""`python -m models.nlu.evaluate` (make eval): NLU quality of the RNN, Snips and their fusion.

* held-out split (hand-written, never trained on) and dev split (blind, written from scenario.md
  by someone who never saw the data; never trained on) with the committed checkpoints;
* k-fold cross-validation on the train split, folds by template group (a phrasing never appears in
  both the fitting and the scoring part), both sources refitted per fold, checkpoint temperatures.
Figures: act accuracy, slot-value exact match (on examples whose gold act has a slot), frame
accuracy (act and slots both right), out-of-scope precision / recall; a confusion matrix.
"""
from __future__ import annotations

import argparse
import sys
import time
import zlib
from collections import Counter
from pathlib import Path
from typing import Any

from models.nlu.dataset import ACT_SLOT, ACTS, Example, load_examples, load_grouped

SOURCES = ("rnn", "snips", "fusion")


def predict(nlu: Any, examples: list[Example]) -> dict[str, list[tuple[str, dict[str, str]]]]:
    """(act, slots) per example for each source and the fusion."""
    out: dict[str, list[tuple[str, dict[str, str]]]] = {s: [] for s in SOURCES}
    if getattr(nlu.rnn.model.cfg, "sent_dim", 0):
        from dialogue.nlu.rnn import prime
        prime(nlu.rnn.tok, [e.text for e in examples])  # batched MiniLM pass, same vectors
    for e in examples:
        r = nlu.understand(e.text)
        out["fusion"].append((r["act"], r["slots"]))
        for s in ("rnn", "snips"):
            out[s].append((r["sources"][s]["act"], r["sources"][s]["slots"]))
    return out


def score(golds: list[Example], preds: list[tuple[str, dict[str, str]]]) -> dict[str, float]:
    n = len(golds)
    act_ok = sum(p[0] == g.act for g, p in zip(golds, preds))
    slotted = [(g, p) for g, p in zip(golds, preds) if g.act in ACT_SLOT and g.slots]
    slot_ok = sum(p[1] == g.slots for g, p in slotted)
    frame_ok = sum(p[0] == g.act and p[1] == g.slots for g, p in zip(golds, preds))
    tp = sum(p[0] == "OutOfScope" and g.act == "OutOfScope" for g, p in zip(golds, preds))
    pred_oos = sum(p[0] == "OutOfScope" for p in preds)
    gold_oos = sum(g.act == "OutOfScope" for g in golds)
    return {"n": n, "act_acc": round(act_ok / max(n, 1), 4),
            "slot_exact": round(slot_ok / max(len(slotted), 1), 4),
            "frame_acc": round(frame_ok / max(n, 1), 4),
            "oos_precision": round(tp / pred_oos, 4) if pred_oos else 1.0,
            "oos_recall": round(tp / gold_oos, 4) if gold_oos else 1.0}


def evaluate_split(split: str = "heldout", ckpt_dir: Path | None = None) -> dict[str, dict[str, float]]:
    """Scores of each source and the fusion on a hand-written split ("heldout" or "dev")."""
    from dialogue.nlu import NLU, default_dir
    nlu = NLU.load(Path(ckpt_dir or default_dir()))
    exs = load_examples(split)
    preds = predict(nlu, exs)
    return {s: score(exs, preds[s]) for s in SOURCES}


def evaluate_heldout(ckpt_dir: Path | None = None) -> dict[str, dict[str, float]]:
    return evaluate_split("heldout", ckpt_dir)


def confusion(golds: list[Example], preds: list[tuple[str, dict[str, str]]]) -> str:
    """Rows gold act, columns predicted act (abbreviated names)."""
    abbr = {a: a[:5] for a in ACTS}
    counts = Counter((g.act, p[0]) for g, p in zip(golds, preds))
    lines = ["gold\\pred   " + " ".join(f"{abbr[a]:>5}" for a in ACTS)]
    for g in ACTS:
        lines.append(f"{g:<11} " + " ".join(f"{counts.get((g, p), 0) or '.':>5}" for p in ACTS))
    return "\n".join(lines)


def cross_validate(folds: int, epochs: int, sentence_encoder: bool = True) -> tuple[dict[str, dict[str, float]], list[Example], dict[str, list]]:
    """Grouped k-fold CV; returns pooled scores, the gold list and the pooled predictions."""
    from dialogue.nlu import NLU, default_dir
    from dialogue.nlu.fusion import Calibration
    from models.nlu.fit import FitConfig
    from models.nlu.train import fit_both
    cal_path = default_dir() / "calibration.json"
    cal = Calibration.load(cal_path) if cal_path.exists() else Calibration()
    grouped = load_grouped("train")
    golds: list[Example] = []
    pooled: dict[str, list] = {s: [] for s in SOURCES}
    for k in range(folds):
        test = [g.example for g in grouped if zlib.crc32(g.group.encode()) % folds == k]
        fit = [g.example for g in grouped if zlib.crc32(g.group.encode()) % folds != k]
        t0 = time.perf_counter()
        rnn, snips, _ = fit_both(fit, FitConfig(epochs=epochs, sentence_encoder=sentence_encoder), progress=False)
        preds = predict(NLU(rnn, snips, cal), test)
        golds += test
        for s in SOURCES:
            pooled[s] += preds[s]
        f = score(test, preds["fusion"])
        print(f"  fold {k + 1}/{folds}: {len(test)} test, fusion act {f['act_acc']:.3f} "
              f"slot {f['slot_exact']:.3f} ({time.perf_counter() - t0:.0f} s)", flush=True)
    return {s: score(golds, pooled[s]) for s in SOURCES}, golds, pooled


def table(title: str, scores: dict[str, dict[str, float]]) -> str:
    cols = ("act_acc", "slot_exact", "frame_acc", "oos_precision", "oos_recall")
    lines = [title, f"{'source':<8}" + "".join(f"{c:>15}" for c in cols)]
    for s, m in scores.items():
        lines.append(f"{s:<8}" + "".join(f"{m[c]:>15.3f}" for c in cols))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m models.nlu.evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("--folds", type=int, default=5, help="cross-validation folds (0 = none)")
    ap.add_argument("--epochs", type=int, default=5,
                    help="HRNN epochs per fold (5, not 8, keeps make eval to a few minutes)")
    ap.add_argument("--errors", action="store_true", help="list held-out and dev errors of the fusion")
    ap.add_argument("--ckpt", type=Path, default=None, help="checkpoint folder (default: the committed one of "
                    "POLINAV_ENCODER's vectors, dialogue.nlu.default_dir)")
    args = ap.parse_args(argv or [])
    import torch
    torch.set_num_threads(1)
    from dialogue.nlu import NLU, default_dir
    nlu = NLU.load(args.ckpt or default_dir())
    titles = {"heldout": "held-out split ({n} hand-written utterances, committed checkpoints)",
              "dev": "dev split ({n} blind natural utterances written from scenario.md, committed checkpoints)"}
    for split, title in titles.items():
        exs = load_examples(split)
        preds = predict(nlu, exs)
        print(table(title.format(n=len(exs)), {s: score(exs, preds[s]) for s in SOURCES}))
        print(f"\nfusion confusion matrix ({split})\n" + confusion(exs, preds["fusion"]) + "\n")
        if args.errors:
            for g, p in zip(exs, preds["fusion"]):
                if p != (g.act, g.slots):
                    print(f"  {g.text!r}: gold {g.act} {g.slots} -> {p[0]} {p[1]}")
            print()
    if args.folds > 1:
        print(f"\n{args.folds}-fold cross-validation on the train split (grouped by template)", flush=True)
        cv, golds, pooled = cross_validate(args.folds, args.epochs, bool(nlu.rnn.model.cfg.sent_dim))
        print(table("pooled over folds", cv))
        print("\nfusion confusion matrix (cross-validation)\n" + confusion(golds, pooled["fusion"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
