#!/usr/bin/env bash
# The whole test suite, exactly as CI runs it (.ci/run calls this). From a fresh clone it needs
# only the Rust toolchain; later suites that need OpenSim install it into .venv themselves.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
cargo clippy --locked --all-targets -- -D warnings
cargo test --locked
