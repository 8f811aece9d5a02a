"""One visitor session: NLU -> politeness features -> flow -> robot (HTTP) -> responses.

The session owns the robot link: it runs the flow's commands, says every response through
POST /speech, sends each utterance's politeness *class* (-1/0/1, the class the politeness model
gave and the wording used) to POST /state/politeness, so the robot's LEDs, head and speed follow
the same discretisation as the words (the server's own thresholds apply only to raw floats from
other clients), follows goals in a
background thread (events arrive while the visitor keeps talking), survives the server going
away (the chat goes on and says so) and picks up again when it comes back.
"""
from __future__ import annotations

import json
import threading
import time
from collections import deque
from pathlib import Path
from typing import IO, Any, Callable

import yaml

from dialogue.context import ContextQueue
from dialogue.flow import DATA, Command, DialogueFlow, FlowConfig, SystemAct
from dialogue.follower import GoalFollower, ReconnectWatcher, RobotTiming
from dialogue.responses import ResponseManager
from dialogue.robot_client import ApiError, RobotClient, RobotUnavailable

EVENT_NAMES = {"succeeded": None, "aborted": "aborted", "canceled": "canceled"}


def load_config(path: Path | None = None) -> dict[str, Any]:
    return yaml.safe_load((path or DATA / "dialogue.yaml").read_text()) or {}


def default_nlu() -> Callable[[str], dict[str, Any]]:
    """The NLU of dialogue/nlu (HRNN + Snips fused), imported only when a session needs it."""
    from dialogue.nlu import understand
    return understand


def default_features() -> Callable[[str], dict[str, Any]]:
    from dialogue.features import analyse
    return analyse


class InteractionLog:
    """JSON lines: turns, events, poses; one object per line, flushed (a crash keeps the log)."""

    def __init__(self, path: Path | str | None) -> None:
        self._file: IO[str] | None = open(path, "w", encoding="utf-8") if path else None
        self._lock = threading.Lock()

    def write(self, record: dict[str, Any]) -> None:
        if self._file is None:
            return
        with self._lock:
            self._file.write(json.dumps({"t": round(time.time(), 3), **record}) + "\n")
            self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


class Session:
    """A visitor talking to the guide; `robot=None` is a session without a robot."""

    def __init__(self, robot: RobotClient | None,
                 nlu: Callable[[str], dict[str, Any]] | None = None,
                 features: Callable[[str], dict[str, Any]] | None = None,
                 seed: int | None = 0, log: Path | str | None = None,
                 on_event: Callable[[dict[str, Any]], None] | None = None,
                 config: dict[str, Any] | None = None) -> None:
        cfg = config if config is not None else load_config()
        known = RobotTiming.__dataclass_fields__
        self.timing = RobotTiming(**{k: v for k, v in (cfg.get("robot") or {}).items() if k in known})
        flow_cfg = {k: v for k, v in (cfg.get("flow") or {}).items() if k in FlowConfig.__dataclass_fields__}
        self.flow = DialogueFlow(FlowConfig(**flow_cfg))
        self.context: ContextQueue = self.flow.context
        self.responses = ResponseManager(seed=seed)
        self.nlu = nlu or default_nlu()
        self.features = features or default_features()
        self.robot = robot
        self.log = InteractionLog(log)
        self.on_event = on_event
        self.dops: list[int] = []       # politeness classes posted to the server, in order
        self.said: deque[str] = deque(maxlen=8)   # the robot's last words (it must not hear itself)
        self._lock = threading.RLock()
        self._follower: GoalFollower | None = None
        self._watcher: ReconnectWatcher | None = None
        self.connected = False
        if robot is None:
            self._offline_locations()
        elif self._connect():
            if self.timing.reset_state_on_start:
                self._reset_robot_state()
            self.log.write({"type": "session", "connected": True, "server": robot.base_url})
        else:
            self.log.write({"type": "session", "connected": False, "server": robot.base_url})
            self._start_watcher()

    # --- connection ---------------------------------------------------------------------------
    def _offline_locations(self) -> None:
        """Without a robot, still name the places (from the locations file, if there is one)."""
        path = DATA / "locations.yaml"
        if path.exists():
            raw = yaml.safe_load(path.read_text()) or {}
            self.flow.set_locations(raw.get("locations") or [])

    def _connect(self) -> bool:
        assert self.robot is not None
        try:
            if not self.robot.is_connected():
                return False
            self.flow.set_locations(self.robot.locations())
            state = self.robot.state()
            if self.timing.replay_politeness_on_reconnect and state.get("turns", 0) == 0:
                for cls in self.dops:          # a restarted server: give it our history back
                    self.robot.set_politeness(cls)
        except ApiError:
            return False
        self.connected = True
        return True

    def _reset_robot_state(self) -> None:
        """A new visitor starts neutral: the cumulative DoP belongs to one interaction."""
        try:
            self.robot.reset_state()
        except ApiError:
            pass

    def _client(self) -> RobotClient:
        assert self.robot is not None
        return RobotClient(self.robot.base_url, self.robot.token, self.timing.http_timeout_s)

    def _start_watcher(self) -> None:
        if self.robot is None or (self._watcher is not None and self._watcher.is_alive()):
            return
        self._watcher = ReconnectWatcher(self._client(), self.timing, self._on_server_up)
        self._watcher.start()

    def _on_server_up(self) -> bool:
        with self._lock:
            if self.connected:
                return True
            if not self._connect():
                return False
            self._emit_event("reconnected", self.flow.on_event("reconnected"))
            return True

    def _lost(self, message: str) -> list[SystemAct]:
        """The link broke: forget the running goal, tell the visitor once, start watching."""
        with self._lock:
            was = self.connected
            self.connected = False
            self._stop_follower()
            self.context.event("connection_lost", message=message)
            self._start_watcher()
            return self.flow.on_event("connection_lost") if was else []

    # --- one turn ------------------------------------------------------------------------------
    def turn(self, text: str, heard: dict[str, Any] | None = None,
             nlu: dict[str, Any] | None = None) -> dict[str, Any]:
        """Handle one utterance; returns the turn record (also logged). `heard`: the recogniser's
        account of a spoken utterance (text, confidence, timings, source), kept in the record;
        `nlu`: this session's NLU result for `text` when the caller already has it."""
        text = str(text).strip()
        nlu = nlu if nlu is not None else self.nlu(text)
        feats = self.features(text)
        dop = float(feats.get("dop", 0.0))
        politeness = max(-1, min(1, int(feats.get("politeness", 0))))  # the model's class
        with self._lock:
            if not self.connected and self.robot is not None:
                self._on_server_up()                      # quick check: is it back already?
            self.dops.append(politeness)
            decision = self.flow.on_user(nlu, dop, politeness)
            acts = decision.acts
            stop_first = decision.command is not None and decision.command.op == "stop"
            if stop_first:                                # "stop": nothing goes before it
                acts = self._run(decision.command, acts)
            pre_acts: list[SystemAct] = []
            state = None
            if self.connected:
                try:
                    state = self.robot.set_politeness(politeness)
                except RobotUnavailable as exc:
                    pre_acts = self._lost(exc.message)
                except ApiError:
                    pass
            if decision.command is not None and not stop_first:
                acts = self._run(decision.command, acts)
            acts = pre_acts + acts
            wording = self.wording_class(politeness)
            responses = self.responses.render_all(acts, wording)
            self._say(responses)
            if self.connected:
                try:
                    state = self.robot.state()
                except ApiError:
                    pass
            record = {"type": "turn", "input": "heard" if heard else "typed", "user": text, "act": nlu.get("act"),
                      "slots": dict(nlu.get("slots") or {}), "confidence": nlu.get("confidence"),
                      "dop": round(dop, 4), "politeness": politeness, "wording": wording,
                      "system_acts": [a.act for a in acts], "responses": responses,
                      "connected": self.connected, "state": state}
            if heard:
                record["heard"] = heard
        self.log.write(record)
        return record

    def ask_repeat(self, heard: dict[str, Any]) -> dict[str, Any]:
        """A heard utterance the recogniser was unsure of: ask the visitor to say it again
        (worded by the visitor's trend) instead of acting on a guess; nothing else moves."""
        with self._lock:
            acts = [SystemAct("AskRepeat", {"heard": heard.get("text", "")})]
            wording = self.wording_class(0)
            responses = self.responses.render_all(acts, wording)
            self._say(responses)
            record = {"type": "turn", "input": "heard", "user": heard.get("text", ""), "act": None, "slots": {},
                      "confidence": None, "dop": None, "politeness": None, "wording": wording,
                      "system_acts": ["AskRepeat"], "responses": responses, "connected": self.connected,
                      "state": None, "heard": heard}
        self.log.write(record)
        return record

    def note(self, record: dict[str, Any]) -> None:
        """Log a record that is not a turn (e.g. heard audio that was ignored)."""
        self.log.write(record)

    def wording_class(self, politeness: int) -> int:
        """The utterance's class; a neutral one ("yes") follows the visitor's trend."""
        if politeness == 0 and self.flow.config.neutral_follows_trend:
            return self.context.politeness_trend()
        return politeness

    def _run(self, command: Command, acts: list[SystemAct]) -> list[SystemAct]:
        if not self.connected:
            return self.flow.command_failed(command, "unreachable", "The robot is not connected.")
        try:
            if command.op == "navigate":
                goal = self.robot.go_to_location(command.args["location_id"])
            elif command.op == "move_to":
                goal = self.robot.move_to(**command.args)
            else:
                self._stop_follower()
                self.robot.stop()
                goal = None
        except RobotUnavailable as exc:
            lost = self._lost(exc.message)
            return lost or self.flow.command_failed(command, "unreachable", exc.message)
        except ApiError as exc:
            return self.flow.command_failed(command, exc.code, exc.message)
        self.flow.command_started(command, goal)
        if goal is not None:
            self._follow(goal, command)
        return acts

    def _say(self, responses: list[str]) -> None:
        if not self.connected:
            return
        for text in responses:
            self.said.append(text)
            try:
                self.robot.say(text)
            except RobotUnavailable as exc:
                self._lost(exc.message)
                return
            except ApiError:
                continue

    # --- following goals -----------------------------------------------------------------------
    def _follow(self, goal: dict[str, Any], command: Command) -> None:
        self._stop_follower()
        location = command.args.get("location_id")
        base = {"goal_id": goal["id"], "kind": goal.get("kind"), "location": location}

        def progress(g: dict[str, Any]) -> None:
            self._emit({"type": "event", "event": "progress", **base, "status": g.get("status"),
                        "distance_remaining": g.get("distance_remaining"), "eta_s": g.get("eta_s"),
                        "elapsed_s": g.get("elapsed_s"), "responses": []})

        def final(g: dict[str, Any]) -> None:
            with self._lock:
                if follower.canceled:
                    return
                acts = self.flow.on_event(g["status"], g)
                name = {"succeeded": "arrived" if location else "moved"}.get(g["status"], g["status"])
                self._emit_event(name, acts, {**base, "reason": g.get("reason"),
                                              "elapsed_s": g.get("elapsed_s")})

        def lost(message: str) -> None:
            acts = self._lost(message)
            self._emit_event("connection_lost", acts, {**base, "reason": message})

        def pose(robot: dict[str, Any]) -> None:
            self.log.write({"type": "pose", "goal_id": goal["id"], "pose": robot.get("pose"),
                            "velocity": robot.get("velocity"), "mode": robot.get("mode")})

        def notice(act: str) -> None:   # the robot's own news (issue 15): a low battery ends the tour
            with self._lock:
                if act == "BatteryLow":
                    self.flow.tour_declined = True
                self._emit_event("battery_low", [SystemAct(act, {})], base)

        def words(act: str) -> str:
            return self.responses.render(SystemAct(act, {}), self.wording_class(0))

        follower = GoalFollower(self._client(), goal["id"], self.timing, progress, final, lost, pose,
                                words=words, on_notice=notice)
        self._follower = follower
        follower.start()

    def _stop_follower(self) -> None:
        if self._follower is not None:
            self._follower.cancel()
            self._follower = None

    def _emit_event(self, name: str, acts: list[SystemAct], extra: dict[str, Any] | None = None) -> None:
        wording = self.wording_class(0)
        responses = self.responses.render_all(acts, wording)
        self._say(responses)
        state = None
        if self.connected and name not in ("connection_lost",):
            try:
                state = self.robot.state()
            except ApiError:
                pass
        self._emit({"type": "event", "event": name, "location": None, **(extra or {}),
                    "system_acts": [a.act for a in acts], "responses": responses, "state": state})

    def _emit(self, record: dict[str, Any]) -> None:
        if record["event"] != "progress":
            self.log.write(record)
        if self.on_event is not None:
            self.on_event(record)

    # --- life cycle ---------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        """True while a robot goal is being followed."""
        return self._follower is not None and self._follower.is_alive()

    def wait_idle(self, timeout_wall_s: float) -> bool:
        """Wait (wall time) until the running goal has finished; True if it did."""
        deadline = time.monotonic() + timeout_wall_s
        while self.busy and time.monotonic() < deadline:
            follower = self._follower
            if follower is not None:
                follower.join(min(0.2, max(0.0, deadline - time.monotonic())))
        return not self.busy

    def close(self) -> None:
        self._stop_follower()
        if self._watcher is not None:
            self._watcher.stop()
        self.log.close()
