"""A design on a long chain (the sparse formulation) with a free or soft pin: its equilibrium
rows are weighted by each coordinate's exact yardstick, so the design reaches its target and
is verified, where IPOPT failed (infeasible, or the iteration limit after minutes).

The cause (sc_casadi/analysis/design/driver.py, _start): the design divides each case's
equilibrium row i by the yardstick d_i of the problem's ``weights`` at the start. The sparse
problem's ``weights`` took the load's measure from its gradient alone. At an equilibrium a
free pin's load gradient vanishes (its load torque is balanced by nothing else), so the pin
fell to the floor: 4.5e-16 where its load is P L = 3.7 (a compressed column turned into
tension), 1e-300 on a straight column, and its row was weighted by 1e15 and more against
the flexures'. Now ``weights`` is the exact yardstick of the sparse verification (the load
Hessian's diagonal with the gradient, O(N)), equal to the nested formulation's.

References: the nested formulation's yardstick (an independent implementation: the symbolic
Hessian of the load potential in the joint coordinates); the closed form P L cos(theta) of a
free base pin under an axial tip force; the moment balance about a free base pin, M = P y_tip
(exact for the discrete model too: the pin carries no moment); the column turned into
tension, tip at -L; the exact elastica of a cantilever under a tip force, shot with scipy
(for a free pin that nothing loads, neutral at any angle: the design and the plain solver may
leave it at different angles, which is not another branch).

Inverse statics from zero loads: every load variable that starts at zero is read at its
yardstick for the weights, since at zero nothing reaches the pin.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Link,
    Moment,
    Pin,
    Point,
    Target,
    optimize_design,
    solve_equilibrium,
    solve_inverse,
)
from sc_casadi.analysis.design import driver as design_driver
from sc_casadi.model.loads import load_values
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.sparse import SparseEquilibriumProblem
from sc_casadi.solve.verify import NEUTRAL_EVENT

N, L, EI, P = 25, 1.0, 1.0, 1.0  # 25 elements after the pin: sparse (SPARSE_ABOVE = 24)


def long_chain(pin, at="base", n=2):
    """N flexures of n terms and ``pin`` at the base or in the middle, a tip point."""
    flexures = [Flexure(f"f{i}", length=L / N, EI=EI, n=n) for i in range(N)]
    if at == "base":
        elements = [pin, *flexures]
    else:
        elements = [*flexures[:N // 2], pin, *flexures[N // 2:]]
    return Chain(elements, points={"tip": Point(f"f{N - 1}")})


def yardsticks(chain, loads, q):
    """The equation weights' yardsticks of the sparse problem and of the nested one at q."""
    args = (q, chain.parameters(), load_values(loads), chain.stiffness_scale())
    sparse = problem_for(chain, loads)
    assert isinstance(sparse, SparseEquilibriumProblem)
    nested = problem_for(chain, loads, formulation="nested")
    return (np.asarray(sparse.weights(*args)[1], dtype=float).ravel(),
            np.array(nested.weights(*args)[1], dtype=float).ravel())


@pytest.mark.parametrize("pin, at, lever", [
    (Pin("free"), "base", L), (Pin("soft", stiffness=1e-6), "base", L),
    (Pin("free"), "middle", L - (N // 2) * L / N)])
def test_a_long_chains_equation_weights_measure_a_pin_on_a_straight_column_by_its_load(
        pin, at, lever):
    # straight in tension: every load gradient is zero, the pin's load all in its Hessian,
    # |d2 (-P l cos theta) / d theta2| = P l with l the lever from the pin to the tip
    chain, loads = long_chain(pin, at), [Force("tip", (P, 0.0))]
    sparse, nested = yardsticks(chain, loads, chain.rest())
    k = 0 if at == "base" else 2 * (N // 2)
    assert sparse[k] == pytest.approx(P * lever, rel=1e-9)
    np.testing.assert_allclose(sparse, nested, rtol=1e-9)


def test_a_long_chains_equation_weights_equal_the_nested_ones_at_a_bent_equilibrium():
    # a tip moment bends the chain on its free pin: the pin's load gradient vanishes at the
    # equilibrium (the gradient's measure alone gave it the floor, 1e-12 of the largest)
    chain = long_chain(Pin("free"))
    loads = [Force("tip", (P, 0.0)), Moment(f"f{N - 1}", 0.3)]
    res = solve_equilibrium(chain, loads)
    assert res.converged and res.stable
    sparse, nested = yardsticks(chain, loads, np.asarray(res.q_vector, dtype=float))
    np.testing.assert_allclose(sparse, nested, rtol=1e-9)
    assert sparse[0] > 0.5 * P * L  # of the order of the load's P L, not the floor


@pytest.mark.slow
def test_design_on_a_long_chain_with_a_free_pin_reaches_its_target_verified():
    # (about 7 s; on the old weights IPOPT ran 140 s to its iteration limit and the least
    # squares left the moment at 6e-260) the tip moment that lifts the tip of a straight
    # column in tension on a free base pin to y: the pin carries no moment, M = P y
    chain, y = long_chain(Pin("free")), 0.24
    loads = [Force("tip", (P, 0.0)), Moment(f"f{N - 1}", 0.0)]
    res = optimize_design(chain, loads, {"loads.1.value": (-1.0, 1.0)},
                          [Target.equal("points.tip.y", y)])
    assert res.converged and res.verified and res.status == "ok", res.message
    assert res.values["loads.1.value"] == pytest.approx(P * y, rel=1e-8)
    # the equilibrium at the design, solved again in the other (nested) formulation
    again = solve_equilibrium(chain, [Force("tip", (P, 0.0)),
                                      Moment(f"f{N - 1}", res.values["loads.1.value"])],
                              formulation="nested")
    assert again.converged and again.stable
    assert again.points["tip"].y == pytest.approx(y, rel=1e-8)
    np.testing.assert_allclose(res.resolved[0].q_vector, again.q_vector, atol=1e-8)


@pytest.mark.slow
def test_design_of_a_compressed_long_column_on_a_free_pin_turns_it_into_tension_verified():
    # (about 45 s, most of it the two plain solves of the compressed column; on the old
    # weights it failed as infeasible) 30 flexures at 1.5x Euler's clamped-free load on a
    # free base pin: the stable state is the column turned half a turn, straight, in
    # tension, its tip at -L whatever the EI
    n = 30
    els = [Pin("free")] + [Flexure(f"f{i}", length=L / n, EI=EI, n=3) for i in range(n)]
    chain = Chain(els, points={"tip": Point(f"f{n - 1}", (0.0, 0.0))})
    res = optimize_design(chain, [Force("tip", (-1.5 * math.pi ** 2 / 4, 0.0))],
                          {"elements.f0.EI": (0.5, 2.0, 1.0)},
                          [Target.equal("points.tip.x", -L)])
    assert res.converged and res.verified and res.status == "ok", res.message
    tip = res.resolved[0].points["tip"]
    np.testing.assert_allclose([tip.x, tip.y], [-L, 0.0], atol=1e-9 * L)
    assert abs(abs(float(res.resolved[0].q["free"][0])) - math.pi) < 1e-9


def shot_tip_y(force, ei0):
    """Tip height of the exact clamped cantilever (length L, the first L/N of bending
    stiffness ei0, the rest EI) under a vertical tip force: x' = cos t, y' = sin t,
    t' = m / EI(s), m' = -F cos t from the clamp, the root moment m(0) found by brentq so
    that the tip carries none."""
    def run(m0):
        z = [0.0, 0.0, 0.0, m0]
        for a, b, ei in ((0.0, L / N, ei0), (L / N, L, EI)):
            z = solve_ivp(lambda s, y, ei=ei: [math.cos(y[2]), math.sin(y[2]), y[3] / ei,
                                               -force * math.cos(y[2])],
                          (a, b), z, rtol=1e-12, atol=1e-14).y[:, -1]
        return z
    return run(brentq(lambda m: run(m)[3], 0.0, 1.5 * force * L, xtol=1e-15))[1]


@pytest.mark.slow
def test_design_on_a_long_chain_with_an_unloaded_free_pin_is_verified_not_another_branch():
    # (about 8 s; on the old branch test it failed: "loading from rest at the optimum
    # reaches another branch (coordinates differ by 0.00133 rad)", the unloaded pin's angle)
    # a free pin and a link after the tip that nothing loads: the pin is an equilibrium at
    # any angle, the design neutral; the base flexure's EI for a tip height
    flexures = [Flexure(f"f{i}", length=L / N, EI=EI, n=2) for i in range(N)]
    chain = Chain([*flexures, Pin("free"), Link("arm", 0.1)],
                  points={"tip": Point(f"f{N - 1}")})
    force, y = 0.1, 0.035
    res = optimize_design(chain, [Force("tip", (0.0, force))], {"elements.f0.EI": (0.5, 2.0)},
                          [Target.equal("points.tip.y", y)])
    assert res.converged and res.verified and res.status == "ok", res.message
    again = res.resolved[0]
    assert again.stable and NEUTRAL_EVENT in again.events
    assert shot_tip_y(force, res.values["elements.f0.EI"]) == pytest.approx(y, rel=1e-6)


def test_the_branch_test_forgives_an_unloaded_pins_angle_and_nothing_else():
    # the re-solved cantilever with an unloaded free pin and link after its tip is neutral;
    # the design's q turned at that pin costs no energy (gap 0), bent in the flexure it is
    # another equilibrium and the whole offset counts
    chain = Chain([Flexure("beam", length=L, EI=EI, n=4), Pin("free"), Link("arm", 0.1)],
                  points={"tip": Point("beam")})
    loads = [Force("tip", (0.0, 0.1))]
    again = solve_equilibrium(chain, loads)
    assert again.converged and again.stable and NEUTRAL_EVENT in again.events
    problem, p, lv = problem_for(chain, loads), chain.parameters(), load_values(loads)
    scale = chain.stiffness_scale()
    for at, expected in ((chain.nq - 1, 0.0), (0, 0.3)):
        q = np.asarray(again.q_vector, dtype=float).copy()
        q[at] += 0.3
        found = SimpleNamespace(energy=float(problem.potential(q, p, lv)[0]))
        gap = design_driver._branch_gap(problem, q, again, p, lv, scale, found)
        assert gap == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("flexures", [2, pytest.param(N, marks=pytest.mark.slow)])
def test_inverse_statics_on_a_free_pin_from_zero_loads_reaches_the_poses_verified(flexures):
    # (the long chain about 10 s) every load starts at zero, so at the start nothing reaches
    # the free pin: its row was weighted against the floor TINY (1e300) and IPOPT's
    # restoration failed (loads.1.value 5e-18); the rows are now weighed with each such
    # load at its yardstick. The poses are those of fx = 3, M = 0.6; the pin carries no
    # moment, so M = fx y at any answer
    els = [Flexure(f"f{i}", length=L / flexures, EI=EI, n=3) for i in range(flexures)]
    chain = Chain([Pin("free"), *els], points={"tip": Point(f"f{flexures - 1}")})
    goal = solve_equilibrium(chain, [Force("tip", (3.0, 0.0)),
                                     Moment(f"f{flexures - 1}", 0.6)]).points["tip"]
    res = solve_inverse(chain, [Force("tip", (0.0, 0.0)), Moment(f"f{flexures - 1}", 0.0)],
                        {"loads.0.fx": (0.0, 20.0, 0.0), "loads.1.value": (-1.0, 1.0, 0.0)},
                        {"points.tip.y": goal.y, "points.tip.x": goal.x})
    assert res.converged and res.verified and res.reachable, res.message
    fx, moment = res.values["loads.0.fx"], res.values["loads.1.value"]
    assert moment == pytest.approx(fx * goal.y, rel=1e-8)
    tip = res.resolved[0].points["tip"]
    assert tip.x == pytest.approx(goal.x, rel=1e-6) and tip.y == pytest.approx(goal.y, rel=1e-6)
