"""Contact of rigid links with surfaces (sc_casadi.model.contact_along.LinkContact through
solve_contact): a strip carrying a rigid pad link, the pad's end on a flat stop, its side on a
disc and on a polygon's vertex, each against the shooting reference
sc_casadi.reference.mandrel.solve_link_touch; the link's centre line never inside the body."""

import functools
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Link, Point
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle, HalfPlane, Polygon
from sc_casadi.model.contact_along import StripContact, surface_gap
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.mandrel import solve_link_touch
from sc_casadi.solve.contact import solve_contact

PAD = 0.5
FINGER = Chain([Flexure("beam", length=1.0, EI=1.0, n=6), Link("pad", length=PAD)],
               points={"tip": Point("pad"), "joint": Point("beam")})
LOAD = (0.0, -3.0)
# the free pad runs from (0.656, -0.669) heading -71.9 deg; OUT is its right normal
OUT = np.array([-0.951, -0.309])
MID = np.array([0.733, -0.907])  # the free pad's middle
APEX = MID - 0.05 * OUT  # 0.05 across the free pad: the pad presses on it
CASES = {
    "stop": (HalfPlane((0.0, -0.5), (0.0, 1.0)), ("end", (0.0, -0.5), (0.0, 1.0))),
    "disc": (Circle(tuple(MID + 0.25 * OUT), 0.3), ("side", tuple(MID + 0.25 * OUT), 0.3)),
    "vertex": (Polygon([tuple(APEX), tuple(APEX + 0.3 * OUT + 0.2 * OUT[::-1] * [1, -1]),
                        tuple(APEX + 0.3 * OUT - 0.2 * OUT[::-1] * [1, -1])]),
               ("side", tuple(APEX), 0.0, tuple(-OUT))),
}


@functools.cache
def pressed(case):
    surface, _ = CASES[case]
    return solve_contact(FINGER, [Force("tip", LOAD)], {"c": StripContact("pad", surface)})


def pad_segment(res, num=2001):
    joint, tip = res.points["joint"], res.points["tip"]
    t = np.linspace(0.0, 1.0, num)[:, None]
    return np.array([joint.x, joint.y]) + t * np.array([tip.x - joint.x, tip.y - joint.y])


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_link_pressed_on_a_body_matches_the_shooting_reference(case):
    surface, touch = CASES[case]
    res = pressed(case)
    entry = res.contacts["c"]
    assert res.converged and res.stable, res.message
    tip = res.points["tip"]
    ref = solve_link_touch(LOAD, PAD, touch,
                           guess=[-2.0, 0.3, tip.angle, res.points["joint"].x,
                                  res.points["joint"].y])
    (f,) = entry["forces"]
    assert entry["active"] and entry["regions"] == [{"from_s": f["s"], "to_s": f["s"]}]
    # n = 6 on a strip loaded at its end only: 1e-8 of its length
    assert f["s"] == pytest.approx(ref.s, abs=1e-7)
    assert np.allclose(entry["force"], ref.contact_force, rtol=1e-6, atol=1e-9)
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-7


@pytest.mark.parametrize("case", sorted(CASES))
def test_no_point_of_the_link_enters_the_body_and_the_body_only_pushes(case):
    surface, _ = CASES[case]
    res = pressed(case)
    gap = surface_gap(surface, pad_segment(res), Pose())
    assert float(np.min(gap)) >= -1e-9
    # the push points out of the body where it acts: away from the disc's centre, the
    # polygon's centroid, along the stop's normal
    inside = {"stop": lambda: None, "disc": lambda: np.array(surface.center),
              "vertex": lambda: np.mean(surface.vertices, axis=0)}[case]()
    joint = res.points["joint"]
    for f in res.contacts["c"]["forces"]:
        at = np.array([joint.x, joint.y]) + f["s"] * np.array(
            [math.cos(joint.angle), math.sin(joint.angle)])
        out = np.array([0.0, 1.0]) if inside is None else at - inside
        assert np.dot(f["force"], out) > 0.0


def test_a_link_clear_of_the_body_is_the_free_answer():
    far = Circle((3.0, 3.0), 0.5)
    res = solve_contact(FINGER, [Force("tip", LOAD)], {"c": StripContact("pad", far)})
    from sc_casadi import solve_equilibrium

    free = solve_equilibrium(FINGER, [Force("tip", LOAD)])
    assert not res.contacts["c"]["active"] and res.contacts["c"]["gap"] > 0.0
    a, b = res.points["tip"], free.points["tip"]
    assert math.hypot(a.x - b.x, a.y - b.y) < 1e-10


def test_a_link_may_touch_several_bodies_a_flexure_names_one():
    res = solve_contact(FINGER, [Force("tip", LOAD)],
                        {"stop": StripContact("pad", CASES["stop"][0]),
                         "far": StripContact("pad", Circle((3.0, 3.0), 0.5))})
    assert res.converged and res.contacts["stop"]["active"]
    assert not res.contacts["far"]["active"]
    chain = Chain([Link("arm", length=1.0)], points={"tip": Point("arm")})
    with pytest.raises(ModelError, match="frame 'hand'"):
        solve_contact(chain, [], {"c": StripContact("arm", Circle((0, 0), 1.0, "hand"))})
