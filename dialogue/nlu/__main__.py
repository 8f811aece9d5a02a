"""`python -m dialogue.nlu`: one utterance per stdin line -> one JSON object per stdout line.

{"text", "act", "slots", "confidence", "dop", "politeness", "sources": {"rnn": {...}, "snips": {...}}}
`dop` / `politeness` (and any other feature outputs) come from `dialogue.features.analyse(text)`;
they are null when that module is absent. Any line (empty, 10,000 characters, emoji, other scripts,
control characters, invalid UTF-8) yields a valid object; utterances may also be given as arguments.

When stdin is not a terminal (a pipe, a file) the lines are read ahead in blocks of up to BLOCK
(only what has already arrived: a slow writer still gets each answer at once), and MiniLM is run
for a whole block at once on the encoder's thread while the previous block is parsed
(`models.encoder.prefetch(..., merged=True)`); the objects are the same as line by line, in order
(docs/speed.md). `--line-by-line`, or a terminal, keeps one line at a time.
"""
from __future__ import annotations

import argparse
import io
import json
import os
import select
import sys
from typing import Any, Callable, Iterable

from dialogue.nlu import understand


def _features() -> Callable[[str], dict[str, Any]]:
    try:
        from dialogue.features import analyse
    except ImportError:
        return lambda text: {}
    return analyse


def line_result(text: str, analyse: Callable[[str], dict[str, Any]]) -> dict[str, Any]:
    try:
        r = understand(text)
    except Exception as exc:  # noqa: BLE001 - one bad line must not end the stream
        r = {"text": text, "act": "OutOfScope", "slots": {}, "confidence": 0.0, "sources": {},
             "error": f"{type(exc).__name__}: {exc}"}
    try:
        feats = analyse(text) or {}
    except Exception as exc:  # noqa: BLE001
        feats = {"feature_errors": {"analyse": f"{type(exc).__name__}: {exc}"}}
    out = {"text": text, "act": r["act"], "slots": r["slots"], "confidence": r["confidence"],
           "dop": feats.get("dop"), "politeness": feats.get("politeness"), "sources": r["sources"]}
    for k, v in feats.items():
        out.setdefault(k, v)
    if "error" in r:
        out["error"] = r["error"]
    return out


BLOCK = 64  # lines read ahead; two blocks' texts (<= 3 a line) stay within the encoder's LRU cache
FIRST_BLOCK = 8  # the first block small, so that parsing starts after a few lines' encoder runs


def run(lines: Iterable[str], write: Callable[[str], Any]) -> int:
    analyse = _features()
    for line in lines:
        write(json.dumps(line_result(line.rstrip("\r\n"), analyse), ensure_ascii=False) + "\n")
    return 0


class BlockReader:
    """Lines from a file descriptor, up to `n` at a time; `wait=False` returns only lines already
    arrived. Lines split on b"\\n" and decoded like the line-by-line path (UTF-8, errors replaced)."""

    def __init__(self, fd: int) -> None:
        self.fd, self.rest, self.ready, self.eof = fd, b"", [], False

    def block(self, n: int, wait: bool) -> list[str]:
        while len(self.ready) < n and not self.eof:
            if (self.ready or not wait) and not select.select([self.fd], [], [], 0)[0]:
                break
            chunk = os.read(self.fd, 1 << 16)
            if not chunk:
                self.eof = True
                if self.rest:
                    self.ready.append(self.rest)
                break
            *lines, self.rest = (self.rest + chunk).split(b"\n")
            self.ready.extend(lines)
        out, self.ready = self.ready[:n], self.ready[n:]
        return [b.decode("utf-8", "replace").rstrip("\r") for b in out]


def _schedule(lines: list[str]) -> None:
    """Start MiniLM on every text these lines will encode, merged into few runs (a speed-up only:
    if it fails, each line encodes its own texts)."""
    try:
        from dialogue.nlu import get_nlu
        from models import encoder
        nlu = get_nlu()
        encoder.prefetch([g for g in map(nlu.encoder_group, lines) if g], merged=True, which=nlu.rnn.which)
    except Exception:  # noqa: BLE001
        pass


def _precompute(lines: list[str]) -> None:
    """The recurrent layers of a block at once (HRNN and politeness BiGRUs: one loop over time
    for all its lines, bit-identical per line; a speed-up only, like _schedule)."""
    try:
        from dialogue.nlu import get_nlu
        get_nlu().precompute(lines)
    except Exception:  # noqa: BLE001
        pass
    try:
        from dialogue.politeness import get_scorer, scored_text
        from models.politeness.checkpoint import Predictor
        s = get_scorer()
        if hasattr(s.rnn, "gru"):      # the numpy BiGRU (fast path)
            texts = [t for line in lines for t in Predictor.scored_texts([scored_text(line)])[0]]
            s.rnn.gru.precompute([s.rnn.emb[s.vocab.encode(t)] for t in dict.fromkeys(texts)])
    except Exception:  # noqa: BLE001
        pass


def run_blocks(reader: BlockReader, write: Callable[[str], Any], n: int = BLOCK) -> int:
    """Like run(), reading ahead: block k+1's encoder runs while block k is parsed; each block's
    recurrent layers run together before its lines are parsed."""
    analyse = _features()
    cur = reader.block(min(n, FIRST_BLOCK), wait=True)
    _schedule(cur)
    while cur:
        nxt = reader.block(n, wait=False)
        _schedule(nxt)
        _precompute(cur)
        for line in cur:
            write(json.dumps(line_result(line, analyse), ensure_ascii=False) + "\n")
        if not nxt:
            nxt = reader.block(n, wait=True)
            _schedule(nxt)
        cur = nxt
    return 0


def _warm_up() -> None:
    """Both models loaded before the first line, so the first line is encoded like the rest (its
    politeness texts in the same run); a load error is reported per line by line_result."""
    try:
        from dialogue.understanding import warm_up
        warm_up()
    except Exception:  # noqa: BLE001
        pass


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m dialogue.nlu", description=__doc__.splitlines()[0])
    ap.add_argument("utterance", nargs="*", help="utterances to parse (default: read stdin)")
    ap.add_argument("--info", action="store_true", help="load the models and print which path answers "
                    "(fast: ONNX MiniLM + numpy RNNs; reference: POLINAV_ENCODER=torch) as JSON, then exit")
    ap.add_argument("--line-by-line", action="store_true",
                    help="read and answer one line at a time even from a pipe or a file (default on a terminal)")
    args = ap.parse_args(argv)
    if args.info:
        from dialogue.understanding import info, warm_up
        seconds = warm_up()
        print(json.dumps({**info(), "load_seconds": round(seconds, 3)}, indent=2))
        return 0
    out = io.TextIOWrapper(sys.stdout.buffer, encoding="utf-8", line_buffering=True)
    _warm_up()
    if args.utterance:
        return run(args.utterance, out.write)
    try:
        if not args.line_by_line and not sys.stdin.isatty():
            return run_blocks(BlockReader(sys.stdin.fileno()), out.write)
        stdin = io.TextIOWrapper(sys.stdin.buffer, encoding="utf-8", errors="replace", newline="\n")
        return run(stdin, out.write)
    except BrokenPipeError:  # the reader went away (e.g. `| head`): a normal end, not an error
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
