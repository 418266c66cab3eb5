"""The README's promises: its example runs and CI runs exactly its test command."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def code_blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, re.S)


def test_python_example_runs(capsys):
    (example,) = code_blocks("python")
    exec(compile(example, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "True True" in out  # IK success and τ(q, 0, 0) = g(q)


def test_ci_runs_the_readme_test_command():
    commands = [block.strip() for block in code_blocks("sh")]
    test_command = next(c for c in commands if "pytest" in c)
    assert test_command in (ROOT / ".ci" / "run").read_text()
    assert any("limbsim reproduce" in c for c in commands)


def test_model_format_examples_run(capsys):
    text = (ROOT / "docs" / "model-format.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    for block in blocks:
        if "my_hand.toml" in block:  # the loading snippet names a user's file
            continue
        exec(compile(block, "docs/model-format.md", "exec"), {})
    assert "0.05" in capsys.readouterr().out
