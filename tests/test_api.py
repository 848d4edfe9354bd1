"""The README's Python example runs as written (issue 20): it is read out of the README, not copied."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def readme_example() -> str:
    text = README.read_text()
    start = text.index("**From Python**")
    return re.search(r"```python\n(.*?)```", text[start:], re.S).group(1)


@pytest.mark.slow
def test_the_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(readme_example(), "README.md", "exec"), scope)
    out = capsys.readouterr().out
    assert "period 1.19" in out and not scope["walk"].summary["fell"]
    table = scope["table"]
    assert set(table["direction"]) == {"forward", "backward"} and set(table["phase_reset"]) == {True, False}
    assert list(tmp_path.iterdir()) == []  # a sweep without out= keeps its store in a temporary folder


def test_api_errors_are_biped_errors(tmp_path):
    from bipedcli import api

    with pytest.raises(api.BipedError, match="unknown config key"):
        api.config(**{"cpg.nope": 1})
    with pytest.raises(api.BipedError, match="not found"):
        api.learn(api.config(), tmp_path / "missing.csv")
