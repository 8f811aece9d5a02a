"""polinav's dead-man runs ON the robot, and a Pepper on NAOqi 2.5 has Python 2.7 (issue 15): its
module must compile and its rule must give the same answers there. Run under a real Python 2.7
interpreter where one is at hand; without one the test skips and says why.

Where a Python 2.7 comes from: Debian 12 has no python2.7 package any more and PyPI ships no
interpreters, so the project cannot install one; this machine has a pyenv-built 2.7.18. Set
POLINAV_PYTHON27 to another one. qi for Python 2.7 is not on PyPI either, so what runs here is the
module's compilation and its `--self-test` (the rule: everything but the qi calls); the qi calls
(`getData`, `insertData`, `stopMove`, as NAOqi 2.5's Python SDK spells them) only on a robot."""
from __future__ import annotations

import glob
import os
import shutil
import subprocess
from pathlib import Path

import pytest

DEADMAN = Path(__file__).resolve().parents[1] / "server" / "backends" / "naoqi" / "deadman_robot.py"


def python27() -> str | None:
    """A working Python 2.7 interpreter: POLINAV_PYTHON27, python2.7 on PATH, or a pyenv build."""
    pyenv = os.environ.get("PYENV_ROOT", os.path.expanduser("~/.pyenv"))
    for candidate in [os.environ.get("POLINAV_PYTHON27"), shutil.which("python2.7"),
                      *sorted(glob.glob(os.path.join(pyenv, "versions", "2.7*", "bin", "python2.7")))]:
        if not candidate:
            continue
        try:
            done = subprocess.run([candidate, "-c", "import sys; print(sys.version_info[:2])"],
                                  capture_output=True, text=True, timeout=20)
        except OSError:
            continue
        if done.returncode == 0 and done.stdout.strip() == "(2, 7)":
            return candidate
    return None


PY27 = python27()
needs_py27 = pytest.mark.skipif(PY27 is None, reason="no Python 2.7 interpreter here (Debian 12 has no python2.7 "
                                                     "package, PyPI ships none; set POLINAV_PYTHON27)")


@needs_py27
def test_the_dead_man_compiles_and_keeps_its_rule_on_python_27(tmp_path):
    done = subprocess.run([PY27, "-m", "py_compile", str(DEADMAN)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    done = subprocess.run([PY27, str(DEADMAN), "--self-test"], capture_output=True, text=True, timeout=60,
                          cwd=tmp_path)
    assert done.returncode == 0 and "self-test on Python 2.7" in done.stdout and done.stdout.rstrip().endswith(
        ": ok"), (done.stdout, done.stderr)


@needs_py27
def test_without_qi_the_dead_man_says_so_on_python_27(tmp_path):
    """Started for real on an interpreter without qi (a laptop's 2.7, not the robot's), it fails
    on the import of qi: nothing before it needs more than the standard library."""
    done = subprocess.run([PY27, str(DEADMAN), "--qi-url", "tcp://127.0.0.1:1"], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    assert done.returncode != 0 and "No module named qi" in done.stderr, done.stderr
