"""Robot backends behind `server.backends.base.RobotBackend`. `make_backend` imports lazily so
the sim (pybullet) is not loaded for a real robot, nor `qi` for the sim."""
from __future__ import annotations

from typing import Any

from server.backends.base import RobotBackend

BACKENDS = ("sim", "naoqi")


def make_backend(name: str, **options: Any) -> RobotBackend:
    """"sim" -> SimBackend(map_yaml=..., start=..., time_scale=..., ...);
    "naoqi" -> NaoqiBackend(robot_url=...). Unknown names raise ValueError."""
    if name == "sim":
        from server.backends.sim import SimBackend
        return SimBackend(**options)
    if name == "naoqi":
        from server.backends.naoqi import NaoqiBackend
        return NaoqiBackend(**options)
    raise ValueError(f"unknown backend {name!r}; choose one of {', '.join(BACKENDS)}")
