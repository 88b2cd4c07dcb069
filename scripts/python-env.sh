#!/usr/bin/env bash
# Makes .venv with OpenSim 4.6 from PyPI (the peer the tests compare against), once.
# Prints the interpreter's path. Safe to run again: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! .venv/bin/python -c "import opensim" >/dev/null 2>&1; then
  python3 -m venv .venv >&2
  .venv/bin/pip install --quiet --disable-pip-version-check "opensim==4.6" >&2
fi
echo "$PWD/.venv/bin/python"
