"""One study running on the operator's page: which participant, which condition, what comes
next. The operator registers a participant, the participant consents on their page, then for
each condition of their order the kit loads the condition's behaviour model on the server
(PUT /state/behaviour), opens a dialogue session logging into the participant's folder, and
after the task shows the questionnaires; operator overrides are logged as such.

Phases: idle -> consent -> ready -> running -> questionnaire -> ready (next condition) ...
-> questionnaire (the end ones) -> done."""
from __future__ import annotations

import threading
import time
from contextlib import contextmanager
from typing import Any, Iterator

from dialogue.robot_client import ApiError, RobotClient
from dialogue.session import Session
from dialogue.study.design import condition_order
from dialogue.study.spec import Study
from dialogue.study.store import END, Participant, StudyInputError, StudyStore, item_order

WORDING_CLASS = {"polite": 1, "neutral": 0, "impolite": -1}
ALLOWS = {"typed": ("typed", "both"), "spoken": ("spoken", "both")}    # what the participant's page may send


class _EntryLog:
    """The session's log, stamping each turn with who entered it: the participant (their page)
    or the operator (the study page's box, or anything else that feeds the session)."""

    def __init__(self, log: Any) -> None:
        self._log, self.local = log, threading.local()

    def write(self, record: dict[str, Any]) -> None:
        if record.get("type") == "turn":
            record["entered_by"] = getattr(self.local, "who", None) or "operator"
        self._log.write(record)

    def close(self) -> None:
        self._log.close()


class StudySession(Session):
    """A dialogue session under a condition's wording policy: `adaptive` words follow the
    visitor (as the plain chat does); `polite` / `neutral` / `impolite` fix the wording.
    Its turn records say who entered them (`entered_by`)."""

    def __init__(self, *args: Any, wording: str = "adaptive", **kwargs: Any) -> None:
        self.wording_policy = wording
        self.ended = False
        super().__init__(*args, **kwargs)
        self.log = _EntryLog(self.log)

    def turn(self, text: str, heard: dict[str, Any] | None = None,
             nlu: dict[str, Any] | None = None) -> dict[str, Any]:
        """A turn that arrives after the condition ended (a recognition still running when the
        operator pressed "end") must not move the robot or reach the next session's pages."""
        if self.ended:
            return {"type": "heard", "ignored": "the condition had ended", "user": text, "heard": heard}
        return super().turn(text, heard, nlu)

    def ask_repeat(self, heard: dict[str, Any]) -> dict[str, Any]:
        if self.ended:
            return {"type": "heard", "ignored": "the condition had ended", "heard": heard}
        return super().ask_repeat(heard)

    def close(self) -> None:
        self.ended = True
        super().close()

    @contextmanager
    def entered_by(self, who: str) -> Iterator[None]:
        """Turns made in this thread inside the block are marked as entered by `who`."""
        self.log.local.who = who
        try:
            yield
        finally:
            self.log.local.who = None

    def wording_class(self, politeness: int) -> int:
        if self.wording_policy in WORDING_CLASS:
            return WORDING_CLASS[self.wording_policy]
        return super().wording_class(politeness)


class StudyRobot(RobotClient):
    """The robot API plus the one call the chat does not need: switching the behaviour model."""

    def set_behaviour(self, name: str, model: dict[str, Any]) -> dict[str, Any]:
        return self._request("PUT", "/state/behaviour", {"name": name, "model": model})


class StudyRunner:
    def __init__(self, study: Study, store: StudyStore, hub: Any, robot: StudyRobot) -> None:
        self.study, self.store, self.hub, self.robot = study, store, hub, robot
        self._lock = threading.RLock()
        self.participant: Participant | None = None
        self.phase = "idle"
        self.position = 0                  # index into the participant's order
        self.pending: list[str] = []       # questionnaires still to answer in this slot
        self.log_path: str | None = None
        self.started_at: float | None = None
        self.message: str | None = None    # the last problem the operator should see
        self.hearing: Any = None           # the running condition's dialogue.asr Hearing (spoken input)
        self._first_seq = 0                # the page records of the running session start after this
        self._spans: dict[str, list[tuple[int, int]]] = {}   # each participant's page records (seq spans)
        self._checked = 0.0

    # --- helpers ------------------------------------------------------------------------------
    def _need(self, *phases: str) -> Participant:
        if self.phase not in phases or self.participant is None:
            raise StudyInputError(409, "wrong_phase", f"Not now: the study is at '{self.phase}' "
                                  f"(this needs {' or '.join(phases)}).", "phase")
        return self.participant

    @property
    def condition(self) -> str | None:
        p = self.participant
        return p.order[self.position] if p is not None and self.position < len(p.order) else None

    @property
    def slot(self) -> str | None:
        return END if self.phase == "questionnaire" and self.position >= len(self.participant.order) \
            else self.condition

    def _log(self, record: dict[str, Any]) -> None:
        session = getattr(self.hub, "session", None)
        if session is not None and self.phase == "running":
            session.log.write(record)

    # --- participants ---------------------------------------------------------------------------
    def register(self, pid: str | None) -> dict[str, Any]:
        """A new participant (nothing on disk yet): their condition order; consent comes next."""
        with self._lock:
            if self.phase not in ("idle", "done"):
                raise StudyInputError(409, "busy", f"{self.participant.id} is still at '{self.phase}'; finish or "
                                      "cancel first.", "participant")
            pid = pid or self.store.next_id()
            self.store.check_new_id(pid)
            order = condition_order(self.study.condition_ids, self.study.spec.design, int(pid[1:]) - 1,
                                    self.study.spec.seed)
            self.participant, self.phase, self.position, self.pending = Participant(pid, order), "consent", 0, []
            return self.status()

    def consent(self, agree: Any) -> dict[str, Any]:
        with self._lock:
            p = self._need("consent")
            if agree is not True:
                self.participant, self.phase = None, "idle"     # declined: nothing was recorded
                self.message = f"{p.id} did not consent; nothing was recorded."
                return self.status()
            self.store.record_consent(p, self.study.spec.consent)
            self.phase = "ready"
            return self.status()

    def cancel(self) -> dict[str, Any]:
        """Abandon the current participant (what is recorded stays until withdrawn)."""
        with self._lock:
            if self.phase == "running":
                self.end_condition(reason="canceled")
            self.participant, self.phase, self.pending = None, "idle", []
            return self.status()

    # --- conditions -------------------------------------------------------------------------------
    def start_condition(self) -> dict[str, Any]:
        with self._lock:
            p = self._need("ready")
            cid = self.condition
            cond = self.study.condition(cid)
            try:
                self.robot.set_behaviour(cid, self.study.behaviours[cid])
            except ApiError as exc:
                raise StudyInputError(502 if exc.status in (None, 503) else 400, exc.code,
                                      f"The server did not take condition {cid}'s behaviour: {exc}", "behaviour")
            self.log_path = str(self.store.session_log(p.id, cid))
            self._first_seq = self.hub.open_session(self.log_path, StudySession, wording=cond.wording)["seq"]
            self.hearing = None
            self.phase, self.started_at = "running", time.time()
            self.hub.session.log.write({"type": "study", "study": self.study.id, "participant": p.id,
                                        "condition": cid, "position": self.position + 1,
                                        "behaviour": cond.behaviour, "wording": cond.wording,
                                        "input": self.study.input_of(cid)})
            return self.status()

    def _allow(self, kind: str) -> StudySession:
        """The running session, if the condition lets the participant's page send `kind` input."""
        self._need("running")
        mode = self.study.input_of(self.condition)
        if mode not in ALLOWS[kind]:
            raise StudyInputError(409, "input_not_allowed", f"Condition {self.condition} takes {mode} input from "
                                  f"the participant, not {kind}.", "input")
        return self.hub.session

    def participant_hearing(self) -> tuple[StudySession, Any]:
        """The session and the recogniser's `Hearing` for one spoken turn from the participant's
        page (with `task.keep_audio`, each recording goes to their audio/ folder)."""
        with self._lock:
            session = self._allow("spoken")
            self._checked = 0.0
            self.ensure_behaviour()
            if self.hearing is None or self.hearing.session is not session:
                from dialogue.asr.hearing import Hearing     # the recogniser only where speech is used
                keep = self.store.audio_dir(self.participant.id) if self.study.spec.task.keep_audio else None
                self.hearing = Hearing(session, keep_audio=keep)
            return session, self.hearing

    def ensure_behaviour(self) -> None:
        """A restarted server comes back with its default model: load the condition's again."""
        if self.phase != "running" or time.monotonic() - self._checked < 1.0:
            return
        self._checked = time.monotonic()
        cid = self.condition
        try:
            if self.robot.state().get("behaviour") != cid:
                self.robot.set_behaviour(cid, self.study.behaviours[cid])
                self._log({"type": "behaviour_restored", "condition": cid})
        except ApiError as exc:
            self.message = f"robot not reachable ({exc})"

    def turn(self, text: str, by: str = "operator") -> dict[str, Any]:
        """A typed turn: the operator's (a transcription, allowed in every mode) or the
        participant's own (only where the condition takes typed input)."""
        with self._lock:
            if by == "participant":
                session = self._allow("typed")
            else:
                self._need("running")
                session = self.hub.session
            self._checked = 0.0
            self.ensure_behaviour()
        with session.entered_by(by):
            record = session.turn(text)     # this condition's session, even if "end" came meanwhile
        return self.hub.add(record) if record.get("type") == "turn" else record

    def dialogue(self, keep: int = 8) -> list[dict[str, Any]]:
        """The running session's last turns and robot replies, for the participant's page."""
        if self.phase != "running":
            return []
        out = []
        for r in self.hub.since(self._first_seq):
            if r.get("type") == "turn" or r.get("responses"):
                out.append({"seq": r["seq"], "user": r.get("user") if r.get("type") == "turn" else None,
                            "input": r.get("input"), "responses": list(r.get("responses") or [])})
        return out[-keep:]

    def override(self, kind: Any, text: Any = None, delta: Any = None) -> dict[str, Any]:
        """The operator steps in: `stop` the robot, `say` a text for it, `nudge` the DoP by ±1.
        Logged as {"type": "override"} in the session log (and counted in the export)."""
        with self._lock:
            self._need("running")
            if kind == "stop":
                result = self.robot.stop()     # the session's follower reports the goal as canceled
            elif kind == "say":
                if not isinstance(text, str) or not text.strip() or len(text) > 500:
                    raise StudyInputError(400, "missing_field", "'text' (1..500 characters) is what the robot "
                                          "should say.", "text")
                result = self.robot.say(text.strip())
            elif kind == "nudge":
                if delta not in (-1, 1) or isinstance(delta, bool):
                    raise StudyInputError(400, "invalid_value", "'delta' must be 1 or -1.", "delta")
                result = self.robot.set_politeness(delta)
            else:
                raise StudyInputError(400, "invalid_value", "'kind' must be stop, say or nudge.", "kind")
            self._log({"type": "override", "kind": kind, "text": text if kind == "say" else None,
                       "delta": delta if kind == "nudge" else None})
            return {"override": kind, "result": result}

    def end_condition(self, reason: str = "operator") -> dict[str, Any]:
        with self._lock:
            p = self._need("running")
            session = self.hub.session
            if session is not None and session.busy:
                try:
                    self.robot.stop()
                except ApiError:
                    pass
            self._spans.setdefault(p.id, []).append((self._first_seq - 1, self.hub.last_seq()))
            if session is not None:
                session.log.write({"type": "session_end", "reason": reason, "arrived": self.arrivals(),
                                   "duration_wall_s": round(time.time() - (self.started_at or time.time()), 3)})
            self.hub.open_session(None)           # the next visitor's words go to no participant's log
            self.pending = list(self.study.after_each)
            self.phase = "questionnaire"
            if not self.pending:
                self._next_slot(p)
            return self.status()

    def withdraw(self, pid: str) -> dict[str, Any]:
        """Withdraw `pid` (GDPR art. 17): their files (the store), and their turns kept in memory
        for the pages, so that /web/live no longer shows what they said."""
        with self._lock:
            if self.participant is not None and self.participant.id == pid:
                self.cancel()
            result = self.store.withdraw(pid)
            forgotten = self.hub.forget(self._spans.pop(pid, []))
            self.hearing = None
            return {**result, "page_records_forgotten": forgotten}

    def arrivals(self) -> int:
        if not self.log_path or self.phase != "running":
            return 0
        try:
            with open(self.log_path, encoding="utf-8") as fh:
                return sum('"event": "arrived"' in line for line in fh)
        except OSError:
            return 0

    def _next_slot(self, p: Participant) -> None:
        if self.position < len(p.order):
            self.position += 1
        if self.position < len(p.order):
            self.phase = "ready"
        elif not self.pending and self.study.at_end and not all(
                self.store.submitted(p.id, END, q) for q in self.study.at_end):
            self.pending, self.phase = list(self.study.at_end), "questionnaire"
        elif not self.pending:
            self.phase = "done"

    # --- questionnaires -----------------------------------------------------------------------------
    def questionnaire(self) -> dict[str, Any] | None:
        """What the participant page shows now (items in this participant's order, any draft)."""
        with self._lock:
            if self.phase != "questionnaire" or not self.pending:
                return None
            p, q = self.participant, self.study.questionnaires[self.pending[0]]
            order = item_order(q, p.id, self.slot, self.study.spec.seed)
            items = [q.item(i).model_dump(exclude={"reverse", "scale"}) for i in order]
            return {"id": q.id, "title": q.title, "instructions": q.instructions, "kind": q.kind,
                    "points": q.points, "anchors": {str(k): v for k, v in q.anchors.items()}, "items": items,
                    "slot": self.slot, "draft": self.store.draft(p.id, self.slot, q.id),
                    "number": len(self._slot_list()) - len(self.pending) + 1, "of": len(self._slot_list())}

    def _slot_list(self) -> list[str]:
        return self.study.at_end if self.slot == END else self.study.after_each

    def submit(self, qid: Any, answers: Any) -> dict[str, Any]:
        with self._lock:
            p = self._need("questionnaire")
            q = self.study.questionnaires.get(qid) if isinstance(qid, str) else None
            if q is None or qid not in self._slot_list():
                raise StudyInputError(400, "invalid_value", f"'{qid}' is not a questionnaire of this step.",
                                      "questionnaire")
            slot = self.slot
            order = item_order(q, p.id, slot, self.study.spec.seed)
            self.store.submit(p.id, slot, q, answers, order, None if slot == END else self.position + 1)
            if qid in self.pending:
                self.pending.remove(qid)
            if not self.pending:
                self._next_slot(p)
            return self.status()

    def save_draft(self, qid: Any, answers: Any) -> dict[str, Any]:
        """Answers so far (the page sends them on every click): a reload or a crash loses none."""
        with self._lock:
            p = self._need("questionnaire")
            if qid not in self.pending or not isinstance(answers, dict):
                raise StudyInputError(400, "invalid_value", "Send the pending questionnaire and its answers.",
                                      "questionnaire")
            return {"saved": self.store.save_draft(p.id, self.slot, self.study.questionnaires[qid], answers)}

    # --- what both pages show ----------------------------------------------------------------------
    def status(self) -> dict[str, Any]:
        with self._lock:
            p = self.participant
            cond = self.study.condition(self.condition) if self.condition else None
            arrived = self.arrivals()
            spec = self.study.spec
            limit = spec.task.time_limit_s
            timed_out = bool(limit and self.phase == "running" and time.time() - (self.started_at or 0) > limit)
            return {"study": {"id": spec.id, "title": spec.title, "design": spec.design,
                              "conditions": self.study.condition_ids, "task": spec.task.model_dump()},
                    "phase": self.phase, "participant": p.id if p else None, "order": p.order if p else None,
                    "position": self.position + 1 if p else None, "condition": cond.id if cond else None,
                    "condition_label": cond.label if cond else None, "pending": list(self.pending),
                    "slot": self.slot if p else None, "arrived": arrived,
                    "task_done": arrived >= spec.task.departments or timed_out, "timed_out": timed_out,
                    "input": self.study.input_of(cond.id) if cond else None,
                    "next_id": self.store.next_id(),
                    "participants": self.store.participant_ids(), "message": self.message}
