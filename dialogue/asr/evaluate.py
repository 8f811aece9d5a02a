"""`python -m dialogue.asr.evaluate` (part of `make eval`): per engine, noise condition and split
(dev: where settings are chosen; held-out: reported, never tuned on), the WER and what the
dialogue makes of the transcripts — act accuracy, slot-value accuracy and politeness-class
accuracy — beside the same figures from the text; how often "stop" is recognised and how often
another utterance is taken for a stop ("false stops"). Renders the sets first when missing.
The WER is over the NLU's normal form (lower case, apostrophes dropped: "i've" = "ive").
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from dialogue.asr.audio import read_wav
from dialogue.asr.engines import ENGINES, words_only
from dialogue.asr.recognizer import Recognizer, StopSpotter, load_config
from dialogue.asr.spoken import CONDITIONS, OUT, VOICES, load_manifest, render, set_items

SPLITS = ("dev", "heldout")
# a wrong action with one of these acts moves the robot or answers its offer (the rest only talk or stop)
MOVES = frozenset({"TakeToPlace", "MoveRobot", "TurnRobot", "Accept", "Reject"})


def wer_counts(ref: str, hyp: str) -> tuple[int, int]:
    """(word edits, reference words) by Levenshtein distance over words of the NLU's form."""
    from models.nlu.dataset import normalise_chars
    r, h = normalise_chars(ref).split(), normalise_chars(hyp).split()
    d = list(range(len(h) + 1))
    for i, rw in enumerate(r, 1):
        prev, d[0] = d[0], i
        for j, hw in enumerate(h, 1):
            prev, d[j] = d[j], min(d[j] + 1, d[j - 1] + 1, prev + (rw != hw))
    return d[len(h)], len(r)


class Scorer:
    """NLU + politeness on a text, cached (the text figures are computed once per text)."""

    def __init__(self) -> None:
        from dialogue.features import analyse
        from dialogue.nlu import understand
        self.nlu, self.features = understand, analyse
        self._cache: dict[str, tuple[str, dict[str, str], int]] = {}
        self._confidence: dict[str, float] = {}

    def __call__(self, text: str) -> tuple[str, dict[str, str], int]:
        if text not in self._cache:
            n = self.nlu(text)
            f = self.features(text)
            self._cache[text] = (n.get("act"), dict(n.get("slots") or {}),
                                 max(-1, min(1, int(f.get("politeness", 0)))))
            self._confidence[text] = float(n.get("confidence") or 0.0)
        return self._cache[text]

    def judge(self, text: str) -> dict[str, Any]:
        """The NLU's act and confidence on a transcript, as the session's NLU gives them."""
        return {"act": self(text)[0], "confidence": self.confidence(text)}

    def confidence(self, text: str) -> float:
        """The NLU's confidence on the text (for the joint ask-again rule)."""
        self(text)
        return self._confidence[text]


def _accuracies(items: list[dict[str, Any]], texts: list[str], score: Callable,
                acted: list[bool] | None = None) -> dict[str, float]:
    """Act, slot-value and politeness-class accuracy over all texts; "wrong" = wrong actions per
    100 utterances: acted on (`acted`: not asked again; text: always) with a wrong act or slot."""
    act = slot = pol = wrong = 0
    n_slot = n_pol = 0
    for i, (it, text) in enumerate(zip(items, texts)):
        a, s, p = score(text)
        act += a == it["act"]
        right = _right(it, (a, s, p))
        wrong += (acted is None or acted[i]) and not right
        if it["slots"]:
            n_slot += 1
            slot += right
        if it["politeness"] is not None:
            n_pol += 1
            pol += p == it["politeness"]
    return {"act": 100.0 * act / max(1, len(items)), "slot": 100.0 * slot / max(1, n_slot),
            "politeness": 100.0 * pol / max(1, n_pol), "wrong": 100.0 * wrong / max(1, len(items))}


def _right(it: dict[str, Any], scored: tuple[str, dict[str, str], int]) -> bool:
    return scored[0] == it["act"] and all(scored[1].get(k) == v for k, v in it["slots"].items())


def _every(items: list, n: int) -> list:
    """n items spread evenly over the list (all of them for n <= 0 or n >= len)."""
    return items if n <= 0 or len(items) <= n else items[:: max(1, len(items) // n)][:n]


def evaluate_engine(rec: Recognizer, out: Path, conditions: list[str], sample: int,
                    score: Scorer, sample_clean: int = 0, with_stop: bool = True,
                    splits: tuple[str, ...] = SPLITS) -> list[dict[str, Any]]:
    """One row per condition and split, and one for both splits together ("all")."""
    rows = []
    for cond in conditions:
        n = sample_clean if cond == "clean" else sample
        per_split = {split: _recognise(rec, out, split, cond, n) for split in splits}
        stop = stop_rate(rec, out, cond, score, n) if with_stop else {"stop": float("nan"), "stop_n": 0}
        false = sum((r["false_stops"] for r in per_split.values()), [])
        both = [("all", _merge(per_split.values()))] if len(per_split) > 1 or with_stop else []
        for split, runs in [*per_split.items(), *both]:
            rows.append(_summary(rec, cond, split, runs, score, stop, false if split == "all" else runs["false_stops"]))
            print(_row(rows[-1]), flush=True)
    return rows


class Transcripts:
    """`--transcripts FILE`: what the recogniser heard, kept per (engine, settings, split,
    condition, clip) in a JSONL file, so another NLU checkpoint is scored on the very same
    transcripts (POLINAV_NLU_DIR=...) without recognising the audio again. Off: always recognise."""

    def __init__(self, path: Path | None, rec: Recognizer) -> None:
        import hashlib
        self.path = path
        config = {k: v for k, v in rec.config.items() if k not in ("unsure", "nbest")}     # not heard: read after
        settings = json.dumps({"engine": rec.engine_name, "config": config}, sort_keys=True, default=str)
        self.tag = hashlib.sha256(settings.encode()).hexdigest()[:12]
        self.rows: dict[str, dict[str, Any]] = {}
        if path is not None and path.exists():
            for line in path.read_text(encoding="utf-8").splitlines():
                r = json.loads(line)
                self.rows[r["key"]] = r

    def __call__(self, rec: Recognizer, wav: Path, key: str) -> dict[str, Any]:
        key = f"{self.tag}/{key}"
        if key not in self.rows:
            res = _timed(rec, wav)
            self.rows[key] = {"key": key, **{k: res[k] for k in ("text", "confidence", "ms", "cpu_ms", "path", "alternatives")},
                              **({"first": res["first"]} if res.get("first") else {})}
            if self.path is not None:
                with self.path.open("a", encoding="utf-8") as fh:
                    fh.write(json.dumps(self.rows[key]) + "\n")
        return self.rows[key]


_TRANSCRIPTS: Transcripts | None = None
_JUDGE: Callable[[str], dict[str, Any]] | None = None     # the NLU's act and confidence (the second opinion's rule)


def _timed(rec: Recognizer, wav: Path) -> dict[str, Any]:
    """One recognition with its CPU time (all of the process's threads: what an idle machine's
    wall time approaches; the wall time on this shared machine is inflated by the load)."""
    pcm = read_wav(wav)
    cpu = time.process_time()
    res = rec.transcribe(pcm, judge=_JUDGE)
    return {**res, "cpu_ms": round((time.process_time() - cpu) * 1000.0, 1)}


def _transcribe(rec: Recognizer, wav: Path, key: str) -> dict[str, Any]:
    return _TRANSCRIPTS(rec, wav, key) if _TRANSCRIPTS is not None else _timed(rec, wav)


def _recognise(rec: Recognizer, out: Path, split: str, cond: str, n: int) -> dict[str, list]:
    runs: dict[str, list] = {"items": [], "hyps": [], "ms": [], "cpu_ms": [], "conf": [], "first": [], "alts": [], "false_stops": []}
    for it in _every(list(load_manifest(out, split)), n):
        res = _transcribe(rec, out / split / cond / f"{it['id']}.wav", f"{split}/{cond}/{it['id']}/{it['text']}")
        runs["items"].append(it)
        runs["hyps"].append(res["text"])
        runs["ms"].append(res["ms"])
        runs["cpu_ms"].append(res.get("cpu_ms", float("nan")))
        runs["conf"].append(res["confidence"])
        runs["first"].append(res.get("first"))
        runs["alts"].append(res.get("alternatives") or [])
        if it["act"] != "AbortRobot" and rec.is_stop_text(res["text"]):
            runs["false_stops"].append((it["text"], res["text"]))
    return runs


def _merge(parts: Any) -> dict[str, list]:
    merged: dict[str, list] = {}
    for p in parts:
        for k, v in p.items():
            merged.setdefault(k, []).extend(v)
    return merged


def _summary(rec: Recognizer, cond: str, split: str, runs: dict[str, list], score: Scorer,
             stop: dict[str, Any], false_stops: list) -> dict[str, Any]:
    items = runs["items"]
    hyps = [h if rec.is_stop_text(h) or not h else rec.nbest.choose(h, alts or [], score.judge)[0]
            for h, alts in zip(runs["hyps"], runs.get("alts") or [[]] * len(items))]
    edits = words = 0
    for it, h in zip(items, hyps):
        e, w = wer_counts(it["text"], h)
        edits, words = edits + e, words + w
    joint = [rec.joint_confidence(c, score.confidence(h)) for c, h in zip(runs["conf"], hyps)]
    firsts = runs.get("first") or [None] * len(items)
    asked = [rec.ask_rule.ask(c, score(h)[0], h, f) for c, h, f in zip(joint, hyps, firsts)]
    speech = _accuracies(items, hyps, score, [not a for a in asked])
    moves = sum(not a and score(h)[0] in MOVES and not _right(it, score(h))
                for it, h, a in zip(items, hyps, asked))
    text = _accuracies(items, [it["text"] for it in items], score)
    alone = {}
    if rec.config.get("compare_min_confidence") is not None:     # --compare-confidence
        th = float(rec.config["compare_min_confidence"])
        acted = [c >= th for c in runs["conf"]]
        alone = {"ask_asr_alone": round(100.0 * acted.count(False) / max(1, len(items)), 1),
                 "wrong_asr_alone": round(_accuracies(items, hyps, score, acted)["wrong"], 1)}
    return {"engine": rec.engine_name, "condition": cond, "split": split, "n": len(items),
            "wer": round(100.0 * edits / max(1, words), 1),
            **{f"{k}_speech": round(v, 1) for k, v in speech.items()},
            **{f"{k}_text": round(v, 1) for k, v in text.items()},
            "wrong_moves": round(100.0 * moves / max(1, len(items)), 1),
            "ask_repeat": round(100.0 * sum(asked) / max(1, len(items)), 1),
            "ask_joint": round(100.0 * sum(c < rec.min_confidence for c in joint) / max(1, len(items)), 1),
            **alone, **stop, "false_stops": len(false_stops), "false_stop_examples": false_stops[:5],
            "ms_p50": round(float(np.percentile(runs["ms"], 50)), 0) if items else 0,
            "ms_p95": round(float(np.percentile(runs["ms"], 95)), 0) if items else 0,
            "cpu_ms_p50": round(float(np.percentile(runs["cpu_ms"], 50)), 0) if items else 0,
            "cpu_ms_p95": round(float(np.percentile(runs["cpu_ms"], 95)), 0) if items else 0}


def stop_rate(rec: Recognizer, out: Path, cond: str, score: Scorer, sample: int = 0) -> dict[str, Any]:
    """Share of "stop" renderings acted on as a stop (a short transcript with a stop word, or the
    NLU saying AbortRobot), how many went by the quick path, and their recognition time."""
    hits = quick = bare = like = 0
    ms = []
    manifest = _every(list(load_manifest(out, "stop")), sample)
    for it in manifest:
        res = _transcribe(rec, out / "stop" / cond / f"{it['id']}.wav", f"stop/{cond}/{it['id']}/{it['text']}")
        ms.append(res["ms"])
        quick += res.get("path") == "quick"
        bare += res.get("path") == "bare"
        like += res.get("path") == "stop-like"
        hits += rec.is_stop_text(res["text"]) or score(res["text"])[0] == "AbortRobot"
    return {"stop": round(100.0 * hits / max(1, len(manifest)), 1), "stop_n": len(manifest),
            "stop_quick": round(100.0 * quick / max(1, len(manifest)), 1), "stop_bare": bare, "stop_like": like,
            "stop_ms_p95": round(float(np.percentile(ms, 95)), 0) if ms else 0}


def kws_sweep(out: Path, thresholds: list[float], cond: str = "clean") -> list[dict[str, Any]]:
    """The keyword path alone: hit rate on "stop" renderings and false alarms on the rest."""
    cfg = dict(load_config().get("stop") or {})
    stops = [read_wav(out / "stop" / cond / f"{it['id']}.wav") for it in load_manifest(out, "stop")]
    others = [read_wav(out / s / cond / f"{it['id']}.wav") for s in SPLITS for it in load_manifest(out, s)
              if it["act"] != "AbortRobot"]
    rows = []
    for th in thresholds:
        spot = StopSpotter({**cfg, "threshold": th, "enabled": True})
        rows.append({"threshold": th, "condition": cond,
                     "hit": round(100.0 * sum(map(spot, stops)) / len(stops), 1),
                     "false_alarm": round(100.0 * sum(map(spot, others)) / len(others), 1)})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def rendered_set(path: Path, root: Path, voices: tuple[str, ...], variants: int,
                 conditions: list[str]) -> tuple[Path, list[str]]:
    """A YAML text set rendered once into root/<name>-<hash of its bytes, voices, variants>/set/
    (ValueError naming a bad row or voice before anything is rendered): (that folder, ["set"])."""
    import hashlib
    raw = Path(path).read_bytes()
    items = set_items(Path(path), variants, voices)
    if not items:
        raise ValueError(f"{path}: no examples to score")
    tag = hashlib.sha256(raw + repr((voices, variants)).encode()).hexdigest()[:12]
    out = root / f"{Path(path).stem}-{tag}"
    if not all((out / "set" / c).is_dir() for c in conditions) or not (out / "set" / "manifest.jsonl").exists():
        render(out, ["set"], variants, tuple(conditions), items_of={"set": items})
    return out, ["set"]


def _row(r: dict[str, Any]) -> str:
    stop = (f"stop {r['stop']:5.1f} of {r['stop_n']} (quick {r.get('stop_quick', 0):5.1f}, bare {r.get('stop_bare', 0)}, stop-like {r.get('stop_like', 0)})  "
            if r["split"] == "all" else "")
    return (f"{r['engine']:14s} {r['condition']:9s} {r['split']:8s} n={r['n']:4d}  WER {r['wer']:5.1f}  "
            f"act {r['act_speech']:5.1f} (text {r['act_text']:5.1f})  slot {r['slot_speech']:5.1f} "
            f"({r['slot_text']:5.1f})  polite {r['politeness_speech']:5.1f} ({r['politeness_text']:5.1f})  "
            f"ask {r['ask_repeat']:4.1f} (joint alone {r.get('ask_joint', 0):4.1f})  wrong/100 {r['wrong_speech']:4.1f} ({r['wrong_text']:4.1f}; moves {r.get('wrong_moves', 0):3.1f})  "
            + (f"[asr alone: ask {r['ask_asr_alone']:4.1f} wrong {r['wrong_asr_alone']:4.1f}]  " if "ask_asr_alone" in r else "")
            + f"{stop}false stops {r['false_stops']}  "
            f"ms p50 {r['ms_p50']:.0f} p95 {r['ms_p95']:.0f}  cpu ms p50 {r.get('cpu_ms_p50', 0):.0f} p95 {r.get('cpu_ms_p95', 0):.0f}")


def _option(text: str) -> tuple[str, Any]:
    """`--option KEY=VALUE` -> (KEY, the YAML value)."""
    import yaml
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise SystemExit(f"--option: {text!r} is not KEY=VALUE")
    return key.strip(), yaml.safe_load(value)


def _with_options(config: dict[str, Any], engine: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """The config with `overrides` in engines.<engine> (so the transcripts' key follows them)."""
    engines = dict(config.get("engines") or {})
    engines[engine] = {**(engines.get(engine) or {}), **overrides}
    return {**config, "engines": engines}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m dialogue.asr.evaluate", description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=OUT, help="the spoken sets (rendered when missing)")
    p.add_argument("--engines", nargs="+", default=["whisper"], choices=sorted(ENGINES),
                   help="default: whisper only (faster-whisper and sphinx are the measured alternatives)")
    p.add_argument("--conditions", nargs="+", default=None, choices=list(CONDITIONS),
                   help="default: all five (with --set: clean)")
    p.add_argument("--sample", type=int, default=None, help="utterances per split (and stop renderings) "
                   "in noisy conditions (0 = all; default 30, with --set all)")
    p.add_argument("--set", type=Path, default=None, metavar="PATH",
                   help="score this YAML text set (the hand-written splits' format, e.g. a sealed blind "
                        "set) spoken instead of the held-out and dev splits: rendered into OUT/sets/")
    p.add_argument("--voices", nargs="+", default=list(VOICES), choices=list(VOICES),
                   help="with --set: the espeak-ng voices its renderings cycle through")
    p.add_argument("--variants", type=int, default=1, help="with --set: renderings per utterance")
    p.add_argument("--sample-clean", type=int, default=0, help="utterances per split in the clean condition (0 = all)")
    p.add_argument("--hotwords", default=None, help="faster-whisper: bias towards these words (docs/speech.md)")
    p.add_argument("--no-stop", action="store_true", help="skip the stop set")
    p.add_argument("--splits", nargs="+", default=list(SPLITS), choices=list(SPLITS),
                   help="dev while tuning; held-out once at the end")
    p.add_argument("--kws-sweep", nargs="*", type=float, default=None, help="keyword-path thresholds to sweep")
    p.add_argument("--json", type=Path, default=None, help="also write the rows to this file")
    p.add_argument("--transcripts", type=Path, default=None,
                   help="keep what was heard in this JSONL file and reuse it (score another NLU checkpoint on the same transcripts)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="override one of the engine's options of data/asr.yaml (YAML value), e.g. model=base")
    p.add_argument("--no-second", action="store_true", help="without the second opinion (data/asr.yaml second_opinion)")
    p.add_argument("--compare-confidence", type=float, default=None, metavar="T",
                   help="also count asked / wrong with the recogniser's confidence alone at T (the rule before the joint one)")
    args = p.parse_args(argv)
    conditions = args.conditions or (["clean"] if args.set else list(CONDITIONS))
    sample = args.sample if args.sample is not None else (0 if args.set else 30)
    if args.set is not None:
        try:
            out, splits = rendered_set(args.set, args.out / "sets", tuple(args.voices), args.variants, conditions)
        except (OSError, ValueError, RuntimeError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        args.out, args.splits, args.no_stop = out, splits, True
    elif not all((args.out / s / "manifest.jsonl").exists() for s in (*SPLITS, "stop")):
        try:
            render(args.out, [*SPLITS, "stop"])
        except RuntimeError as exc:
            print(f"speech evaluation skipped: {exc}", file=sys.stderr)
            return 0
    if args.kws_sweep is not None:
        kws_sweep(args.out, args.kws_sweep or [1e-30, 1e-25, 1e-20, 1e-15, 1e-10, 1e-5])
        return 0
    score = Scorer()
    global _JUDGE
    _JUDGE = score.judge
    rows = []
    what = f"the set {args.set}" if args.set else "held-out + dev"
    print(f"speech (spoken {what}, espeak-ng renderings): figures from speech, (from text)")
    for name in args.engines:
        config = {**load_config(), **({} if args.compare_confidence is None else
                                      {"compare_min_confidence": args.compare_confidence})}
        if args.no_second:
            config["second_opinion"] = {**(config.get("second_opinion") or {}), "enabled": False}
        overrides = dict(_option(o) for o in args.option)
        if args.hotwords and name == "faster-whisper":
            overrides["hotwords"] = args.hotwords
        rec = Recognizer(config=_with_options(config, name, overrides), engine=name)
        global _TRANSCRIPTS
        _TRANSCRIPTS = Transcripts(args.transcripts, rec) if args.transcripts else None
        t0 = time.perf_counter()
        load_s = rec.load()
        print(f"{name}: loaded in {load_s:.2f} s", flush=True)
        rows += evaluate_engine(rec, args.out, conditions, sample, score, args.sample_clean,
                                not args.no_stop, tuple(args.splits))
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1))
        print(f"{name}: {time.perf_counter() - t0:.0f} s", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
