"""The train-split generator draws one random stream per template: editing one template group
leaves every other group's sentences, their order and the hand-written splits bit-identical, and
the output does not depend on the process (no salted hash())."""
from __future__ import annotations

import copy
import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

from models.nlu import dataset
from models.nlu.dataset import Grouped, generate_train

ROOT = Path(__file__).resolve().parents[1]
NEW_VP = "walk me over to {room} if that works"          # texts no other template produces
NEW_MENTION = "did {room} ever win a prize for its robots"


def _rows(grouped: tuple[Grouped, ...], skip: set[str]) -> list[tuple]:
    return [(g.group, g.example.text, g.example.act, tuple(sorted(g.example.slots.items())),
             g.example.politeness) for g in grouped if g.group not in skip]


def _held_out(train: tuple[Grouped, ...], path: Path) -> list[str]:
    texts = {g.example.text for g in train}
    return [e.text for e in dataset.hand_written(path) if e.text not in texts]


@pytest.fixture(scope="module")
def spec_and_train() -> tuple[dict, tuple[Grouped, ...]]:
    spec = dataset._load_yaml(dataset.TEMPLATES)
    assert spec["random_streams"] == "per_template"
    return spec, dataset._train_grouped()          # the split the models load (one generation per process)


def test_editing_one_group_leaves_every_other_group_identical(spec_and_train) -> None:
    spec, before = spec_and_train
    edited = copy.deepcopy(spec)
    vps = edited["acts"]["TakeToPlace"]["vps"]
    old_vp = vps[3]                                   # a group in the middle of the act: "lead me to {room}"
    vps[3] = NEW_VP                                   # one phrasing changed
    edited["acts"]["OutOfScope"]["mentions"][0].insert(0, NEW_MENTION)  # and one added, first in its list
    after = generate_train(edited)
    touched = {f"vp:{old_vp}", f"vp:{NEW_VP}", f"mn:{NEW_MENTION}"}
    assert _rows(after, touched) == _rows(before, touched)
    # the edit did happen: the old phrasing is gone, the new ones are there
    assert not any(g.group == f"vp:{old_vp}" for g in after)
    assert sum(g.group == f"vp:{NEW_VP}" for g in after) > 20
    assert sum(g.group == f"mn:{NEW_MENTION}" for g in after) >= 5
    for path in (dataset.HELDOUT, dataset.DEV):
        assert _held_out(after, path) == _held_out(before, path)


def test_a_change_of_draws_stays_inside_its_group(spec_and_train) -> None:
    """More fills for one mention (more draws from its stream) moves nothing else."""
    spec, before = spec_and_train
    edited = copy.deepcopy(spec)
    phrase = edited["acts"]["OutOfScope"]["mentions"][0][0]
    edited["acts"]["OutOfScope"]["mentions"][0][0] = phrase + " these days"
    after = generate_train(edited)
    touched = {f"mn:{phrase}", f"mn:{phrase} these days"}
    assert _rows(after, touched) == _rows(before, touched)
    assert _rows(after, set()) != _rows(before, set())


def test_the_split_does_not_depend_on_the_process_hash_seed(spec_and_train) -> None:
    _, train = spec_and_train
    digest = hashlib.sha256("\n".join(map(repr, _rows(train, set()))).encode()).hexdigest()
    code = ("import hashlib; from tests.test_nlu_generator import _rows; from models.nlu import dataset;"
            "spec = dict(dataset._load_yaml(dataset.TEMPLATES), random_streams='per_template');"
            "print(hashlib.sha256('\\n'.join(map(repr, _rows(dataset.generate_train(spec), set()))).encode()).hexdigest())")
    env = dict(os.environ, PYTHONHASHSEED="12345")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=120, check=True).stdout.strip()
    assert out == digest


def test_stream_seeds_are_stable() -> None:
    from models.streams import stream_seed
    assert stream_seed(20181105, "TakeToPlace\x00phrase\x000\x00{room}") == stream_seed(
        20181105, "TakeToPlace\x00phrase\x000\x00{room}")
    assert stream_seed(1, "a") != stream_seed(2, "a") != stream_seed(1, "b")
    # a fixed value: a change of the seeding rule (and so of every sentence) is a visible change
    assert stream_seed(0, "x") == int.from_bytes(hashlib.sha256(b"0\x00x").digest()[:8], "big")


def test_single_stream_mode_is_the_old_generator_and_a_bad_mode_is_an_error(spec_and_train) -> None:
    """random_streams: single (the draw the politeness checkpoint is pinned to) still draws from
    one stream: an edit early in the file moves later templates' sentences there, not with
    per_template."""
    spec, _ = spec_and_train
    single = dict(spec, random_streams="single")
    edited = copy.deepcopy(single)
    edited["acts"]["TakeToPlace"]["vps"][3] = NEW_VP
    touched = {f"vp:{spec['acts']['TakeToPlace']['vps'][3]}", f"vp:{NEW_VP}"}
    assert _rows(generate_train(edited), touched) != _rows(dataset._train_grouped("single"), touched)
    with pytest.raises(ValueError, match="random_streams"):
        generate_train(dict(spec, random_streams="sometimes"))
