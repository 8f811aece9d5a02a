"""Pepper's body in pybullet: the URDF, the head joints (velocity-limited toward targets, as
ALMotion.setAngles does) and the LED links (ALLeds groups, colours set and read in pybullet)."""
from __future__ import annotations

import math
from pathlib import Path

import pybullet as pb

URDF = Path(__file__).with_name("pepper.urdf")

# ALLeds group -> LED links of the URDF
LED_GROUPS: dict[str, tuple[str, ...]] = {
    "FaceLeds": ("LEyeLed", "REyeLed"),
    "LeftFaceLeds": ("LEyeLed",),
    "RightFaceLeds": ("REyeLed",),
    "ChestLeds": ("ChestLed",),
    "ShoulderLeds": ("LShoulderLed", "RShoulderLed"),
    "AllLeds": ("LEyeLed", "REyeLed", "ChestLed", "LShoulderLed", "RShoulderLed"),
}
JOINT_CHAINS = {"Head": ("HeadYaw", "HeadPitch")}


def _check_rgb(rgb) -> tuple[float, float, float]:
    try:
        vals = tuple(float(v) for v in rgb)
    except (TypeError, ValueError):
        raise ValueError(f"rgb must be three numbers in [0, 1], got {rgb!r}") from None
    if len(vals) != 3 or not all(math.isfinite(v) and 0.0 <= v <= 1.0 for v in vals):
        raise ValueError(f"rgb must be three numbers in [0, 1], got {rgb!r}")
    return vals  # type: ignore[return-value]


class PepperBody:
    """The robot's multibody; every method expects the caller to hold the sim lock."""

    def __init__(self, client: int, x: float, y: float, theta: float, default_speed_fraction: float = 0.2):
        self.client = client
        self.id = pb.loadURDF(str(URDF), [x, y, 0.0], pb.getQuaternionFromEuler([0, 0, theta]),
                              useFixedBase=False, flags=pb.URDF_USE_IMPLICIT_CYLINDER,
                              physicsClientId=client)
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {}
        self.limits: dict[str, tuple[float, float, float]] = {}
        for j in range(pb.getNumJoints(self.id, physicsClientId=client)):
            info = pb.getJointInfo(self.id, j, physicsClientId=client)
            name, kind, link = info[1].decode(), info[2], info[12].decode()
            self.links[link] = j
            if kind == pb.JOINT_REVOLUTE:
                self.joints[name] = j
                self.limits[name] = (float(info[8]), float(info[9]), float(info[11]))
                pb.setJointMotorControl2(self.id, j, pb.VELOCITY_CONTROL, force=0, physicsClientId=client)
        self._targets: dict[str, tuple[float, float]] = {}  # joint -> (target, rad/s)
        self._fades: dict[str, tuple[tuple[float, ...], tuple[float, ...], float, float]] = {}
        self.default_speed_fraction = default_speed_fraction

    # -- base pose -------------------------------------------------------------------------
    def set_pose(self, x: float, y: float, theta: float) -> None:
        pb.resetBasePositionAndOrientation(self.id, [x, y, 0.0], pb.getQuaternionFromEuler([0, 0, theta]),
                                           physicsClientId=self.client)

    # -- joints ------------------------------------------------------------------------------
    def _names(self, names: list[str]) -> list[str]:
        if isinstance(names, str):
            names = [names]
        out: list[str] = []
        for n in names:
            if n in JOINT_CHAINS:
                out.extend(JOINT_CHAINS[n])
            elif n in self.joints:
                out.append(n)
            else:
                raise ValueError(f"unknown joint {n!r}; known: {sorted(self.joints) + sorted(JOINT_CHAINS)}")
        return out

    def set_angles(self, names: list[str], angles: list[float], speed_fraction: float) -> None:
        joints = self._names(names)
        if isinstance(angles, (int, float)):
            angles = [float(angles)] * len(joints)
        angles = list(angles)
        if len(angles) != len(joints):
            raise ValueError(f"{len(joints)} joints ({joints}) but {len(angles)} angles")
        if not (isinstance(speed_fraction, (int, float)) and 0.0 < speed_fraction <= 1.0):
            raise ValueError(f"speed_fraction must be in (0, 1], got {speed_fraction!r}")
        for name, a in zip(joints, angles):
            if not isinstance(a, (int, float)) or not math.isfinite(a):
                raise ValueError(f"angle for {name} must be a finite number, got {a!r}")
            lo, hi, vmax = self.limits[name]
            self._targets[name] = (min(max(float(a), lo), hi), vmax * speed_fraction)

    def get_angles(self, names: list[str]) -> list[float]:
        return [float(pb.getJointState(self.id, self.joints[n], physicsClientId=self.client)[0])
                for n in self._names(names)]

    def joint_busy(self) -> bool:
        return bool(self._targets)

    # -- LEDs --------------------------------------------------------------------------------
    def _led_links(self, group: str) -> tuple[str, ...]:
        if group not in LED_GROUPS:
            raise ValueError(f"unknown LED group {group!r}; known: {sorted(LED_GROUPS)}")
        return LED_GROUPS[group]

    def _set_link_rgb(self, link: str, rgb) -> None:
        pb.changeVisualShape(self.id, self.links[link], rgbaColor=[*rgb, 1.0], physicsClientId=self.client)

    def fade_rgb(self, group: str, rgb, duration: float, now: float) -> None:
        links = self._led_links(group)
        rgb = _check_rgb(rgb)
        if not isinstance(duration, (int, float)) or not math.isfinite(duration) or duration < 0:
            raise ValueError(f"duration must be a finite number >= 0, got {duration!r}")
        for link in links:
            if duration == 0:
                self._fades.pop(link, None)
                self._set_link_rgb(link, rgb)
            else:
                self._fades[link] = (self.link_rgb(link), rgb, now, now + duration)

    def link_rgb(self, link: str) -> tuple[float, float, float]:
        idx = self.links[link]
        for shape in pb.getVisualShapeData(self.id, physicsClientId=self.client):
            if shape[1] == idx:
                return tuple(round(float(c), 4) for c in shape[7][:3])  # type: ignore[return-value]
        raise RuntimeError(f"LED link {link} has no visual shape")

    def get_rgb(self, group: str) -> tuple[float, float, float]:
        return self.link_rgb(self._led_links(group)[0])

    # -- per sim step --------------------------------------------------------------------
    def step(self, now: float, dt: float) -> None:
        for name, (target, speed) in list(self._targets.items()):
            j = self.joints[name]
            q = pb.getJointState(self.id, j, physicsClientId=self.client)[0]
            dq = target - q
            if abs(dq) <= speed * dt:
                q, done = target, True
            else:
                q, done = q + math.copysign(speed * dt, dq), False
            pb.resetJointState(self.id, j, q, physicsClientId=self.client)
            if done:
                del self._targets[name]
        for link, (c0, c1, t0, t1) in list(self._fades.items()):
            f = min(1.0, (now - t0) / (t1 - t0))
            self._set_link_rgb(link, [a + (b - a) * f for a, b in zip(c0, c1)])
            if f >= 1.0:
                del self._fades[link]

    def camera_pose(self):
        st = pb.getLinkState(self.id, self.links["CameraDepth_frame"], computeForwardKinematics=True,
                             physicsClientId=self.client)
        return st[4], st[5]
