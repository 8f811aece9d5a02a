"""One chat turn's understanding: `understand(text)` + `analyse(text)` (NLU + politeness + the other
registered features), as dialogue.session calls them. Prints (docs/speed.md):

* latency p50/p95/p99 of a turn, fresh utterances (never seen: nothing cached) and repeated ones,
  on the machine as it is ("quiet") and with one busy process this benchmark starts ("loaded"),
  for the default path, the fp32 ONNX path (POLINAV_ENCODER=onnx) and (fewer turns) the reference
  path (POLINAV_ENCODER=torch); `--compare`: int8 and fp32 interleaved in one process (blocks of
  BLOCK turns each in turn), the fair before/after on a shared machine;
* the per-stage split of a fresh turn on the fast path;
* start-up: a fresh process until both models answer, for each path; `python -m dialogue.nlu`
  over 1,000 lines, end to end.
The machine's load average is printed beside the figures: on a shared machine they are pessimistic."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
N_FAST = 300
N_REF = 60
BLOCK = 25
DEFAULT = os.environ.get("POLINAV_ENCODER") or "onnx"  # the default path (models.encoder.DEFAULT; int8: selectable)
READY = ("import time, sys; t0 = time.perf_counter()\n"
         "from dialogue.nlu import understand\nfrom dialogue.features import analyse\n"
         "understand('hello'); analyse('hello')\n"
         "print(f'READY {time.perf_counter() - t0:.3f} torch={\"torch\" in sys.modules}', flush=True)\n")


def _load() -> str:
    return "load average " + " / ".join(f"{x:.1f}" for x in os.getloadavg())


def _pct(xs: list[float]) -> str:
    a = np.array(xs) * 1000
    return f"p50 {np.percentile(a, 50):6.2f}  p95 {np.percentile(a, 95):6.2f}  p99 {np.percentile(a, 99):6.2f} ms"


def utterances(n: int) -> list[str]:
    """Fresh, realistic turns: held-out + dev texts, half typed (capital, end punctuation), each
    given a distinct tail word so no cache (encoder, Snips memo) has seen the exact text."""
    from models.nlu.dataset import load_examples
    base = list(dict.fromkeys(e.text for e in load_examples("heldout") + load_examples("dev")))
    tails = ["please", "thanks", "now", "ok", "then", "again", "too", "sir", "madam", "friend"]
    out = []
    for i in range(n):
        t = base[i % len(base)]
        t = f"{t} {tails[(i // len(base)) % len(tails)]}"
        out.append(t[0].upper() + t[1:] + "?" if i % 2 else t)
    return out


CPU: list[float] = []  # process CPU seconds (both threads) of the last _turns call, one per turn


def _turns(texts: list[str]) -> list[float]:
    from dialogue.features import analyse
    from dialogue.nlu import understand
    lat = []
    CPU.clear()
    for t in texts:
        c, a = time.process_time(), time.perf_counter()
        understand(t)
        analyse(t)
        lat.append(time.perf_counter() - a)
        CPU.append(time.process_time() - c)
    return lat


class Busy:
    """One busy process (a pure-Python loop) for the loaded rows; stopped on exit."""

    def __enter__(self) -> "Busy":
        self.p = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        time.sleep(0.5)
        return self

    def __exit__(self, *exc: object) -> None:
        self.p.kill()
        self.p.wait()


_LOADED: dict[str, tuple] = {}  # backend -> (NLU, politeness scorer), for swapping paths in one process


def use(path: str) -> None:
    """Make `path` ("int8" / "onnx" / "torch") the process's understanding path: its checkpoints
    and encoder (loaded once, then swapped in: dialogue.nlu and dialogue.politeness singletons)."""
    import dialogue.nlu as nlu_mod
    import dialogue.politeness as pol_mod
    os.environ["POLINAV_ENCODER"] = path
    if path not in _LOADED:
        nlu_mod._instance, pol_mod._SCORER = None, None
        _LOADED[path] = (nlu_mod.get_nlu(), pol_mod.get_scorer())
    nlu_mod._instance, pol_mod._SCORER = _LOADED[path]


def compare(n: int, paths: tuple[str, ...] = ("onnx", "int8")) -> None:
    """Fresh turns, the paths interleaved in blocks of BLOCK turns (each path its own texts, from
    the same pool), quiet and with one busy process: the before/after under the same load."""
    texts = utterances(2 * n * len(paths))
    for p in paths:
        use(p)
        _turns(["warm up", "Could you take me to the shop?"])
    for cond in ("quiet", "loaded"):
        lat: dict[str, list[float]] = {p: [] for p in paths}
        cpu: dict[str, list[float]] = {p: [] for p in paths}
        off = 0 if cond == "quiet" else n * len(paths)
        with (Busy() if cond == "loaded" else _Nothing()):
            for b in range(0, n, BLOCK):
                for j, p in enumerate(paths):
                    use(p)
                    lo = off + b * len(paths) + j * BLOCK
                    lat[p] += _turns(texts[lo:lo + min(BLOCK, n - b)])
                    cpu[p] += CPU
        print(f"interleaved, fresh turns, {cond}{' (+1 busy process)' if cond == 'loaded' else ''}  ({_load()})")
        for p in paths:
            print(f"  {p:<5} {_pct(lat[p])}  CPU per turn median {1000 * np.median(cpu[p]):.2f} ms "
                  f"mean {1000 * np.mean(cpu[p]):.2f} ms (n={len(lat[p])})")


class _Nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


def latency_table(n: int, label: str) -> None:
    texts = utterances(2 * n)
    _turns(["warm up", "Could you take me to the shop?"])
    quiet_fresh = _turns(texts[:n])
    cpu_fresh = float(np.median(CPU)) * 1000
    quiet_rep = _turns(texts[:n])
    with Busy():
        loaded_fresh = _turns(texts[n:])
        loaded_rep = _turns(texts[n:])
    print(f"{label}: one turn = understand() + analyse()  ({_load()})")
    print(f"  fresh,    quiet   {_pct(quiet_fresh)}  (n={n}; CPU per turn, both threads: median {cpu_fresh:.1f} ms)")
    print(f"  repeated, quiet   {_pct(quiet_rep)}")
    print(f"  fresh,    loaded  {_pct(loaded_fresh)}  (+1 busy process)")
    print(f"  repeated, loaded  {_pct(loaded_rep)}")


def stages(n: int = 200) -> None:
    """Fresh-utterance cost of each stage, called one after the other (no prefetch overlap)."""
    from dialogue.features.sentiment import sentiment
    from dialogue.nlu import get_nlu
    from dialogue.nlu.fusion import fuse
    from dialogue.nlu.rnn import encoder_text
    from dialogue.politeness import get_scorer
    from models import encoder
    from models.politeness.text import clean
    nlu, pol = get_nlu(), get_scorer()
    rows: dict[str, list[float]] = {k: [] for k in (
        "MiniLM, NLU text", "MiniLM, politeness rows left", "HRNN (numpy)", "Snips parse", "fusion",
        "politeness BiGRU (numpy)", "politeness head (tf-idf, strategies)", "other features (sentiment)")}
    tick = time.perf_counter
    for t in utterances(n):
        c = clean(t)
        scored, _ = pol.scored_texts([c])
        a = tick(); encoder.encode([encoder_text(nlu.rnn.tok, t)], nlu.rnn.which); rows["MiniLM, NLU text"].append(tick() - a)
        # what politeness still encodes once the NLU's row is cached (head_emb_text nlu_words: only
        # the urgency-free variant, when there is one; docs/speed.md part 5)
        a = tick(); encoder.encode(pol.encoder_texts([c]), pol.head.encoder_backend if pol.head else None)
        rows["MiniLM, politeness rows left"].append(tick() - a)
        a = tick(); r = nlu.rnn.parse(t); rows["HRNN (numpy)"].append(tick() - a)  # its vector is cached now
        a = tick(); s = nlu.snips.parse(t); rows["Snips parse"].append(tick() - a)
        a = tick(); fuse(r, s, nlu.calibration, nlu.config); rows["fusion"].append(tick() - a)
        a = tick(); pol.rnn_dop(scored); rows["politeness BiGRU (numpy)"].append(tick() - a)
        if pol.head:
            a = tick(); pol.head.dop(scored); rows["politeness head (tf-idf, strategies)"].append(tick() - a)
        a = tick(); sentiment(t); rows["other features (sentiment)"].append(tick() - a)
    enc = encoder.load(nlu.rnn.which)
    groups = [nlu.encoder_group(t) for t in utterances(n)]
    one = sum(len({tuple(i) for i in enc.ids(list(dict.fromkeys(g)))}) == 1 for g in groups if g)
    print(f"per stage, fresh utterance, {nlu.rnn.which} path, one after the other (a turn overlaps MiniLM with Snips)  ({_load()})")
    print(f"  MiniLM rows a fresh turn: one (shared by the NLU and politeness) on {one} of {n} turns")
    for k, xs in rows.items():
        if not xs:
            continue
        print(f"  {k:<40} {_pct(xs)}")


def encoder_options(n: int = 200) -> None:
    """The encoder files `make encoder` builds (docs/speed.md), on 1 and 2 intra-op threads, one
    utterance at a time, and how far int8's vectors are from fp32's (the int8 checkpoints were
    trained on int8 vectors: models/checkpoints/*-int8)."""
    import onnxruntime as ort
    from dialogue.nlu.rnn import encoder_text
    from dialogue.nlu import get_nlu
    from models import encoder, encoder_onnx
    keys = [encoder_text(get_nlu().rnn.tok, t) for t in utterances(n)]
    fp32 = encoder.load_fast("fp32")
    print(f"MiniLM options, one utterance at a time  ({_load()})")
    out = {}
    for kind in encoder_onnx.KINDS:
        for threads in (1, 2):
            so = ort.SessionOptions()
            so.intra_op_num_threads, so.inter_op_num_threads = threads, 1
            enc = encoder_onnx.OnnxEncoder(ort.InferenceSession(str(encoder_onnx.onnx_path(kind)), so,
                                                                providers=["CPUExecutionProvider"]),
                                           fp32.tokenizer, encoder_onnx.onnx_path(kind), threads, kind)
            lat, cpu = [], []
            for k in keys:
                a, c = time.perf_counter(), time.process_time()
                out[kind] = enc.run_ids(enc.ids([k]))
                lat.append(time.perf_counter() - a)
                cpu.append(time.process_time() - c)
            print(f"  {kind}, {threads} thread{'s' if threads > 1 else ' '}  {_pct(lat)}  CPU median {1000 * np.median(cpu):.2f} ms")
    cos = (encoder.encode(keys, "int8") * fp32.embed(keys)).sum(1)
    print(f"  int8 vs fp32 vectors: cosine mean {cos.mean():.4f} min {cos.min():.4f} on {n} utterances")


def _child(cmd: list[str], env: dict, stdin: str | None = None) -> tuple[float, float, str]:
    """(wall s, CPU s = user + sys of the child, stdout) of one fresh process."""
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, env=env, input=stdin, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.stdout + ("" if out.returncode == 0 else "failed: " + out.stderr[-300:])


def startup() -> None:
    for path in ("int8", "onnx", "torch"):
        wall, cpu, out = _child([sys.executable, "-c", READY], {**os.environ, "POLINAV_ENCODER": path})
        line = next((x for x in out.splitlines() if x.startswith("READY")), out[-300:])
        print(f"start-up, {path:5s} path: process start -> both models answered {wall:5.2f} s wall, "
              f"{cpu:5.2f} s CPU  (in-process {line})  ({_load()})")
    wall, cpu, out = _child([sys.executable, "-m", "dialogue.nlu"], {**os.environ, "POLINAV_ENCODER": DEFAULT},
                            "\n".join(utterances(1000)) + "\n")
    print(f"python -m dialogue.nlu over 1,000 fresh lines, {DEFAULT} path: {wall:.2f} s wall, {cpu:.2f} s CPU in all "
          f"({len(out.splitlines())} JSON lines)  ({_load()})")


def main(argv: list[str] | None = None) -> int:
    """`--latency-only`: the default path's turn latency table (quiet and + 1 busy process);
    `--compare`: int8 and fp32 interleaved in one process (the before/after on a shared machine)."""
    import warnings
    warnings.filterwarnings("ignore")
    args = sys.argv[1:] if argv is None else argv
    if "--compare" in args:
        compare(N_FAST)
        return 0
    if "--latency-only" in args:
        use(DEFAULT)
        latency_table(N_FAST, f"default path ({DEFAULT} MiniLM, numpy HRNN/BiGRU)")
        return 0
    startup()
    use(DEFAULT)
    latency_table(N_FAST, f"default path ({DEFAULT} MiniLM, numpy HRNN/BiGRU)")
    stages()
    if DEFAULT != "onnx":
        use("onnx")
        latency_table(N_FAST, "fp32 path (POLINAV_ENCODER=onnx, numpy HRNN/BiGRU)")
    compare(N_REF * 2)
    encoder_options()
    if os.environ.get("POLINAV_BENCH_REFERENCE", "1") != "0":
        use("torch")
        latency_table(N_REF, "reference path (POLINAV_ENCODER=torch: sentence-transformers, torch HRNN/BiGRU)")
    use(DEFAULT)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
