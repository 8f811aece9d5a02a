"""NAOqi facts polinav relies on that no documentation found states, checked on a real robot by
`python -m server.check_robot --robot-url ... --verify` (docs/naoqi.md, "Verify on a real Pepper").

Why here and not in the tests: the fake robot was written from the same guesses, so it can only
agree with them. Each check prints what the robot answered and "as assumed" or what differs:
- `ALMemory.getTimestamp(key)` -> [value, seconds, microseconds]: two inserts 0.5 s apart must be
  stamped 0.5 s apart read as s + us * 1e-6 (read as ms or ns they would not be);
- an inserted key's stamp and a depth frame's ALImage stamp on the same clock (the backend maps
  camera stamps through inserted keys);
- "CameraDepth" as an ALMotion chain name (`getPosition`), at a head's height;
- `processRemote(nbOfChannels, nbOfSamplesByChannel, timeStamp, inputBuffer)` argument order, and
  that channel configuration 3 (AL::FRONTCHANNEL) at 16 kHz gives one channel. Which microphone
  it is cannot be told by software alone: see the checklist's manual step;
- the depth camera's own session (depth_link.py, round 8): that the robot accepts a second qi
  session from this computer (opened by the backend's own `DepthSession`, same address and login)
  with ALVideoDevice on it, and that a depth subscription is not tied to one session: its frames
  read on the other session, still new while and after that one is opened and closed, and it is
  released by `unsubscribe` on the session that made it.
Writes on the robot: the key `polinav/ClockProbe` (as the backend does), two depth subscriptions
and an ALAudioDevice subscription of 1 s, all undone. Nothing moves.
"""
from __future__ import annotations

import threading
import time
from collections import Counter
from typing import Any, Callable

from server.backends.base import BackendUnavailable
from server.backends.naoqi.depth import K_DEPTH_CAMERA, K_DEPTH_COLORSPACE, K_QVGA
from server.backends.naoqi.depth_link import DepthSession, DepthSessionRefused

PROBE_KEY = "polinav/ClockProbe"
MIC_NAME = "PolinavCheckMic"
SESSION_PROBE = "polinav_check_session"


def _stamp(memory: Any, call: Callable, n: int) -> tuple[float, float, list]:
    """Insert n, read its stamp; (laptop time before, after, getTimestamp's answer)."""
    a = time.monotonic()
    call(memory, "insertData", PROBE_KEY, n)
    answer = list(call(memory, "getTimestamp", PROBE_KEY))
    return a, time.monotonic(), answer


def check_timestamp_units(memory: Any, call: Callable, report: Any) -> float | None:
    """-> the robot's stamp of the second insert (s), or None."""
    try:
        a1, b1, first = _stamp(memory, call, 1)
        time.sleep(0.5)
        a2, b2, second = _stamp(memory, call, 2)
    except (RuntimeError, AttributeError) as exc:
        report.add("getTimestamp units", f"cannot tell ({exc})")
        report.fix(f"ALMemory.getTimestamp does not answer ({exc}): laser stamps fall back to polling")
        return None
    if len(first) != 3 or first[0] != 1 or second[0] != 2:
        report.add("getTimestamp units", f"unexpected answer {first!r} / {second!r}")
        report.fix("ALMemory.getTimestamp is not [value, s, us] on this robot: report it (docs/naoqi.md)")
        return None
    robot = (second[1] + second[2] * 1e-6) - (first[1] + first[2] * 1e-6)
    lo, hi = a2 - b1 - 0.02, b2 - a1 + 0.02
    if lo <= robot <= hi and 0 <= first[2] < 1_000_000:
        report.add("getTimestamp units", f"[value, s, us] as assumed (inserts {a2 - a1:.3f} s apart, stamped "
                                         f"{robot:.3f} s apart)")
        return second[1] + second[2] * 1e-6
    as_ms = (second[1] + second[2] * 1e-3) - (first[1] + first[2] * 1e-3)
    guess = " (the third value reads as milliseconds)" if lo <= as_ms <= hi else ""
    report.add("getTimestamp units", f"NOT as assumed: inserts {a2 - a1:.3f} s apart, stamped {robot:.6f} s apart "
                                     f"as s + us{guess}")
    report.fix("ALMemory.getTimestamp's [value, s, us] reading is wrong on this robot: laser and depth stamps "
               "would be mis-mapped; report it with this output (docs/naoqi.md)")
    return None


def check_camera_clock(insert_stamp: float | None, frame_stamp: float | None, report: Any) -> None:
    if insert_stamp is None or frame_stamp is None:
        report.add("camera clock", "cannot tell (no insert stamp or no depth frame)")
        return
    gap = frame_stamp - insert_stamp
    if abs(gap) < 5.0:
        report.add("camera clock", f"depth frames on ALMemory's clock as assumed (frame - insert {gap:+.3f} s)")
    else:
        report.add("camera clock", f"NOT the same clock: frame - insert {gap:+.1f} s")
        report.fix("depth frames are stamped on another clock than ALMemory's: the backend falls back to the "
                   "smallest-age mapping, which takes the camera's latency for clock offset; report it")


def check_camera_name(motion: Any, call: Callable, report: Any) -> None:
    try:
        pose = [float(v) for v in call(motion, "getPosition", "CameraDepth", 2, True)]
    except (RuntimeError, AttributeError, TypeError, ValueError) as exc:
        report.add("CameraDepth name", f"NOT answering ({exc})")
        report.fix("ALMotion.getPosition('CameraDepth') fails: find the depth camera's name with "
                   "ALMotion.getSensorNames() and report it (docs/naoqi.md)")
        return
    ok = len(pose) == 6 and 0.8 < pose[2] < 1.4
    report.add("CameraDepth name", ("answers as assumed" if ok else "answers, but not at a head's height")
               + f" (x {pose[0]:.3f}, z {pose[2]:.3f} m)" if len(pose) >= 3 else f"odd answer {pose!r}")
    if not ok:
        report.fix("ALMotion.getPosition('CameraDepth') is not the head camera's pose: report it")


class _Mic:
    """A processRemote that records what it is given, untyped (the order is the question)."""

    def __init__(self) -> None:
        self.calls: list[tuple] = []
        self.got = threading.Event()

    def processRemote(self, a: Any, b: Any, c: Any, d: Any) -> None:  # noqa: N802 (NAOqi's name)
        if len(self.calls) < 5:
            self.calls.append((a, b, c, d))
        self.got.set()


def check_process_remote(session: Any, audio: Any, call: Callable, listen_url: str | None, report: Any) -> None:
    if audio is None:
        report.add("processRemote order", "cannot tell (no ALAudioDevice)")
        return
    mic = _Mic()
    try:
        if listen_url:
            session.listen(listen_url)   # the robot calls back: listen where it can reach this computer
        session.registerService(MIC_NAME, mic)
        call(audio, "setClientPreferences", MIC_NAME, 16000, 3, 0)
        call(audio, "subscribe", MIC_NAME)
        mic.got.wait(3.0)
        call(audio, "unsubscribe", MIC_NAME)
    except (RuntimeError, AttributeError) as exc:
        report.add("processRemote order", f"cannot tell: the robot cannot call this computer back ({exc})")
        report.fix("ALAudioDevice cannot call this computer back (libqi-python issue 17, docs/naoqi.md): run the "
                   "check on the robot itself, or use the relay; the argument order stays unverified")
        return
    if not mic.calls:
        report.add("processRemote order", "cannot tell: no audio arrived within 3 s")
        return
    channels, samples, stamp, buffer = mic.calls[-1]
    order_ok = isinstance(stamp, (list, tuple)) and len(stamp) == 2 and not isinstance(buffer, (list, tuple))
    report.add("processRemote order", ("(channels, samples, timeStamp, buffer) as assumed" if order_ok else
                                       f"NOT as assumed: third {type(stamp).__name__}, fourth {type(buffer).__name__}")
               + f"; configuration 3 at 16 kHz gives {channels} channel(s) of {samples} samples")
    if not order_ok:
        report.fix("processRemote's arguments come in another order on this robot: report it (docs/naoqi.md)")
    if channels != 1:
        report.fix(f"channel configuration 3 gave {channels} channels, not one: FRONTCHANNEL is not 3 here; "
                   "report it")


def _new_frame(video: Any, call: Callable, handle: str, old: tuple | None, wait: float = 3.0) -> tuple | None:
    """The (s, us) stamp of a frame other than `old` within `wait` s, or None: a frame the camera
    took since, not the one a stopped stream would keep answering."""
    end = time.monotonic() + wait
    while True:
        try:
            image = call(video, "getImageRemote", handle)
        except (RuntimeError, AttributeError):
            image = None
        if image is not None and (image[4], image[5]) != old:
            return image[4], image[5]
        if time.monotonic() > end:
            return None
        time.sleep(0.05)


def check_second_session(address: Any, video: Any, call: Callable, report: Any, timeout: float = 5.0) -> None:
    """A subscription on the check's session; a second session (the backend's DepthSession) lists
    it and reads a frame of it; after that session closed, the first still gets new frames and
    unsubscribes. The backend relies on both when its depth frames go on a session of their own."""
    if video is None:
        report.add("second qi session", "cannot tell (no ALVideoDevice)")
        return
    try:
        handle = str(call(video, "subscribeCamera", SESSION_PROBE, K_DEPTH_CAMERA, K_QVGA, K_DEPTH_COLORSPACE, 5))
    except (RuntimeError, AttributeError) as exc:
        report.add("second qi session", f"cannot tell (the depth camera refused a subscription: {exc})")
        return
    released = False
    try:
        first = _new_frame(video, call, handle, None)
        second = DepthSession(address, timeout, timeout, Counter())
        try:
            listed = handle in second.call("getSubscribers")
            report.add("second qi session", "accepted, ALVideoDevice answers on it as assumed")
        except DepthSessionRefused as exc:
            report.add("second qi session", f"REFUSED: {exc}")
            report.fix("the robot refuses a second qi session from this computer: the backend then sends the "
                       "depth frames on its main connection (a warning in its log), where every answer waits "
                       "behind a 154 kB frame; set the naoqi backend option depth_own_session=False to skip the "
                       "attempt, use a cable, and report it (docs/naoqi.md)")
            report.add("camera across sessions", "cannot tell (no second session)")
            return
        except BackendUnavailable as exc:
            listed = False
            report.add("second qi session", f"accepted, but ALVideoDevice fails on it ({exc})")
            report.fix("ALVideoDevice fails on a second qi session: set the naoqi backend option "
                       "depth_own_session=False (depth on the main connection) and report it (docs/naoqi.md)")
        try:
            read_there = second.call("getImageRemote", handle) is not None
        except BackendUnavailable:
            read_there = False
        while_open = _new_frame(video, call, handle, first)
        second.close(wait=True)
        after = _new_frame(video, call, handle, while_open)
        try:
            released = bool(call(video, "unsubscribe", handle)) and handle not in call(video, "getSubscribers")
        except (RuntimeError, AttributeError):
            pass
    finally:
        if not released:
            try:
                call(video, "unsubscribe", handle)
            except (RuntimeError, AttributeError):
                pass
    if first is None:
        report.add("camera across sessions", "cannot tell (no depth frame)")
        return
    _report_across(listed, read_there, bool(while_open), bool(after), released, report)


def _report_across(listed: bool, read_there: bool, while_open: bool, after: bool, released: bool,
                   report: Any) -> None:
    wrong = [what for what, ok in (("not listed on the second session", listed),
                                   ("its frames not readable there", read_there),
                                   ("no new frame while that session was open", while_open),
                                   ("no new frame after it closed", after),
                                   ("not released by unsubscribe on its own session", released)) if not ok]
    if not wrong:
        report.add("camera across sessions", "a subscription is not tied to one session as assumed (read on "
                                             "the other, new frames while and after it was open, released)")
        return
    report.add("camera across sessions", "NOT as assumed: " + "; ".join(wrong))
    report.fix("a depth subscription is tied to the qi session that made it, or another session's closing "
               "stops it: the backend's depth frames on a session of their own may stop or leak a "
               "subscription; set the naoqi backend option depth_own_session=False and report it (docs/naoqi.md)")
