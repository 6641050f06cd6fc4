"""The README's examples run, its figures exist, and CI runs its test command."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_readme_python_examples_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "2.4677" in out  # the buckling load quoted beside the example


def test_readme_starts_with_the_two_commands_and_ci_runs_the_test_command():
    commands = re.findall(r"```sh\n(.*?)\n```", README, flags=re.S)[:2]
    assert "sc-casadi run scenarios/" in commands[0]
    assert commands[1].endswith("python -m pytest")
    ci = (ROOT / ".ci" / "run").read_text()
    assert "python -m pytest" in ci and 'pip install --quiet -e ".[test]"' in ci
    scenario = commands[0].split("sc-casadi run ")[1].split()[0]
    assert (ROOT / scenario).exists()


def test_every_figure_the_readme_shows_is_committed():
    figures = re.findall(r"\]\((plots/[^)]+\.png)\)", README)
    assert len(figures) >= 5
    for fig in figures:
        assert (ROOT / fig).exists(), fig
