"""The behaviour model of data/behaviour.yaml (the paper's Fig. 3): its curves run the way the
scenario specifies, it refuses malformed files with a sentence, and its plot is drawn."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml

from server.config import DATA, ROOT, ConfigError
from server.state_manager import load_behaviour


@pytest.fixture(scope="module")
def model():
    return load_behaviour(DATA / "behaviour.yaml")


def sweep(model):
    lo, hi = model.sum_range
    return np.linspace(lo - 2, hi + 2, 201)


def test_neutral_is_neutral(model):
    act = model.actuators(0.0)
    assert act["led_rgb"] == [1.0, 1.0, 1.0] and act["voice_pitch"] == 1.0 and act["head_pitch"] == 0.0
    assert act["speed_scale"] == 1.0 and 0.1 <= act["max_vel_xy"] <= 0.55


def test_head_rises_for_polite_and_lowers_for_impolite(model):
    pitch = np.array([model.head_pitch(model.clamp(s)) for s in sweep(model)])
    assert np.all(np.diff(pitch) <= 1e-12)                        # non-increasing in politeness
    assert pitch[0] > 0 > pitch[-1]                               # NAOqi HeadPitch: + is down


def test_speed_is_slower_for_polite_and_within_pepper_limits(model):
    vel = np.array([model.max_vel_xy(model.clamp(s)) for s in sweep(model)])
    assert np.all(np.diff(vel) <= 1e-12) and vel[0] > vel[-1]
    assert vel.min() >= 0.1 and vel.max() <= 0.55


def test_voice_pitch_rises_towards_both_extremes(model):
    s = sweep(model)
    pitch = np.array([model.voice_pitch(model.clamp(v)) for v in s])
    neg, pos = pitch[s <= 0], pitch[s >= 0]
    assert np.all(np.diff(neg) <= 1e-12) and np.all(np.diff(pos) >= -1e-12)
    assert pitch.min() == pytest.approx(1.0) and pitch[0] > 1.0 and pitch[-1] > 1.0


def test_led_colour_goes_red_impolite_white_neutral_green_polite(model):
    s = sweep(model)
    rgb = np.array([[model.led_rgb(model.clamp(v), k) for k in "rgb"] for v in s])
    greenness = rgb[:, 1] - rgb[:, 0]
    assert np.all(np.diff(greenness) >= -1e-12)
    assert rgb[0, 0] > 0.9 and rgb[0, 1] < 0.3           # impolite end: red
    assert rgb[-1, 1] > 0.9 and rgb[-1, 0] < 0.3         # polite end: green
    assert np.all((rgb >= 0) & (rgb <= 1))


def test_discretisation_and_saturation(model):
    assert [model.discretise(d) for d in (-1, -0.5, -0.2, 0, 0.2, 0.5, 1)] == [-1, -1, 0, 0, 0, 1, 1]
    lo, hi = model.sum_range
    assert model.clamp(hi + 3) == hi and model.clamp(lo - 3) == lo
    assert model.actuators(hi + 3) == model.actuators(hi)


def _write(tmp_path, mutate) -> str:
    doc = yaml.safe_load((DATA / "behaviour.yaml").read_text())
    mutate(doc)
    path = tmp_path / "behaviour.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.mark.parametrize("mutate,words", [
    (lambda d: d["curves"]["head_pitch"].update(x=[0, -5, 5]), "strictly increasing"),
    (lambda d: d["curves"]["max_vel_xy"].update(y=[0.9, 0.35, 0.15]), "0.1 .. 0.55"),
    (lambda d: d["curves"]["led_rgb"].update(g=[0.1, 1.0]), "as many finite values as x"),
    (lambda d: d["curves"].pop("voice_pitch"), "voice_pitch"),
    (lambda d: d["dop_thresholds"].update(polite=-0.5), "impolite < polite"),
    (lambda d: d["curves"]["head_pitch"].update(y=[2.0, 0.0, -0.2]), "within"),
])
def test_bad_behaviour_files_are_refused_with_a_sentence(tmp_path, mutate, words):
    with pytest.raises(ConfigError, match=words):
        load_behaviour(_write(tmp_path, mutate))


def test_missing_behaviour_file(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_behaviour(tmp_path / "none.yaml")


def test_behaviour_plot_is_a_png(tmp_path):
    out = tmp_path / "behaviour.png"
    done = subprocess.run([sys.executable, "-m", "server.plots", "behaviour", "-o", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_an_led_group_the_robot_lacks_is_skipped_not_fatal(tmp_path):
    """A behaviour.yaml naming an LED group this robot does not have still drives the rest."""
    from tests.support.live_server import in_process_app

    path = _write(tmp_path, lambda d: d.update(led_groups=["NoSuchLeds", "FaceLeds"]))
    with in_process_app(tmp_path / "world", behaviour_path=path, navigation=False) as app:
        c = app.test_client()
        r = c.post("/api/v1/state/politeness", json={"dop": 1})
        assert r.status_code == 200, r.get_data(as_text=True)
        assert r.get_json()["actuators"]["head_pitch"] < 0
