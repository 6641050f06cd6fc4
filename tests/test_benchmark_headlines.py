"""Performance figures in the READMEs are generated from benchmarks/results/summary.json, never
typed: the blocks are what benchmarks/headline.py renders, and the README's prose claims hold
for the numbers measured."""

import importlib.util
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = importlib.util.spec_from_file_location("headline", ROOT / "benchmarks" / "headline.py")
headline = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(headline)
SUMMARY = json.loads((ROOT / "benchmarks" / "results" / "summary.json").read_text())


def test_both_readmes_show_the_block_rendered_from_the_committed_summary():
    for readme in headline.READMES:
        assert headline.current_block(readme) == headline.render(
            SUMMARY, headline.link_for(readme)), (
            f"{readme}: run `python benchmarks/headline.py` (or the full benchmark run)")


def _number(pattern, text):
    m = re.search(pattern, text)
    assert m, (pattern, text)
    return float(m.group(1).replace(",", ""))


def test_the_readme_intro_claims_hold_for_the_measured_numbers():
    intro = (ROOT / "README.md").read_text().split("## The Python API")[0]
    throughput = " ".join(SUMMARY["headlines"]["throughput"])
    scaling = " ".join(SUMMARY["headlines"]["scaling"])
    assert "over 100,000 equilibria per second" in intro
    assert _number(r"SC-3 sweep \(BatchSolver, compiled\): ([\d,]+) equilibria/s",
                   throughput) > 100_000
    assert "chains of 1,000\n  flexures build and solve in under 4 s" in intro
    build = _number(r"N = 1000 .*?build ([\d.]+) s", scaling)
    solve = _number(r"N = 1000 .*?solve ([\d.]+) (?:ms|s)", scaling)
    unit = 1e-3 if re.search(r"N = 1000 .*?solve [\d.]+ ms", scaling) else 1.0
    assert build + solve * unit < 4.0
    # The single verified solve, warm caches: the study's table of it (1000 timed calls).
    assert "SC-3 cantilever takes under 0.2 ms from Python" in intro
    work = json.loads((ROOT / "benchmarks" / "results" / "work_precision.json").read_text())
    (sc3,) = [r for r in work["data"]["single_solves"] if r["case"].startswith("SC-3")]
    assert sc3["auto"]["time"] < 200e-6 and sc3["target"] == 100e-6


def test_the_readme_intro_scipy_comparison_holds_for_the_measured_ratios():
    # scipy shooting against SC at equal tip accuracy, every accuracy of the headline: one
    # solve_equilibrium over ten times faster, the batch sweep over 100 times.
    intro = (ROOT / "README.md").read_text().split("## The Python API")[0]
    assert "over ten times faster than a scipy shooting solve of\n  the exact elastica" in intro
    assert "over 100 times faster per equilibrium than that\n  scipy solve" in intro
    work = json.loads((ROOT / "benchmarks" / "results" / "work_precision.json").read_text())
    versus = work["data"]["scipy_vs_sc"]
    assert versus
    for row in versus.values():
        assert row["single_ratio"] > 10 and row["batch_ratio"] > 100
