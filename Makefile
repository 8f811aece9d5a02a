# polinav — two commands on a fresh clone: `make run` and `make test`.
# Everything installs into .venv at the repository root, once (a stamp file keeps it quick).
# Python 3.11 (torch 2.13.0's CPU wheel and snips' retagged wheels are for 3.11)
PY_SYS ?= $(shell command -v python3.11 2>/dev/null || echo python3)
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# make test runs the test files on up to 4 cores (pytest-xdist, one file per worker so that a
# file's shared fixtures start once); PYTEST_ARGS= for one process, e.g. make test PYTEST_ARGS=
TEST_JOBS   ?= $(shell n=$$(nproc 2>/dev/null || echo 1); echo $$(( n < 4 ? n : 4 )))
PYTEST_ARGS ?= -n $(TEST_JOBS) --dist loadfile
SHELL := /bin/bash
.SHELLFLAGS := -o pipefail -c
# pip on these machines warns about absent local index folders; keep the install readable
QUIET := 2> >(grep -v -e 'is ignored: it is neither' >&2)

.PHONY: run serve test bench eval train examples venv clean-venv help encoder

help:
	@echo "make run    - server on the simulated Pepper + the chat client"
	@echo "make test   - the whole test suite"
	@echo "make serve  - the robot server alone (python -m server)"
	@echo "make bench  - benchmarks (medians, p95/p99 on this machine)"
	@echo "make eval   - model evaluation (NLU, politeness)"
	@echo "make train  - retrain every model from data/ (and ../shared where present)"
	@echo "make examples - re-record the two example tours (logs + Figure-6 plots) in data/examples/"

$(STAMP): pyproject.toml scripts/install_snips.sh
	@$(PY_SYS) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || { echo "polinav needs Python 3.11; '$(PY_SYS)' is $$($(PY_SYS) --version 2>&1). Install python3.11 or run: make PY_SYS=/path/to/python3.11 ..."; exit 1; }
	@test -x $(PY) || $(PY_SYS) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip $(QUIET)
	# torch first, pinned: a CPU build that installs from this machine's disk
	$(PY) -m pip install -q torch==2.13.0 $(QUIET)
	# numpy before pybullet (pybullet needs it at import)
	$(PY) -m pip install -q numpy $(QUIET)
	$(PY) -m pip install -q -e '.[dev]' $(QUIET)
	# gtsam (server/mapping's pose graph) without its declared pytest>=9 (see pyproject.toml)
	$(PY) -m pip install -q --no-deps gtsam==4.3.0 $(QUIET)
	bash scripts/install_snips.sh $(PY)
	@touch $(STAMP)

venv: $(STAMP)

run: $(STAMP) encoder
	$(PY) -m scripts.run

serve: $(STAMP)
	$(PY) -m server

test: $(STAMP) encoder
	$(PY) -m pytest $(PYTEST_ARGS)

bench: $(STAMP) encoder
	$(PY) -m benchmarks

eval: $(STAMP) encoder
	$(PY) -m models.evaluate
	# speech: spoken held-out + dev sets (rendered into artifacts/speech/ when missing), per engine
	$(PY) -m dialogue.asr.evaluate

train: $(STAMP)
	$(PY) -m models.train

examples: $(STAMP)
	$(PY) -m scripts.record_dialogue_examples

clean-venv:
	rm -rf $(VENV)

# the ONNX export of MiniLM (the understanding fast path, docs/speed.md) and its int8 quantisation:
# built from the installed weights when missing, corrupt or stale (sha256 in models/encoder_onnx.json);
# gitignored, 90 + 23 MB
encoder: $(STAMP)
	@$(PY) -m models.encoder_onnx ensure
