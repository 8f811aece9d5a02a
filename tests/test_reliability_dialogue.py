"""Utterance fuzzing of the dialogue side with the real models: whatever a visitor types —
random unicode with lone surrogates, 10,000-character lines, control characters, blank lines,
mixed scripts — NLU, politeness and the whole session answer validly and never crash, and the
dialogue state stays consistent (context bounded, visited places known and unique, commands
well formed). tests/test_nlu_robustness.py has the short-text NLU property; these add the
hostile shapes, the politeness model, the session and the flow under random event orders."""
from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dialogue.flow import DialogueFlow, FlowConfig
from dialogue.nlu import understand
from dialogue.politeness import get_scorer, score
from dialogue.responses import ResponseManager
from dialogue.session import Session
from models.nlu.dataset import ACTS, SLOT_VALUES

SETTINGS = settings(max_examples=150, deadline=None, database=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SCRIPTS = ["take me to the retail department please", "stop", "yes", "no thanks", "turn left", "move forward",
           "what can you show me", "hello", "thank you", "bye", "education", "could you kindly guide me",
           "go away stupid robot", "Привет", "你好，带我去商店", "مرحبا", "😀🤖", "ﾃｽﾄ"]
controls = st.text(st.characters(max_codepoint=0x9F, categories=["Cc"]), max_size=20)
blank = st.text(" \t\r\n\u00a0\u2028\u200b\ufeff\u3000", max_size=30)
any_unicode = st.text(st.characters(codec=None, exclude_categories=[]), max_size=200)   # surrogates too
long_line = st.builds(lambda s, n: (s * (10_000 // max(1, len(s)) + 1))[:n], st.text(min_size=1, max_size=20),
                      st.integers(5_000, 10_000))
mixed = st.lists(st.sampled_from(SCRIPTS) | controls | any_unicode, min_size=1, max_size=5).map(" ".join)
utterance = st.one_of(any_unicode, controls, blank, long_line, mixed, st.sampled_from(SCRIPTS))


def check_nlu(r: dict) -> None:
    assert r["act"] in ACTS, r["act"]
    assert isinstance(r["slots"], dict) and all(v in SLOT_VALUES.get(k, ()) for k, v in r["slots"].items()), r
    assert 0.0 <= r["confidence"] <= 1.0 and math.isfinite(r["confidence"])


def check_politeness(p: dict) -> None:
    assert -1.0 <= p["dop"] <= 1.0 and math.isfinite(p["dop"]), p
    assert p["politeness"] in (-1, 0, 1) and p["politeness"] == get_scorer().thresholds.classify(p["dop"]), p


@SETTINGS
@given(text=utterance)
def test_nlu_answers_any_utterance(text):
    check_nlu(understand(text))


@SETTINGS
@given(text=utterance)
def test_politeness_answers_any_utterance(text):
    check_politeness(score(text))


@pytest.mark.parametrize("value", [None, 5, 3.5, b"please", ["please"], {"text": "please"}, float("nan")])
def test_politeness_answers_what_is_not_text(value):
    check_politeness(score(value))


@pytest.fixture(scope="module")
def responses() -> ResponseManager:
    return ResponseManager(seed=0)


@settings(max_examples=40, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                 HealthCheck.function_scoped_fixture])
@given(lines=st.lists(utterance, min_size=1, max_size=12))
def test_a_session_without_robot_survives_any_visitor(lines, responses):
    session = Session(None, seed=0)
    ids = {loc["id"] for loc in session.flow.locations}
    try:
        for i, line in enumerate(lines, 1):
            rec = session.turn(line)
            assert rec["act"] in ACTS and rec["connected"] is False and rec["state"] is None
            assert rec["politeness"] in (-1, 0, 1) and -1.0 <= rec["dop"] <= 1.0
            assert rec["responses"] and all(isinstance(t, str) and t.strip() for t in rec["responses"]), rec
            assert set(rec["system_acts"]) <= set(responses.acts), rec["system_acts"]
            assert len(session.context) <= session.flow.config.context_size
            assert len(session.dops) == i
            assert set(session.flow.visited) <= ids and session.flow.task is None
    finally:
        session.close()


# the flow alone, with robot events in any order (what a real robot can do to it)
nlu_dict = st.fixed_dictionaries({
    "act": st.sampled_from(ACTS + ("NotAnAct", "")),
    "slots": st.fixed_dictionaries({}, optional={"room": st.sampled_from(SLOT_VALUES["room"]) | st.text(max_size=10),
                                                 "direction": st.sampled_from(SLOT_VALUES["direction"])
                                                 | st.text(max_size=6)}),
    "text": utterance})
event = st.tuples(st.sampled_from(["succeeded", "aborted", "canceled", "connection_lost", "reconnected"]),
                  st.sampled_from(["task", "other", "none"]), st.text(max_size=40))
step = st.one_of(st.tuples(st.just("user"), nlu_dict, st.floats(-1, 1), st.sampled_from([-1, 0, 1])),
                 st.tuples(st.just("event"), event), st.tuples(st.just("failed"), st.sampled_from(
                     ["no_path", "unknown_location", "robot_unavailable", "unreachable", "http_500", "x"])))


@settings(max_examples=150, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(steps=st.lists(step, max_size=40))
def test_the_flow_stays_consistent_under_any_order_of_turns_and_events(steps, responses):
    flow = DialogueFlow(FlowConfig.load())
    flow.set_locations([{"id": r, "name": f"{r.title()} department", "description": f"The {r}."}
                        for r in SLOT_VALUES["room"]])
    ids = set(SLOT_VALUES["room"])
    n_goals, command = 0, None
    for kind, *args in steps:
        acts = []
        if kind == "user":
            nlu, dop, pol = args
            decision = flow.on_user(nlu, dop, pol)
            acts, command = decision.acts, decision.command
            if command is not None:
                assert command.op in ("navigate", "move_to", "stop"), command
                if command.op == "navigate":
                    assert command.args["location_id"] in ids, command
                if command.op == "move_to":
                    assert all(math.isfinite(v) and abs(v) <= 2 * math.pi for v in command.args.values()), command
                n_goals += 1
                flow.command_started(command, {"id": f"g{n_goals}"} if command.op != "stop" else None)
        elif kind == "event":
            (name, which, reason), = args
            goal_id = {"task": flow.task.goal_id if flow.task else None, "other": "g-other", "none": None}[which]
            acts = flow.on_event(name, {"id": goal_id, "reason": reason} if goal_id else None)
        elif command is not None:
            acts = flow.command_failed(command, args[0], "the server said no")
        for pol in (-1, 0, 1):
            assert all(text.strip() for text in responses.render_all(acts, pol)), acts
        assert len(flow.context) <= flow.config.context_size
        assert set(flow.visited) <= ids and len(flow.visited) == len(set(flow.visited))
        assert flow.task is None or flow.task.kind in ("navigate", "move_to")
