"""Every result number of README.md and of the site pages that took its prose over
(docs/theory.md, docs/getting-started.md: PAGES) matches what the project computes, to the
digits it quotes (docs/claims.md). (Performance figures are generated: docs/performance.md's
block is benchmarks/headline.py's, tests/test_benchmark_headlines.py.)

The sources: plots/summary.md (written by ``sc-casadi paper``; checked here against fast
computations, and regenerated in full by the slow test) and fast computations. A number in
the README's prose that is neither a claim below nor an input listed in INPUTS fails."""

import math
import re
from pathlib import Path

import pytest
from claims import NUMBER, finger_pad, matches_digits, matches_relative

from sc_casadi import Force, buckling_loads, solve_equilibrium
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.studies import cantilever

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
#: The README and the site pages its prose moved to; each claim below is found in one of them
#: and every number in their prose is a claim or an input.
PAGES = {name: (ROOT / name).read_text(encoding="utf-8")
         for name in ("README.md", "docs/theory.md", "docs/getting-started.md")}
SUMMARY = (ROOT / "plots" / "summary.md").read_text()
EULER = math.pi**2 / 4
PINNED_ROOT = 4.493409457909064  # the first root of tan x = x


# -- reading the files ------------------------------------------------------------------------

def prose(text=None):
    """The pages (README first) without code blocks, generated parts, math (notation, not
    results: ``$...$``, ``$$...$$``) and any "## Performance" section."""
    if text is None:
        return "\n\n".join(prose(page) for page in PAGES.values())
    text = re.sub(r"<!-- BEGIN GENERATED: ([a-z-]+).*?<!-- END GENERATED: \1 -->", "", text,
                  flags=re.S)
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"\$\$.*?\$\$", "", text, flags=re.S)
    text = re.sub(r"\$[^$\n]+\$", "", text)
    parts = re.split(r"(?m)^(## .*)$", text)
    out, skip = [], False
    for part in parts:
        if part.startswith("## "):
            skip = part.strip() == "## Performance"
        if not skip:
            out.append(part)
    return "".join(out)


def code_blocks(lang="python"):
    """The pages' code blocks, README first."""
    return [b for page in PAGES.values()
            for b in re.findall(rf"```{lang}\n(.*?)```", page, flags=re.S)]


def summary_rows(section):
    """The table rows (lists of cells, header and rule lines dropped) of a summary section."""
    body = SUMMARY.split(f"## {section}")[1].split("\n## ")[0]
    rows = []
    for line in body.splitlines():
        if line.startswith("|") and not line.startswith("| ---"):
            rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows[1:] if rows else rows  # without the header (the first table's)


def rows_where(section, **first):
    """Rows of ``section`` whose leading cells equal ``first``'s values, in order."""
    keys = list(first.values())
    return [r for r in summary_rows(section) if r[:len(keys)] == [str(k) for k in keys]]


def cell(section, *lead, col):
    (row,) = [r for r in summary_rows(section) if r[:len(lead)] == [str(k) for k in lead]]
    return float(row[col].replace("%", "").strip())


def tip(case, n, col):
    return cell("Tip deflection", case, n, col=col)


def finger_line(case):
    m = re.search(rf"^{re.escape(case)}: pad distance ({NUMBER}) um = ({NUMBER}) % of the "
                  rf"finger length, angle difference ({NUMBER}) deg\.$", SUMMARY, flags=re.M)
    return tuple(float(g) for g in m.groups())


def sc_error(n):
    body = SUMMARY.split("| SC n | error / L |")[1].split("| discrete N |")[0]
    return float(re.search(rf"^\| {n} \| ({NUMBER}) \|$", body, flags=re.M)[1])


def discrete_error(N):
    body = SUMMARY.split("| discrete N | error / L |")[1].split("\n## ")[0]
    return float(re.search(rf"^\| {N} \| ({NUMBER}) \|$", body, flags=re.M)[1])


def stage_rows():
    return [[float(c) for c in r] for r in summary_rows("Parallel-guiding stage")]


# -- the claims: (the README's phrase, a {} for each number, the values they state) ----------

def buckling_ratios(ns=range(2, 6)):
    """err(n) / err(n+1) / (n+1)^2 of the cantilever's critical load (fast)."""
    crit = {n: buckling_loads(cantilever(n=n), [Force("tip", (-1.0, 0.0))]).critical_load_factor
            for n in range(2, max(ns) + 2)}
    err = {n: crit[n] / EULER - 1 for n in crit}
    return [err[n] / err[n + 1] / (n + 1) ** 2 for n in ns]


CLAIMS = [
    # the opening list
    ("The 3-parameter model is within {} % of the flexure length",
     lambda: max(tip(c, 3, 2) for c in "ABC"), "<"),
    ("6 parameters within {} L under a large tip load", lambda: sc_error(6), "<"),
    # mechanisms
    ("clamped-pinned\n`{} pi^2 EI/L^2`", lambda: PINNED_ROOT**2 / math.pi**2, "="),
    ("to {} L up to F = 6 EI/L^2",
     lambda: max(max(abs(y - yr), abs(x - xr)) for _, y, x, yr, xr in stage_rows()), "<"),
    ("axial forces of +-{} EI/L^2", lambda: _stage_axial(), "="),
    # validation
    ("The 3-parameter model stays within {} % of L", lambda: max(tip(c, 3, 2) for c in "ABC"),
     "<"),
    ("(worst {} %)", lambda: max(tip(c, 3, 2) for c in "ABC"), "="),
    ("about {} deg (worst", lambda: max(tip(c, 3, 3) for c in "ABC"), "~"),
    ("(worst {} deg)", lambda: max(tip(c, 3, 3) for c in "ABC"), "="),
    ("the pad agrees within {} % of the finger's length",
     lambda: max(finger_line(c)[1] for c in ("tendon", "tendon + pad force")), "="),
    ("length and\n{} deg (the paper",
     lambda: max(finger_line(c)[2] for c in ("tendon", "tendon + pad force")), "="),
    ("n = 2 gives\n{} (+", lambda: cell("Buckling of the clamped-free", 2, col=1), "="),
    ("2.48596 (+{} %)", lambda: cell("Buckling of the clamped-free", 2, col=2), "="),
    ("n = 3 gives {} (+", lambda: cell("Buckling of the clamped-free", 3, col=1), "="),
    ("2.46774 (+{} %)", lambda: cell("Buckling of the clamped-free", 3, col=2), "="),
    ("divides the error\nby {} (n+1)^2 (n = 2)", lambda: buckling_ratios()[0], "="),
    ("to {} (n+1)^2 (n = 5)", lambda: buckling_ratios()[-1], "="),
    ("Euler's pi^2/4 = {} to rounding", lambda: EULER, "="),
    ("to rounding by n = 8", lambda: cell("Buckling of the clamped-free", 8, col=1), None),
    ("(n = 6: {} L", lambda: sc_error(6), "="),
    ("n = 8: {} L)", lambda: sc_error(8), "="),
    ("({} coordinates for 1e-6 L)",
     lambda: 256 * math.sqrt(discrete_error(256) / 1e-6), "~512"),
]


def _stage_axial():
    from claims import stage_elastica

    return stage_elastica(6.0).axial


def _phrase_regex(phrase):
    parts = [re.escape(p).replace(r"\ ", r"\s+").replace("\\\n", r"\s+")
             for p in phrase.split("{}")]
    return re.compile(f"({NUMBER})".join(p.replace("\n", r"\s+") for p in parts))


@pytest.mark.parametrize("phrase, source, kind", CLAIMS, ids=[c[0][:40] for c in CLAIMS])
def test_readme_number_matches_its_source(phrase, source, kind):
    m = _phrase_regex(phrase).search(prose())
    assert m, (f"neither README.md nor {list(PAGES)[1:]} says {phrase!r} any more: update "
               "the claim with the text")
    value = source()
    if kind is None:       # the phrase's number is an input; the source is checked below
        assert matches_digits(value, "2.4674011") and matches_digits(EULER, "2.4674011")
        return
    quoted = m[1]
    if kind == "<":
        assert value < float(quoted), (phrase, value)
    elif kind == "~":      # "about": within 5 % of the quoted value
        assert abs(value / float(quoted) - 1) < 0.05, (phrase, value)
    elif kind == "~512":   # 1/N^2 extrapolated from N = 256: 512 links reach 1e-6 to a digit
        assert quoted == "512"
        assert matches_digits(discrete_error(256) * (256 / 512) ** 2, "1e-6"), value
    else:
        assert matches_digits(value, quoted), (phrase, quoted, value)


# Numbers in the pages' prose that are inputs, names or settings, not results; each phrase
# must occur in one of them (a stale entry fails too).
INPUTS = [
    "(SE(2))", "3-parameter model", "figs. 6-7", "held at 90 deg", "1 %", "1 deg",
    "2-parameter model", "fig. 8", "SC-3 against 16", "the paper: 0.1 %, 0.1 deg",
    "**Buckling (paper IV).**", "P L^2/EI", "n = 2", "n = 3", "(n+1)^2", "(2k-1)^2 pi^2/4",
    "pi^2/4", "(P L^2/EI = 5)", "1/N^2", "1e-6 L", "n = 6", "n = 8", "(n = 2)", "(n = 5)",
    "`24 EI/L^3`", "pi^2 EI/L^2", "(SC-10, lines)", "F = 6 EI/L^2", "EI/L^2",
    "Exit status 0", "; 1: valid", "; 2: invalid", "model.chain[2].flexure.length",
    '[1.57, 0, 0]', "6 parameters", "`n + 2`",
    # performance, from benchmarks/results/summary.json (tests/test_benchmark_headlines.py)
    "100,000 equilibria per second", "1,000\n  flexures", "under 4 s", "under 0.2 ms",
    "SC-3 cantilever", "over 100 times faster per equilibrium",
    # the architecture: quadrature nodes (a setting) and its accuracy (tests/test_flexure.py)
    "24 + 4n nodes", "~1e-13 for bends of three turns",
    # getting started: the Python version, the plots' file names
    "Python 3.10", "`01-equilibrium.png`", "`01-equilibrium-2.png`", "`02-stiffness.png`",
    "`03-buckling.png`", "`04-sweep.png`",
    # the designed finger: its load (the scenario's input; its results are check: lines there)
    "the 10 N tendon",
    # the install: pyproject's requires-python (test_the_readme_states_the_python_it_needs),
    # and the measured size of a [cli] install and of the suite (facts of a machine, not
    # results of the model)
    "Python >= 3.10", "about 600 MB", "CasADi (280 MB)", "SciPy (140 MB", "some 2,800 tests",
]


def test_the_readme_states_the_python_it_needs():
    pyproject = (ROOT / "pyproject.toml").read_text()
    needed = re.search(r'requires-python = ">=([0-9.]+)"', pyproject)[1]
    assert f"Python >= {needed}" in (ROOT / "README.md").read_text()


def test_every_number_in_the_readme_prose_is_a_claim_or_an_input():
    text = prose()
    covered = []
    for phrase, _, _ in CLAIMS:
        covered += [m.span() for m in _phrase_regex(phrase).finditer(text)]
    for phrase in INPUTS:
        rx = re.compile(re.escape(phrase).replace("\\\n", r"\s+").replace(r"\ ", r"\s+"))
        spans = [m.span() for m in rx.finditer(text)]
        assert spans, f"INPUTS lists {phrase!r}, which none of {list(PAGES)} says"
        covered += spans
    loose = []
    for m in re.finditer(r"(?<![\w.])[0-9]+(?:,[0-9]{3})*(?:\.[0-9]+)?(?:e[-+]?[0-9]+)?(?![\w])",
                         text):
        if not any(a <= m.start() and m.end() <= b for a, b in covered):
            line = text[:m.start()].count("\n")
            loose.append(f"{m[0]!r} in: {text.splitlines()[line].strip()}")
    assert not loose, (f"numbers in {list(PAGES)} that no claim checks (add them to CLAIMS with "
                       "their source, or to INPUTS if they are not results):\n"
                       + "\n".join(loose))


def test_quadrature_claim_is_tested():
    text = (ROOT / "tests" / "test_flexure.py").read_text()
    assert "def test_tip_quadrature_is_converged_for_bends_of_three_turns" in text
    assert "to ~1e-13 for |phi| up to 6 pi" in text and "atol=2e-13" in text


# -- the README's code comments: printed values ----------------------------------------------

def _run_block(block):
    printed = []
    exec(compile(block, "README.md", "exec"), {"print": lambda *a: printed.append(a)})
    return printed


def test_printed_values_in_the_examples_match_their_comments():
    api = re.findall(r"```python\n(.*?)```", PAGES["README.md"], flags=re.S)[0]
    (mech,) = re.findall(r"```python\n(.*?)```", PAGES["docs/theory.md"], flags=re.S)
    pad, _, crit = _run_block(api)
    m = re.search(rf"# Pose\(x=({NUMBER}), y=({NUMBER}), angle=({NUMBER})\)", api)
    p = pad[0]
    assert all(matches_digits(v, q) for v, q in zip((p.x, p.y, p.angle), m.groups())), p
    m = re.search(rf"critical_load_factor\)  # ({NUMBER})\n", api)
    assert matches_digits(crit[0], m[1]), crit
    k, _ = _run_block(mech)
    m = re.search(rf"# ({NUMBER}) = 24 EI/L\^3", mech)
    assert matches_digits(k[0], m[1]) and matches_digits(24.0, m[1])


# -- plots/summary.md against fast computations -----------------------------------------------

def test_summary_buckling_table_is_the_computed_one():
    for row in summary_rows("Buckling of the clamped-free"):
        n, crit = int(row[0]), row[1]
        got = buckling_loads(cantilever(n=n), [Force("tip", (-1.0, 0.0))]).critical_load_factor
        assert matches_digits(got, crit), (n, got)
        assert matches_digits(100 * (got / EULER - 1), row[2].rstrip(" %")), n


def test_summary_finger_numbers_are_the_computed_ones():
    rows = summary_rows("Two-link finger")
    for case, pad_force in (("tendon", False), ("tendon + pad force", True)):
        sc3, d16 = finger_pad(None, pad_force), finger_pad(16, pad_force)
        for model, pad in (("SC-3", sc3), ("16-segment", d16)):
            (row,) = [r for r in rows if r[:2] == [case, model]]
            for got, quoted in zip((pad.x, pad.y, pad.angle_deg), row[2:]):
                assert matches_digits(got, quoted), (case, model, got, quoted)
        dist = math.hypot(sc3.x - d16.x, sc3.y - d16.y)
        um, pct, deg = (f"{v:g}" for v in finger_line(case))
        assert matches_digits(dist * 1e6, um) and matches_digits(100 * dist / 0.097, pct)
        assert matches_digits(abs(sc3.angle_deg - d16.angle_deg), deg)


def test_summary_tip_error_table_is_the_computed_one_for_sc():
    ref = solve_elastica((0.0, 5.0))
    for n in range(1, 9):
        t = solve_equilibrium(cantilever(n=n), [Force("tip", (0.0, 5.0))]).points["tip"]
        err = math.hypot(t.x - ref.tip_x, t.y - ref.tip_y)
        # error / L: relative, so at round-off level (n = 8: 4.4e-11) an order of magnitude
        assert matches_relative(err, f"{sc_error(n):.3e}"), (n, err)


def test_summary_stage_row_at_full_load_is_the_coupled_elastica():
    from claims import stage_elastica

    ref = stage_elastica(6.0)
    force, y, x, y_ref, x_ref = stage_rows()[-1]
    assert force == 6.0
    assert matches_digits(ref.y - 0.15, f"{y_ref:.7f}")
    assert matches_digits(1 - ref.x, f"{x_ref:.7f}")


# -- the whole of plots/ regenerated (slow) ---------------------------------------------------

@pytest.mark.slow
def test_committed_summary_is_what_the_paper_command_writes(tmp_path):
    from sc_casadi.validation.paper import main

    main(["--out", str(tmp_path)])
    for name in ("summary.md", "paper_table1_finger.md"):
        ours = (tmp_path / name).read_text().splitlines()
        committed = (ROOT / "plots" / name).read_text().splitlines()
        assert len(ours) == len(committed), name
        for a, b in zip(ours, committed):
            if a.startswith("First contact"):   # the smallest gap is round-off (~1e-14 m)
                a, b = (re.sub(r"smallest gap .*", "", s) for s in (a, b))
            assert same_line(a, b), f"{name}: regenerated {a!r}, committed {b!r}"


def same_line(ours, committed):
    """A regenerated summary line says what the committed one says: the same text and the
    same numbers, those at round-off level (below claims.ROUNDOFF: the tables' relative
    errors, error / L and the buckling loads' relative error) to their order of magnitude
    (docs/claims.md, "Round-off level")."""
    split = re.compile(rf"({NUMBER})")
    a, b = split.split(ours), split.split(committed)
    if len(a) != len(b):
        return False
    return all(x == y if i % 2 == 0 else (x == y or matches_relative(x, y))
               for i, (x, y) in enumerate(zip(a, b)))


@pytest.mark.parametrize(("ours", "committed", "same"), [
    ("| 8 | 4.436e-11 |", "| 8 | 4.435e-11 |", True),          # round-off: the order
    ("| 10 | 9.8696044 | -1.44e-15 |", "| 10 | 9.8696044 | -1.67e-15 |", True),
    ("| 8 | 5.0e-10 |", "| 8 | 4.435e-11 |", False),           # over a decade off
    ("| 7 | 2.777e-09 |", "| 7 | 2.776e-09 |", False),          # above round-off: digits
    ("| 7 | 9.8696045 |", "| 7 | 9.8696044 |", False),
])
def test_round_off_level_summary_numbers_are_compared_to_their_order_only(ours, committed,
                                                                          same):
    assert same_line(ours, committed) is same


@pytest.mark.parametrize(("line", "value", "holds"), [
    ("x ~= 4.435e-11", 4.4355e-11, True),
    ("x ~= 4.435e-11", -4.4355e-12, True),      # the sign of round-off is not claimed
    ("x ~= 4.435e-11", 3.9e-12, False),         # more than a decade below
    ("x ~= 1.67e-15", 0.0, True),               # below the noise floor: an upper bound
    ("x ~= 1.67e-15", 2e-14, False),
    ("x = 4.435e-11", 4.4362e-11, False),       # "=" still claims the digits
])
def test_order_of_magnitude_claim_holds_to_a_decade(line, value, holds):
    from claims import check, parse_claims

    (_, _, claim), = parse_claims(f"#   check: {line}\n")
    assert (check(claim, value) is None) is holds
