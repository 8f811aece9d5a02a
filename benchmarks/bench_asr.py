"""Speech input on this machine: each recogniser's load time and the memory it adds to the
process, recognition time per utterance, and end of speech -> robot command for spoken turns
through the real session (recogniser + NLU + politeness + flow + HTTP to a live server on the
sim): the time from the end of the visitor's audio to the moment the robot command (a
navigation goal, or the stop) has been accepted by the server. The end-to-command rounds run
twice: as the machine is ("ambient", its load average printed) and "loaded" with two extra
busy processes (one per core) beside it.

`POLINAV_BENCH_ASR_ENGINES=whisper,faster-whisper,sphinx` chooses the engines of the first part.

`python -m benchmarks.bench_asr --requests` (2 min 38 s at load 12, less idle) runs only the latency table of
navigation requests: the dev split's TakeToPlace utterances, each in its own espeak-ng voice (so
the unsure ones take the second pass as often as they do in the evaluation), spoken to a live sim
server; wall and CPU time of every stage (VAD end-pointing, quick pass, tiny.en encoder and beam,
the second pass, NLU) and end of speech -> goal accepted, median / p95 / p99.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time

from benchmarks.bench_dialogue import pct, report

SENTENCES = ["could you please show me the retail department", "take me to the shop now",
             "stop", "where is the clinic", "i would like to see the tourism department please",
             "yes please", "hello", "could you take me to the education area"]
VOICES = [("en-us", 160, 50), ("en-gb", 140, 40), ("en-029", 180, 60)]


def rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def bench_engines(clips: list) -> None:
    from dialogue.asr.recognizer import Recognizer
    names = os.environ.get("POLINAV_BENCH_ASR_ENGINES", "whisper,faster-whisper,sphinx").split(",")
    for name in [n.strip() for n in names if n.strip()]:
        before = rss_mb()
        t0 = time.perf_counter()
        rec = Recognizer(engine=name)
        rec.load()
        load_s = time.perf_counter() - t0
        rec.transcribe(clips[0])                   # first call: lazy buffers
        after = rss_mb()
        print(f"{name:<8} load {load_s:5.2f} s   memory added {after - before:6.0f} MB (RSS, after one utterance)",
              flush=True)
        wall, cpu = [], []
        for c in clips:
            t0 = time.process_time()
            wall.append(rec.transcribe(c)["ms"])
            cpu.append((time.process_time() - t0) * 1000.0)
        report(f"{name}: transcribe one utterance", wall)
        report(f"{name}: CPU time of it (all threads)", cpu)   # what an idle machine's wall time nears


def burners(n: int) -> list[subprocess.Popen]:
    """n busy processes (the "loaded" machine), ended by the caller."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


class StageClock:
    """When each step of a spoken turn finished (time.monotonic()): the real session's NLU,
    politeness features and robot calls wrapped by a recorder that calls them unchanged, so the
    chain can be profiled stage by stage (where "goal accepted" really is within the turn)."""

    STAGES = ("nlu", "features", "set_politeness", "go_to_location", "stop")

    def __init__(self, session) -> None:
        self.marks: dict[str, float] = {}
        self.cpu: dict[str, float] = {}         # CPU ms of each wrapped call (the last one)
        for obj, name in ((session, "nlu"), (session, "features"), (session.robot, "set_politeness"),
                          (session.robot, "go_to_location"), (session.robot, "stop")):
            setattr(obj, name, self._recorder(name, getattr(obj, name)))

    def _recorder(self, name: str, fn):
        def call(*args, **kwargs):
            cpu = time.process_time()
            out = fn(*args, **kwargs)
            self.marks[name] = time.monotonic()
            self.cpu[name] = (time.process_time() - cpu) * 1000.0
            return out
        return call


def bench_end_to_command(clips: list, rounds: int = 5, label: str = "") -> None:
    from dialogue.asr.hearing import Hearing
    from dialogue.asr.recognizer import default_recognizer
    from dialogue.robot_client import RobotClient
    from dialogue.session import Session
    from tests.support.live_server import LiveServer
    rec = default_recognizer()
    rec.load()
    go = [c for s, c in clips if s.startswith(("could you please show", "take me"))]
    stop = [c for s, c in clips if s == "stop"]
    with LiveServer(time_scale=20) as srv:
        session = Session(RobotClient(srv.url), seed=0)
        clock = StageClock(session)
        hearing = Hearing(session, rec)
        session.nlu("hello")
        session.features("hello")
        times: dict[str, list[float]] = {}
        quick = 0
        for _ in range(rounds):
            for g, s in zip(go, stop * len(go)):
                for clip, kind, command in ((g, "request", "go_to_location"), (s, "stop", "stop")):
                    clock.marks.clear()
                    end = time.monotonic()
                    record = hearing.hear(clip, "bench", speech_end=end)
                    assert record["type"] == "turn" and command in clock.marks, record
                    heard = record["heard"]
                    quick += heard.get("path") == "quick"
                    row = {"recognised": heard["end_to_turn_ms"],
                           **{f"{k} done": (t - end) * 1000.0 for k, t in clock.marks.items()},
                           "command accepted": (clock.marks[command] - end) * 1000.0,
                           "turn done": heard["end_to_done_ms"]}
                    for k, v in row.items():
                        times.setdefault(f"{kind}: {k}", []).append(v)
                    for k, v in (heard.get("stages_ms") or {}).items():
                        times.setdefault(f"{kind}: asr {k}", []).append(v)
                    time.sleep(0.3)
        session.close()
    print(f"-- end of speech -> command, {label} (load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores); stops by the quick path: {quick} of {len(times['stop: turn done'])}",
          flush=True)
    for name, ms in times.items():
        report(name, ms)
    nav, halt = times["request: command accepted"], times["stop: command accepted"]
    print(f"   target p95 <= 700 ms: goal accepted p95 {pct(nav, 95):.0f} ms, stop accepted p95 "
          f"{pct(halt, 95):.0f} ms", flush=True)


def dev_requests() -> list[tuple[str, object]]:
    """The dev split's TakeToPlace utterances rendered in their own voice, rate and pitch."""
    from dialogue.asr.spoken import espeak, split_items
    return [(it.text, espeak(it.text, it.voice, it.rate, it.pitch))
            for it in split_items("dev") if it.act == "TakeToPlace"]


def vad_cpu_ms(clip, cfg: dict) -> float:
    """CPU ms the endpointer spends on one utterance (0.3 s of quiet before, 0.8 s after, in
    100 ms reads as a microphone delivers them)."""
    import numpy as np
    from dialogue.asr.audio import RATE
    from dialogue.asr.vad import Segmenter, VadConfig
    seg = Segmenter(VadConfig.from_dict({**cfg, "speculate_ms": 0}))
    audio = np.concatenate([np.zeros(int(0.3 * RATE), np.int16), clip, np.zeros(int(0.8 * RATE), np.int16)])
    cpu = time.process_time()
    for i in range(0, len(audio), RATE // 10):
        list(seg.feed(audio[i:i + RATE // 10]))
    return (time.process_time() - cpu) * 1000.0


def bench_requests(requests: list) -> None:
    """End of speech -> goal accepted for natural spoken requests, stage by stage (wall and CPU)."""
    from dialogue.asr.hearing import Hearing
    from dialogue.asr.recognizer import default_recognizer
    from dialogue.robot_client import RobotClient
    from dialogue.session import Session
    from tests.support.live_server import LiveServer
    rec = default_recognizer()
    rec.load()
    times: dict[str, list[float]] = {}
    counts = {"goal": 0, "asked again": 0, "other turn": 0, "second pass": 0}
    with LiveServer(time_scale=20) as srv:
        session = Session(RobotClient(srv.url), seed=0)
        clock, hearing = StageClock(session), Hearing(session, rec)
        for text, clip in [requests[0], *requests]:      # the first one warms up (not counted)
            warm = not times
            clock.marks.clear()
            clock.cpu.clear()
            end, cpu = time.monotonic(), time.process_time()
            record = hearing.hear(clip, "bench", speech_end=end)
            cpu_ms = (time.process_time() - cpu) * 1000.0
            if warm:
                times["(first request after load, not counted)"] = [(time.monotonic() - end) * 1000.0]
                session.turn("stop")
                continue
            heard = record.get("heard") or {}
            stages = heard.get("stages_ms") or {}
            counts["second pass"] += "second" in stages
            if "go_to_location" in clock.marks:
                counts["goal"] += 1
                times.setdefault("goal accepted (wall)", []).append((clock.marks["go_to_location"] - end) * 1000.0)
                times.setdefault("hear + turn, CPU of the dialogue process", []).append(cpu_ms)
            else:
                counts["asked again" if record.get("system_acts") == ["AskRepeat"] else "other turn"] += 1
            times.setdefault("VAD end-pointing CPU", []).append(vad_cpu_ms(clip, rec.config.get("vad") or {}))
            for k in ("nlu", "features"):
                if k in clock.cpu:
                    times.setdefault(f"{k} CPU", []).append(clock.cpu[k])
            for k, v in stages.items():
                times.setdefault(f"asr {k}", []).append(v)
            times.setdefault("asr total (wall)", []).append(heard.get("asr_ms", 0.0))
            session.turn("stop")                          # the next request starts from rest
            time.sleep(0.2)
        session.close()
    first = times.pop("(first request after load, not counted)")
    print(f"-- navigation requests (dev TakeToPlace, {len(requests)} spoken; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores): {counts}; first request after load "
          f"{first[0]:.0f} ms (not counted)", flush=True)
    for name in sorted(times, key=lambda n: (not n.startswith(("goal", "hear")), n)):
        report(name, times[name])
    nav = times.get("goal accepted (wall)") or [float("nan")]
    print(f"   target p95 <= 700 ms: goal accepted p95 {pct(nav, 95):.0f} ms (n = {len(nav)}), "
          f"CPU p95 {pct(times.get('hear + turn, CPU of the dialogue process') or [float('nan')], 95):.0f} ms",
          flush=True)


def speech_end_s(clip) -> float:
    """Where the voice in a clip stops (the last 10 ms above -45 dBFS), in seconds."""
    from dialogue.asr.audio import RATE, rms_dbfs
    step = RATE // 100
    loud = [i for i in range(0, len(clip) - step + 1, step) if rms_dbfs(clip[i:i + step]) > -45.0]
    return ((loud[-1] + step) if loud else len(clip)) / RATE


def bench_microphone(clips: list, rounds: int = 3) -> None:
    """The --listen path as a microphone delivers it: each request, after 0.3 s of quiet and
    followed by 1.2 s of it, arrives in 100 ms reads at the pace of real time; the VAD must wait
    out its hangover before the utterance closes. From the moment the voice stops (in stream
    time) to the goal accepted by the server, with the recogniser started early in the hangover
    (Speculator, data/asr.yaml vad.speculate_ms) and without (speculate_ms 0)."""
    import numpy as np
    from dialogue.asr.audio import RATE
    from dialogue.asr.hearing import Hearing
    from dialogue.asr.recognizer import default_recognizer
    from dialogue.asr.sources import Speculator
    from dialogue.asr.vad import Segmenter, VadConfig
    from dialogue.robot_client import RobotClient
    from dialogue.session import Session
    from tests.support.live_server import LiveServer
    rec = default_recognizer()
    go = [c for s, c in clips if s.startswith(("could you please show", "take me", "i would like"))]
    raw = dict(rec.config.get("vad") or {})
    with LiveServer(time_scale=20) as srv:
        session = Session(RobotClient(srv.url), seed=0)
        clock, hearing = StageClock(session), Hearing(session, rec)
        session.nlu("hello")
        times: dict[str, list[float]] = {}
        for _ in range(rounds):
            for clip in go:
                for label, ms in (("speculating", raw.get("speculate_ms", 150)), ("no speculation", 0)):
                    vad = VadConfig.from_dict({**raw, "speculate_ms": ms})
                    early = Speculator(hearing)
                    seg = Segmenter(vad, on_pause=early.start)
                    audio = np.concatenate([np.zeros(int(0.3 * RATE), np.int16), clip,
                                            np.zeros(int(1.2 * RATE), np.int16)])
                    clock.marks.clear()
                    t0 = time.monotonic()
                    voice_end = t0 + 0.3 + speech_end_s(clip)
                    record = None
                    for i in range(0, len(audio), RATE // 10):
                        time.sleep(max(0.0, t0 + (i + RATE // 10) / RATE - time.monotonic()))
                        for utt in seg.feed(audio[i:i + RATE // 10]):
                            record = early.hear(seg, utt, "bench")
                        if record is not None:
                            break
                    if record is not None and "go_to_location" in clock.marks:
                        times.setdefault(f"mic, {label}: voice ends -> goal accepted", []).append(
                            (clock.marks["go_to_location"] - voice_end) * 1000.0)
                    session.turn("stop")                 # the next request starts from rest
                    time.sleep(0.3)
        session.close()
    print(f"-- microphone path (VAD hangover {raw.get('end_silence_ms', 500)} ms, load average "
          f"{os.getloadavg()[0]:.1f})", flush=True)
    for name, ms in times.items():
        report(name, ms)


def main(argv: list[str] | None = None) -> int:
    if shutil.which("espeak-ng") is None:
        print("bench_asr skipped: espeak-ng is not installed (no audio to recognise)")
        return 0
    from dialogue.asr.spoken import espeak
    print(f"load average at the start {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)
    bench_requests(dev_requests())
    if "--requests" in (argv or []):
        return 0
    clips = [(s, espeak(s, *VOICES[i % len(VOICES)])) for i, s in enumerate(SENTENCES)]
    bench_engines([c for _, c in clips])
    bench_end_to_command(clips, label="ambient")
    bench_microphone(clips)
    procs = burners(os.cpu_count() or 2)
    try:
        bench_end_to_command(clips, label=f"loaded (+{len(procs)} busy processes)")
    finally:
        for p in procs:
            p.kill()
            p.wait()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
