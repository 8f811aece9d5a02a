#!/usr/bin/env bash
# Installs snips-nlu 0.20.2 into the given venv on Python 3.11 (see docs/snips-nlu.md):
# its native parts publish only cp38 wheels, which load through ctypes and run on 3.11 once
# retagged; snips itself goes in with --no-deps (its pins predate 3.11). Idempotent.
set -euo pipefail
PY=${1:-.venv/bin/python}
if "$PY" -c "import snips_nlu, snips_nlu_utils, snips_nlu_parsers" 2>/dev/null; then
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$PY" -m pip install -q wheel
"$PY" -m pip download -q --no-deps --only-binary=:all: --platform manylinux1_x86_64 \
  --python-version 3.8 --implementation cp -d "$tmp/cp38" \
  snips-nlu-utils==0.9.1 snips-nlu-parsers==0.4.3
mkdir -p "$tmp/py3"
for whl in "$tmp"/cp38/*.whl; do
  "$PY" -m wheel tags --remove --python-tag py3 --abi-tag none "$whl" >/dev/null
done
"$PY" -m pip install -q --no-deps "$tmp"/cp38/*py3-none*.whl snips-nlu==0.20.2
"$PY" -c "import snips_nlu, snips_nlu_utils, snips_nlu_parsers" && echo "snips-nlu 0.20.2 installed"
