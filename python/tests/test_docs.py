"""The example of docs/python.md runs, from the repository's root."""

import os
import re

from conftest import ROOT


def test_the_python_guide_example_runs(tmp_path, capsys):
    text = (ROOT / "docs" / "python.md").read_text()
    [example] = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    # Its relative paths are the repository's; it writes into a scratch copy of nothing else.
    example = example.replace('"models/', f'"{ROOT}/models/')
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(example, "docs/python.md", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "<FitResult Σ|error|" in out and "Σ|error| 598.5 %" in out
    assert (tmp_path / "shoulder_girdle.fitted.xml").exists()
    assert len([l for l in out.splitlines() if " measured " in l]) == 12
