"""A strip on a large mandrel (R = 5 to 50 L, a light wrap: the pressure T/R along it is
far below the force where it leaves): the contact region starts at the clamp, against the
exact solution of sc_casadi/reference/mandrel.py. Before, a short light wrap was taken for
a point contact (its stations press too little to count) and a longer one started at
0.018 L, a free piece lying on the surface in front of it."""

import math

import pytest

from sc_casadi import Chain, Flexure, Force, Point
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact
from sc_casadi.reference.mandrel import solve_mandrel
from sc_casadi.solve.contact import solve_contact

BEAM = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})


def check(radius, s_star):
    force = 1.0 / (radius * (1.0 - s_star))  # the small-deflection s* = L - EI / (F R)
    res = solve_contact(BEAM, [Force("tip", (0.0, -force))],
                        {"m": StripContact("beam", Circle((0.0, -radius), radius))})
    ref = solve_mandrel(force, 1.0, 1.0, radius)
    assert res.converged and res.method == "split", res.message
    (region,) = [r for r in res.contacts["m"]["regions"] if r["to_s"] > r["from_s"]]
    assert region["from_s"] == 0.0  # from the clamp
    assert abs(region["to_s"] - ref.s_star) < 1e-6
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-9
    assert res.penetration <= 1e-9


@pytest.mark.parametrize("radius, s_star", [(20.0, 0.2), (20.0, 0.5), (50.0, 0.8)])
def test_a_light_wrap_on_a_large_mandrel_starts_at_the_clamp(radius, s_star):
    check(radius, s_star)


@pytest.mark.slow
@pytest.mark.parametrize("radius, s_star", [(5.0, 0.2), (50.0, 0.2), (50.0, 0.5),
                                            (20.0, 0.8)])
def test_a_light_wrap_on_a_large_mandrel_starts_at_the_clamp_at_more_radii(radius, s_star):
    check(radius, s_star)
