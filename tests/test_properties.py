"""Property-based claims over generated chains and loads (hypothesis)."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sc_casadi import (
    Chain,
    EquilibriumProblem,
    Flexure,
    Force,
    Link,
    Moment,
    Pin,
    Point,
    solve_equilibrium,
)
from sc_casadi.model.loads import load_values

SETTINGS = settings(max_examples=50, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
length = st.floats(0.05, 2.0)
stiffness = st.floats(0.1, 10.0)


@st.composite
def elements(draw, i):
    kind = draw(st.sampled_from(["sc", "sc", "discrete", "prbm", "link", "pin"]))
    name = f"e{i}"
    if kind == "sc":
        return Flexure(name, draw(length), draw(stiffness), n=draw(st.integers(1, 5)))
    if kind == "discrete":
        return Flexure(name, draw(length), draw(stiffness), model="discrete",
                       segments=draw(st.integers(1, 8)))
    if kind == "prbm":
        return Flexure(name, draw(length), draw(stiffness), model="prbm")
    if kind == "link":
        return Link(name, draw(length), draw(st.floats(-90, 90)))
    return Pin(name, stiffness=draw(stiffness), rest_angle_deg=draw(st.floats(-30, 30)))


@st.composite
def loaded_chains(draw, max_load=1.0):
    """A chain with at least one elastic joint, a tip point, and a force and a moment
    scaled to the chain's stiffness (``max_load`` ~ the joint rotation it can cause)."""
    count = draw(st.integers(1, 4))
    els = [draw(elements(i)) for i in range(count)]
    if not any(e.nq for e in els):
        els.append(Flexure(f"e{count}", draw(length), draw(stiffness)))
    chain = Chain(els, points={"tip": Point(els[-1].name, (draw(st.floats(-0.1, 0.1)), 0.0))})
    # The softest joint sets how far a load moves the tip.
    k = min(e.EI / e.length if isinstance(e, Flexure) else e.stiffness for e in chain.joints)
    ell = chain.characteristic_length()
    f = draw(st.tuples(st.floats(-1, 1), st.floats(-1, 1)))
    m = draw(st.floats(-1, 1))
    loads = [Force("tip", (max_load * k / ell * f[0], max_load * k / ell * f[1])),
             Moment(els[-1].name, max_load * k * m)]
    return chain, loads


def _energy(chain, loads, q):
    problem = EquilibriumProblem.of(chain, loads)
    return float(problem.potential(q, chain.parameters(), load_values(loads))[0])


@SETTINGS
@given(loaded_chains())
def test_every_converged_equilibrium_passes_independent_checks(case):
    chain, loads = case
    res = solve_equilibrium(chain, loads)
    if not res.converged:
        assert res.message and not res.stable  # a failure is always explained
        return
    problem = EquilibriumProblem.of(chain, loads)
    p, v = chain.parameters(), load_values(loads)
    # Stationarity, by central differences of the potential (not the solver's own gradient).
    h, q = 1e-6, res.q_vector
    for i in range(chain.nq):
        e = np.zeros(chain.nq)
        e[i] = h
        dv = (float(problem.potential(q + e, p, v)[0])
              - float(problem.potential(q - e, p, v)[0])) / (2 * h)
        assert abs(dv) < 1e-5 * chain.stiffness_scale()
    # Stability as reported agrees with the eigenvalues of the Hessian.
    w = np.linalg.eigvalsh(np.array(problem.hessian(q, p, v)))
    assert res.stable == bool(w[0] > -1e-9 * chain.stiffness_scale())
    assert all(math.isfinite(x) for pose in res.points.values()
               for x in (pose.x, pose.y, pose.angle))


@SETTINGS
@given(loaded_chains(max_load=1e-4))
def test_small_loads_give_proportionally_small_deflections(case):
    chain, loads = case
    unloaded = solve_equilibrium(chain, [])
    rest = unloaded.points["tip"]
    one = solve_equilibrium(chain, loads)
    two = solve_equilibrium(chain, loads, load_factor=2.0)
    assert one.converged and two.converged and one.stable
    d1 = np.array([one.points["tip"].x - rest.x, one.points["tip"].y - rest.y])
    d2 = np.array([two.points["tip"].x - rest.x, two.points["tip"].y - rest.y])
    assert np.linalg.norm(d1) < 1e-2 * chain.characteristic_length()
    # Linear response: twice the load, twice the deflection, up to the second-order terms and
    # the solver's absolute resolution (IPOPT converges the scaled gradient to 1e-12: ~1e-10
    # L here). The second-order part of a displacement is at most ~ length x rotation^2 (a
    # point offset L from a bent flexure's tip moves along the axis by L theta^2 / 3, even
    # where force and moment cancel most of the linear part), and d2 - 2 d1 is twice it.
    ell = chain.characteristic_length()
    turn = max(abs(f.angle - r.angle) for f, r in
               zip(one.frames.values(), unloaded.frames.values()))
    bound = 1e-3 * np.linalg.norm(d1) + 2 * ell * turn**2 + 1e-10 * ell
    assert np.allclose(d2, 2 * d1, atol=bound)


@SETTINGS
@given(loaded_chains(max_load=2.0), st.data())
def test_a_reported_minimisation_never_increases_the_energy(case, data):
    chain, loads = case
    q0 = np.array(data.draw(st.lists(st.floats(-1, 1), min_size=chain.nq, max_size=chain.nq)))
    initial = chain.split(q0 + chain.rest())
    res = solve_equilibrium(chain, loads, initial=initial)
    if res.converged:
        assert res.energy <= _energy(chain, loads, q0 + chain.rest()) + 1e-12 * abs(res.energy)
