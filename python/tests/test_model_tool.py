"""The package against the command line: the same values, the same positioned errors, the GIL
released during long calls, and Ctrl-C stopping a fit."""

import _thread
import json
import threading
import time

import numpy as np
import pytest

import model_tool
from conftest import MODEL, ROOT, TARGETS, cli, cli_json, without_provenance


@pytest.fixture(scope="module")
def model():
    return model_tool.load(MODEL)


def target_rows():
    lines = TARGETS.read_text().splitlines()
    header = lines[0].split(",")
    rows = []
    for line in lines[1:]:
        values = line.split(",")
        row = dict(zip(header, values))
        for k in ("force_n", "elevation_rad", "protraction_rad", "weight"):
            if k in row:
                row[k] = float(row[k])
        rows.append(row)
    return rows


def test_load_and_validate_match_the_command_line(model):
    assert model.name == "shoulder_girdle"
    assert len(model.muscles) == 19 and len(model.coordinates) == 9
    assert model.validate() == [] == cli_json("validate", "--format", "json", MODEL)
    for case in sorted((ROOT / "tests" / "invalid").glob("*.xml")):
        expected = cli_json("validate", "--format", "json", case, check=False)
        got = [
            {"file": d.file, "line": d.line, "column": d.column, "severity": d.severity, "message": d.message}
            for d in model_tool.validate(case)
        ]
        assert got == expected, case.name
        with pytest.raises(model_tool.ModelError) as raised:
            model_tool.load(case)
        errors = [d for d in raised.value.diagnostics if d.severity == "error"]
        assert errors, case.name
        assert str(errors[0]) in str(raised.value)


@pytest.mark.parametrize("method", ["thesis", "static"])
def test_simulate_equals_the_command_line(model, method):
    got = model_tool.simulate(model, TARGETS, method=method)
    expected = cli_json("simulate", MODEL, TARGETS, "--format", "json", "--method", method)
    assert without_provenance(got) == without_provenance(expected)
    assert got["provenance"]["inputs"] == expected["provenance"]["inputs"]
    assert got["provenance"]["options"] == expected["provenance"]["options"]


def test_targets_as_rows_or_columns_equal_the_file(model):
    from_file = model_tool.simulate(model, TARGETS)
    rows = target_rows()
    columns = {k: [r[k] for r in rows] for k in rows[0]}
    for given in (rows, columns):
        got = model_tool.simulate(model, given)
        assert without_provenance(got) == without_provenance(from_file)
        assert got["provenance"]["inputs"][1]["path"] == "<targets>"


def test_fit_equals_the_command_line_and_writes_the_same_file(model, tmp_path):
    args = dict(exercises="elev_*,dep_*", restarts=1, seed=3)
    result = model_tool.fit(model, TARGETS, **args)
    out = tmp_path / "cli.fitted.xml"
    expected = cli_json(
        "fit", MODEL, TARGETS, "--exercises", "elev_*,dep_*", "--restarts", "1", "--seed", "3",
        "--format", "json", "-o", out,
    )
    assert without_provenance(result.result) == without_provenance(expected)
    assert result.result["provenance"]["options"] == expected["provenance"]["options"]
    assert result.converged == expected["converged"]
    assert result.total_abs_error_pct == expected["total_abs_error_pct"]
    mine = tmp_path / "python.fitted.xml"
    result.write(mine)
    assert mine.read_bytes() == out.read_bytes()
    assert mine.read_text() == result.text
    # Only the fitted numbers changed: the fitted model loads and simulates as the fit says.
    again = model_tool.simulate(model_tool.load(mine), TARGETS)
    assert [e["force_n"] for e in again["exercises"]] == [e["force_n"] for e in result.result["exercises"]]


def test_inspect_equals_the_command_line(tmp_path):
    arm = model_tool.load(ROOT / "models" / "examples" / "arm_cylinder.xml")
    poses = ROOT / "tests" / "poses" / "arm_sweep.csv"
    expected = cli_json("inspect", arm.path, "--poses", poses, "--format", "json")
    for given in (poses, [{"pose": p["pose"], **p["coordinates"]} for p in expected]):
        got = model_tool.inspect(arm, given)
        assert got["poses"] == [p["pose"] for p in expected]
        assert got["muscles"] == arm.muscles and got["coordinate_names"] == arm.coordinates
        lengths = np.array([[m["length_m"] for m in p["muscles"]] for p in expected])
        arms = np.array(
            [[[m["moment_arms_m"][c] for c in arm.coordinates] for m in p["muscles"]] for p in expected]
        )
        assert got["lengths"].shape == lengths.shape and np.array_equal(got["lengths"], lengths)
        assert np.array_equal(got["moment_arms"], arms)
        assert np.array_equal(
            got["coordinates"], np.array([[p["coordinates"][c] for c in arm.coordinates] for p in expected])
        )
        assert np.array_equal(got["in_contact"], np.array([[m["in_contact"] for m in p["muscles"]] for p in expected]))
    default = model_tool.inspect(arm)
    assert default["poses"] == ["default"] and default["lengths"].shape == (1, 1)


def test_errors_carry_positions(model, tmp_path):
    rows = target_rows()[:3]
    rows[1]["protocol"] = "elevaton"
    with pytest.raises(model_tool.ModelError) as raised:
        model_tool.simulate(model, rows)
    [d] = raised.value.diagnostics
    assert (d.file, d.line, d.severity) == ("<targets>", 3, "error")
    assert "elevaton" in d.message and "elevation" in d.message
    # The same rows as a file: the command line's message at the same place.
    path = tmp_path / "targets.csv"
    model_tool_text = TARGETS.read_text().splitlines()
    model_tool_text[2] = model_tool_text[2].replace(",elevation,", ",elevaton,", 1)
    path.write_text("\n".join(model_tool_text[:4]) + "\n")
    with pytest.raises(model_tool.ModelError) as from_file:
        model_tool.simulate(model, path)
    code, _, stderr = cli("simulate", MODEL, path, check=False)
    assert code == 1
    assert stderr.strip().splitlines()[0] == str(from_file.value.diagnostics[0])
    with pytest.raises(ValueError):
        model_tool.simulate(model, TARGETS, method="quasistatic")
    with pytest.raises(OSError):
        model_tool.load(tmp_path / "missing.xml")
    with pytest.raises(ValueError):
        model_tool.fit(model, TARGETS, exercises="nothing_like_this")


def test_other_threads_run_during_a_fit(model):
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        start = time.monotonic()
        model_tool.fit(model, TARGETS, exercises="elev_*", restarts=0)
        elapsed = time.monotonic() - start
    finally:
        done.set()
        ticker.join()
    # Held, the GIL would have kept the ticker to a handful of ticks.
    assert len(ticks) > 0.5 * elapsed / 0.01, (len(ticks), elapsed)


def test_ctrl_c_stops_a_fit(model, tmp_path):
    # A fit of several minutes (16 whole searches), interrupted after half a second.
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        model_tool.fit(model, TARGETS, starts=16)
    elapsed = time.monotonic() - start
    timer.cancel()
    assert elapsed < 10, elapsed
    assert list(tmp_path.iterdir()) == []
    # The package is usable afterwards.
    assert model_tool.simulate(model, TARGETS)["total_abs_error_pct"] > 0


def test_the_type_hints_cover_the_package():
    import ast
    import inspect as python_inspect

    stub = ast.parse((ROOT / "python" / "model_tool" / "__init__.pyi").read_text())
    declared = {n.name: n for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    for name in model_tool.__all__:
        if name == "__version__":
            continue
        assert name in declared, name
        thing = getattr(model_tool, name)
        node = declared[name]
        if isinstance(node, ast.FunctionDef):
            hinted = [a.arg for a in node.args.args]
            actual = list(python_inspect.signature(thing).parameters)
            assert hinted == actual, name
        else:
            public = {m for m in dir(thing) if not m.startswith("_")}
            hinted = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)
            }
            assert public <= hinted | {"add_note", "args", "with_traceback"}, (name, public - hinted)
