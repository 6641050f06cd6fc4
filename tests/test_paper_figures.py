"""The README's figure command regenerates every figure, with the paper's numbers."""

import re
from pathlib import Path

from sc_casadi.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_paper_command_writes_every_readme_figure_with_the_papers_numbers(tmp_path):
    assert main(["paper", "--out", str(tmp_path)]) == 0
    readme = (ROOT / "README.md").read_text()
    for fig in re.findall(r"\]\(plots/([^)]+\.png)\)", readme):
        assert (tmp_path / fig).stat().st_size > 10_000, fig
    summary = (tmp_path / "summary.md").read_text()
    assert "| 2 | 2.4859617 |" in summary and "| 3 | 2.4677382 |" in summary
    worst_c3 = re.search(r"\| C \| 3 \| ([0-9.]+) \| ([0-9.]+) \|", summary)
    assert float(worst_c3.group(1)) < 1.0 and float(worst_c3.group(2)) < 1.1
    assert (tmp_path / "paper_table1_finger.md").exists()
