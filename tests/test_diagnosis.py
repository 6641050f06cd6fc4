"""A failed solve reads as a failure (the load factor reached, the poses there, the likely
cause), and a unit slip or a strain beyond the model's range is warned about."""

import contextlib
import io
import json
import math
from pathlib import Path

import pytest

from sc_casadi.cli import main
from sc_casadi.scenario import load_scenario, parse_scenario, run_scenario
from sc_casadi.scenario.diagnosis import MAX_STRAIN, MIN_SLENDERNESS, section_warnings

ROOT = Path(__file__).resolve().parents[1]

FINGER = """name: finger-overload
model:
  base: {x: 0.0, y: 0.0, angle_deg: 90}
  chain:
    - flexure: {name: proximal, length: 0.012, EI: 1.0e-3, E: 2.0e9, c: 0.000425, n: 3}
    - link:    {name: proximal_link, length: 0.045}
    - flexure: {name: distal, length: 0.010, E: 2.0e9, width: 0.01, thickness: THICK, n: 3}
    - link:    {name: distal_link, length: 0.030}
  points:
    pad:   {frame: distal, at: [0.015, 0.005]}
    t0:    {frame: base, at: [-0.005, 0.005]}
    t1:    {frame: proximal, at: [0.0, 0.005]}
    t2:    {frame: proximal, at: [0.045, 0.005]}
    t3:    {frame: distal, at: [0.0, 0.005]}
    t4:    {frame: distal, at: [0.022, 0.005]}
loads:
  - tendon:  {tension: TENSION, route: [t0, t1, t2, t3, t4]}
analyses:
  - equilibrium: {}
  - buckling: {}
"""


@pytest.fixture(scope="module")
def overloaded(tmp_path_factory):
    """The finger pulled with a 10 kN tendon (the paper's finger takes 10 N)."""
    folder = tmp_path_factory.mktemp("overload")
    path = folder / "finger.yaml"
    path.write_text(FINGER.replace("THICK", "0.00085").replace("TENSION", "10000.0"))
    out = folder / "out"
    summary = io.StringIO()
    with contextlib.redirect_stdout(summary), contextlib.redirect_stderr(io.StringIO()):
        code = main(["run", str(path), "--out", str(out), "--no-plots"])
    return code, json.loads((out / "results.json").read_text()), summary.getvalue()


def test_a_stalled_solve_reports_the_load_factor_it_reached_not_the_one_asked(overloaded):
    code, data, _ = overloaded
    assert code == 1
    eq = data["analyses"][0]
    assert not eq["converged"]
    assert eq["requested_load_factor"] == 1.0
    # The load factor it stopped at is the one its message names, far below the load asked.
    assert 0 < eq["load_factor"] < 0.01
    assert f"stalled at load factor {eq['load_factor']:.6g}" in eq["message"]


def test_a_stalled_solve_names_the_buckling_load_it_stalled_past(overloaded):
    _, data, _ = overloaded
    eq, buckling = data["analyses"][0], data["analyses"][1]
    critical = buckling["critical_load_factor"]
    # The pattern buckles (about the unloaded finger) just below where the path stalled:
    # the likely cause, named with its value.
    assert buckling["converged"] and 0 < critical < eq["load_factor"] < 1.5 * critical
    assert f"first critical load factor is {critical:.3g}" in eq["likely_cause"]
    assert "likely cause: " in eq["message"]
    assert "buckling analysis" in eq["likely_cause"]


def test_the_summary_of_a_stalled_solve_says_it_is_not_an_equilibrium(overloaded):
    _, _, out = overloaded
    assert "[1] equilibrium: FAILED; energy" in out
    assert "stopped at load factor 0.0043" in out and "of 1 asked for" in out
    assert "not an equilibrium: the configuration where the solve stopped" in out
    assert "likely cause: the load pattern's first critical load factor is 0.0038" in out


def test_a_thickness_in_the_wrong_unit_is_warned_with_its_key_path(tmp_path, capsys):
    """thickness: 0.85 (meant as mm) on the 10 mm distal flexure: it runs (a very stiff
    flexure) and says so, in the summary and in results.json."""
    path = tmp_path / "slip.yaml"
    path.write_text(FINGER.replace("THICK", "0.85").replace("TENSION", "10.0"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-plots"]) == 0
    text = capsys.readouterr().out
    expected = ("model.chain[2].flexure.thickness = 0.85 is 85 times the flexure's length "
                "0.01: not a slender strip (length / thickness = 0.0118, the model needs "
                f"{MIN_SLENDERNESS:g} or more); a unit slip (mm written in m)?")
    assert f"warning: {expected}" in text
    assert json.loads((out / "results.json").read_text())["warnings"] == [expected]


def test_a_section_given_by_c_is_checked_as_thickness_2c():
    data = {"model": {"chain": [{"flexure": {"length": 0.01, "EI": 1.0, "c": 0.0015}}]}}
    (warning,) = section_warnings(data)
    assert "model.chain[0].flexure.c = 0.0015 (a thickness of 0.003)" in warning
    assert "length / thickness = 3.33" in warning and "shear" in warning
    assert section_warnings({"model": {"chain": [{"flexure": {"length": 0.01,
                                                              "c": 0.0009}}]}}) == []


def test_a_strain_beyond_the_models_range_is_warned():
    """A 50 x 10 x 3 mm steel strip bent by an end moment into a half circle: the
    curvature is M / EI = pi / L everywhere (the exact elastica), the strain
    c kappa = 0.0015 pi / 0.05 = 9.42 %, beyond the small-strain range."""
    EI = 200e9 * 0.01 * 0.003**3 / 12
    moment = EI * math.pi / 0.05
    text = f"""name: bent
model:
  chain: [{{flexure: {{name: strip, length: 0.05, E: 200.0e9, width: 0.01, thickness: 0.003}}}}]
loads: [{{moment: {{frame: strip, value: {moment!r}}}}}]
analyses: [{{equilibrium: {{}}}}]
"""
    results = run_scenario(parse_scenario(text)).results
    strain = 0.0015 * math.pi / 0.05
    assert strain > MAX_STRAIN
    assert results["analyses"][0]["flexures"]["strip"]["max_strain"] == pytest.approx(
        strain, rel=1e-9)
    (warning,) = results["warnings"]
    assert warning.startswith("analyses[0] (equilibrium): flexure 'strip' bends to a strain "
                              "of 9.42 % at load factor 1, beyond the small-strain range")
    # A tenth of that moment bends it to 0.94 %: nothing to warn about.
    quiet = run_scenario(parse_scenario(text.replace(repr(moment), repr(moment / 10))))
    assert "warnings" not in quiet.results


def test_no_shipped_scenario_has_a_section_that_is_not_slender():
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        sc = load_scenario(path)
        assert section_warnings(sc.data) == [], path.name
        for v in sc.variants:
            assert section_warnings(v.scenario.data) == [], (path.name, v.name)


def test_the_thresholds_the_docs_state_are_the_codes():
    from sc_casadi.scenario.results import LONG_LIST

    text = (ROOT / "docs" / "results-json.md").read_text()
    assert MIN_SLENDERNESS == 5 and "thickness below 5" in text
    assert MAX_STRAIN == 0.05 and "strain above 5 %" in text
    assert LONG_LIST == 100 and "more than 100 items" in text
