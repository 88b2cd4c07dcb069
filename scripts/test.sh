#!/usr/bin/env bash
# The whole test suite, exactly as CI runs it (.ci/run calls this). From a fresh clone it needs
# the Rust toolchain and python3 (with venv and pip), and reaches PyPI once for opensim==4.6,
# the XML Schema validators and pytest (and maturin, to build the Python package), and the
# Debian mirrors once for Chromium (the report's browser check).
set -euo pipefail
cd "$(dirname "$0")/.."

# OpenSim 4.6 (the peer the comparison tests run against), the XML Schema validators and
# pytest, from PyPI, installed once into .venv; the Python extension builds against it.
MODEL_TOOL_PYTHON="$(bash scripts/python-env.sh)"
export MODEL_TOOL_PYTHON PYO3_PYTHON="$MODEL_TOOL_PYTHON"
cargo fmt --all -- --check
cargo clippy --locked --workspace --all-targets -- -D warnings
bash scripts/browser-env.sh
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
cargo test --locked 2>&1 | tee "$log"
# The Python package, built from this tree into .venv, against the command line's JSON.
cargo build --locked --release
"$MODEL_TOOL_PYTHON" -m pip install --quiet --disable-pip-version-check .
"$MODEL_TOOL_PYTHON" -m pytest -q python/tests 2>&1 | tee -a "$log"
# One closing line over all test binaries and the Python tests.
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } }
     /^[0-9]+ (passed|failed)/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } }
     END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
