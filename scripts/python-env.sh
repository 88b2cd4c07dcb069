#!/usr/bin/env bash
# Makes .venv with the Python packages the tests use, once: OpenSim 4.6 from PyPI (the peer the
# comparison tests run against), two XML Schema validators the project did not write
# (xmlschema, and lxml for libxml2's) and pytest (the Python package's tests). Prints the
# interpreter's path. Safe to run again: it only
# installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
packages=("opensim==4.6" "xmlschema==4.3.2" "lxml==6.2.1" "pytest==8.4.2")
if ! .venv/bin/python -c "import opensim, xmlschema, lxml.etree, pytest" >/dev/null 2>&1; then
  [ -x .venv/bin/python ] || python3 -m venv .venv >&2
  .venv/bin/pip install --quiet --disable-pip-version-check "${packages[@]}" >&2
fi
echo "$PWD/.venv/bin/python"
