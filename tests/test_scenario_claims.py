"""Every scenario header's ``check:`` lines hold for a run of the file, to the digits they
quote (the convention: docs/claims.md, "Numbers in prose"; the parser: tests/claims.py)."""

import json
import re
from pathlib import Path

import pytest
from claims import Claim, check, evaluate, header, matches_digits, parse_claims

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
# interface-example.yaml is verbatim from interface.md and quotes no result.
UNCHECKED = {"interface-example.yaml"}
FILES = sorted(p.name for p in SCENARIOS.glob("*.yaml") if p.name not in UNCHECKED)


@pytest.fixture(scope="module")
def results(scenario_run):
    """The results.json dict of a scenario: the session's one CLI run of the file (which
    tests/test_shipped_scenarios.py checks too)."""

    def go(name):
        code, printed, out = scenario_run(SCENARIOS / name)
        assert code == 0, printed
        return json.loads((out / "results.json").read_text())

    return go


@pytest.mark.parametrize("name", FILES)
def test_header_claims_hold(name, results):
    text = (SCENARIOS / name).read_text()
    lines = parse_claims(text)
    claims = [c for kind, _, *rest in lines if kind == "check" for c in rest]
    assert claims, f"{name}: the header has no 'check:' line"
    data = results(name)
    assert data["converged"], data["failures"]
    lets, failed = {}, []
    for kind, _, *rest in lines:
        if kind == "let":
            lets[rest[0]] = evaluate(rest[1], data, lets)
            continue
        claim = rest[0]
        why = check(claim, evaluate(claim.expr, data, lets))
        if why:
            failed.append(why)
    assert not failed, f"{name}:\n" + "\n".join(failed)


# Phrases of a header whose numbers are inputs, references to the paper or tolerances of
# tests/test_shipped_scenarios.py, not results; each must occur in its header.
NOT_RESULTS = {
    "compliant-four-bar.yaml": ["30 x 40 mm"],
    "finger-grasp.yaml": ["radius 15 mm"],
    "finger-design-grid.yaml": ["40 x 25 grid"],
    "force-deflection-sweep.yaml": ["E = 200 GPa"],
    "palm-two-fingers.yaml": ["m/s^2", "(to 1e-10)"],
    "paper-buckling-study.yaml": ["eqs. 29-33"],
    "paper-case-a.yaml": ["figs. 6-7"],
    "paper-case-b.yaml": ["figs. 6-7", "90 + 20 = 110 deg"],
    "paper-case-c.yaml": ["figs. 6-7", "(110 deg in the base frame)"],
    "parallel-guiding-stage.yaml": ["L^3 / (24 EI)", "(24 EI / L^3)"],
    "fin-ray-finger.yaml": ["N m^2"],
    "tendon-finger-on-cylinder.yaml": ["N m^2"],
    "two-link-finger.yaml": ["fig. 8", "(within 0.1 % and 0.1 deg)"],
    "two-link-finger-tendon.yaml": ["fig. 8", "(within 0.1 % and 0.1 deg)"],
}
_NUMBER = r"(?<![\w.])[-+]?[0-9]+(?:\.[0-9]+)?(?:e[-+]?[0-9]+)?(?![\w])"


@pytest.mark.parametrize("name", FILES)
def test_every_number_in_the_header_prose_is_checked(name):
    """A number in the header's prose is the value of a number in a check line or in the
    file's YAML (an input), or inside a NOT_RESULTS phrase. A heuristic guard (it matches
    values, not meanings) against a result quoted in prose and never checked."""
    text = (SCENARIOS / name).read_text()
    claim_lines = {number for _, number, *_ in parse_claims(text)}
    known = set()
    for number, line in header(text):
        if number in claim_lines:
            known |= {abs(float(x)) for x in re.findall(_NUMBER, line)}
    known |= {abs(float(x)) for x in re.findall(_NUMBER, text.split("\nname:", 1)[1])}
    prose = "\n".join(line for number, line in header(text) if number not in claim_lines)
    for phrase in NOT_RESULTS.get(name, []):
        assert phrase in prose, f"{name}: NOT_RESULTS lists {phrase!r}, no longer in the header"
        prose = prose.replace(phrase, " ")
    loose = [x for x in re.findall(_NUMBER, prose) if abs(float(x)) not in known]
    assert not loose, (f"{name}: numbers in the header's prose that no check line states "
                       f"(add a check, or a NOT_RESULTS phrase if it is not a result): {loose}")


def test_every_scenario_but_the_verbatim_example_has_claims():
    assert UNCHECKED | set(FILES) == {p.name for p in SCENARIOS.iterdir() if p.is_file()}
    for name in UNCHECKED:
        assert "check:" not in (SCENARIOS / name).read_text()


# -- the convention itself --------------------------------------------------------------------

def test_digits_set_the_tolerance():
    assert matches_digits(0.24084695, "0.2408")
    assert not matches_digits(0.24084695, "0.2409")
    assert matches_digits(0.24084695, "0.24") and not matches_digits(0.2451, "0.24")
    assert matches_digits(1.357e-7, "1.4e-7") and not matches_digits(1.357e-7, "1.3e-7")
    assert matches_digits(-0.0355253, "-0.0355")
    assert matches_digits(3.0000000001, "3") and not matches_digits(3.6, "3")


def test_claim_lines_parse_and_compare():
    text = ("# Header\n#   let tip = analyses[0].points.tip\n"
            "#   check: tip.x - 1 = -0.25\n"
            "#   check: variants[name=b].analyses[-1].v = 2 ~ 1e-9\n"
            "#   check: abs(analyses[0].points.tip.y) < 1e-12\n"
            "name: x\n#   check: not in the header = 1\n")
    lines = parse_claims(text)
    assert [line[0] for line in lines] == ["let", "check", "check", "check"]
    data = {"analyses": [{"points": {"tip": {"x": 0.7501, "y": 0.0}}}],
            "variants": [{"name": "a", "analyses": [{"v": 0}]},
                         {"name": "b", "analyses": [{"v": 5}, {"v": 2.0}]}]}
    lets = {"tip": evaluate(lines[0][3], data)}
    values = [evaluate(c.expr, data, lets) for _, _, c in lines[1:]]
    assert values == pytest.approx([-0.2499, 2.0, 0.0])
    assert [check(c, v) for (_, _, c), v in zip(lines[1:], values)] == [None, None, None]
    assert "the run gives" in check(Claim(1, "x", "=", "-0.26"), -0.2499)


def test_a_malformed_claim_is_an_error_not_a_pass():
    with pytest.raises(ValueError, match="not 'check: EXPR = VALUE"):
        parse_claims("#   check: analyses[0].x == 1\n")
    with pytest.raises(NameError, match="unknown name '__import__'"):
        evaluate("__import__('os')", {"analyses": []})
    with pytest.raises(ValueError, match="not allowed"):
        evaluate("[analyses[0].x for _ in ()]", {"analyses": [{"x": 1}]})
    with pytest.raises(KeyError, match="no key 'nope'"):
        evaluate("analyses[0].nope", {"analyses": [{"x": 1}]})
