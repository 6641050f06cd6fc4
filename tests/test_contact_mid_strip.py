"""A contact region inside the strip, free at both ends of it: a cantilever pressed over a
cylinder by a tip force beyond it lands on the cylinder at a, wraps it to b and leaves it,
against the exact solution sc_casadi.reference.mandrel.solve_mid_wrap."""

import functools
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact, surface_gap
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.mandrel import solve_mid_wrap
from sc_casadi.solve.contact import solve_contact

BEAM = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
CENTER, R, F = (0.45, -1.02), 1.0, 10.0  # the cylinder's top 0.02 L below the clamp's line
CYLINDER = Circle(CENTER, R)


@functools.cache
def wrapped():
    return solve_contact(BEAM, [Force("tip", (0.0, -F))], {"cyl": StripContact("beam", CYLINDER)})


@functools.cache
def exact():
    # started from round numbers near the answer (the wrap from 0.75 to 0.89 L)
    return solve_mid_wrap((0.0, -F), CENTER, R, guess=[-1.0, 2.3, 0.3, 0.75, 0.44])


# one solve of 11 s (the two region ends solved for in turn): the slow run
@pytest.mark.slow
def test_a_strip_pressed_over_a_cylinder_wraps_an_interior_region_as_the_exact_solution():
    res, ref = wrapped(), exact()
    assert res.converged and res.stable and res.method == "split", res.message
    entry = res.contacts["cyl"]
    (region,) = entry["regions"]
    assert 0.0 < ref.a < ref.b < 1.0
    # n = 6 per free piece: the landing point 1.1e-5 L off, the rest closer
    assert region["from_s"] == pytest.approx(ref.a, abs=3e-5)
    assert region["to_s"] == pytest.approx(ref.b, abs=1e-7)
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-9
    concentrated = sorted((f for f in entry["forces"] if f["kind"] == "concentrated"),
                          key=lambda f: f["s"])
    assert [f["s"] for f in concentrated] == [region["from_s"], region["to_s"]]
    assert np.allclose(concentrated[0]["force"], ref.landing_force, rtol=1e-4)
    assert np.allclose(concentrated[1]["force"], ref.leaving_force, rtol=1e-7)
    (pressure,) = {f["pressure"] for f in entry["forces"] if f["kind"] == "distributed"}
    assert pressure == pytest.approx(ref.pressure, rel=1e-7)
    assert entry["tension"][0] == pytest.approx(ref.tension, rel=1e-7)
    assert np.allclose(entry["force"], ref.resultant, rtol=1e-5)


@pytest.mark.slow
def test_the_interior_wrap_lies_on_the_cylinder_and_is_free_on_both_sides():
    res = wrapped()
    (region,) = res.contacts["cyl"]["regions"]
    s, xy, angle, kappa = res.strip("cyl", 2001)
    gap = surface_gap(CYLINDER, xy, Pose())
    on = (s >= region["from_s"]) & (s <= region["to_s"])
    assert np.max(np.abs(gap[on])) < 1e-12 and np.allclose(kappa[on], -1.0 / R)
    radial = xy[on] - np.array(CENTER)  # tangent to the circle: heading normal to the radius
    assert np.max(np.abs(np.cos(angle[on]) * radial[:, 0] + np.sin(angle[on]) * radial[:, 1])) \
        < 1e-12
    # off the region the strip is clear of the cylinder, nowhere inside it
    assert float(np.min(gap)) >= -1e-12
    assert float(np.min(gap[s < region["from_s"] - 0.05])) > 0.0
    assert float(np.min(gap[s > region["to_s"] + 0.05])) > 0.0
    for f in res.contacts["cyl"]["forces"]:
        at = xy[np.argmin(np.abs(s - f["s"]))]
        assert np.dot(f["force"], at - np.array(CENTER)) > 0.0
