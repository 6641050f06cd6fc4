"""The paper's validation claims (section III.B) and convergence, against the exact elastica."""

import math

import numpy as np
import pytest

from sc_casadi import Force, solve_equilibrium
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.studies import (
    cantilever,
    compare_tip_case,
    paper_tip_load,
    tip_error_study,
)

THETAS = [20, 35, 50, 65, 80, 95, 105]


@pytest.fixture(scope="module")
def references():
    return {(c, t): paper_tip_load(c, t) for c in "ABC" for t in THETAS}


@pytest.mark.parametrize("case", ["A", "B", "C"])
def test_three_parameter_model_within_one_percent_and_one_degree_on_every_case(case, references):
    for theta in THETAS:
        c = compare_tip_case(case, theta, n=3, reference=references[case, theta])
        assert c.converged and c.stable
        assert c.position_error < 0.01, (theta, c.position_error)
        # "about 1 deg": the worst case (C at theta = 20 deg) is 1.05 deg.
        assert c.angle_error_deg < 1.1, (theta, c.angle_error_deg)


def test_case_a_is_an_arc_that_every_model_reproduces_exactly(references):
    for n in (1, 2, 3):
        c = compare_tip_case("A", 50, n=n, reference=references["A", 50])
        assert c.position_error < 1e-10 and c.angle_error_deg < 1e-8


@pytest.mark.parametrize("case", ["B", "C"])
def test_two_parameter_model_is_clearly_worse_on_cases_b_and_c(case, references):
    worst = {n: max(compare_tip_case(case, t, n=n, reference=references[case, t]).position_error
                    for t in THETAS) for n in (2, 3)}
    assert worst[2] > 3 * worst[3]
    assert worst[2] > 0.01  # the 2-parameter model leaves the paper's 1 % band


def test_paper_loads_really_hold_the_tip_at_ninety_degrees(references):
    for (case, _theta), ref in references.items():
        assert ref.tip_angle == pytest.approx(math.pi / 2, abs=1e-10)
        if case == "C":
            assert ref.moment == pytest.approx(-math.pi / 2)


def test_tip_error_falls_exponentially_with_n_on_a_large_transverse_load():
    """P L^2/EI = 5 transverse: n = 6 is far below 1e-4 L, and every added term helps."""
    study = tip_error_study(force=(0.0, 5.0), ns=range(1, 9))
    errors = dict(study["sc"])
    assert errors[6] < 1e-6
    assert errors[8] < 1e-9
    ns = sorted(errors)
    assert all(errors[b] < errors[a] for a, b in zip(ns, ns[1:]))
    # Spectral convergence: the error falls by more than 5x per term on average.
    rate = (math.log(errors[1]) - math.log(errors[8])) / 7
    assert rate > math.log(5)


def test_discrete_model_converges_to_the_elastica_as_one_over_n_squared():
    study = tip_error_study(force=(0.0, 5.0), ns=(), segments=(16, 32, 64, 128))
    n, e = np.array(study["discrete"]).T
    slope = np.polyfit(np.log(n), np.log(e), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.05)


def test_prbm_is_within_one_percent_of_length_for_transverse_tip_forces():
    """Howell's 1R model (gamma = 0.85, K_theta = 2.65, c_theta = 1.24) against the elastica,
    PL^2/EI from 0.25 to 3: the averaged K_theta makes it ~4 % too stiff at small loads, so
    the tip sits within 1 % of L and 1.5 deg, not closer."""
    for P in (0.25, 0.5, 1.0, 2.0, 3.0):
        ref = solve_elastica((0.0, P))
        tip = solve_equilibrium(cantilever(model="prbm"), [Force("tip", (0.0, P))]).points["tip"]
        assert math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y) < 0.01
        assert abs(tip.angle - ref.tip_angle) < math.radians(1.5)


def test_default_load_stepping_reaches_the_same_case_b_shape_where_it_is_the_natural_branch(
        references):
    """For theta < 90 deg loading from rest reaches the compared (90 deg tip) configuration."""
    ref = references["B", 50]
    res = solve_equilibrium(cantilever(n=3), [Force("tip", ref.force)])
    assert res.points["tip"].angle_deg == pytest.approx(90.0, abs=0.1)
