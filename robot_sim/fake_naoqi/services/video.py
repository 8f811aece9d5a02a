"""ALVideoDevice of the fake robot: the head depth camera, rendered on request outside the sim.

`subscribeCamera(name, 2 kDepthCamera, resolution, 17 kDepthColorSpace, fps)` -> a handle;
`getImageRemote(handle)` -> NAOqi's ALImage [width, height, layers (2), colour space (17), s, us,
bytes (uint16 mm, little-endian, 0 = no measurement), camera id, left, top, right, bottom angle];
a frame is rendered at most `fps` times per sim second (callers in between get the same frame),
in a process of its own (`depth_render.py`), so the sim's clock and the other services go on
while it renders.
Sensor generations (`FakeState.depth_sensor`): "xtion" (Pepper before 1.8, 58 x 45 deg) and
"stereo" (1.8, 72 x 58 deg, whose VGA depth comes back as 80 x 60, as on the robot).
Field conditions (`FakeState.field`, field.yaml): the sensor's noise and holes on every frame, and
its latency: a frame rendered for a request is answered `latency_s` robot s after its exposure.
"""
from __future__ import annotations

import math
import os
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import qi
from qi._type import _Signature

from robot_sim.fake_naoqi.depth_render import DepthRenderProcess
from robot_sim.fake_naoqi.services.common import CallLog

K_DEPTH_CAMERA, K_DEPTH_COLORSPACE = 2, 17
RESOLUTIONS = {0: (160, 120), 1: (320, 240), 2: (640, 480)}
VFOV_DEG = {"xtion": 45.0, "stereo": 58.0}


class _ALImageSignature(_Signature):
    """ALImage as a typed tuple: qi 3.1.5 sends Python bytes inside a dynamic list as their repr()
    string, so the raw buffer needs a signature ('r'). (qi.Struct is broken in 3.1.5.)"""
    signature = "(iiiiiiridddd)"


MIN_DEPTH_M = 0.4   # nearer than this the sensor reports 0 (no measurement), like the Xtion
LATE_S = 0.5        # wall s a render may take before getImageRemote answers the last frame instead


@dataclass
class _Stream:
    """One subscription and its latest frame."""

    size: tuple[int, int]
    fps: int
    frame: list[Any] | None = None
    t: float = -1e9            # sim time of the latest frame
    lock: threading.Lock = field(default_factory=threading.Lock)


@qi.multiThreaded()
class ALVideoDevice:
    def __init__(self, sim: Any, log: CallLog) -> None:
        self._sim, self._log, self._state = sim, log, log.state
        self._lock = threading.Lock()
        self._subs: dict[str, _Stream] = {}
        self._renderer: DepthRenderProcess | None = None
        self._rng = np.random.default_rng(0)   # the field's noise: the same run gives the same frames

    def subscribeCamera(self, name: str, camera: int, resolution: int, color_space: int, fps: int) -> str:
        self._log.add("ALVideoDevice.subscribeCamera", (name, camera, resolution, color_space, fps))
        if int(camera) != K_DEPTH_CAMERA:
            raise ValueError(f"ALVideoDevice: the fake robot has only the depth camera (2), not {camera}")
        if int(color_space) != K_DEPTH_COLORSPACE:
            raise ValueError("ALVideoDevice: the depth camera gives kDepthColorSpace (17) only")
        if int(resolution) not in RESOLUTIONS:
            raise ValueError(f"ALVideoDevice: unknown resolution {resolution}")
        if not 1 <= int(fps) <= 30:
            raise ValueError(f"ALVideoDevice: fps must be 1..30, got {fps}")
        w, h = RESOLUTIONS[int(resolution)]
        if self._state.depth_sensor == "stereo" and int(resolution) == 2:
            w, h = 80, 60   # Pepper 1.8's stereo depth at VGA
        with self._lock:
            if self._renderer is None and os.environ.get("POLINAV_FAKE_DEPTH_RENDER", "process") != "inline":
                self._renderer = DepthRenderProcess(self._sim)   # here, not with the robot: most never ask
            handle, k = str(name), 0
            while handle in self._subs:   # NAOqi appends _0, _1 ... to a name already taken
                handle, k = f"{name}_{k}", k + 1
            self._subs[handle] = _Stream((w, h), int(fps))
        return handle

    def unsubscribe(self, handle: str) -> bool:
        self._log.add("ALVideoDevice.unsubscribe", (handle,))
        with self._lock:
            return self._subs.pop(str(handle), None) is not None

    def setFrameRate(self, handle: str, fps: int) -> bool:
        """NAOqi's ALVideoDevice.setFrameRate(handle, frameRate): the subscription's rate from now on."""
        self._log.add("ALVideoDevice.setFrameRate", (handle, fps))
        if not 1 <= int(fps) <= 30:
            raise ValueError(f"ALVideoDevice: fps must be 1..30, got {fps}")
        with self._lock:
            stream = self._subs.get(str(handle))
            if stream is None:
                raise RuntimeError(f"ALVideoDevice: no subscriber {handle!r}")
            stream.fps = int(fps)
        return True

    def getSubscribers(self) -> list[str]:
        with self._lock:
            return sorted(self._subs)

    def releaseImage(self, handle: str) -> None:
        return None

    @qi.bind(_ALImageSignature(), [qi.String])
    def getImageRemote(self, handle: str) -> list[Any]:
        """The frame of the last 1/fps sim seconds, rendered now if there is none: exposed when
        asked, so its stamp is the moment of the request (the sim runs on while it renders)."""
        with self._lock:
            stream = self._subs.get(str(handle))
        if stream is None:
            raise RuntimeError(f"ALVideoDevice::getImageRemote: no subscriber {handle!r}")
        with stream.lock:   # one render per frame, however many callers
            if stream.frame is None or self._sim.time() - stream.t >= 1.0 / stream.fps:
                rendered = self._render(*stream.size, late_ok=stream.frame is not None)
                if rendered is not None:   # None: the render process is late, the last frame stands
                    stream.frame, stream.t = rendered
                    self._wait_latency(rendered[1])
            return stream.frame

    def _render(self, w: int, h: int, late_ok: bool) -> tuple[list[Any], float] | None:
        vfov = VFOV_DEG[self._state.depth_sensor]
        renderer = self._renderer
        if renderer is not None and renderer.is_up():
            out = renderer.render(w, h, vfov, wait_s=LATE_S if late_ok else 30.0)
            if out is None:
                self._log.counts["depth_frames_late"] += 1
                return None
            depth, t = out
            self._log.counts["depth_frames_render_process"] += 1
        else:   # the render process is starting (or died): in the sim, which stops its clock
            depth, t, _pos, _orn, _base = self._sim.render_depth_image(w, h, vfov)
            self._log.counts["depth_frames_in_sim"] += 1
        far = float(self._sim.depth.far)
        metres = np.where((depth >= far * 0.999) | (depth < MIN_DEPTH_M), 0.0, depth)
        metres = self._state.field.depth.apply(metres, self._rng)
        mm = np.where(metres < MIN_DEPTH_M, 0.0, np.round(metres * 1000.0))
        raw = np.clip(mm, 0, 65535).astype("<u2").tobytes()
        hfov = 2.0 * math.atan(w / h * math.tan(math.radians(vfov) / 2))
        vf = math.radians(vfov)
        sec = int(t)
        return [w, h, 2, K_DEPTH_COLORSPACE, sec, int(round((t - sec) * 1e6)), raw, K_DEPTH_CAMERA,
                hfov / 2, vf / 2, -hfov / 2, -vf / 2], t

    def _wait_latency(self, exposed: float) -> None:
        """The sensor's pipeline: the frame is answered `latency_s` robot s after its exposure."""
        latency = self._state.field.depth.latency_s
        if latency > 0:
            left = exposed + latency - float(self._sim.time())
            if left > 0:
                time.sleep(left / float(self._sim.time_scale))

    def _shutdown(self) -> None:
        """The robot shuts down: end the render process (not a qi method: "_")."""
        with self._lock:
            renderer, self._renderer = self._renderer, None
        if renderer is not None:
            renderer.close()
