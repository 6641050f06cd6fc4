"""The README's examples run, its figures and relative links exist, and CI runs its test
command; the site pages that took the README's figures show committed files."""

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


def test_every_figure_the_readme_and_the_theory_page_show_is_committed():
    figures = re.findall(r"\]\((plots/[^)]+\.png)\)", README)
    assert len(figures) == 1, "the README shows one picture; the rest are on the site"
    theory = (ROOT / "docs" / "theory.md").read_text()
    moved = re.findall(r"\]\(\.\./(plots/[^)]+\.png)\)", theory)
    assert len(moved) >= 7
    for fig in figures + moved:
        assert (ROOT / fig).exists(), fig


def relative_links(text):
    """The targets of the Markdown links and images of ``text`` that are not URLs or
    anchors, without their ``#anchor``."""
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    targets = re.findall(r"\]\(([^)\s]+)\)", text)
    return [t.split("#")[0] for t in targets
            if not re.match(r"[a-z]+:", t) and not t.startswith("#")]


def test_the_readmes_relative_links_resolve():
    links = relative_links(README)
    assert len(links) >= 10 and any(link.startswith("docs/") for link in links)
    missing = [link for link in links if not (ROOT / link).exists()]
    assert not missing, f"README.md links to files that do not exist: {missing}"


def test_the_readme_links_every_page_of_the_site_sources():
    """Each top-level page of the site (docs/*.md) is one click from the README."""
    links = set(relative_links(README))
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")} - {"docs/index.md"}
    assert pages <= links, sorted(pages - links)


def test_the_design_page_examples_run_and_their_asserts_hold(capsys):
    """docs/design.md's example (inverse statics, a two-variable design) as a reader runs it."""
    page = (ROOT / "docs" / "design.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", page, flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "docs/design.md", "exec"), {})
    assert capsys.readouterr().out
