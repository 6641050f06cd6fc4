"""The headline block that the READMEs show, rendered from ``results/summary.json`` only.

Performance figures in prose are claims: benchmarks/README.md and the site's performance page
(docs/performance.md) carry
this block between ``<!-- results:begin -->`` and ``<!-- results:end -->``, written by the
full benchmark run (``run_all.py``) and checked by ``tests/test_benchmark_headlines.py``
against the committed summary.json, so no number there is typed by hand.

    python benchmarks/headline.py        # rewrite both blocks from results/summary.json

Deliberately free of heavy imports: the test suite loads it.
"""

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
SUMMARY = HERE / "results" / "summary.json"
READMES = (HERE / "README.md", HERE.parent / "docs" / "performance.md")
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"


def machine_line(m):
    return (f"{m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, "
            f"casadi {m['casadi']}, numpy {m['numpy']}, scipy {m['scipy']}; "
            f"BLAS threads {m['blas_threads'].get('OPENBLAS_NUM_THREADS') or 'default'}; "
            f"load average at start {m['load_average']}")


def render(summary, link="results/summary.md"):
    """The block's lines (markers included) for a summary.json dict."""
    info = summary["machine"]
    block = [BEGIN, "",
             f"Last full run: {info['date']}, {summary['total_wall_time']:.0f} s, on "
             f"{machine_line(info)}.", ""]
    for name, lines in summary["headlines"].items():
        if isinstance(lines, str):
            block.append(f"- **{name}**: FAILED ({lines})")
            continue
        alone = (summary.get("alone") or {}).get(name)
        when = f" (run alone: {alone['date']})" if alone else ""
        block += [f"- **{name}**{when}: {h}" for h in lines]
    block += ["", f"Full tables: [{link}]({link}).", "", END]
    return block


def link_for(readme):
    """The summary's path as seen from ``readme`` (the site copies results/ into
    docs/benchmarks/ when it is built)."""
    return "results/summary.md" if readme.parent == HERE else "benchmarks/summary.md"


def current_block(readme):
    """The block as it stands in ``readme`` (markers included), or None."""
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        return None
    return (BEGIN + text.split(BEGIN, 1)[1].split(END, 1)[0] + END).split("\n")


def refresh(summary=None):
    """Rewrite the block of every README from ``summary`` (default: results/summary.json)."""
    summary = summary or json.loads(SUMMARY.read_text())
    for readme in READMES:
        text = readme.read_text()
        if BEGIN not in text or END not in text:
            continue
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        readme.write_text(head + "\n".join(render(summary, link_for(readme))) + tail)


if __name__ == "__main__":
    refresh()
