"""The context queue: the preceding turns the flow's rules read (paper, Sect. 3.3).

A bounded deque of entries — the visitor's acts with slots and DoP, the system's acts with the
question they leave open, and robot events — so that a bare "retail" can answer "which
department?", and "yes" can accept the department just proposed.
"""
from __future__ import annotations

import time
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import Any, Iterator


@dataclass
class Entry:
    """One item of the context: who spoke (user/system) or what happened (event)."""

    kind: str                               # "user" | "system" | "event"
    act: str                                # dialogue act, system act or event name
    slots: dict[str, Any] = field(default_factory=dict)
    dop: float | None = None                # user turns only
    politeness: int | None = None           # user turns only (1 / 0 / -1)
    expects: str | None = None              # system turns: "room" | "accept" | "direction"
    stamp: float = field(default_factory=time.time)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class ContextQueue:
    """Bounded history; old turns fall off the front, rules look from the back."""

    def __init__(self, maxlen: int = 20) -> None:
        self._items: deque[Entry] = deque(maxlen=maxlen)

    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self) -> Iterator[Entry]:
        return iter(list(self._items))

    def push(self, entry: Entry) -> Entry:
        self._items.append(entry)
        return entry

    def user(self, act: str, slots: dict[str, Any], dop: float, politeness: int) -> Entry:
        return self.push(Entry("user", act, dict(slots), dop=dop, politeness=politeness))

    def system(self, act: str, slots: dict[str, Any] | None = None,
               expects: str | None = None) -> Entry:
        return self.push(Entry("system", act, dict(slots or {}), expects=expects))

    def event(self, name: str, **slots: Any) -> Entry:
        return self.push(Entry("event", name, slots))

    def last(self, kind: str | None = None, act: str | None = None) -> Entry | None:
        """The most recent entry of that kind (and act), or None."""
        for entry in reversed(self._items):
            if (kind is None or entry.kind == kind) and (act is None or entry.act == act):
                return entry
        return None

    def open_question(self) -> Entry | None:
        """The system turn still waiting for an answer: the last system turn, if it asked one.

        Any later system turn that asks nothing closes the question (the visitor moved on)."""
        last = self.last("system")
        return last if last is not None and last.expects else None

    def politeness_trend(self) -> int:
        """Sign of the visitor's summed politeness classes so far (1 / 0 / -1)."""
        total = sum(e.politeness or 0 for e in self._items if e.kind == "user")
        return (total > 0) - (total < 0)

    def as_list(self) -> list[dict[str, Any]]:
        return [e.as_dict() for e in self._items]
