"""The sociolinguistic feature registry merges every feature's output (real politeness feature)."""
from __future__ import annotations

from dataclasses import dataclass

import pytest

import dialogue.features as features
from dialogue.politeness import score


@dataclass(frozen=True)
class Length:
    name: str = "test_length"

    def analyse(self, text: str) -> dict:
        return {"n_words": len(text.split())}


@dataclass(frozen=True)
class Broken:
    name: str = "test_broken"

    def analyse(self, text: str) -> dict:
        raise RuntimeError("boom")


def test_builtin_features_are_registered_by_discovery() -> None:
    assert {"politeness", "sentiment"} <= set(features.registered())
    text = "Could you please show me the education department?"
    out = features.analyse(text)
    assert {k: out[k] for k in ("dop", "politeness")} == score(text)
    assert "sentiment" in out and "feature_errors" not in out


@pytest.mark.parametrize("text,sign", [("that was lovely, thank you", 1), ("this is useless and boring", -1),
                                       ("I am not happy", -1), ("take me to the shop", 0)])
def test_sentiment_feature(text: str, sign: int) -> None:
    s = features.analyse(text)["sentiment"]
    assert -1 <= s <= 1
    assert (s > 0.2) if sign > 0 else (s < -0.2) if sign < 0 else (s == 0.0)


def test_outputs_are_merged_and_failures_reported() -> None:
    features.register(Length())
    features.register(Broken())
    try:
        out = features.analyse("Show me the shop now")
        assert out["n_words"] == 5
        assert out["politeness"] == -1 and -1 <= out["dop"] <= 1
        assert "test_broken" in out["feature_errors"]
    finally:
        features.unregister("test_length")
        features.unregister("test_broken")
    assert "n_words" not in features.analyse("hello")


def test_name_clash_and_non_features_are_refused() -> None:
    @dataclass(frozen=True)
    class Other:
        name: str = "politeness"

        def analyse(self, text: str) -> dict:
            return {}
    features.registered()
    with pytest.raises(ValueError):
        features.register(Other())
    with pytest.raises(TypeError):
        features.register(object())  # type: ignore[arg-type]


@pytest.mark.parametrize("text", [None, "", "x" * 10_000, "😀", 3.5])
def test_analyse_never_raises(text: object) -> None:
    out = features.analyse(text)
    assert out["politeness"] in (-1, 0, 1)
