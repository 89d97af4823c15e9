"""The examples in the README and in the docstrings run and say what they claim."""

import doctest
import importlib
import re
from pathlib import Path

import pytest

README = Path(__file__).parents[1] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md", "exec"), {})
    printed = capsys.readouterr().out
    assert printed.startswith("survived 128 70.619 m")
    assert (tmp_path / "state.png").exists()


def test_readme_gives_exactly_two_setup_commands():
    text = README.read_text()
    setup = text.split("## Set-up")[1].split("\n## ")[0]
    commands = re.findall(r"```bash\n(.*?)```", setup, flags=re.S)
    assert [c.strip().startswith("pip install") for c in commands] == [True, True]


@pytest.mark.parametrize("name", ["pogo", "pogo.model", "pogo.simulate", "pogo.sweep", "pogo.gait"])
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failures, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert tried > 0
    assert failures == 0
