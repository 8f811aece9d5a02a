"""The full pass's scenario prompt (data/asr.yaml `engines.whisper.prompt`) is written out, in the
order measured best (docs/speech.md): it must name every department of data/locations.yaml, the
server's own list, so a department added there without adding it to the prompt fails here."""
from __future__ import annotations

from pathlib import Path

import yaml

from dialogue.asr.recognizer import load_config

LOCATIONS = Path(__file__).resolve().parents[1] / "data" / "locations.yaml"


def test_the_written_prompt_names_every_department_of_the_locations_file() -> None:
    prompt = load_config()["engines"]["whisper"]["prompt"].lower()
    rows = yaml.safe_load(LOCATIONS.read_text())["locations"]
    assert rows, "data/locations.yaml lists no department"
    missing = [r["name"] for r in rows if f"the {r['name'].lower()}" not in prompt]
    assert not missing, f"engines.whisper.prompt does not name {missing}"
    assert "{" not in prompt, "the prompt is used as written: no template fields"
