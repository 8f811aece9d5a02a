"""`python -m dialogue.asr FILE.wav [FILE.wav ...] [--engine NAME]`: one JSON object a
line per file, {"file", "text", "confidence", "ms"} (plus "alternatives", "stop" and "path":
"quick" | "full" | "bare" | "silence"), or {"file", "error"} with a sentence for a file that cannot be
used. Exit 0 if every file was recognised, 1 if any had an error, 2 for a bad command line."""
from __future__ import annotations

import argparse
import json
import sys

from dialogue.asr.audio import AudioError, read_wav
from dialogue.asr.recognizer import Recognizer


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m dialogue.asr", description=__doc__.split("\n")[0])
    p.add_argument("files", nargs="+", metavar="FILE.wav")
    p.add_argument("--engine", default=None, help="recogniser (default: data/asr.yaml's engine)")
    args = p.parse_args(argv)
    try:
        rec = Recognizer(engine=args.engine)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    failed = 0
    for name in args.files:
        try:
            pcm = read_wav(name, max_s=rec.max_audio_s)
            out = rec.transcribe(pcm)
            stop, _ = rec.spot_stop(pcm)
            record = {"file": name, "text": out["text"], "confidence": out["confidence"], "ms": out["ms"],
                      "alternatives": out["alternatives"], "stop": stop or rec.is_stop_text(out["text"]),
                      "path": out.get("path", "full")}
        except AudioError as exc:
            failed += 1
            record = {"file": name, "error": f"{name}: {exc}."}
        except (ImportError, OSError, RuntimeError) as exc:   # a broken install: say so, per file
            failed += 1
            record = {"file": name, "error": f"{name}: the recogniser failed ({exc})."}
        print(json.dumps(record), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
