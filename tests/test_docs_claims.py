"""Every result number of docs/ is generated or checked (docs/claims.md, "Numbers in prose").

docs/scenario-format.md's key tables and its results.json example are generated
(``python -m sc_casadi.scenario.docs --docs``; tests/test_scenario_spec.py checks they are
current). Its "Shipped scenarios" table is written by hand: each number of a row must be one
that the scenario's own header states, in a ``check:``/``let`` line or in its prose (which
tests/test_scenario_claims.py holds to the check lines), to the row's digits: the same
value, or a rounding of it that every run passing the header's check rounds to. The
interface example's header is verbatim from the interface document and states nothing, so
its row is checked against a run of the file. The rest of docs/ (prose outside code blocks
and generated parts) may hold no result number but those listed in PROSE.
"""

import json
import math
import re
from decimal import Decimal
from pathlib import Path

import pytest
from claims import evaluate, finger_pad, header, matches_digits, parse_claims

from sc_casadi.scenario import load_scenario, results_json, run_scenario

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FORMAT = (DOCS / "scenario-format.md").read_text(encoding="utf-8")
SCENARIOS = ROOT / "scenarios"
# A number in prose: not part of a name (sc3, n8, discrete16, SC-3 counts as 3), a version
# or a section number (III.B); a sign only where it is one ("-0.0355", "+-9.60").
NUMBER = r"(?<![\w.])[-+]?[0-9]+(?:\.[0-9]+)?(?:e[-+]?[0-9]+)?(?![\w.]*[\w])"

# Phrases of a row that are inputs of the file, names or notation, not results; each must be
# in its row. (The "what it shows" column may also quote any number of the file's YAML.)
NOT_RESULTS = {
    "paper-case-a.yaml": ["(2/pi, 2/pi)"],
    "paper-buckling-study.yaml": ["(n1)", "(n2,", "(n3,", "(n4)", "n5..n8", "of n8",
                                  "9 pi^2/4", "`P L^2/EI`"],
    "constrained-buckling.yaml": ["`P L^2/EI`"],
    "two-link-finger.yaml": ["case (iv)"],
    "two-link-finger-tendon.yaml": ["case (ii)"],
}

# The interface example's row, checked against a run: (number as the row writes it, its
# key path in results.json).
INTERFACE_ROW = [
    ("-0.032330", "analyses[0].points.pad.x"),
    ("0.071588", "analyses[0].points.pad.y"),
    ("132.32", "analyses[0].points.pad.angle_deg"),
]

# Phrases of the prose of docs/ (outside code, inline code, tables and generated parts)
# whose numbers are not results: settings, limits, versions, counts, the digits
# convention's own wording. Each must be in its file.
PROSE = {
    "scenario-format.md": [
        "Draft 2020-12", "Draft\n2020-12)", "at most 64 characters", "beyond 1e300",
        "YAML 1.1", "YAML 1.2", "within ±1e100", "above 1e-100", "UTF-8", "at most 5 MB",
        "1 coordinate", "(>= 0)", "more than 1e-8 of the mechanism's length",
        "from 0", "3 smooth-curvature parameters against 16", "stages 3 and 4",
        "4 significant digits", "4\nsignificant digits", "below 1e-10, to 2", "(3 × 3",
        "default 0", "more than 100 items", "is a 4 x 5 example",
    ],
    "stability.md": [],
    # the hash's name; its limits are in a table, which tests/test_size_limits.py checks
    "security.md": ["SHA-256"],
    # the schema's draft, the thresholds of sc_casadi.scenario.diagnosis (MIN_SLENDERNESS,
    # MAX_STRAIN: tests/test_diagnosis.py) and LONG_LIST of sc_casadi.scenario.results
    "results-json.md": ["Draft 2020-12", "(>= 0)", "thickness below 5", "strain above 5 %",
                        "more than 100 items"],
    "claims.md": [
        "within 1e-9", "within 4 %", "within 1 %", "SC-3", "4 significant digits",
    ],
    # the exported kernel's options, exit status, load walk and thresholds (settings), and
    # the example's inputs; its output is checked by tests/test_export.py, which runs it
    "export.md": [
        "(default 16 and 4)", "status 2", "`loads0` = 0", "`warm` = 1", "`warm` = 0", "`warm` 0",
        "above 1e-9 means", "0.5 rad", "is 1.0 when", "1e-7, pivot > 1e-9",
        "jump <= 0.35", "else 0.0", "return 0", "for 8 N", "9 N",
        "below 0.05 rad", "1e-8)",  # LOOSE_STEP_TOL and STEP_TOL (sc_casadi.solve.newton)
    ],
    # a model's name, the target, the single-solve timing's settings
    # (SINGLE_REPEATS and BLOCKS of benchmarks/work_precision.py) and PIVOTS_MAX_NQ of
    # sc_casadi.solve.nested, checked below
    "performance.md": ["SC-3", "the 100x target", "10,000 calls per case\n  in 20 blocks",
                       "above 16 coordinates"],
}
# Pages whose every prose number tests/test_readme_claims.py checks (its PAGES: the README's
# claims moved there), so the rule here would only repeat it.
CHECKED_AS_README = {"theory.md", "getting-started.md"}
# Results in the prose of docs/, each checked below: (file, phrase, its number).
PROSE_RESULTS = [
    ("claims.md", "where the run gives 0.2408", "0.2408"),
    ("claims.md", "where it gives 52.51 um", "52.51"),
]


def _section(text, title):
    return text.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]


def shipped_rows():
    """``{file: (what it shows, expected numbers)}`` of the "Shipped scenarios" table."""
    rows = {}
    for line in _section(FORMAT, "Shipped scenarios").splitlines():
        m = re.match(r"^\| `([^`]+\.yaml)` \| (.*) \| (.*) \|$", line)
        if m:
            rows[m.group(1)] = (m.group(2), m.group(3))
    return rows


ROWS = shipped_rows()


def _bounds(quoted):
    """The interval a quoted number claims (docs/claims.md: its last digit sets it)."""
    q = Decimal(quoted)
    half = Decimal(1).scaleb(q.as_tuple().exponent) / 2
    return q - half, q + half


def rounds_to(stated, quoted):
    """Whether a number ``stated`` (a checked claim) says ``quoted`` too: the same value, or
    every value ``stated`` allows rounds to ``quoted``."""
    if Decimal(stated) == Decimal(quoted):
        return True
    (lo, hi), (qlo, qhi) = _bounds(stated), _bounds(quoted)
    return qlo <= lo and hi <= qhi and Decimal(stated) * Decimal(quoted) > 0


def numbers(text):
    return re.findall(NUMBER, text)


def without(text, phrases, where):
    for phrase in phrases:
        assert phrase in text, f"{where}: {phrase!r} is listed but no longer there"
        text = text.replace(phrase, " ")
    return text


def header_numbers(name):
    """The numbers the header of ``scenarios/name`` states (check/let lines and prose)."""
    return numbers("\n".join(line for _, line in header((SCENARIOS / name).read_text())))


def yaml_numbers(name):
    return numbers((SCENARIOS / name).read_text().split("\nname:", 1)[1])


def test_the_table_has_a_row_per_scenario():
    assert sorted(ROWS) == sorted(p.name for p in SCENARIOS.glob("*.yaml"))


@pytest.mark.parametrize("name", sorted(set(ROWS) - {"interface-example.yaml"}))
def test_each_number_of_a_row_is_stated_by_its_checked_header(name):
    what, expected = ROWS[name]
    assert [kind for kind, *_ in parse_claims((SCENARIOS / name).read_text())].count("check")
    stated = header_numbers(name)
    inputs = stated + yaml_numbers(name)
    phrases = NOT_RESULTS.get(name, [])
    expected = without(expected, [p for p in phrases if p in expected], name)
    what = without(what, [p for p in phrases if p in what], name)
    for phrase in phrases:
        assert phrase not in expected and phrase not in what, (name, phrase)
    loose = [x for x in numbers(expected) if not any(rounds_to(s, x) for s in stated)]
    assert not loose, (f"{name}: the row's expected numbers {loose} are not stated by the "
                       "header (take its checked value, or add a check line to the header)")
    loose = [x for x in numbers(what) if not any(rounds_to(s, x) for s in inputs)]
    assert not loose, f"{name}: the row's description quotes {loose}, not in the file"


def test_the_interface_example_row_holds_for_a_run():
    what, expected = ROWS["interface-example.yaml"]
    assert numbers(what) == []
    assert sorted(numbers(expected)) == sorted(n for n, _ in INTERFACE_ROW)
    run = run_scenario(load_scenario(SCENARIOS / "interface-example.yaml"))
    data = json.loads(results_json(run.results))
    wrong = [(n, path, evaluate(path, data)) for n, path in INTERFACE_ROW
             if not matches_digits(evaluate(path, data), n)]
    assert not wrong, f"the interface example's row: quoted, key path, the run gives: {wrong}"


def test_rounding_a_checked_number():
    assert rounds_to("69.648", "69.65") and rounds_to("30.6150", "30.615")
    assert rounds_to("0.535", "0.535") and not rounds_to("0.535", "0.5347")
    assert not rounds_to("2.4860", "2.4859617") and not rounds_to("52.5", "52")
    assert not rounds_to("0.2345", "0.235") and not rounds_to("9.60", "-9.60")


def prose(text):
    """``text`` without code blocks, generated parts, tables, indented (code) lines, inline
    code and the numbers of numbered lists."""
    text = re.sub(r"<!-- BEGIN GENERATED: ([a-z-]+).*?<!-- END GENERATED: \1 -->", "", text,
                  flags=re.S)
    # the benchmark block, generated by benchmarks/headline.py (tests/test_benchmark_headlines)
    text = re.sub(r"<!-- results:begin -->.*?<!-- results:end -->", "", text, flags=re.S)
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = "\n".join(line for line in text.splitlines()
                     if not line.startswith(("|", "    ")))
    text = re.sub(r"`[^`\n]*`", "`code`", text)
    return re.sub(r"(?m)^[0-9]+\. ", "", text)


@pytest.mark.parametrize("name", sorted(p.name for p in DOCS.glob("*.md")
                                         if p.name not in CHECKED_AS_README))
def test_the_prose_of_docs_states_no_unchecked_result(name):
    text = (DOCS / name).read_text(encoding="utf-8")
    for where, phrase, _ in PROSE_RESULTS:
        if where == name:
            assert phrase in text, f"docs/{name}: {phrase!r} is listed but no longer there"
            text = text.replace(phrase, " ")
    text = prose(without(text, PROSE.get(name, []), name))
    loose = numbers(text)
    assert not loose, (f"docs/{name}: numbers in prose that are neither generated, checked "
                       f"(PROSE_RESULTS) nor listed in PROSE as settings or names: {loose}")


def test_the_pages_left_to_the_readme_claims_are_checked_there():
    import test_readme_claims

    assert {f"docs/{name}" for name in CHECKED_AS_README} <= set(test_readme_claims.PAGES)


def test_the_prose_results_hold():
    assert [n for _, phrase, n in PROSE_RESULTS] == [numbers(p)[-1] for _, p, _ in
                                                     PROSE_RESULTS]
    # the stage's sideways motion: the number its checked header states
    assert "0.2408" in header_numbers("parallel-guiding-stage.yaml")
    # the tendon finger's sc3-discrete16 pad distance (the header checks 52.5 um; the scenario
    # equals the Python API's finger to 1e-9 m, which its header checks too)
    sc3, d16 = finger_pad(None, False), finger_pad(16, False)
    assert matches_digits(1e6 * math.hypot(sc3.x - d16.x, sc3.y - d16.y), "52.51")


def test_the_header_quoted_in_claims_md_is_the_stage_files():
    """The example header in docs/claims.md is parallel-guiding-stage.yaml's, line by line
    (a line ending in " ..." is the start of one)."""
    block = re.search(r"```yaml\n(.*?)```", (DOCS / "claims.md").read_text(), re.S).group(1)
    lines = (SCENARIOS / "parallel-guiding-stage.yaml").read_text().splitlines()
    for line in block.splitlines():
        if line.endswith(" ..."):
            assert any(x.startswith(line[:-4]) for x in lines), line
        else:
            assert line in lines, line


def test_the_performance_page_states_the_single_solve_timings_settings():
    text = (ROOT / "benchmarks" / "work_precision.py").read_text()
    assert "SINGLE_REPEATS = 10_000" in text and "BLOCKS = 20" in text
    assert "10,000 calls per case\n  in 20 blocks" in (DOCS / "performance.md").read_text()


def test_the_performance_page_states_where_numpy_takes_the_stability_factor_over():
    from sc_casadi.solve.nested import PIVOTS_MAX_NQ

    assert PIVOTS_MAX_NQ == 16
    assert "for one compiled kernel evaluates the answer in a second call; above 16 " \
        "coordinates\n  numpy factorises" in (DOCS / "performance.md").read_text()
