"""Claims about chains and their equilibria, against closed forms and independent solutions."""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from sc_casadi import (
    Chain,
    EquilibriumProblem,
    Flexure,
    Force,
    Link,
    LoadError,
    ModelError,
    Moment,
    Pin,
    Point,
    Pose,
    Tendon,
    solve_equilibrium,
    sweep_equilibrium,
)
from sc_casadi.model.loads import load_values
from sc_casadi.reference.studies import cantilever
from sc_casadi.validation.paper import finger, finger_loads


@pytest.mark.parametrize("n", [2, 3, 5])
@pytest.mark.parametrize("P", [1e-4, 1e-3])
def test_small_transverse_tip_load_matches_linear_beam_theory(n, P):
    """delta = P L^3 / (3 EI), tip angle P L^2 / (2 EI), error O(P^3) (SC n >= 2 is exact in
    linear theory: the curvature P (L - s) / EI is linear)."""
    length, ei = 0.05, 2.0e-3
    res = solve_equilibrium(cantilever(n=n, length=length, EI=ei), [Force("tip", (0.0, P))])
    tip = res.points["tip"]
    delta = P * length**3 / (3 * ei)
    nondim = P * length**2 / ei
    assert tip.y == pytest.approx(delta, rel=nondim**2)
    assert tip.angle == pytest.approx(P * length**2 / (2 * ei), rel=nondim**2)


def test_pin_with_spring_balances_a_transverse_force():
    """k theta = F l cos(theta) for a rigid link on a torsional spring (closed form root)."""
    k, ell, force = 2.0, 0.3, 9.0
    chain = Chain([Pin("hinge", stiffness=k), Link("arm", length=ell)],
                  points={"end": Point("arm", (0.0, 0.0))})
    res = solve_equilibrium(chain, [Force("end", (0.0, force))])
    theta = brentq(lambda t: k * t - force * ell * math.cos(t), 0, math.pi / 2)
    assert res.converged and res.stable
    assert res.q["hinge"][0] == pytest.approx(theta, abs=1e-10)


def test_tendon_torque_is_tension_times_moment_arm():
    """A tendon from a base guide to the arm tip: k theta = -T dl/dtheta (independent root)."""
    k, ell, tension = 1.0, 0.2, 3.0
    anchor = np.array([0.0, 0.1])
    chain = Chain([Pin("hinge", stiffness=k), Link("arm", length=ell)],
                  points={"a": Point("base", tuple(anchor)), "b": Point("arm", (0.0, 0.0))})
    res = solve_equilibrium(chain, [Tendon(tension, ("a", "b"))])

    def length(t):
        return np.hypot(ell * math.cos(t) - anchor[0], ell * math.sin(t) - anchor[1])

    def balance(t, h=1e-6):
        return k * t + tension * (length(t + h) - length(t - h)) / (2 * h)

    assert res.q["hinge"][0] == pytest.approx(brentq(balance, 0.0, 1.5), abs=1e-8)


def test_base_pose_rotates_and_moves_the_whole_mechanism():
    base = Pose.from_deg(0.3, -0.2, 90.0)
    plain = solve_equilibrium(cantilever(), [Moment("beam", 1.0)])
    chain = Chain(cantilever().elements, cantilever().points, base=base)
    moved = solve_equilibrium(chain, [Moment("beam", 1.0)])
    p, m = plain.points["tip"], moved.points["tip"]
    assert (m.x, m.y) == pytest.approx((0.3 - p.y, -0.2 + p.x), abs=1e-12)
    assert m.angle_deg == pytest.approx(p.angle_deg + 90.0)


def test_results_do_not_depend_on_units():
    """SI (m, N) and the nondimensional form (L = 1, EI = 1) give the same shape."""
    length, ei, P = 0.025, 4.0e-4, 2.0
    si = solve_equilibrium(cantilever(length=length, EI=ei), [Force("tip", (-0.3 * P, P))])
    nd_load = P * length**2 / ei
    nd = solve_equilibrium(cantilever(), [Force("tip", (-0.3 * nd_load, nd_load))])
    assert np.allclose(si.q["beam"], nd.q["beam"], atol=1e-9)
    assert si.points["tip"].x / length == pytest.approx(nd.points["tip"].x, abs=1e-10)
    assert si.energy * length / ei == pytest.approx(nd.energy, rel=1e-9)


def test_gradient_and_hessian_agree_with_finite_differences():
    chain = finger()
    loads = finger_loads(pad_force=True)
    problem = EquilibriumProblem.of(chain, loads)
    p, lv = chain.parameters(), load_values(loads)
    rng = np.random.default_rng(0)
    q = rng.normal(scale=0.3, size=chain.nq)
    h = 1e-6
    grad = np.array(problem.gradient(q, p, lv)).ravel()
    hess = np.array(problem.hessian(q, p, lv))
    fd_grad, fd_hess = np.zeros_like(grad), np.zeros_like(hess)
    for i in range(chain.nq):
        e = np.zeros(chain.nq)
        e[i] = h
        fd_grad[i] = (float(problem.potential(q + e, p, lv)[0])
                      - float(problem.potential(q - e, p, lv)[0])) / (2 * h)
        fd_hess[:, i] = (np.array(problem.gradient(q + e, p, lv)).ravel()
                         - np.array(problem.gradient(q - e, p, lv)).ravel()) / (2 * h)
    assert np.allclose(grad, fd_grad, rtol=1e-6, atol=1e-9 * np.abs(grad).max())
    assert np.allclose(hess, fd_hess, rtol=1e-5, atol=1e-7 * np.abs(hess).max())
    assert np.allclose(hess, hess.T)


def test_point_jacobian_agrees_with_finite_differences():
    chain = finger()
    model = chain.model()
    jac = ca.Function("J", [model.q, model.p], [ca.jacobian(ca.vertcat(*model.points["pad"]),
                                                            model.q)])
    q, p = np.linspace(-0.4, 0.5, chain.nq), chain.parameters()
    h = 1e-6
    fd = np.column_stack([
        (np.array(model.kinematics(q + h * e, p)[1])[:, 0]
         - np.array(model.kinematics(q - h * e, p)[1])[:, 0]) / (2 * h)
        for e in np.eye(chain.nq)
    ])
    assert np.allclose(np.array(jac(q, p)), fd, atol=1e-9)


@pytest.mark.parametrize("pad_force", [False, True], ids=["tendon", "tendon+pad"])
def test_three_parameter_finger_agrees_with_sixteen_segment_model_within_paper_bounds(
        pad_force, finger_length):
    """Paper III.C: pad within 0.1 % of the finger's length and 0.1 deg of the 16-link model."""
    sc = solve_equilibrium(finger(n=3), finger_loads(pad_force))
    rl = solve_equilibrium(finger(model="discrete", segments=16), finger_loads(pad_force))
    assert sc.converged and sc.stable and rl.converged and rl.stable
    a, b = sc.points["pad"], rl.points["pad"]
    assert math.hypot(a.x - b.x, a.y - b.y) < 1e-3 * finger_length
    assert abs(a.angle_deg - b.angle_deg) < 0.1
    assert a.angle_deg > 120  # the tendon really curls the finger


def test_finger_converges_as_both_models_are_refined(finger_length):
    """SC-8 and the 128-segment model agree far more tightly than SC-3 and 16 segments."""
    sc = solve_equilibrium(finger(n=8), finger_loads(pad_force=True)).points["pad"]
    rl = solve_equilibrium(finger(model="discrete", segments=128),
                           finger_loads(pad_force=True)).points["pad"]
    assert math.hypot(sc.x - rl.x, sc.y - rl.y) < 1e-5 * finger_length * 10
    assert abs(sc.angle_deg - rl.angle_deg) < 2e-3


def test_one_compiled_solver_serves_every_load_value_and_geometry():
    a = cantilever(n=3, length=1.0)
    b = cantilever(n=3, length=0.02, EI=5e-4)
    assert EquilibriumProblem.of(a, [Force("tip", (0, 1))]) is \
        EquilibriumProblem.of(b, [Force("tip", (3, -2))])
    assert a.model() is b.model()


def test_sweep_follows_the_branch_and_starts_at_rest():
    sw = sweep_equilibrium(cantilever(), [Force("tip", (0.0, 2.0))], np.linspace(0, 1, 6))
    assert sw.converged and len(sw.cases) == 6
    ys = [c.points["tip"].y for c in sw.cases]
    assert ys[0] == 0.0 and all(b > a for a, b in zip(ys, ys[1:]))
    single = solve_equilibrium(cantilever(), [Force("tip", (0.0, 2.0))])
    assert ys[-1] == pytest.approx(single.points["tip"].y, abs=1e-10)


def test_compression_beyond_buckling_from_rest_ends_on_the_stable_bent_branch():
    res = solve_equilibrium(cantilever(n=4), [Force("tip", (-1.5 * math.pi**2 / 4, 0.0))])
    assert res.converged and res.stable
    assert abs(res.points["tip"].angle) > 0.5
    assert any("saddle" in e for e in res.events)


def test_an_iteration_limit_of_one_is_reported_as_failed_with_the_reason():
    res = solve_equilibrium(cantilever(), [Force("tip", (0.0, 5.0))], options={"max_iter": 1})
    assert not res.converged and not res.stable
    assert "stalled" in res.message or "did not converge" in res.message


def test_initial_guess_selects_another_stable_branch():
    """A follower-free fixed force: bending the other way is also stable at large load."""
    load = [Force("tip", (-8.0, 0.5))]
    default = solve_equilibrium(cantilever(n=4), load)
    other = solve_equilibrium(cantilever(n=4), load, initial={"beam": [-2.0, 0.0, 0.0, 0.0]})
    assert default.stable and other.stable
    assert default.points["tip"].y > 0 > other.points["tip"].y


@pytest.mark.parametrize("make, error, fragment", [
    (lambda: Chain([]), ModelError, "no elements"),
    (lambda: Chain([Link("a", 1.0), Link("a", 1.0)]), ModelError, "used twice"),
    (lambda: Chain([Link("base", 1.0)]), ModelError, "used twice"),
    (lambda: Chain([Link("a", 1.0)], points={"p": Point("nowhere")}), ModelError,
     "does not exist"),
    (lambda: Link("a", -1.0), ModelError, "length must be > 0"),
    (lambda: Pin("a", stiffness=-1.0), ModelError, "stiffness must be >= 0"),
    (lambda: Tendon(1.0, ("a",)), LoadError, "at least two points"),
    (lambda: Force("p", (1.0, math.inf)), LoadError, "finite"),
    (lambda: solve_equilibrium(cantilever(), [Force("nope", (0, 1))]), LoadError, "no such point"),
    (lambda: solve_equilibrium(cantilever(), [Moment("nope", 1.0)]), LoadError, "no such frame"),
    (lambda: solve_equilibrium(cantilever(), initial={"beam": [0.0]}), ModelError,
     "has 1 values"),
    (lambda: solve_equilibrium(cantilever(), initial={"arm": [0.0]}), ModelError, "no such joint"),
])
def test_meaningless_input_is_refused_before_any_solve(make, error, fragment):
    with pytest.raises(error, match=fragment):
        make()


def test_a_moment_on_the_fixed_base_is_refused():
    with pytest.raises(LoadError, match="fixed ground"):
        solve_equilibrium(cantilever(), [Moment("base", 1.0)])


def test_tendon_guides_that_coincide_at_rest_are_refused():
    chain = Chain([Pin("p", stiffness=1.0), Link("l", 1.0)],
                  points={"a": Point("base", (1.0, 0.0)), "b": Point("l", (0.0, 0.0))})
    with pytest.raises(LoadError, match="coincide in the unloaded mechanism"):
        solve_equilibrium(chain, [Tendon(1.0, ("a", "b"))])


@pytest.mark.slow  # 2000 minimum load steps (3.6 s)
def test_a_run_of_jumps_is_one_event_not_thousands():
    chain = Chain([Flexure("f", 1.0, 1.0, n=3), Pin("p", stiffness=1.0), Link("l", 1.0)],
                  points={"t": Point("l", (0.0, 0.0))})
    # IPOPT's adaptive stepping: every minimum step turns the frames by more than
    # MAX_STEP_MOTION, so it stops at the step limit, with the run of jumps as one note.
    res = solve_equilibrium(chain, [Moment("l", 1e3)], method="ipopt")
    assert not res.converged and "more than 2000 steps" in res.message
    assert len(res.events) <= 3 and "consecutive minimum load steps" in res.events[-1]


@pytest.mark.slow
def test_the_newton_path_follows_a_moment_winding_the_chain_to_its_linear_answer():
    """The same 1000 N m moment: U is quadratic and the moment's work linear in q, so the
    equilibrium is exactly q = M L / EI (the flexure's q_0) and M / k (the pin), 159 turns;
    the Newton kernel's increments are small enough to follow the winding continuously."""
    chain = Chain([Flexure("f", 1.0, 1.0, n=3), Pin("p", stiffness=1.0), Link("l", 1.0)],
                  points={"t": Point("l", (0.0, 0.0))})
    res = solve_equilibrium(chain, [Moment("l", 1e3)])
    assert res.converged and res.stable and res.solver.status == "Newton_Succeeded"
    assert res.q["f"] == pytest.approx([1e3, 0.0, 0.0], abs=1e-9)
    assert res.q["p"] == pytest.approx([1e3], rel=1e-12)
    assert not res.events  # no step jumped


def test_a_null_minimum_eigenvalue_says_why():
    entry = solve_equilibrium(Chain([Link("a", 1.0)]), []).as_dict()
    assert entry["min_eigenvalue"] is None
    assert entry["null_reasons"]["min_eigenvalue"] == "the chain has no joint coordinates"
