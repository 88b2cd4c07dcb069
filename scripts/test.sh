#!/usr/bin/env bash
# The whole test suite, exactly as CI runs it (.ci/run calls this). From a fresh clone it needs
# the Rust toolchain and python3 (with venv and pip), and reaches PyPI once for opensim==4.6 and
# the Debian mirrors once for Chromium (the report's browser check).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
cargo clippy --locked --all-targets -- -D warnings
# OpenSim 4.6 (the peer the comparison tests run against) and the XML Schema validators, from
# PyPI, installed once into .venv.
MODEL_TOOL_PYTHON="$(bash scripts/python-env.sh)"
export MODEL_TOOL_PYTHON
bash scripts/browser-env.sh
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
cargo test --locked 2>&1 | tee "$log"
# One closing line over all test binaries.
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } }
     END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
