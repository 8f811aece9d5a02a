"""Bad input never crashes; the CLI contract holds (subprocess); concurrent use is safe."""
from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dialogue.nlu import understand
from models.nlu.dataset import ACTS

ROOT = Path(__file__).resolve().parents[1]
KEYS = {"text", "act", "slots", "confidence", "dop", "politeness", "sources"}


def _valid(r: dict) -> None:
    assert r["act"] in ACTS and isinstance(r["slots"], dict)
    assert 0.0 <= r["confidence"] <= 1.0
    assert set(r["sources"]) == {"rnn", "snips"}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=300))
def test_any_text_gives_a_valid_result(text: str) -> None:
    _valid(understand(text))


@pytest.mark.parametrize("text", ["", "   ", "\x00\x01\x02", "😀🤖🎉", "你好，带我去商店", "Привет робот",
                                  "x" * 10_000, "take me to the shop " * 600, "\u202e\u200b\ufeff"])
def test_hostile_input_is_out_of_scope(text: str) -> None:
    r = understand(text)
    _valid(r)
    assert r["act"] == "OutOfScope" and r["slots"] == {}


def test_non_string_is_a_clear_error() -> None:
    with pytest.raises(TypeError, match="needs a str"):
        understand(None)  # type: ignore[arg-type]


def test_concurrent_calls_match_sequential() -> None:
    texts = ["take me to the shop", "stop", "hello", "turn left", "no thanks", "tell me a joke"] * 5
    sequential = [(r["act"], r["slots"]) for r in map(understand, texts)]
    with ThreadPoolExecutor(4) as pool:
        parallel = [(r["act"], r["slots"]) for r in pool.map(understand, texts)]
    assert parallel == sequential


def test_cli_one_json_object_per_line() -> None:
    lines = ["could you please show me the retail department", "", "x" * 10_000, "😀😀", "你好",
             "hi\x01there\x7f", "can you turn right"]
    data = ("\n".join(lines) + "\n").encode("utf-8") + b"\xff\xfe broken utf8\n"
    proc = subprocess.run([sys.executable, "-W", "ignore", "-m", "dialogue.nlu"], input=data,
                          capture_output=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr.decode()
    out = [json.loads(x) for x in proc.stdout.decode("utf-8").splitlines()]
    assert len(out) == len(lines) + 1
    for o in out:
        assert KEYS <= set(o)
        _valid(o)
    assert (out[0]["act"], out[0]["slots"]) == ("TakeToPlace", {"room": "retail"})
    assert out[0]["text"] == lines[0]
    assert [o["act"] for o in out[1:5]] == ["OutOfScope"] * 4
    assert (out[6]["act"], out[6]["slots"]) == ("TurnRobot", {"direction": "right"})


def test_cli_arguments() -> None:
    proc = subprocess.run([sys.executable, "-W", "ignore", "-m", "dialogue.nlu", "hello", "stop"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert [json.loads(x)["act"] for x in proc.stdout.splitlines()] == ["Greeting", "AbortRobot"]
