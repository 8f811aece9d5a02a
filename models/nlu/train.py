"""`python -m models.nlu.train`: rebuild the NLU checkpoints reproducibly.

1. Split the train set by template group into fit (85 %) and calibration (15 %) parts; train the
   HRNN and Snips on the fit part and fit each source's temperature on the calibration part.
2. Retrain both on the whole train split (the held-out split is never used) and save them to
   models/checkpoints/nlu/{hrnn,snips_engine}, with calibration.json and manifest.json
   (data hash, seeds, configs, held-out metrics, timings).
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
import zlib
from dataclasses import asdict
from pathlib import Path

import torch

from dialogue.nlu import CHECKPOINT_DIR
from dialogue.nlu.fusion import Calibration, fit_temperature
from dialogue.nlu.rnn import RNNNLU
from dialogue.nlu.snips_engine import SnipsNLU
from models.nlu import hrnn
from models.nlu.dataset import Example, Grouped, data_hash, load_examples, load_grouped
from models.nlu.fit import FitConfig, fit_rnn

CALIBRATION_SHARE = 15  # percent of template groups


def split_calibration(grouped: list[Grouped]) -> tuple[list[Example], list[Example]]:
    """Deterministic (crc32 of the template group) fit / calibration split."""
    fit, cal = [], []
    for g in grouped:
        (cal if zlib.crc32(g.group.encode()) % 100 < CALIBRATION_SHARE else fit).append(g.example)
    return fit, cal


def fit_both(examples: list[Example], fc: FitConfig, progress: bool) -> tuple[RNNNLU, SnipsNLU, dict[str, float]]:
    t0 = time.perf_counter()
    model, tok = fit_rnn(examples, fc, progress=progress)
    t1 = time.perf_counter()
    snips = SnipsNLU.train(examples, seed=fc.seed)
    t2 = time.perf_counter()
    return RNNNLU(model, tok), snips, {"rnn_s": round(t1 - t0, 2), "snips_s": round(t2 - t1, 2)}


def calibrate_sources(rnn: RNNNLU, snips: SnipsNLU, cal: list[Example]) -> Calibration:
    labels = [e.act for e in cal]
    rnn_d = [r.probs for r in rnn.parse_batch([e.text for e in cal])]
    snips_d = [snips.parse(e.text).probs for e in cal]
    return Calibration(rnn=fit_temperature(rnn_d, labels), snips=fit_temperature(snips_d, labels))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m models.nlu.train", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=CHECKPOINT_DIR, help="checkpoint folder")
    ap.add_argument("--seed", type=int, default=FitConfig.seed)
    ap.add_argument("--epochs", type=int, default=FitConfig.epochs)
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--no-encoder", action="store_true",
                    help="plain HRNN act head (no MiniLM sentence embedding: the wide & deep ablation)")
    args = ap.parse_args(argv or [])
    torch.set_num_threads(1)
    fc = FitConfig(seed=args.seed, epochs=args.epochs, sentence_encoder=not args.no_encoder)
    grouped = load_grouped("train")
    train = [g.example for g in grouped]
    fit_part, cal_part = split_calibration(grouped)
    print(f"train {len(train)} examples (fit {len(fit_part)}, calibration {len(cal_part)}); "
          f"held-out {len(load_examples('heldout'))} (never used here)", flush=True)
    rnn_c, snips_c, _ = fit_both(fit_part, fc, not args.quiet)
    cal = calibrate_sources(rnn_c, snips_c, cal_part)
    print(f"temperatures: rnn {cal.rnn:.3f}, snips {cal.snips:.3f}", flush=True)
    rnn, snips, timing = fit_both(train, fc, not args.quiet)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=".nlu-"))
    try:
        hrnn.save(rnn.model, rnn.tok, staging / "hrnn")
        snips.persist(staging / "snips_engine")
        cal.save(staging / "calibration.json")
        for name in ("hrnn", "snips_engine", "calibration.json"):
            target = out / name
            if target.is_dir():
                shutil.rmtree(target)
            elif target.exists():
                target.unlink()
            (staging / name).rename(target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    from models.nlu.evaluate import evaluate_split  # after saving: evaluates what was written
    metrics = evaluate_split("heldout", out)
    dev_metrics = evaluate_split("dev", out)
    manifest = {
        "data_sha256": data_hash(), "seed": args.seed, "fit": asdict(fc), "hrnn": asdict(rnn.model.cfg),
        "vocab_size": len(rnn.tok.vocab), "train_examples": len(train), "calibration_examples": len(cal_part),
        "temperatures": asdict(cal), "train_seconds": timing, "heldout": metrics,
        "dev": dev_metrics, "dev_examples": len(load_examples("dev")),
        "torch": torch.__version__, "files": {p.relative_to(out).as_posix(): p.stat().st_size
                                               for p in sorted(out.rglob("*")) if p.is_file() and p.name != "manifest.json"},
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True))
    print(json.dumps({"heldout": metrics, "dev": dev_metrics, "train_seconds": timing}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
