"""Every contact evaluation of a design (and of a sweep) is the equilibrium of its own geometry
(sc_casadi/solve/contact.py, started from a neighbouring answer; the design's root find and
least squares in sc_casadi/analysis/design/contact.py start each evaluation from the last).

The bug these tests hold fixed: started from the answer at another thickness, stiffness or
load, the contact solve kept the neighbour's contact region (or point contact) where the
strip at its own geometry no longer touches, and called it converged: the finger of
scenarios/finger-shaped-to-wrap.yaml with its thickness bounded by 0.002 m reported the
lower bound's 47.0161 degree wrap at the upper bound, where the strip does not touch the
cylinder at all, and the design called its bounds not bracketing. Each evaluation here is
held to a fresh solve from rest at the same geometry and to an independent answer: the exact
tendon finger or strip on the mandrel (scipy shooting, sc_casadi/reference/tendon_wrap.py and
mandrel.py), and, where the strip no longer touches, the free cantilever (the exact
elastica, or the equilibrium without the surface).

Planar only: contacts along flexures are planar (the spatial schema refuses them), so no
spatial path serves these evaluations."""

import math
import re

import pytest
from scipy.optimize import brentq

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Point,
    Target,
    Tendon,
    optimize_design,
    solve_equilibrium,
)
from sc_casadi.analysis.design.contact import contact_value
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.mandrel import solve_mandrel
from sc_casadi.reference.tendon_wrap import solve_tendon_wrap
from sc_casadi.solve.contact import solve_contact, sweep_contact

# the finger of scenarios/finger-shaped-to-wrap.yaml (SI): a PEEK strip 0.06 m long, 0.01 m
# wide, its cable (1.2 N) tied 0.0004 m off its tip on the object's side, running to the pulley
LENGTH, E, WIDTH, RADIUS = 0.06, 3.6e9, 0.01, 0.048
TENSION, OFFSET, PULLEY = 1.2, 0.0004, (0.072, -0.12)
OBJECT = {"object": StripContact("finger", Circle((0.0, -RADIUS), RADIUS))}
WRAP = "contacts.object.wrap_angle_deg"
THICKNESS = "model.chain[0].flexure.thickness"


def finger(t):
    return Chain([Flexure.from_section("finger", LENGTH, E, WIDTH, t, n=6)],
                 points={"pulley": Point("base", PULLEY), "tab": Point("finger", (0.0, -OFFSET)),
                         "tip": Point("finger")})


def cable():
    return [Tendon(TENSION, ("pulley", "tab"))]


def exact_finger(t):
    return solve_tendon_wrap(TENSION, offset=OFFSET, anchor=PULLEY, radius=RADIUS, length=LENGTH,
                             EI=E * WIDTH * t ** 3 / 12)


def separation(res, name):
    return max((r["to_s"] for r in res.contacts[name]["regions"]), default=0.0)


def assert_same_answer(res, fresh, name, length):
    """``res`` is the fresh solve's answer: the same contact pattern, region ends to 1e-7 of
    the length, the tip to 1e-9 of it."""
    assert res.converged and res.stable, res.message
    assert fresh.converged and fresh.stable, fresh.message
    got, want = res.contacts[name]["regions"], fresh.contacts[name]["regions"]
    assert len(got) == len(want), (got, want)
    for a, b in zip(got, want):
        assert abs(a["from_s"] - b["from_s"]) <= 1e-7 * length
        assert abs(a["to_s"] - b["to_s"]) <= 1e-7 * length
    p, q = res.points["tip"], fresh.points["tip"]
    assert math.hypot(p.x - q.x, p.y - q.y) <= 1e-9 * length


def test_the_finger_started_from_another_thickness_is_the_fresh_and_exact_finger_at_its_own():
    # across the thickness where the cable stops pressing the strip onto the cylinder
    # (about 0.001 m: 21 degrees at 0.0008, none at 0.0012) and back, each solve started
    # from the last one's answer, as the design's root find does
    last = None
    for t in (0.0005, 0.002, 0.0007, 0.0012, 0.0009):
        res = solve_contact(finger(t), cable(), OBJECT, start=last)
        fresh = solve_contact(finger(t), cable(), OBJECT)
        assert_same_answer(res, fresh, "object", LENGTH)
        ref = exact_finger(t)
        assert separation(res, "object") == pytest.approx(ref.s_star, abs=3e-5 * LENGTH)
        tip = res.points["tip"]
        assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) <= 1e-8 * LENGTH
        if ref.s_star == 0.0:
            # no contact: the finger without the cylinder
            free = solve_equilibrium(finger(t), cable())
            assert not res.contacts["object"]["active"]
            assert math.hypot(tip.x - free.points["tip"].x,
                              tip.y - free.points["tip"].y) <= 1e-10 * LENGTH
        last = res


def test_the_wrap_the_design_reports_at_each_bound_is_the_fresh_solves_and_the_exact_fingers():
    # a goal no thickness in [0.0005, 0.002] m reaches (the strip wraps 47 degrees at most):
    # the design says so and quotes the wrap at each bound, which must be the strip's own
    # there: 47.0161 degrees at 0.0005 m and none at 0.002 m (the old code quoted 47.0161 at
    # both, the lower bound's answer kept at the upper)
    res = optimize_design(finger(0.0008), cable(), {THICKNESS: (0.0005, 0.002)},
                          [Target.equal(WRAP, 60.0)], contacts=OBJECT)
    assert not res.solved and not res.verified
    m = re.search(r"is (\S+) at \S+ = 0\.0005 and (\S+) at 0\.002,", res.message)
    assert m, res.message
    for quoted, t in zip(m.groups(), (0.0005, 0.002)):
        fresh = solve_contact(finger(t), cable(), OBJECT)
        assert float(quoted) == pytest.approx(contact_value(fresh, WRAP), rel=1e-5, abs=1e-9)
        exact = math.degrees(exact_finger(t).s_star / RADIUS)
        assert float(quoted) == pytest.approx(exact, rel=1e-4, abs=1e-9)
    assert float(m.group(2)) == 0.0 and exact_finger(0.002).s_star == 0.0


@pytest.mark.slow
def test_the_finger_designed_with_bounds_past_where_contact_stops_is_the_exact_40_degree_finger():
    # the shipped design with its upper bound 0.002 m (no contact there): the bounds now
    # bracket the goal and the design finds the thickness the exact finger wraps 40 degrees
    # at (a scalar root find on the reference), verified
    res = optimize_design(finger(0.0008), cable(), {THICKNESS: (0.0005, 0.002)},
                          [Target.equal(WRAP, 40.0), Target.bound("flexures.finger.max_stress",
                                                                  upper=1e8)],
                          contacts=OBJECT)
    assert res.solved and res.verified, res.message
    want = brentq(lambda t: math.degrees(exact_finger(t).s_star / RADIUS) - 40.0,
                  0.00055, 0.00065, xtol=1e-12)
    assert res.values[THICKNESS] == pytest.approx(want, rel=1e-5)


def beam(ei, length=1.0):
    return Chain([Flexure("beam", length=length, EI=ei, n=6)], points={"tip": Point("beam")})


MANDREL = {"mandrel": StripContact("beam", Circle((0.0, -0.8), 0.8))}


@pytest.mark.parametrize(("scale", "stiffnesses"), [(1.0, (1.0, 5.0, 2.0, 1.0)),
                                                    (1e-3, (1.0, 5.0, 1.0)),
                                                    (1e3, (1.0, 5.0, 1.0))])
def test_a_strip_started_from_a_stiffness_it_wrapped_at_is_the_exact_strip_on_the_mandrel(
        scale, stiffnesses):
    # tip force 3 EI0/L^2, mandrel radius 0.8 L: EI = 1 lies on it to 0.4227 L; EI = 5 does
    # not touch it (F L < EI/R), the free cantilever's elastica; and back. The same strip
    # 1e-3 and 1e3 times as long (the force over the square): the same answer in L
    length, force, radius = scale, 3.0 / scale ** 2, 0.8 * scale
    mandrel = {"mandrel": StripContact("beam", Circle((0.0, -radius), radius))}
    last = None
    for ei in stiffnesses:
        loads = [Force("tip", (0.0, -force))]
        res = solve_contact(beam(ei, length), loads, mandrel, start=last)
        assert_same_answer(res, solve_contact(beam(ei, length), loads, mandrel), "mandrel",
                           length)
        ref = solve_mandrel(force, length, ei, radius)
        # s* to the n = 6 model's truncation (1.2e-5 L at EI = 2, where the wrap is short)
        assert separation(res, "mandrel") == pytest.approx(ref.s_star, abs=3e-5 * length)
        tip = res.points["tip"]
        assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) <= 1e-8 * length
        if ref.s_star == 0.0:
            free = solve_elastica((0.0, -force), length=length, EI=ei)
            assert math.hypot(tip.x - free.tip_x, tip.y - free.tip_y) <= 1e-8 * length
        last = res


def test_a_load_sweep_that_lifts_the_strip_off_the_mandrel_gives_the_exact_strip_each_step():
    # sweep_contact starts each step from the last: the tip force falls from 3 (wrapped to
    # 0.42 L) to 0.5 (free: the old code kept the region there, its tip 0.26 L off) and
    # rises again
    forces = (3.0, 0.5, 3.0)
    steps = sweep_contact(beam(1.0), [Force("tip", (0.0, -1.0))], MANDREL, forces)
    for f, res in zip(forces, steps):
        ref = solve_mandrel(f, 1.0, 1.0, 0.8)
        assert res.converged and res.stable, res.message
        assert separation(res, "mandrel") == pytest.approx(ref.s_star, abs=1e-5)
        tip = res.points["tip"]
        assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) <= 1e-8


def test_a_point_contact_started_from_a_load_it_touched_at_opens_where_the_strip_lifts_off():
    # the strip touches a cylinder below its middle at one section under a tip force 5
    # EI/L^2; started from that answer at a tip force 0.2 it does not touch (the old code
    # held the touch with a pull, its tip 0.15 L off the free cantilever's)
    cyl = {"cyl": StripContact("beam", Circle((0.45, -0.38), 0.3))}
    touched = solve_contact(beam(1.0), [Force("tip", (0.0, -5.0))], cyl)
    assert [r["from_s"] == r["to_s"] for r in touched.contacts["cyl"]["regions"]] == [True]
    for f in (0.2, 1.0):
        loads = [Force("tip", (0.0, -f))]
        res = solve_contact(beam(1.0), loads, cyl, start=touched)
        assert_same_answer(res, solve_contact(beam(1.0), loads, cyl), "cyl", 1.0)
        if f == 0.2:
            free = solve_elastica((0.0, -f), length=1.0, EI=1.0)
            tip = res.points["tip"]
            assert not res.contacts["cyl"]["active"]
            assert math.hypot(tip.x - free.tip_x, tip.y - free.tip_y) <= 1e-8
