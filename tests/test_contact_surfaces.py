"""More than one surface on one flexure (a SurfaceSet through solve_contact): a strip
pressed onto a mandrel whose tip rests on a flat stop, against the exact solution
sc_casadi.reference.mandrel.solve_mandrel_with_stop; each surface reported under its own
contact; the strip outside both everywhere."""

import functools
import math

import numpy as np
import pytest
import scipy.optimize

from sc_casadi import Chain, Flexure, Force, Link, Mechanism, Point
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle, HalfPlane, Polygon
from sc_casadi.model.contact_along import StripContact, surface_gap
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.mandrel import solve_corner, solve_mandrel, solve_mandrel_with_stop
from sc_casadi.solve.contact import solve_contact

BEAM = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
R = 0.8
MANDREL = Circle((0.0, -R), R)
# 0.05 L above where the tip of the strip on the mandrel alone comes to rest
STOP_Y = solve_mandrel(3.0, 1.0, 1.0, R).tip[1] + 0.05
STOP = HalfPlane((0.0, STOP_Y), (0.0, 1.0))


@functools.cache
def pressed():
    return solve_contact(BEAM, [Force("tip", (0.0, -3.0))],
                         {"mandrel": StripContact("beam", MANDREL),
                          "stop": StripContact("beam", STOP)})


@pytest.mark.slow
def test_a_strip_on_a_mandrel_with_its_tip_on_a_stop_matches_the_exact_solution():
    ref = solve_mandrel_with_stop((0.0, -3.0), (0.0, STOP_Y), (0.0, 1.0), R, guess=[0.3, 0.5])
    res = pressed()
    assert res.converged and res.stable and res.method == "split", res.message
    mandrel, stop = res.contacts["mandrel"], res.contacts["stop"]
    (region,) = mandrel["regions"]
    # n = 6: s* 1e-5 L off (as on the mandrel alone), the rest to 1e-9
    assert region["from_s"] == 0.0 and region["to_s"] == pytest.approx(ref.s_star, abs=3e-5)
    assert stop["regions"] == [{"from_s": 1.0, "to_s": 1.0}]
    assert np.allclose(stop["force"], ref.stop_force, rtol=1e-8, atol=1e-9)
    assert np.allclose(mandrel["force"], ref.mandrel_force, rtol=1e-4)
    assert mandrel["tension"][0] == pytest.approx(ref.tension, rel=1e-4)
    assert stop["tension"] == []
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-9
    # the whole strip outside both bodies, on dense samples
    _, xy, _, _ = res.strip("stop", 2000)
    assert float(np.min(surface_gap(MANDREL, xy, Pose())[1:])) >= -1e-9
    assert float(np.min(surface_gap(STOP, xy, Pose()))) >= -1e-9


APEX = (0.6, -0.2)
WEDGE = Polygon([APEX, (APEX[0] - 0.3, APEX[1] - 0.5), (APEX[0] + 0.3, APEX[1] - 0.5)])


def test_a_strip_on_a_corner_with_its_tip_on_a_stop_matches_the_exact_solution():
    # the stop 0.003 L above where the tip on the corner alone comes to rest: the tip rests
    # on it and the strip still presses the corner. Reference: the corner solution under the
    # tip force plus the stop's push N (0, 1), N the root of "the tip on the stop"
    stop_y = solve_corner((0.0, -3.0), APEX).tip[1] + 0.003
    n_stop = scipy.optimize.brentq(
        lambda n: solve_corner((0.0, -3.0 + n), APEX).tip[1] - stop_y, 0.0, 1.0, xtol=1e-15)
    ref = solve_corner((0.0, -3.0 + n_stop), APEX)
    res = solve_contact(BEAM, [Force("tip", (0.0, -3.0))],
                        {"wedge": StripContact("beam", WEDGE),
                         "stop": StripContact("beam", HalfPlane((0.0, stop_y), (0.0, 1.0)))})
    assert res.converged and res.stable, res.message
    wedge, stop = res.contacts["wedge"], res.contacts["stop"]
    (corner,) = wedge["regions"]
    assert corner["from_s"] == corner["to_s"] == pytest.approx(ref.s, abs=1e-8)
    assert np.allclose(wedge["force"], ref.contact_force, rtol=1e-8)
    assert stop["regions"] == [{"from_s": 1.0, "to_s": 1.0}]
    assert stop["force"][1] == pytest.approx(n_stop, rel=1e-8) and abs(stop["force"][0]) < 1e-9
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-9
    _, xy, _, _ = res.strip("wedge", 2000)
    assert float(np.min(surface_gap(WEDGE, xy, Pose()))) >= -1e-9
    assert float(np.min(surface_gap(HalfPlane((0.0, stop_y), (0.0, 1.0)), xy, Pose()))) \
        >= -1e-9


def test_surfaces_on_one_flexure_are_fixed_in_one_frame():
    holder = Chain([Link("arm", length=0.1)])
    mech = Mechanism({"holder": holder, "strip": BEAM})
    with pytest.raises(ModelError, match="fixed in one frame"):
        solve_contact(mech, [], {"a": StripContact("beam", MANDREL),
                                 "b": StripContact("beam", Circle((0, 1.0), 0.5, "arm"))})
