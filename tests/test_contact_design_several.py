"""Design with contact along flexures beyond one variable, one goal and one load case
(sc_casadi/analysis/design/contact.py: a bounded Levenberg-Marquardt iteration over verified
contact solves), against independent references: the exact strip on the arc
(sc_casadi/reference/mandrel.py) and the small-deflection closed form s* = L - EI/(F R)."""

import math

import pytest

from sc_casadi import Chain, Flexure, Force, Point, Target, optimize_design
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact
from sc_casadi.reference.mandrel import solve_mandrel


def make(ei=1.0, length=1.0):
    return Chain([Flexure("beam", length=length, EI=ei, n=6)], points={"tip": Point("beam")})


def mandrel(radius):
    return {"mandrel": StripContact("beam", Circle((0.0, -radius), radius))}


def solved_to(res, k):
    """What the design's row ``k`` may miss the exact answer by: the hundredth of its allowed
    change it is solved to, plus its own truncation estimate (n against n + 2)."""
    row = res.accuracy["targets"][k]
    return [0.01 * a + e for a, e in zip(row["allowed"], row["estimate"])]


def test_ei_and_tip_force_chosen_for_separation_and_resultant_give_the_exact_mandrels_both():
    # R = 2 L: the strip wraps about half its length (large deflection); s* fixes F/EI,
    # the resultant then F; both checked on the exact strip on the arc at the design
    s_star, resultant = 0.55, 1.2
    res = optimize_design(make(), [Force("tip", (0.0, -1.0))],
                          {"elements.beam.EI": (0.7, 1.5), "loads.0.fy": (-1.6, -0.8)},
                          [Target.equal("contacts.mandrel.separation", s_star),
                           Target.equal("contacts.mandrel.resultant", resultant)],
                          contacts=mandrel(2.0))
    assert res.solved and res.reachable and res.verified, res.message
    assert res.ipopt_status == "contact least squares"
    ei, force = res.values["elements.beam.EI"], -res.values["loads.0.fy"]
    exact = solve_mandrel(force, 1.0, ei, 2.0)
    assert abs(exact.s_star - s_star) <= solved_to(res, 0)[0]
    assert abs(math.hypot(*exact.resultant) - resultant) <= solved_to(res, 1)[0]
    # each goal is met to a hundredth of its allowed change at the design's n
    for t, row in zip(res.targets, res.accuracy["targets"]):
        assert abs(t.achieved[0] - t.target.value) <= 0.01 * row["allowed"][0]
    assert all(r.converged and r.stable for r in res.resolved)


@pytest.mark.slow
def test_ei_and_length_chosen_for_two_separations_at_two_tip_forces_match_the_closed_form():
    # two load cases (tip force 0.1 and 0.2) on a mandrel of radius 20 L: s*_k = L - EI/(F_k R)
    # is 0.5 and 0.75 at EI = L = 1 (small deflection)
    res = optimize_design(make(0.9, 1.05), [Force("tip", (0.0, -0.1))],
                          {"elements.beam.EI": (0.8, 1.2), "elements.beam.length": (0.9, 1.1)},
                          [Target.equal("contacts.mandrel.separation", 0.5, case=0),
                           Target.equal("cases.1.contacts.mandrel.separation", 0.75)],
                          cases=[1.0, 2.0], contacts=mandrel(20.0))
    assert res.verified, res.message
    ei, length = res.values["elements.beam.EI"], res.values["elements.beam.length"]
    # the closed form neglects the strip's turning (0.025 rad): agreement to 3e-4
    assert ei == pytest.approx(1.0, abs=3e-4) and length == pytest.approx(1.0, abs=3e-4)
    for k, (force, goal) in enumerate(((0.1, 0.5), (0.2, 0.75))):
        exact = solve_mandrel(force, length, ei, 20.0)
        assert abs(exact.s_star - goal) <= solved_to(res, k)[0]
        assert res.targets[k].cases == (k,)
    assert res.load_factors == (1.0, 2.0) and len(res.resolved) == 2


@pytest.mark.slow
def test_ei_and_length_chosen_for_wrap_angles_on_two_object_sizes_give_the_exact_wraps():
    # one mapping of contacts per case: mandrels of radius 20 L and 40 L under the same tip
    # force; wrap angles 0.025 and 0.01875 rad are s* = 0.5 and 0.75 at EI = L = 1
    goals = (0.025, 0.75 / 40.0)
    res = optimize_design(make(0.9, 1.05), [], {"elements.beam.EI": (0.8, 1.2),
                                                "elements.beam.length": (0.9, 1.1)},
                          [Target.equal("contacts.mandrel.wrap_angle", g, case=k)
                           for k, g in enumerate(goals)],
                          cases=[[Force("tip", (0.0, -0.1))]] * 2,
                          contacts=[mandrel(20.0), mandrel(40.0)])
    assert res.verified, res.message
    ei, length = res.values["elements.beam.EI"], res.values["elements.beam.length"]
    for k, (radius, goal) in enumerate(zip((20.0, 40.0), goals)):
        exact = solve_mandrel(0.1, length, ei, radius)
        assert abs(exact.s_star / radius - goal) <= solved_to(res, k)[0]


@pytest.mark.slow
def test_goals_no_design_within_the_bounds_meets_are_the_closest_unreachable_and_named():
    # s* = 0.5 at a force of 0.1 and 0.2 asks EI = L = 1 (above); with EI held in
    # [0.8, 0.9] the two cannot both be met: the closest design, with the misses named
    res = optimize_design(make(0.85, 1.0), [Force("tip", (0.0, -0.1))],
                          {"elements.beam.EI": (0.8, 0.9), "elements.beam.length": (0.9, 1.1)},
                          [Target.equal("contacts.mandrel.separation", 0.5, case=0),
                           Target.equal("contacts.mandrel.separation", 0.75, case=1)],
                          cases=[1.0, 2.0], contacts=mandrel(20.0))
    assert res.solved and not res.reachable and not res.verified
    assert "cannot all be met within the bounds" in res.message
    assert "a target is not met: cases.1.contacts.mandrel.separation" in res.message \
        or "a target is not met: cases.0.contacts.mandrel.separation" in res.message
    # held at its upper bound, where the misses are least
    assert res.values["elements.beam.EI"] == pytest.approx(0.9, abs=1e-9)


def test_a_strip_whose_length_is_a_design_variable_is_solved_at_that_length():
    # a layout's boundaries are arc lengths of the strip it was solved on: a neighbour's
    # layout must not start a strip of another length (it would answer for the old one)
    res = optimize_design(make(1.0, 1.05), [Force("tip", (0.0, -0.1))],
                          {"elements.beam.length": (0.9, 1.1)},
                          [Target.equal("contacts.mandrel.separation", 0.5)],
                          contacts=mandrel(20.0))
    assert res.verified, res.message
    length = res.values["elements.beam.length"]
    assert solve_mandrel(0.1, length, 1.0, 20.0).s_star == pytest.approx(0.5, abs=1e-5)
    assert length == pytest.approx(1.0, abs=3e-4)  # s* = L - EI/(F R)


@pytest.mark.slow
def test_a_tip_force_per_load_case_for_a_separation_per_case_gives_the_exact_mandrels():
    # cases.K.loads.I.fy sets one case's load only: each case's own force for its own s*
    goals = (0.5, 0.6)
    res = optimize_design(make(), [], {f"cases.{k}.loads.0.fy": (-1.6, -0.8) for k in (0, 1)},
                          [Target.equal("contacts.mandrel.separation", g, case=k)
                           for k, g in enumerate(goals)],
                          cases=[[Force("tip", (0.0, -1.0))]] * 2, contacts=mandrel(2.0))
    assert res.verified, res.message
    for k, goal in enumerate(goals):
        force = -res.values[f"cases.{k}.loads.0.fy"]
        assert res.loads[k][0].value[1] == -force
        exact = solve_mandrel(force, 1.0, 1.0, 2.0)
        assert abs(exact.s_star - goal) <= solved_to(res, k)[0]
