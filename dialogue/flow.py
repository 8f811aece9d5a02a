"""Rule-based dialogue flow of the guide (paper Sect. 3.3, scenario "the tour").

The flow is pure decision: it reads the visitor's act (an NLU dict), the context queue and the
tour state, and answers with system acts (what to say) and at most one robot command (what to
do). The session runs the command over HTTP and reports back what happened
(`command_failed`, `on_event`), so every rule can be exercised without a robot and the same
rules drive the sim or a real Pepper.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dialogue.context import ContextQueue
from dialogue.nlu.policy import PolicyConfig, PolicyDecision, decide, default_config, has_request_force
from models.nlu.dataset import normalise

DATA = Path(__file__).resolve().parents[1] / "data"


@dataclass
class SystemAct:
    """Something the robot says: a key of data/responses.yaml plus the slots to fill in."""

    act: str
    slots: dict[str, Any] = field(default_factory=dict)
    expects: str | None = None   # the answer this act waits for: room / accept / direction


@dataclass
class Command:
    """One robot action: navigate (location_id), move_to (x, y, theta) or stop."""

    op: str
    args: dict[str, Any] = field(default_factory=dict)


@dataclass
class Decision:
    acts: list[SystemAct]
    command: Command | None = None


@dataclass
class FlowConfig:
    move_distance_m: float = 0.5
    turn_angle_deg: float = 90.0
    context_size: int = 20
    move_directions: dict[str, list[float]] = field(default_factory=lambda: {
        "forward": [1, 0], "backward": [-1, 0], "left": [0, 1], "right": [0, -1]})
    turn_directions: dict[str, int] = field(default_factory=lambda: {"left": 1, "right": -1})
    tour_order: list[str] = field(default_factory=list)
    places_unknown: str = "our departments"
    neutral_follows_trend: bool = True
    lowercase_place_names: bool = True

    @classmethod
    def load(cls, path: Path | None = None) -> "FlowConfig":
        raw = yaml.safe_load((path or DATA / "dialogue.yaml").read_text()) or {}
        known = cls.__dataclass_fields__
        return cls(**{k: v for k, v in (raw.get("flow") or {}).items() if k in known})


@dataclass
class Task:
    """The robot action the flow is waiting on."""

    kind: str                      # "navigate" | "move_to"
    room: str | None = None
    goal_id: str | None = None


class DialogueFlow:
    """The guide's rules. Not thread-safe by itself: the session serialises calls."""

    def __init__(self, config: FlowConfig | None = None, context: ContextQueue | None = None,
                 policy: PolicyConfig | None = None) -> None:
        self.config = config or FlowConfig.load()
        self.policy = policy or default_config()   # execute or confirm (data/nlu/policy.yaml)
        self.context = context or ContextQueue(self.config.context_size)
        self.locations: list[dict[str, Any]] = []    # from GET /locations once connected
        self.visited: list[str] = []
        self.task: Task | None = None
        self.tour_declined = False

    # --- knowledge of the places ----------------------------------------------------------
    def set_locations(self, locations: list[dict[str, Any]]) -> None:
        self.locations = [dict(loc) for loc in locations]

    def place(self, room: str) -> dict[str, Any]:
        """The location, its name as said mid-sentence ("Retail department" -> "retail department")."""
        for loc in self.locations:
            if loc["id"] == room:
                name = str(loc.get("name") or room)
                if self.config.lowercase_place_names and name[1:2].islower():
                    name = name[0].lower() + name[1:]
                return {**loc, "name": name}
        return {"id": room, "name": room, "description": ""}

    def tour(self) -> list[str]:
        ids = [loc["id"] for loc in self.locations]
        order = [r for r in self.config.tour_order if not ids or r in ids]
        return order or ids

    def next_unvisited(self) -> str | None:
        return next((r for r in self.tour() if r not in self.visited), None)

    def places_text(self) -> str:
        """"the retail, education and tourism departments" (a shared last word is said once)."""
        names = [self.place(r)["name"] for r in self.tour()]
        if not names:
            return self.config.places_unknown
        if len(names) == 1:
            return f"the {names[0]}"
        words = [n.split() for n in names]
        tail = words[0][-1]
        if all(len(w) > 1 and w[-1].lower() == tail.lower() for w in words):
            heads = [" ".join(w[:-1]) for w in words]
            return "the " + ", ".join(heads[:-1]) + " and " + heads[-1] + f" {tail}s"
        return ", ".join(f"the {n}" for n in names[:-1]) + f" and the {names[-1]}"

    def _room_in(self, nlu: dict[str, Any]) -> str | None:
        """The room slot if it is a known place; else a place named in the bare text."""
        room = (nlu.get("slots") or {}).get("room")
        known = {loc["id"]: loc for loc in self.locations}
        if room and (not known or room in known):
            return room
        words = set(re.findall(r"[a-z]+", str(nlu.get("text", "")).lower()))
        for loc_id, loc in known.items():
            name_words = set(re.findall(r"[a-z]+", str(loc.get("name", "")).lower()))
            if loc_id.lower() in words or (name_words and name_words <= words):
                return loc_id
        return None

    def _direction_in(self, nlu: dict[str, Any]) -> str | None:
        direction = (nlu.get("slots") or {}).get("direction")
        if direction:
            return direction
        words = re.findall(r"[a-z]+", str(nlu.get("text", "")).lower())
        return next((w for w in words if w in self.config.move_directions), None)

    # --- the rules ------------------------------------------------------------------------
    def on_user(self, nlu: dict[str, Any], dop: float = 0.0, politeness: int = 0) -> Decision:
        """Decide the answer to one visitor utterance (an NLU result)."""
        act = nlu.get("act") or "OutOfScope"
        question = self.context.open_question()
        self.context.user(act, nlu.get("slots") or {}, dop, politeness)
        expects = question.expects if question else None

        # an answer to the open question may come as any act that carries the slot
        if expects == "room" and act not in ("AbortRobot", "Reject", "ListPlaces"):
            room = self._room_in(nlu) or (nlu.get("mentions") or {}).get("room")
            # `mentions`: the NLU's unasked() already found no request force in these words; a
            # model-made OutOfScope that names a room is checked here
            if room and act == "OutOfScope" and ("mentions" in nlu or not has_request_force(
                    normalise(str(nlu.get("text", ""))), self.policy)):
                # a remark that names a room ("is the clinic a real hospital") is no answer: ask
                return self._record(self._confirm(PolicyDecision("confirm", "TakeToPlace",
                                                                 {"room": room}, "mentioned")))
            if room:
                return self._record(self._navigate(room))
        if expects == "direction" and act not in ("AbortRobot", "Reject"):
            direction = self._direction_in(nlu)
            if direction:
                return self._record(self._motion(question.slots.get("motion", "MoveRobot"), direction))
        handler = getattr(self, f"_on_{act}", None)
        decision = handler(nlu, question) if handler else self._on_OutOfScope(nlu, question)
        return self._record(decision)

    def _record(self, decision: Decision) -> Decision:
        for sa in decision.acts:
            self.context.system(sa.act, sa.slots, sa.expects)
        return decision

    def _navigate(self, room: str) -> Decision:
        place = self.place(room)
        self.tour_declined = False
        return Decision([SystemAct("LeadTo", {"room": room, "name": place["name"]})],
                        Command("navigate", {"location_id": room}))

    def _ask_room(self, slots: dict[str, Any] | None = None) -> Decision:
        act = "UnknownRoom" if (slots or {}).get("unknown") else "AskRoom"
        return Decision([SystemAct(act, {"places": self.places_text(), **(slots or {})},
                                   expects="room")])

    def _motion(self, motion: str, direction: str) -> Decision:
        cfg = self.config
        if motion == "TurnRobot" and direction in cfg.turn_directions:
            theta = math.radians(cfg.turn_angle_deg) * cfg.turn_directions[direction]
            return Decision([SystemAct("Turning", {"direction": direction})],
                            Command("move_to", {"x": 0.0, "y": 0.0, "theta": theta}))
        if direction in cfg.move_directions:
            ux, uy = cfg.move_directions[direction]
            d = cfg.move_distance_m
            return Decision([SystemAct("Moving", {"direction": direction, "distance": d})],
                            Command("move_to", {"x": ux * d, "y": uy * d, "theta": 0.0}))
        return Decision([SystemAct("AskDirection", {"motion": motion}, expects="direction")])

    def _checked(self, nlu: dict[str, Any], act: str, slots: dict[str, str]) -> Decision | None:
        """A confirmation question when the policy does not let this robot action run as it is."""
        d = decide({**nlu, "act": act, "slots": slots}, self.policy)
        return self._confirm(d) if d.action == "confirm" else None

    def _confirm(self, d: PolicyDecision) -> Decision:
        """"Shall I take you to the tourism department?" - "yes" runs it, "no" drops it."""
        slots: dict[str, Any] = {"motion": d.act, "reason": d.reason, **d.slots}
        if d.act == "TakeToPlace":
            slots["name"] = self.place(d.slots["room"])["name"]
            act = "ConfirmNavigate"
        else:
            act = "ConfirmTurn" if d.act == "TurnRobot" else "ConfirmMove"
        return Decision([SystemAct(act, slots, expects="confirm")])

    def _confirmed(self, question: Any) -> Decision:
        slots = question.slots
        if slots.get("motion") == "TakeToPlace" and slots.get("room"):
            return self._navigate(slots["room"])
        return self._motion(str(slots.get("motion", "MoveRobot")), str(slots.get("direction", "")))

    def _on_TakeToPlace(self, nlu: dict[str, Any], question: Any) -> Decision:
        room = self._room_in(nlu)
        if room:
            return self._checked(nlu, "TakeToPlace", {"room": room}) or self._navigate(room)
        asked = (nlu.get("slots") or {}).get("room")
        if not asked and question is not None and question.expects == "accept" and question.slots.get("next"):
            return self._navigate(question.slots["next"])   # "lead the way" to the proposed place
        return self._ask_room({"unknown": asked} if asked else None)

    def _on_Accept(self, nlu: dict[str, Any], question: Any) -> Decision:
        if question is not None and question.expects == "confirm":
            return self._confirmed(question)
        if question is not None and question.expects == "accept" and question.slots.get("next"):
            return self._navigate(question.slots["next"])
        if question is not None and question.expects == "room":
            return self._ask_room()
        return Decision([SystemAct("Acknowledge")])

    def _on_Reject(self, nlu: dict[str, Any], question: Any) -> Decision:
        if question is not None and question.expects == "confirm":
            return Decision([SystemAct("ConfirmDropped")])   # the robot stays where it is
        if question is not None and question.expects in ("accept", "room"):
            self.tour_declined = True
            return Decision([SystemAct("TourDeclined", {"visited": len(self.visited)})])
        return Decision([SystemAct("Acknowledge")])

    def _on_AbortRobot(self, nlu: dict[str, Any], question: Any) -> Decision:
        self.task = None   # whatever was running is over: its "canceled" is not news
        return Decision([SystemAct("Stopped")], Command("stop"))

    def _on_MoveRobot(self, nlu: dict[str, Any], question: Any) -> Decision:
        direction = (nlu.get("slots") or {}).get("direction")
        if direction:
            return self._checked(nlu, "MoveRobot", {"direction": direction}) or self._motion("MoveRobot", direction)
        return self._motion("MoveRobot", "")

    def _on_TurnRobot(self, nlu: dict[str, Any], question: Any) -> Decision:
        direction = (nlu.get("slots") or {}).get("direction")
        if direction:
            return self._checked(nlu, "TurnRobot", {"direction": direction}) or self._motion("TurnRobot", direction)
        return self._motion("TurnRobot", "")

    def _on_ListPlaces(self, nlu: dict[str, Any], question: Any) -> Decision:
        return Decision([SystemAct("ListPlaces", {"places": self.places_text()}, expects="room")])

    def _on_Greeting(self, nlu: dict[str, Any], question: Any) -> Decision:
        return Decision([SystemAct("Greeting", {"places": self.places_text()})])

    def _on_Thanking(self, nlu: dict[str, Any], question: Any) -> Decision:
        return Decision([SystemAct("Thanking")])

    def _on_Goodbye(self, nlu: dict[str, Any], question: Any) -> Decision:
        return Decision([SystemAct("Goodbye")])

    def _on_OutOfScope(self, nlu: dict[str, Any], question: Any) -> Decision:
        room = (nlu.get("mentions") or {}).get("room")
        if room and (not self.locations or room in {loc["id"] for loc in self.locations}):
            # talk ABOUT a department ("is the retail department hiring"): the robot stays,
            # says what it can, and offers to go there; "yes" goes, "no" drops it
            place = self.place(room)
            return Decision([SystemAct("AboutPlace", {"motion": "TakeToPlace", "room": room,
                                                      "name": place["name"],
                                                      "description": place.get("description", ""),
                                                      "reason": "mentioned"}, expects="confirm")])
        return Decision([SystemAct("OutOfScope", {"places": self.places_text()})])

    # --- what the robot did -------------------------------------------------------------
    def command_started(self, command: Command, goal: dict[str, Any] | None) -> None:
        """The server accepted the command; remember what we now wait for."""
        if command.op == "navigate":
            self.task = Task("navigate", command.args["location_id"], (goal or {}).get("id"))
        elif command.op == "move_to":
            self.task = Task("move_to", None, (goal or {}).get("id"))
        else:
            self.task = None

    def command_failed(self, command: Command, code: str, message: str) -> list[SystemAct]:
        """The server refused the command (or is away): what to say instead."""
        self.context.event("command_failed", op=command.op, code=code)
        room = command.args.get("location_id")
        if code in ("unreachable", "robot_unavailable") or code.startswith("http_503"):
            acts = [SystemAct("NotConnected", {"room": room or ""})]
        elif code == "no_path":
            acts = [SystemAct("NoPath", {"room": room, "name": self.place(room)["name"],
                                         "reason": message})]
        elif code == "unknown_location":
            acts = self._ask_room({"unknown": room}).acts
        else:
            acts = [SystemAct("Failed", {"reason": message})]
        return self._record(Decision(acts)).acts

    def on_event(self, event: str, goal: dict[str, Any] | None = None) -> list[SystemAct]:
        """A robot event: the goal finished (succeeded/aborted/canceled), or the link changed."""
        goal = goal or {}
        task = self.task
        if task is not None and goal.get("id") and task.goal_id and goal["id"] != task.goal_id:
            return []   # a preempted goal's end is not news
        self.context.event(event, goal_id=goal.get("id"), room=task.room if task else None)
        if event in ("connection_lost", "reconnected"):
            if event == "connection_lost":
                self.task = None
            return self._record(Decision([SystemAct(
                "ConnectionLost" if event == "connection_lost" else "Reconnected")])).acts
        if task is None:
            return []
        self.task = None
        if event == "succeeded" and task.kind == "navigate":
            return self._record(self._arrived(task.room)).acts
        if event == "succeeded":
            return self._record(Decision([SystemAct("MotionDone")])).acts
        if event == "aborted":
            reason = goal.get("reason") or ""
            if task.room is None:
                return self._record(Decision([SystemAct("MotionAborted", {"reason": reason})])).acts
            slots = {"room": task.room, "name": self.place(task.room)["name"], "reason": reason}
            return self._record(Decision([SystemAct("Aborted", slots)])).acts
        return []   # canceled by someone else (a new goal, a teleop): nothing to say

    def _arrived(self, room: str | None) -> Decision:
        if room and room not in self.visited:
            self.visited.append(room)
        place = self.place(room or "")
        slots = {"room": room, "name": place["name"], "description": place.get("description", "")}
        nxt = self.next_unvisited()
        if nxt is not None and not self.tour_declined:
            return Decision([SystemAct("FinishedOne", {**slots, "next": nxt,
                                                       "next_name": self.place(nxt)["name"]},
                                       expects="accept")])
        if nxt is None:
            return Decision([SystemAct("Arrived", slots), SystemAct("TourDone")])
        return Decision([SystemAct("Arrived", slots)])
