"""The spatial model's speed on the site's performance page is generated from the committed
benchmarks/results/spatial.json, never typed: the block is what benchmarks/spatial_docs.py
renders, and its MET / MISSED words are what the measured numbers say."""

import importlib.util
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = importlib.util.spec_from_file_location("spatial_docs",
                                              ROOT / "benchmarks" / "spatial_docs.py")
spatial_docs = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(spatial_docs)
STUDY = json.loads((ROOT / "benchmarks" / "results" / "spatial.json").read_text())


def test_the_performance_page_shows_the_spatial_block_rendered_from_the_committed_results():
    assert spatial_docs.current_block() == spatial_docs.render(STUDY), (
        "docs/performance.md: run `python benchmarks/spatial_docs.py` (or the full "
        "benchmarks/spatial.py run)")


def test_the_spatial_targets_are_called_met_or_missed_as_the_measured_numbers_say():
    solve, batch = STUDY["data"]["solve"], STUDY["data"]["batch"]
    ratio = solve[1]["time"] / solve[0]["time"]
    best = max(row["eq_per_s"] for row in batch)
    text = " ".join(STUDY["headlines"])
    assert re.search(rf"{ratio:.1f}x \(target <= 5x {'MET' if ratio <= 5 else 'MISSED'}\)",
                     text)
    assert re.search(rf"{best:,.0f} equilibria/s \(target >= 50,000/s "
                     rf"{'MET' if best >= 50_000 else 'MISSED'}\)", text)
    # the solve once its kernels are compiled (the default path after COMPILE_AFTER solves,
    # gcc run apart) is called the same way, and every kernel it names had compiled
    for row in STUDY["data"].get("compiled_solve", []):
        r = row["time"] / row["planar"]
        assert all(row["compiled"].values()) and row["ok"]
        assert re.search(rf"Once its kernels are compiled .*?gcc {row['flags']} run apart.*?"
                         rf"{r:.1f}x \(target <= 5x {'MET' if r <= 5 else 'MISSED'}\)", text)
    # every option row the block lists was measured (in that run, or in the run the block
    # names, carried over): none typed
    assert STUDY["data"]["options"] and all(row["instructions"] > 0
                                            for row in STUDY["data"]["options"])
