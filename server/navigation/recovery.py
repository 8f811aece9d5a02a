"""Recovery behaviours before a blocked goal is given up (Nav2's clear / back-up / spin).

When the way stays blocked for a few replans, the navigator runs this once per goal: forget the
obstacle layer's marks (a stale mark — a person who walked on — may be all that blocks the
route; what is really there is marked again by the next scans), back up a little if the
costmap behind the robot is free (Pepper's lasers do not see behind it, so only the map and
the marks still remembered vouch for that space), then turn in place so the lasers sweep the
sectors they did not see. Then the navigator replans; only if that fails too does it abort.
Each step returns a velocity command; durations are robot time and bounded."""
from __future__ import annotations

import math
from dataclasses import dataclass

from server.backends.base import Pose2D
from server.navigation.costmap import INSCRIBED, Costmap


@dataclass
class RecoveryConfig:
    backup_m: float
    backup_speed: float
    spin_rad: float
    spin_speed: float


class Recovery:
    def __init__(self, config: RecoveryConfig, costmap: Costmap, pose: Pose2D, now: float) -> None:
        self.config = config
        self.costmap = costmap
        self.done = False
        self.log: list[str] = []          # what was done, for the goal's reason
        costmap.clear_obstacles()
        self.log.append("cleared the obstacle marks")
        self._stage = "backup" if self._free_behind(pose) else "spin"
        if self._stage == "spin":
            self.log.append("could not back up (no free space behind)")
        self._start = pose
        self._t0 = now
        self._turned = 0.0
        self._last_theta = pose.theta

    def _free_behind(self, pose: Pose2D) -> bool:
        c = self.config
        back = (pose.x - (c.backup_m + 0.05) * math.cos(pose.theta), pose.y - (c.backup_m + 0.05) * math.sin(pose.theta))
        return bool(c.backup_m > 0 and int(self.costmap.segment_costs([(pose.x, pose.y), back]).max()) < INSCRIBED)

    def step(self, pose: Pose2D, now: float) -> tuple[float, float, float]:
        """(vx, vy, wz) for this cycle; sets `done` when the sequence has finished."""
        c = self.config
        if self._stage == "backup":
            moved = math.hypot(pose.x - self._start.x, pose.y - self._start.y)
            timeout = now - self._t0 > 2.0 * c.backup_m / max(c.backup_speed, 1e-3) + 1.0
            if moved >= c.backup_m or timeout or not self._free_behind(pose):
                self.log.append(f"backed up {moved:.2f} m")
                self._stage, self._t0, self._last_theta = "spin", now, pose.theta
            else:
                return -c.backup_speed, 0.0, 0.0
        if self._stage == "spin":
            self._turned += abs((pose.theta - self._last_theta + math.pi) % (2 * math.pi) - math.pi)
            self._last_theta = pose.theta
            timeout = now - self._t0 > 2.0 * c.spin_rad / max(c.spin_speed, 1e-3) + 1.0
            if self._turned >= c.spin_rad or timeout:
                self.log.append(f"turned {math.degrees(self._turned):.0f} degrees to look around")
                self._stage = "done"
            else:
                return 0.0, 0.0, c.spin_speed
        self.done = True
        return 0.0, 0.0, 0.0
