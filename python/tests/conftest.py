"""Shared helpers: the repository's root, and the command line whose JSON the package must equal
(target/release/model-tool, or MODEL_TOOL_BIN)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "models" / "shoulder_girdle.xml"
TARGETS = ROOT / "models" / "targets" / "garner_shim_male.csv"


def cli_path():
    path = pathlib.Path(os.environ.get("MODEL_TOOL_BIN", ROOT / "target" / "release" / "model-tool"))
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo build --release` (scripts/test.sh does)")
    return path


def cli(*args, check=True):
    """The command line's result: (exit code, stdout, stderr)."""
    done = subprocess.run([str(cli_path()), *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"model-tool {' '.join(map(str, args))}: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def cli_json(*args, check=True):
    return json.loads(cli(*args, check=check)[1])


def without_provenance(d):
    return {k: v for k, v in d.items() if k != "provenance"}
