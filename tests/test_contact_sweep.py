"""A sweep with contact along a flexure, driven from the scenario file (a strip closing onto a
mandrel step by step): every step against the single contact solve from rest and against the
exact strip on the arc (sc_casadi/reference/mandrel.py), the contact region continuous along
the sweep, and the entry's contact path, summary and plot."""

import functools
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact
from sc_casadi.reference.mandrel import solve_mandrel
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.analyses import kind
from sc_casadi.scenario.results import validate_results
from sc_casadi.solve.contact import solve_contact

R, F = 0.8, 6.0  # the mandrel's radius over L; the largest tip force over EI / L^2
FACTORS = [0.1, 0.4, 0.7, 1.0]  # F = 0.6 (no contact: the strip bends less than the mandrel)
SCENARIO = f"""name: closing
model:
  chain:
    - flexure: {{name: strip, length: 1.0, EI: 1.0, n: 6}}
  points: {{tip: {{frame: strip}}}}
  contacts:
    - name: mandrel
      flexure: strip
      circle: {{center: [0, {-R}], radius: {R}}}
loads:
  - force: {{at: tip, value: [0.0, {-F}]}}
analyses:
  - sweep: {{load_factor: {{from: {FACTORS[0]}, to: {FACTORS[-1]}, num: {len(FACTORS)}}}}}
accuracy: {{estimate: false}}
"""


@functools.cache
def swept():
    sc = parse_scenario(SCENARIO)
    out = run_scenario(sc)
    return sc, out.results, out.results["analyses"][0]


@functools.cache
def alone(lam):
    """The single contact solve at load factor ``lam``, from rest (no neighbour)."""
    chain = Chain([Flexure("strip", length=1.0, EI=1.0, n=6)], points={"tip": Point("strip")})
    return solve_contact(chain, [Force("tip", (0.0, -F))],
                         {"mandrel": StripContact("strip", Circle((0.0, -R), R))},
                         load_factor=lam)


def test_each_step_of_a_closing_sweep_is_the_single_contact_solve_at_its_load():
    _, results, entry = swept()
    assert entry["converged"] and entry["load_factors"] == pytest.approx(FACTORS)
    assert entry["solve_path"]["method"] == "contact"
    for lam, case in zip(FACTORS, entry["cases"]):
        ref = alone(lam)
        assert case["converged"] and ref.converged, ref.message
        c, r = case["contacts"]["mandrel"], ref.contacts["mandrel"]
        assert c["active"] == r["active"]
        # region ends to the solver's BOUNDARY_TOL (1e-9 L) each
        assert [s for g in c["regions"] for s in (g["from_s"], g["to_s"])] == pytest.approx(
            [s for g in r["regions"] for s in (g["from_s"], g["to_s"])], abs=1e-8)
        assert c["force"] == pytest.approx(r["force"], rel=1e-6, abs=1e-9)
        tip = case["points"]["tip"]
        assert math.hypot(tip["x"] - ref.points["tip"].x, tip["y"] - ref.points["tip"].y) < 1e-9
    assert validate_results(results) is None


def test_each_step_of_a_closing_sweep_matches_the_exact_strip_on_the_arc():
    _, _, entry = swept()
    for lam, case in zip(FACTORS, entry["cases"]):
        exact = solve_mandrel(F * lam, 1.0, 1.0, R)
        c = case["contacts"]["mandrel"]
        tip = case["points"]["tip"]
        assert math.hypot(tip["x"] - exact.tip[0], tip["y"] - exact.tip[1]) < 1e-8
        if exact.s_star == 0.0:  # F L < EI / R: the strip curves less than the mandrel
            assert not c["active"] and not c["regions"] and c["force"] == [0.0, 0.0]
            continue
        (region,) = c["regions"]
        assert region["from_s"] == 0.0 and region["to_s"] == pytest.approx(exact.s_star,
                                                                            abs=1e-5)
        # the concentrated force at s* is the series' shear there: 2e-5 off at n = 6
        assert c["force"] == pytest.approx(exact.resultant, rel=1e-4)


def test_the_contact_region_grows_continuously_along_a_closing_sweep():
    # continuity: once it touches, one region from the clamp, its end moving with the
    # load as the exact s*(F) does (no jump from step to step: each step's change equals
    # the exact change), the resultant likewise
    _, _, entry = swept()
    path = entry["contact_path"]["mandrel"]
    assert path["load_factor"] == pytest.approx(FACTORS)
    exact = [solve_mandrel(F * lam, 1.0, 1.0, R) for lam in FACTORS]
    touching = [i for i, a in enumerate(path["active"]) if a]
    assert touching == list(range(touching[0], len(FACTORS))) and touching[0] == 1
    ends = [path["regions"][i][0][1] for i in touching]
    assert all(b > a for a, b in zip(ends, ends[1:]))
    for i, j in zip(touching, touching[1:]):
        step = path["regions"][j][0][1] - path["regions"][i][0][1]
        assert step == pytest.approx(exact[j].s_star - exact[i].s_star, abs=2e-5)
        dforce = path["magnitude"][j] - path["magnitude"][i]
        assert dforce == pytest.approx(math.hypot(*exact[j].resultant)
                                       - math.hypot(*exact[i].resultant), rel=1e-4)
    for i in touching:
        assert path["contact_length"][i] == pytest.approx(path["regions"][i][0][1])
        case = entry["cases"][i]["contacts"]["mandrel"]
        assert path["force"][i] == case["force"]


def test_the_summary_of_a_contact_sweep_tabulates_the_regions_and_resultants_per_step():
    _, _, entry = swept()
    lines = kind("sweep").summary_lines(entry, "m", "N")
    text = "\n".join(lines)
    assert "contact mandrel along the sweep:" in text and "contact solver" in text
    rows = [ln for ln in lines if ln.strip().startswith(("0.", "1 "))]
    assert len(rows) == len(FACTORS) and "open" in rows[0] and "touching" in rows[-1]
    assert f"0-{entry['contact_path']['mandrel']['regions'][-1][0][1]:.5g}" in rows[-1]


def test_the_plot_of_a_contact_sweep_draws_the_strips_the_regions_and_the_resultant():
    sc, _, entry = swept()
    (make,) = kind("sweep").plots(sc, entry, "closing")
    fig = make()
    ax1, ax2, ax3 = fig.axes[:3]
    assert ax1.get_xlabel() == "x [m]" and "displacement of tip" in ax2.get_xlabel()
    assert ax3.get_xlabel() == "load factor λ [-]"
    # one bar a touching step, from s = 0 to s*
    bars = [ln for ln in ax3.get_lines() if len(ln.get_xdata()) == 2]
    path = entry["contact_path"]["mandrel"]
    assert len(bars) == sum(path["active"])
    assert max(np.max(b.get_ydata()) for b in bars) == pytest.approx(path["regions"][-1][0][1])
    # the surface is drawn (a filled disc) and the resultant on the twin axis
    assert ax1.patches and any("resultant" in ln.get_label() for ln in fig.axes[-1].get_lines())


def test_a_sweep_with_contact_along_a_flexure_refuses_a_start_guess_at_its_key_path():
    from sc_casadi.errors import ScenarioError

    text = SCENARIO.replace("num: 4}", "num: 4}, initial: {strip: [0.1]}")
    with pytest.raises(ScenarioError, match=r"analyses\[0\]\.sweep\.initial.*no initial"):
        parse_scenario(text)
