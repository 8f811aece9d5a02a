"""The scenario prompt of the full recognition pass, built from data: whisper's "previous text"
slot holds a sentence naming the lab's departments (data/locations.yaml, the same file the
server's map navigation reads), so a department added or renamed there is expected by the
recogniser too, without editing data/asr.yaml."""
from __future__ import annotations

from pathlib import Path

import yaml

LOCATIONS = Path(__file__).resolve().parents[2] / "data" / "locations.yaml"


def department_names(path: Path = LOCATIONS) -> list[str]:
    """The departments' spoken names in the file's order ("the retail department", ...)."""
    try:
        rows = (yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}).get("locations") or []
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"engines.whisper.prompt: cannot read the departments from {path}: {exc}") from exc
    names = [str(r.get("name") or r.get("id") or "").strip().lower() for r in rows if isinstance(r, dict)]
    if not all(names) or not names:
        raise ValueError(f"engines.whisper.prompt: {path} has a location without a name or id")
    return [f"the {n}" for n in names]


def scenario_prompt(template: str, path: Path = LOCATIONS) -> str:
    """`template` with `{departments}` replaced by the departments named as a list ("the retail
    department, the education department or the tourism department"); other text unchanged."""
    if "{departments}" not in template:
        return template
    names = department_names(path)
    listed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]
    return template.replace("{departments}", listed)
