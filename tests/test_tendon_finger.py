"""A tendon-driven finger strip closing on a cylinder (scenarios/tendon-finger-on-cylinder.yaml
in the Python API, nondimensional): the wrapped part against the cylinder's geometry, the
contact forces against the statics of the strip and the cable, the open finger against the
same finger solved without contact, and against the shooting reference
(sc_casadi/reference/tendon_wrap.py)."""

import functools
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Point, Tendon, solve_equilibrium
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact, surface_gap, surface_normal
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.tendon_wrap import solve_tendon_wrap
from sc_casadi.solve.contact import solve_contact

# the scenario's finger over its length L = 0.06 m: the cylinder R = 0.048 m, the tab on the
# strip's face (half its thickness, 0.0004 m, off the centre line), the pulley at
# (0.072, -0.12) m
R, OFFSET, ANCHOR = 0.8, 0.0004 / 0.06, (1.2, -2.0)
OBJECT = Circle((0.0, -R), R)
FINGER = Chain([Flexure("finger", length=1.0, EI=1.0, n=6)],
               points={"pulley": Point("base", ANCHOR), "tab": Point("finger", (0.0, -OFFSET)),
                       "tip": Point("finger")})


def cable(tension):
    return [Tendon(tension, ("pulley", "tab"))]


@functools.cache
def grasp(tension):
    return solve_contact(FINGER, cable(tension), {"object": StripContact("finger", OBJECT)})


def cable_pull(res, tension):
    """The cable's force on the tab, from the tab's and the pulley's positions."""
    tab = np.array([res.points["tab"].x, res.points["tab"].y])
    u = np.array(ANCHOR) - tab
    return tab, tension * u / np.linalg.norm(u)


@pytest.mark.parametrize("tension", [3.0, 30.0])
def test_tendon_finger_matches_the_shooting_reference_of_the_strip_wrapped_on_the_cylinder(
        tension):
    ref = solve_tendon_wrap(tension, OFFSET, ANCHOR, R)
    res = grasp(tension)
    entry = res.contacts["object"]
    assert res.converged and res.stable and res.method == "split", res.message
    (region,) = entry["regions"]
    assert region["from_s"] == 0.0 and region["to_s"] == pytest.approx(ref.s_star, abs=3e-5)
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-9
    assert np.allclose(entry["force"], ref.resultant, rtol=1e-4)
    assert entry["tension"][0] == pytest.approx(ref.tension, rel=1e-4)


@pytest.mark.parametrize("tension", [3.0, 30.0])
def test_the_wrapped_part_lies_on_the_cylinder_and_leaves_it_with_its_curvature(tension):
    # on [0, s*] every sampled section is on the circle (gap 0) heading along its tangent;
    # the free part starts with the cylinder's curvature -1/R (the moment is continuous)
    res = grasp(tension)
    s_star = res.contacts["object"]["regions"][0]["to_s"]
    s, xy, angle, kappa = res.strip("object", 2001)
    on = s <= s_star
    assert np.max(np.abs(surface_gap(OBJECT, xy[on], Pose()))) < 1e-12
    nu = surface_normal(OBJECT, xy[on], Pose())
    assert np.max(np.abs(np.cos(angle[on]) * nu[:, 0] + np.sin(angle[on]) * nu[:, 1])) < 1e-6
    assert np.allclose(kappa[on], -1.0 / R, rtol=1e-12)
    free = s > s_star
    leaving = kappa[free][0]
    # to the n = 6 series' truncation (the curvature at a piece's end is its least accurate
    # number: 1.2e-3 of 1/R off where the short free part turns hard at T = 30)
    assert leaving == pytest.approx(-1.0 / R, rel=2e-3)


@pytest.mark.parametrize("tension", [3.0, 30.0])
def test_the_cylinders_forces_and_the_cables_pull_balance_the_clamp_by_statics(tension):
    # the strip beyond the clamp: its clamp-side internal force is the axial tension along
    # the clamp's tangent (+x), its moment EI kappa(0) = -EI/R: the moments about the clamp
    # of every force on the strip (the cylinder's, the cable's at the tab) sum to it
    res = grasp(tension)
    entry = res.contacts["object"]
    tab, pull = cable_pull(res, tension)
    assert np.allclose(np.add(entry["force"], pull), [entry["tension"][0], 0.0],
                       rtol=1e-9, atol=1e-9 * tension)
    moment = float(tab[0] * pull[1] - tab[1] * pull[0])
    s, xy, _, _ = res.strip("object", 4001)
    for f in entry["forces"]:
        r = xy[np.argmin(np.abs(s - f["s"]))]
        moment += float(r[0] * f["force"][1] - r[1] * f["force"][0])
    # to the truncation of n = 6 (s* is 1.3e-5 L off at T = 3, 2.7e-7 L at T = 30)
    assert moment == pytest.approx(-1.0 / R, rel=1e-4 if tension == 3.0 else 1e-5)


@pytest.mark.parametrize("tension", [3.0, 30.0])
def test_the_finger_never_enters_the_cylinder_and_the_cylinder_never_pulls(tension):
    res = grasp(tension)
    s, xy, _, _ = res.strip("object", 4001)
    assert float(np.min(surface_gap(OBJECT, xy, Pose()))) >= -1e-12
    entry = res.contacts["object"]
    assert entry["tension"][0] > 0.0
    for f in entry["forces"]:
        assert f.get("pressure", 0.0) >= 0.0
        normal = surface_normal(OBJECT, xy[np.argmin(np.abs(s - f["s"]))], Pose())[0]
        assert np.dot(f["force"], normal) > 0.0
    # the cable, straight from the tab (on the strip's face) to the pulley, clears the
    # object (the circle less the half thickness)
    tab, _ = cable_pull(res, tension)
    line = tab + np.linspace(0.0, 1.0, 2001)[:, None] * (np.array(ANCHOR) - tab)
    body = Circle(OBJECT.center, R - OFFSET)
    assert float(np.min(surface_gap(body, line, Pose()))) >= -1e-12


def test_the_open_finger_is_the_finger_solved_without_the_cylinder():
    # T = 1: the free finger curls less than the cylinder (kappa(0) > -1/R), touches it at
    # the palm only, and its answer is the one without contact
    ref = solve_tendon_wrap(1.0, OFFSET, ANCHOR, R)
    assert ref.s_star == 0.0 and -1.0 / R < ref.base_curvature < 0.0
    res = grasp(1.0)
    free = solve_equilibrium(FINGER, cable(1.0))
    assert res.converged and free.converged
    assert not res.contacts["object"]["active"] and res.contacts["object"]["forces"] == []
    for name in ("tab", "tip"):
        a, b = res.points[name], free.points[name]
        assert math.hypot(a.x - b.x, a.y - b.y) < 1e-10 and abs(a.angle - b.angle) < 1e-10
    assert math.hypot(res.points["tip"].x - ref.tip[0], res.points["tip"].y - ref.tip[1]) < 1e-9
