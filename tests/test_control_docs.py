"""docs/control.md: its Python example runs and prints what it promises."""

import re
from pathlib import Path

DOC = (Path(__file__).resolve().parents[1] / "docs" / "control.md").read_text()


def test_control_doc_example_runs(capsys):
    (example,) = re.findall(r"```python\n(.*?)```", DOC, re.S)
    exec(compile(example, "docs/control.md", "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    assert lines[:2] == ["True", "True"]
    assert lines[2].startswith("diverged at")
