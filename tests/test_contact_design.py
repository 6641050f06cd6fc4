"""Design with contact along a flexure (sc_casadi/analysis/contact_design.py): the stiffness
that lays a strip on a mandrel to a target separation point, against the small-deflection
closed form s* = L - EI/(F R) (so EI = (L - s*) F R) and the exact strip on the arc
(sc_casadi/reference/mandrel.py), verified at n and n + 2."""

import pytest
from scipy.optimize import brentq

from sc_casadi import Chain, Flexure, Force, Point
from sc_casadi.analysis.contact_design import contact_quantity, design_wrap
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact
from sc_casadi.reference.mandrel import solve_mandrel


def make(ei):
    return Chain([Flexure("beam", length=1.0, EI=ei, n=6)], points={"tip": Point("beam")})


def mandrel(radius):
    return {"mandrel": StripContact("beam", Circle((0.0, -radius), radius))}


def test_a_strip_designed_to_leave_a_large_mandrel_at_mid_length_has_the_closed_form_ei():
    # R = 20 L, F = 0.1 EI0/L^2: the strip turns 0.025 rad on the mandrel (small deflection)
    force, radius, s_star = 0.1, 20.0, 0.5
    d = design_wrap(make, [Force("tip", (0.0, -force))], mandrel(radius), "mandrel",
                    "separation", s_star, (0.9, 1.1), tolerance=1e-6)
    assert d.reachable and d.verified, d.message
    assert d.value == pytest.approx((1.0 - s_star) * force * radius, rel=1e-3)
    # the exact strip on the arc with the designed EI leaves the mandrel at the target
    assert solve_mandrel(force, 1.0, d.value, radius).s_star == pytest.approx(s_star, abs=1e-6)
    # solved to a hundredth of the tolerance, and the same with n + 2 terms
    assert abs(d.achieved - s_star) <= 1e-8 and abs(d.achieved_n2 - s_star) <= 1e-6
    assert contact_quantity(d.result, "mandrel", "separation") == d.achieved


@pytest.mark.slow
def test_a_strip_designed_to_wrap_a_mandrel_far_has_the_exact_solutions_ei():
    # large deflection: R = 0.8 L, F = 3; the EI that leaves it at s* = 0.6 L from the exact
    # solution by a scalar root find (scipy brentq on reference/mandrel.py)
    force, radius, s_star = 3.0, 0.8, 0.6
    exact = brentq(lambda ei: solve_mandrel(force, 1.0, ei, radius).s_star - s_star, 0.3, 2.0,
                   xtol=1e-13)
    d = design_wrap(make, [Force("tip", (0.0, -force))], mandrel(radius), "mandrel",
                    "separation", s_star, (0.5, 1.2))
    assert d.verified, d.message
    assert d.value == pytest.approx(exact, rel=1e-4)
    assert abs(d.achieved_n2 - s_star) < 1e-4  # the truncation: n + 2 moves s* by 5e-6 L


@pytest.mark.slow
def test_a_strip_designed_to_a_wrap_angle_turns_that_angle_on_the_mandrel():
    force, radius, angle = 3.0, 0.8, 0.5
    d = design_wrap(make, [Force("tip", (0.0, -force))], mandrel(radius), "mandrel",
                    "wrap_angle", angle, (0.5, 1.2))
    assert d.verified, d.message
    ref = solve_mandrel(force, 1.0, d.value, radius)
    assert ref.s_star / radius == pytest.approx(angle, abs=1e-5)


def test_a_wrap_the_bounds_do_not_bracket_is_unreachable_and_says_which_way():
    # EI from 0.9 to 1.1 at F = 0.1, R = 20: s* from 0.55 to 0.45; 0.9 is out of reach
    d = design_wrap(make, [Force("tip", (0.0, -0.1))], mandrel(20.0), "mandrel", "separation",
                    0.9, (0.9, 1.1))
    assert not d.reachable and not d.verified
    assert "do not bracket" in d.message and "widen the bounds" in d.message


def test_design_wrap_refuses_a_bad_quantity_contact_or_bounds():
    loads, contacts = [Force("tip", (0.0, -0.1))], mandrel(20.0)
    with pytest.raises(ModelError, match="quantity must be one of"):
        design_wrap(make, loads, contacts, "mandrel", "grip", 0.5, (0.9, 1.1))
    with pytest.raises(ModelError, match="no contact 'disc'"):
        design_wrap(make, loads, contacts, "disc", "separation", 0.5, (0.9, 1.1))
    with pytest.raises(ModelError, match="lower < upper"):
        design_wrap(make, loads, contacts, "mandrel", "separation", 0.5, (1.1, 0.9))
