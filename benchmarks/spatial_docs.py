"""The spatial-speed block of docs/performance.md, rendered from ``results/spatial.json`` only.

The block between ``<!-- BEGIN GENERATED: spatial-speed -->`` and ``<!-- END GENERATED:
spatial-speed -->`` carries the numbers of the last full ``benchmarks/spatial.py`` run (its
headlines, the batch rows and every option measured for a smaller exact Hessian), so no
number there is typed by hand; ``tests/test_spatial_benchmark_docs.py`` checks it is what the
committed spatial.json gives.

    python benchmarks/spatial_docs.py    # rewrite the block from results/spatial.json

Deliberately free of heavy imports: the test suite loads it.
"""

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "spatial.json"
PAGE = HERE.parent / "docs" / "performance.md"
BEGIN = "<!-- BEGIN GENERATED: spatial-speed (python benchmarks/spatial_docs.py; do not edit) -->"
END = "<!-- END GENERATED: spatial-speed -->"


def _time(t):
    if t is None:
        return "-"
    return f"{t * 1e6:.3g} us" if t < 1e-3 else f"{t * 1e3:.3g} ms" if t < 1 else f"{t:.3g} s"


def render(study):
    """The block's lines (markers included) for a spatial.json dict."""
    data, info = study["data"], study["machine"]
    lines = [BEGIN, "", f"Run of {info['date']} on {info['cpu']}, {info['cores']} cores, load "
             f"average at start {info['load_average']} ([its tables](benchmarks/spatial.md)):",
             ""]
    lines += [f"- {h}" for h in study["headlines"]]
    for row in data["batch"]:
        start = "" if "predictor" not in row else (
            f", each case from {'the secant predictor' if row['predictor'] else 'the last answer'}"
            f" ({row['steps']:.2f} steps a case, Newton and chord)")
        lines.append(f"- Batch sweep, {row['backend']}{start}: {row['cases']:,} cases in "
                     f"{_time(row['time'])} (median), {row['eq_per_s']:,.0f} equilibria/s; "
                     f"first sweep (build, compile) {_time(row['build'])}.")
    if data["options"]:
        when = (f"measured in the run of {data['options_run']} (carried over: not measured "
                "again)" if data.get("options_run") else "measured in the same run")
        lines += ["", f"Each option for a smaller exact Hessian, {when}:", ""]
        for row in data["options"]:
            call = "" if row["call"] is None else f", {_time(row['call'])} a call"
            lines.append(f"- {row['option']}: {row['instructions']:,} SX instructions{call}; "
                         f"{row['note']}.")
    return lines + ["", END]


def current_block(page=PAGE):
    """The block as it stands in ``page`` (markers included), or None."""
    text = page.read_text()
    if BEGIN not in text or END not in text:
        return None
    return (BEGIN + text.split(BEGIN, 1)[1].split(END, 1)[0] + END).split("\n")


def refresh(study=None, page=PAGE):
    """Rewrite the block of ``page`` from ``study`` (default: results/spatial.json)."""
    study = study or json.loads(RESULTS.read_text())
    text = page.read_text()
    if BEGIN not in text or END not in text:
        return
    head, rest = text.split(BEGIN, 1)
    page.write_text(head + "\n".join(render(study)) + rest.split(END, 1)[1])


if __name__ == "__main__":
    refresh()
