"""`python -m dialogue.asr.evaluate --set PATH`: any YAML text set of the hand-written splits'
format scored spoken (espeak-ng render -> the real recogniser -> the real NLU and politeness),
so a sealed blind set can be measured once without anyone reading it. A two-row set keeps it
short; bad rows and voices are refused before anything is rendered or loaded."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from dialogue.asr import evaluate

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed: no audio")


def test_a_text_set_is_scored_spoken(tmp_path: Path) -> None:
    spoken = tmp_path / "mini.yaml"
    spoken.write_text("examples:\n"
                      "  - [could you please take me to the healthcare department, TakeToPlace, {room: healthcare}, 1]\n"
                      "  - [hello, Greeting, null, 0]\n")
    rows = tmp_path / "rows.json"          # the scenario LM off: this is about the set, not the rescoring
    assert evaluate.main(["--set", str(spoken), "--out", str(tmp_path / "speech"), "--voices", "en-us",
                          "--no-second", "--option", "lm_weight=0", "--json", str(rows)]) == 0
    (row,) = json.loads(rows.read_text())            # one condition (clean), one split, no "all" row
    assert (row["split"], row["condition"], row["n"]) == ("set", "clean", 2)
    assert row["act_text"] == 100.0 and row["politeness_text"] == 100.0
    assert {"act_speech", "politeness_speech", "wrong_speech", "ask_repeat", "wer"} <= set(row)
    assert 0.0 <= row["act_speech"] <= 100.0 and row["wer"] < 100.0      # something was heard
    (folder,) = (tmp_path / "speech" / "sets").iterdir()
    manifest = [json.loads(x) for x in (folder / "set" / "manifest.jsonl").read_text().splitlines()]
    assert [m["voice"] for m in manifest] == ["en-us", "en-us"] and len(list((folder / "set" / "clean").glob("*.wav"))) == 2


def test_a_bad_set_is_refused_naming_the_row(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("examples:\n  - [take me to the shop, TakeMe, {room: retail}, 0]\n")
    assert evaluate.main(["--set", str(bad), "--out", str(tmp_path / "speech")]) == 2
    assert "unknown act 'TakeMe' in 'take me to the shop'" in capsys.readouterr().err
    assert evaluate.main(["--set", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "speech")]) == 2
    assert "missing.yaml" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        evaluate.main(["--set", str(bad), "--voices", "en-klingon"])
    assert not (tmp_path / "speech").exists()       # nothing rendered for a refused set
