"""The full pass's scenario prompt names every department of data/locations.yaml (the server's
own list): written out in data/asr.yaml (that order measured better, docs/speech.md), or built from
the file by `{departments}`; a locations file it cannot use is refused naming the setting and the file."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from dialogue.asr.prompt import LOCATIONS, scenario_prompt
from dialogue.asr.recognizer import load_config


def test_the_prompt_lists_the_lab_departments_from_the_locations_file(tmp_path: Path) -> None:
    shipped = scenario_prompt(load_config()["engines"]["whisper"]["prompt"])
    built = scenario_prompt("{departments}")
    for row in yaml.safe_load(LOCATIONS.read_text())["locations"]:    # a new department: name it there
        assert f"the {row['name'].lower()}" in shipped and f"the {row['name'].lower()}" in built
    lab = tmp_path / "locations.yaml"
    lab.write_text("locations:\n  - {id: cafe, name: Cafe, x: 1, y: 1}\n  - {id: library, x: 2, y: 2}\n"
                   "  - {id: gym, name: Sports hall, x: 3, y: 3}\n")
    assert scenario_prompt("Take me to {departments}.", lab) == "Take me to the cafe, the library or the sports hall."
    assert scenario_prompt("No list here.", tmp_path / "missing.yaml") == "No list here."


def test_a_locations_file_it_cannot_use_is_refused_naming_it(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"engines.whisper.prompt: cannot read .*missing.yaml"):
        scenario_prompt("{departments}", tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("locations:\n  - {x: 1, y: 2}\n")
    with pytest.raises(ValueError, match=r"bad.yaml has a location without a name or id"):
        scenario_prompt("{departments}", bad)
