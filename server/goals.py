"""Goal objects of the API (`move_to` and `navigate`), shared by the motion manager and the
navigator. A goal is updated in place by the thread that runs it and read by the routes, so
every change goes through `update()` under the goal's lock, and `as_dict()` is a snapshot."""
from __future__ import annotations

import itertools
import threading
from dataclasses import dataclass, field
from typing import Any

ACTIVE_STATES = ("pending", "active")
FINAL_STATES = ("succeeded", "aborted", "canceled")
_ids = itertools.count(1)


@dataclass
class Goal:
    kind: str                      # "navigate" | "move_to"
    target: dict[str, Any]
    id: str = field(default_factory=lambda: f"g{next(_ids)}")
    status: str = "pending"
    distance_remaining: float | None = None
    elapsed_s: float = 0.0
    eta_s: float | None = None
    path: list[list[float]] = field(default_factory=list)
    reason: str | None = None
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False, compare=False)
    _done: threading.Event = field(default_factory=threading.Event, repr=False, compare=False)

    @property
    def is_active(self) -> bool:
        return self.status in ACTIVE_STATES

    def update(self, **fields: Any) -> None:
        """Change fields; a final status is sticky (a finished goal never comes back)."""
        with self._lock:
            if self.status in FINAL_STATES:
                return
            for key, value in fields.items():
                setattr(self, key, value)
            if self.status in FINAL_STATES:
                self._done.set()

    def finish(self, status: str, reason: str | None = None) -> bool:
        """Move to a final status once; returns False if the goal had already finished."""
        assert status in FINAL_STATES, status
        with self._lock:
            if self.status in FINAL_STATES:
                return False
            self.status, self.reason = status, reason
            if status == "succeeded":
                self.eta_s = 0.0
            self._done.set()
            return True

    def wait(self, timeout: float | None = None) -> bool:
        """Block (wall time) until the goal is final; True if it is."""
        return self._done.wait(timeout)

    def as_dict(self) -> dict[str, Any]:
        with self._lock:
            return {
                "id": self.id, "kind": self.kind, "target": dict(self.target),
                "status": self.status, "distance_remaining": self.distance_remaining,
                "elapsed_s": self.elapsed_s, "eta_s": self.eta_s,
                "path": [list(p) for p in self.path], "reason": self.reason,
            }
