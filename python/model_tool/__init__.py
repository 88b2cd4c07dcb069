"""model-tool from Python: load shoulder-girdle models, simulate maximal isometric exercises, fit
the muscles' optimal fibre and tendon slack lengths, and inspect muscle paths.

The functions mirror the command line (docs/python.md): `simulate` and `fit` give the same data
as `model-tool simulate --format json` and `model-tool fit --format json`, as dicts and lists;
`FitResult.write` is the same format-preserving write-back; `inspect` gives lengths and moment
arms as numpy arrays. Targets and poses are a CSV file's path, or rows (a list of dicts) or
columns (a dict of lists).
"""

from __future__ import annotations

import csv
import io
import json
import os

from . import _native
from ._native import Diagnostic, FitResult, Model, ModelError, __version__, load, validate

__all__ = [
    "Diagnostic",
    "FitResult",
    "Model",
    "ModelError",
    "__version__",
    "fit",
    "inspect",
    "load",
    "simulate",
    "validate",
]

#: The targets table's columns, in the command line's order (`weight` optional).
TARGET_COLUMNS = ("exercise", "protocol", "force_n", "elevation_rad", "protraction_rad", "weight")


def _cell(value):
    # repr() of a float is its shortest round-trip text, as the command line writes numbers.
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _rows(data, first_columns):
    """Rows (a list of mappings) or columns (a mapping of lists) as a list of dicts."""
    if isinstance(data, dict):
        columns = list(data)
        length = len(data[columns[0]]) if columns else 0
        if any(len(data[c]) != length for c in columns):
            raise ValueError("every column needs the same number of values")
        return [{c: data[c][k] for c in columns} for k in range(length)]
    rows = list(data)
    if not all(isinstance(r, dict) for r in rows):
        raise TypeError("rows must be mappings of column name to value")
    return rows


def _table(data, first_columns, label):
    """(name, text): a path as is (read by the native module), else rows written as CSV."""
    if isinstance(data, (str, os.PathLike)):
        return os.fspath(data), None
    rows = _rows(data, first_columns)
    columns = [c for c in first_columns if any(c in r for r in rows)]
    columns += sorted({c for r in rows for c in r} - set(columns))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for r in rows:
        writer.writerow([_cell(r[c]) if c in r else "" for c in columns])
    return label, out.getvalue()


def simulate(model, targets, method=None, gravity=False):
    """The maximal-force posture and force of each target exercise: `model-tool simulate
    --format json` as a dict."""
    name, text = _table(targets, TARGET_COLUMNS, "<targets>")
    return json.loads(_native.simulate(model, name, text, method, gravity))


def fit(
    model,
    targets,
    exercises=None,
    seed=1,
    restarts=8,
    starts=1,
    params=None,
    method=None,
    gravity=False,
    max_iterations=60,
):
    """Fits every muscle's Lom and Lst (or `params`) to the measured forces, as `model-tool
    fit`; the result's `result` is its JSON as a dict, `write(path)` writes the fitted model.
    Ctrl-C stops it (KeyboardInterrupt) and nothing is written."""
    name, text = _table(targets, TARGET_COLUMNS, "<targets>")
    if exercises is not None and not isinstance(exercises, str):
        exercises = ",".join(exercises)
    if isinstance(params, str):
        params = [params]
    return _native.fit(
        model,
        name,
        text,
        exercises=exercises,
        params=None if params is None else list(params),
        restarts=restarts,
        starts=starts,
        seed=seed,
        max_iterations=max_iterations,
        method=method,
        gravity=gravity,
    )


def inspect(model, poses=None):
    """Muscle lengths and moment arms per pose (the default pose when `poses` is None), as
    numpy arrays: `lengths` (poses × muscles, m), `moment_arms` (poses × muscles × coordinates,
    m, r = −∂L/∂q), `coordinates` (poses × coordinates, rad), with the names alongside."""
    if poses is None:
        return _native.inspect(model)
    name, text = _table(poses, ("pose",), "<poses>")
    return _native.inspect(model, name, text)
