"""Long validation studies (``python -m pytest -m slow``; CI runs them too)."""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point, buckling_loads, solve_equilibrium
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.studies import cantilever, compare_tip_case, tip_error_study

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("case", ["B", "C"])
def test_three_parameter_model_within_paper_bounds_at_every_degree(case):
    """Paper III.B on a 1-degree grid, theta = 20..105 deg, against the exact elastica."""
    worst_pos, worst_ang = 0.0, 0.0
    for theta in range(20, 106):
        c = compare_tip_case(case, float(theta), n=3)
        assert c.converged and c.stable
        worst_pos, worst_ang = max(worst_pos, c.position_error), max(worst_ang,
                                                                     c.angle_error_deg)
    assert worst_pos < 0.01 and worst_ang < 1.1


def test_a_thousand_flexure_chain_reproduces_the_elastica_of_one_beam():
    N = 1000
    chain = Chain([Flexure(f"f{i}", length=1.0 / N, EI=1.0, n=3) for i in range(N)],
                  points={"tip": Point(f"f{N - 1}", (0.0, 0.0))})
    res = solve_equilibrium(chain, [Force("tip", (-1.0, 4.0))])
    ref = solve_elastica((-1.0, 4.0))
    assert res.converged and res.stable
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y) < 1e-9


def test_discrete_model_keeps_its_second_order_rate_to_512_segments():
    study = tip_error_study(force=(0.0, 5.0), ns=(), segments=(64, 128, 256, 512))
    n, e = np.array(study["discrete"]).T
    slopes = np.diff(np.log(e)) / np.diff(np.log(n))
    assert np.allclose(slopes, -2.0, atol=0.02)
    assert e[-1] < 1.2e-6


def test_buckling_load_approaches_euler_from_above_and_reaches_it_by_n_8():
    """A Rayleigh-Ritz model: every n gives an upper bound, decreasing with n, within 1e-12
    of pi^2/4 from n = 8 on (up to n = 14: no spurious root appears below it)."""
    euler, previous = math.pi**2 / 4, math.inf
    for n in range(2, 15):
        crit = buckling_loads(cantilever(n=n), [Force("tip", (-1.0, 0.0))]).critical_load_factor
        assert euler * (1 - 1e-13) <= crit <= previous * (1 + 1e-13)
        previous = crit
        if n >= 8:
            assert crit == pytest.approx(euler, rel=1e-12)
