"""The README's figure command regenerates every figure, with the paper's numbers."""

import re
from pathlib import Path

import pytest

from sc_casadi.cli import main

ROOT = Path(__file__).resolve().parents[1]


# Slow (it draws every figure): the numbers it prints are asserted by the default run, in
# tests/test_paper_validation.py, test_buckling.py and test_mechanisms.py.
@pytest.mark.slow
def test_paper_command_writes_every_readme_figure_with_the_papers_numbers(tmp_path):
    assert main(["paper", "--out", str(tmp_path), "--scenarios", str(ROOT / "scenarios")]) == 0
    shown = (ROOT / "README.md").read_text() + (ROOT / "docs" / "theory.md").read_text()
    figures = re.findall(r"\]\((?:\.\./)?plots/([^)]+\.png)\)", shown)
    assert len(set(figures)) >= 8
    for fig in figures:
        assert (tmp_path / fig).stat().st_size > 10_000, fig
    summary = (tmp_path / "summary.md").read_text()
    assert "| 2 | 2.4859617 |" in summary and "| 3 | 2.4677382 |" in summary
    worst_c3 = re.search(r"\| C \| 3 \| ([0-9.]+) \| ([0-9.]+) \|", summary)
    assert float(worst_c3.group(1)) < 1.0 and float(worst_c3.group(2)) < 1.1
    assert (tmp_path / "paper_table1_finger.md").exists()
    # Mechanisms: the stage against the coupled exact elastica, the constrained columns.
    rows = re.findall(r"^\| ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) \|$",
                      summary, flags=re.M)
    assert len(rows) == 7
    for _, y, x, y_ref, x_ref in rows:
        assert abs(float(y) - float(y_ref)) < 2e-7 and abs(float(x) - float(x_ref)) < 2e-7
    pinned_n10 = re.search(r"\| pinned \(slider\) \| 10 \| ([0-9.]+) \|", summary)
    assert abs(float(pinned_n10.group(1)) / 4.493409457909064**2 - 1) < 1e-6
