"""Issue 12 item 1: every solve on the compiled Newton fast path where it applies, IPOPT as
the fallback, the same answers either way (the forced IPOPT path is the reference)."""

import math

import casadi as ca
import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Link,
    Moment,
    Pin,
    Point,
    buckling_loads,
    solve_equilibrium,
    sweep_equilibrium,
    tangent_stiffness,
)
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Contact, HalfPlane
from sc_casadi.model.mechanism import Mechanism
from sc_casadi.reference.studies import cantilever, parallel_stage
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.newton import (
    NEWTON_STATUS,
    OPTIMISE_AFTER,
    Kernel,
    newton_step,
    with_common_subexpressions,
)
from sc_casadi.validation.paper import finger, finger_loads

AGREE = 1e-10


def both(chain, loads, **kw):
    """The default (Newton first) and the forced IPOPT answer of one case."""
    return (solve_equilibrium(chain, loads, **kw),
            solve_equilibrium(chain, loads, method="ipopt", **kw))


def assert_same_answer(fast, slow, length=1.0, force=1.0):
    assert fast.converged and slow.converged, (fast.message, slow.message)
    assert fast.stable == slow.stable
    assert np.max(np.abs(fast.q_vector - slow.q_vector)) < AGREE
    for name, pose in slow.points.items():
        other = fast.points[name]
        assert abs(other.x - pose.x) < AGREE * length and abs(other.y - pose.y) < AGREE * length
        assert abs(other.angle - pose.angle) < AGREE
    assert abs(fast.energy - slow.energy) < AGREE * max(1.0, abs(slow.energy))
    for name, r in slow.reactions.items():
        assert np.max(np.abs(np.subtract(fast.reactions[name]["force"], r["force"]))) \
            < AGREE * force


def random_cases(rng, count, scale):
    return [scale * rng.uniform(-1.0, 1.0, 2) for _ in range(count)]


def test_newton_answers_the_sc3_cantilever_and_agrees_with_ipopt_within_1e_10_on_random_loads():
    rng = np.random.default_rng(1)
    chain = cantilever(n=3)
    methods = []
    for force in random_cases(rng, 12, 6.0):
        moment = float(rng.uniform(-1.0, 1.0))
        fast, slow = both(chain, [Force("tip", tuple(force)), Moment("beam", moment)])
        assert_same_answer(fast, slow)
        assert slow.solver.method == "ipopt"
        methods.append(fast.solver.method)
    assert methods.count("newton") == len(methods)


def test_the_sc3_cantilever_at_p_l2_over_ei_5_from_rest_is_answered_by_newton():
    fast, slow = both(cantilever(n=3), [Force("tip", (0.0, 5.0))])
    assert fast.solver.method == "newton" and fast.solver.status == NEWTON_STATUS
    assert fast.converged and fast.stable and fast.solver.relative_gradient_norm < 1e-12
    assert_same_answer(fast, slow)


def test_newton_answers_the_two_link_finger_and_agrees_with_ipopt_on_random_pad_forces():
    rng = np.random.default_rng(2)
    chain = finger()
    tendon = finger_loads(False)
    for pad in random_cases(rng, 6, 1.0):
        fast, slow = both(chain, [*tendon, Force("pad", tuple(pad))])
        assert fast.solver.method == "newton"
        assert_same_answer(fast, slow, length=0.1, force=10.0)


def test_a_welded_parallel_stage_goes_through_kkt_newton_with_the_same_reactions_as_ipopt():
    rng = np.random.default_rng(3)
    mech = parallel_stage(n=6)
    for force in random_cases(rng, 6, 4.0):
        fast, slow = both(mech, [Force("stage_mid", tuple(force))])
        assert fast.solver.method == "newton"
        assert_same_answer(fast, slow, force=max(1.0, float(np.max(np.abs(force)))))
        assert fast.reactions["stage"]["kind"] == slow.reactions["stage"]["kind"]


def test_a_free_pin_singular_at_rest_falls_back_to_ipopt_and_says_so():
    # A free pin carries nothing at rest: its Hessian is singular there, so Newton cannot
    # start and IPOPT answers (the compressed straight state is a saddle it leaves).
    chain = Chain([Flexure("f", length=1.0, EI=1e3), Pin("p"), Link("l", length=1.0)],
                  points={"tip": Point("l")})
    fast, slow = both(chain, [Force("tip", (-1e-3, 1e-4))])
    assert fast.solver.method == "ipopt"
    assert_same_answer(fast, slow)


@pytest.mark.parametrize("factor", [0.8, 1.3, 2.0])
def test_a_column_past_buckling_falls_back_where_newton_meets_the_saddle_and_agrees(factor):
    # Below the Euler load Newton answers; above it the straight state turns into a saddle
    # that Newton's Cholesky test refuses, and the IPOPT steps leave it along its mode.
    euler = math.pi ** 2 / 4
    loads = [Force("tip", (-factor * euler, 0.0))]
    fast, slow = both(cantilever(n=4), loads)
    assert fast.solver.method == ("newton" if factor < 1 else "ipopt")
    assert_same_answer(fast, slow)
    assert fast.events == slow.events


def test_random_load_cases_agree_including_the_ones_that_fall_back():
    rng = np.random.default_rng(4)
    chain = cantilever(n=4)
    seen = set()
    for i in range(8):
        axial = float(rng.uniform(-3.0, 0.5)) * math.pi ** 2 / 4
        lateral = float(rng.uniform(-0.05, 0.05)) if i % 2 else 0.0  # pure: a bifurcation
        fast, slow = both(chain, [Force("tip", (axial, lateral))])
        assert_same_answer(fast, slow)
        seen.add(fast.solver.method)
    assert seen == {"newton", "ipopt"}


def test_a_contact_stays_on_ipopt():
    beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=4)], points={"tip": Point("beam")})
    mech = Mechanism({"c": beam}, constraints={
        "floor": Contact("tip", HalfPlane((0.0, -1e-3), (0.0, 1.0)))})
    assert problem_for(mech, [Force("tip", (0.0, -0.01))]).newton is None
    res = solve_equilibrium(mech, [Force("tip", (0.0, -0.01))])
    assert res.converged and res.solver.method == "ipopt"


def test_a_closure_only_mechanism_has_a_kkt_newton_path_and_a_long_chain_none():
    assert problem_for(parallel_stage(), [Force("stage_mid", (0.0, 1.0))]).newton is not None
    long = Chain([Flexure(f"f{i}", length=0.1, EI=1.0) for i in range(30)],
                 points={"tip": Point("f29")})
    res = solve_equilibrium(long, [Force("tip", (0.0, 1.0))])
    assert res.converged and res.solver.method == "ipopt"  # sparse: IPOPT's banded KKT


def test_sweeps_follow_the_branch_by_newton_and_agree_with_ipopt():
    chain = cantilever(n=3)
    loads = [Force("tip", (0.0, 1.0))]
    factors = np.linspace(0.0, 8.0, 9)
    fast = sweep_equilibrium(chain, loads, factors)
    slow = sweep_equilibrium(chain, loads, factors, method="ipopt")
    assert {c.solver.method for c in fast.cases} == {"newton"}
    for a, b in zip(fast.cases, slow.cases):
        assert_same_answer(a, b)


def test_the_stiffness_of_a_newton_answer_equals_that_of_the_ipopt_answer():
    fast, slow = both(cantilever(n=3), [Force("tip", (1.0, 3.0))])
    assert fast.solver.method == "newton"
    kf = tangent_stiffness(fast, at="tip").cartesian_stiffness
    ks = tangent_stiffness(slow, at="tip").cartesian_stiffness
    assert np.max(np.abs(kf - ks)) < AGREE * np.max(np.abs(ks))
    fast, slow = both(parallel_stage(), [Force("stage_mid", (0.0, 2.0))])
    kf = tangent_stiffness(fast, at="stage_mid").cartesian_stiffness
    ks = tangent_stiffness(slow, at="stage_mid").cartesian_stiffness
    assert np.max(np.abs(kf - ks)) < 1e-8 * np.max(np.abs(ks))


def test_an_initial_guess_and_fixed_load_steps_go_through_newton_too():
    chain = cantilever(n=3)
    loads = [Force("tip", (0.0, 2.0))]
    ref = solve_equilibrium(chain, loads, method="ipopt")
    near = {"beam": ref.q_vector + 1e-3}
    fast, slow = both(chain, loads, initial=near)
    assert fast.solver.method == "newton"
    assert_same_answer(fast, slow)
    fast, slow = both(chain, loads, load_steps=3)
    assert fast.solver.method == "newton" and fast.solver.load_steps == 3
    assert_same_answer(fast, slow)


def test_the_iteration_limit_of_the_options_bounds_newton_too():
    res = solve_equilibrium(cantilever(), [Force("tip", (0.0, 5.0))], options={"max_iter": 3})
    assert res.solver.method == "ipopt"


def test_an_unknown_method_is_refused_with_the_choices():
    with pytest.raises(ModelError, match="auto, ipopt"):
        solve_equilibrium(cantilever(), [Force("tip", (0.0, 1.0))], method="newtonish")


def test_a_compiled_kernel_gives_the_answers_of_the_virtual_machine():
    problem = problem_for(cantilever(n=2), [Force("tip", (0.0, 1.0))])
    function = problem.newton.kernel.function
    vm, c = Kernel(function, compile_after=10 ** 9), Kernel(function, compile_after=1)
    args = (np.zeros(2), cantilever(n=2).parameters(), np.zeros(2), np.array([0.3, 2.0]), 1.0,
            1.0)
    out_c = c(*args)
    assert c.compiled
    for a, b in zip(vm(*args), out_c):
        assert np.max(np.abs(a - b)) < 1e-13


def test_a_kernel_too_large_for_the_compiler_stays_in_the_virtual_machine():
    problem = problem_for(cantilever(n=2), [Force("tip", (0.0, 1.0))])
    function = problem.newton.kernel.function
    kernel = Kernel(function, compile_after=1, optimise=lambda: (function, 10 ** 9))
    args = (np.zeros(2), cantilever(n=2).parameters(), np.zeros(2), np.array([0.3, 2.0]), 1.0,
            1.0)
    kernel(*args)
    kernel(*args)
    assert not kernel.compiled


def test_merging_common_subexpressions_changes_no_answer_and_shortens_the_graph():
    # What a kernel is rebound to on its OPTIMISE_AFTER-th call (and what is compiled).
    chain = cantilever(n=4)
    model = chain.model()
    q, p, lv = model.q, model.p, ca.SX.sym("loads", 2)
    v = model.energy - ca.dot(lv, model.kinematics(q, p)[1][:2, 0])
    step = newton_step(q, p, lv, v)
    merged = with_common_subexpressions(step)
    assert merged.n_instructions() < step.n_instructions()
    rng = np.random.default_rng(3)
    for _ in range(5):
        args = (rng.normal(size=4) * 0.3, chain.parameters(), rng.normal(size=2))
        for a, b in zip(step(*args), merged(*args)):
            assert np.max(np.abs(np.array(a) - np.array(b))) < 1e-13


def test_a_kernel_switches_to_the_merged_graph_after_some_calls_with_the_same_answers():
    problem = problem_for(cantilever(n=3), [Force("tip", (0.0, 1.0))])
    function = problem.newton.kernel.function
    kernel = Kernel(function, compile_after=10 ** 9)
    args = (np.zeros(3), cantilever(n=3).parameters(), np.zeros(2), np.array([0.3, 2.0]), 1.0,
            1.0)
    first = kernel(*args)
    for _ in range(OPTIMISE_AFTER):
        last = kernel(*args)
    assert kernel.optimised and not kernel.compiled
    for a, b in zip(first, last):
        assert np.max(np.abs(a - b)) < 1e-13


def test_a_start_at_the_answer_is_confirmed_in_one_step_and_a_nearby_one_in_a_few():
    # solve_equilibrium(initial=...) at the loads to solve: one increment of Newton steps
    # (the load-stepping path kernel would take a step in each of its increments).
    chain, loads = finger(), finger_loads((0.0, -2.0))
    rest = solve_equilibrium(chain, loads)
    again = solve_equilibrium(chain, loads, initial=rest.q)
    assert again.solver.method == "newton" and again.solver.iterations == 1
    assert np.max(np.abs(again.q_vector - rest.q_vector)) < 1e-12
    near = solve_equilibrium(chain, finger_loads((0.0, -2.1)), initial=rest.q)
    far = solve_equilibrium(chain, finger_loads((0.0, -2.1)))
    assert near.solver.method == "newton" and near.solver.iterations <= 4
    assert np.max(np.abs(near.q_vector - far.q_vector)) < 1e-10


def test_the_newton_kernel_returns_the_measures_of_the_answer_function_at_its_answer():
    # The path kernel evaluates sc_answer at its own answer (one call answers and measures):
    # the same numbers as the answer function called on that answer.
    chain, loads = finger(), finger_loads((0.3, -2.0))
    problem = problem_for(chain, loads)
    p, lv, scale = chain.parameters(), np.concatenate([load.values() for load in loads]), 0.7
    q, _, ok, _, measures = problem.newton.path(chain.rest(), p, 0.0 * lv, lv, warm=True,
                                                scale=scale)
    assert ok
    direct = problem.answer(q, p, lv, scale)  # sc_answer evaluated on its own
    g, pair, d, frames, points, scalars = measures
    assert np.max(np.abs(g - direct.gradient)) < 1e-12
    assert np.max(np.abs(pair.reshape(2, q.size, q.size) - direct.pair)) < 1e-9
    assert np.max(np.abs(d - direct.yardsticks)) < 1e-9
    assert np.max(np.abs(frames.reshape(3, -1, order="F") - direct.frames)) < 1e-12
    assert np.max(np.abs(points.reshape(3, -1, order="F") - direct.points)) < 1e-12
    assert scalars.tolist()[:4] == pytest.approx(
        [direct.energy, direct.elastic_energy, direct.gradient_norm, direct.relative],
        rel=1e-9, abs=1e-15)
    assert direct.finite and scalars[4] == 1.0 and direct.definite and scalars[5] == 1.0


def test_a_configuration_beyond_floating_point_is_unverifiable_not_verified():
    # sc_answer's finite flag: an infinite coordinate makes the measures not finite, and
    # the verification says so instead of passing NaN on.
    chain, loads = cantilever(n=3), [Force("tip", (0.0, 1.0))]
    problem = problem_for(chain, loads)
    p, lv = chain.parameters(), np.array([0.0, 1.0])
    check = problem.verify(np.array([np.inf, 0.0, 0.0]), p, lv, chain.stiffness_scale())
    assert not math.isfinite(check.relative) and not check.stable
    assert problem.verify(chain.rest(), p, lv, chain.stiffness_scale()).relative > 0.0


def test_a_structure_too_large_to_carry_the_answer_in_its_kernel_gives_the_same_answer(
        monkeypatch):
    # Above COMPILE_MAX_INSTRUCTIONS for the step and sc_answer together the kernel does not
    # carry the answer's measures; the verification then evaluates sc_answer on its own.
    import sc_casadi.solve.newton as newton
    from sc_casadi import clear_caches

    chain, loads = cantilever(n=4), [Force("tip", (0.3, 2.0))]
    fused = solve_equilibrium(chain, loads)
    assert problem_for(chain, loads).newton.measures
    monkeypatch.setattr(newton, "COMPILE_MAX_INSTRUCTIONS", 100)
    clear_caches()
    apart = solve_equilibrium(chain, loads)
    assert not problem_for(chain, loads).newton.measures
    assert apart.solver.method == fused.solver.method == "newton"
    assert np.array_equal(apart.q_vector, fused.q_vector)
    assert apart.converged and apart.stable
    assert np.allclose(apart.eigenvalues, fused.eigenvalues, rtol=1e-12, atol=0.0)
    clear_caches()  # the next test builds the kernels with the real bound


def test_a_solve_from_rest_that_newton_answers_makes_one_call_into_c(monkeypatch):
    # The path kernel answers and measures at once (sc_answer inside it): the verification
    # and the result read what it returned, with no second evaluation.
    chain, loads = cantilever(n=3), [Force("tip", (0.0, 5.0))]
    solve_equilibrium(chain, loads)  # kernels built
    calls = []
    original = Kernel.__call__

    def counted(self, *args):
        calls.append(self.function.name())
        return original(self, *args)

    monkeypatch.setattr(Kernel, "__call__", counted)
    res = solve_equilibrium(chain, [Force("tip", (0.0, 5.0 * (1 + 1e-9)))])
    assert res.converged and res.stable and res.solver.method == "newton"
    assert calls == ["sc_newton_path_8x10"]


def test_the_answer_pivots_decide_definiteness_as_the_smallest_scaled_eigenvalue_does():
    # sc_answer's LDL pivots of D^-1/2 K D^-1/2 - EIGEN_TOL I are all positive exactly where
    # its smallest eigenvalue exceeds EIGEN_TOL: a compressed column, straight (a saddle past
    # the Euler load, a minimum below it) and at random bent configurations.
    from sc_casadi.solve.verify import EIGEN_TOL

    chain = cantilever(n=4)
    p, scale = chain.parameters(), chain.stiffness_scale()
    problem = problem_for(chain, [Force("tip", (-1.0, 0.0))])
    rng = np.random.default_rng(8)
    seen = set()
    for factor in (0.5, 1.5, 3.0, 8.0):
        lv = np.array([-factor * math.pi ** 2 / 4, 0.0])
        for q in [chain.rest()] + [rng.normal(0.0, 0.6, chain.nq) for _ in range(12)]:
            a = problem.answer(q, p, lv, scale)
            smallest = np.linalg.eigvalsh(a.pair[0])[0]
            if abs(smallest - EIGEN_TOL) > 1e-9:  # away from the tie, to rounding
                assert a.definite == (smallest > EIGEN_TOL)
                seen.add(a.definite)
    assert seen == {True, False}


def test_above_the_pivot_bound_numpy_decides_definiteness_with_the_same_verdict():
    # Past PIVOTS_MAX_NQ coordinates sc_answer carries no factor (its n^3 graph would
    # outgrow the rest); the verification factorises with numpy, the same test.
    from sc_casadi.solve.nested import PIVOTS_MAX_NQ

    chain = cantilever(n=PIVOTS_MAX_NQ + 2)
    p, scale = chain.parameters(), chain.stiffness_scale()
    for force, stable in (((0.0, 3.0), True), ((-2.0 * math.pi ** 2 / 4, 0.0), False)):
        loads = [Force("tip", force)]
        problem = problem_for(chain, loads)
        answer = problem.answer(chain.rest(), p, np.array(force), scale)
        assert answer.definite is None
        check = problem.verify(chain.rest(), p, np.array(force), scale, eigenvalues=False)
        eager = problem.verify(chain.rest(), p, np.array(force), scale)
        assert check.stable == eager.stable == stable == (eager.margin > -1e-9)
        assert np.array_equal(check.spectrum(), eager.eigenvalues)
    res = solve_equilibrium(chain, [Force("tip", (0.0, 3.0))])
    assert res.converged and res.stable and res.eigenvalues[0] > 0.0


def test_the_eigenvalues_a_result_computes_when_asked_are_those_of_the_tangent_stiffness():
    # A solve decides stability by the pivots and leaves the eigenvalues to the result: on
    # first read they are those of K (a chain) or of the reduced Hessian (a closure), the
    # same numbers the eager verification gives.
    chain, loads = cantilever(n=3), [Force("tip", (0.4, 3.0))]
    res = solve_equilibrium(chain, loads)
    problem = problem_for(chain, loads)
    k = np.array(problem.hessian(res.q_vector, chain.parameters(), [0.4, 3.0]))
    assert res.solver.method == "newton" and res.stable
    assert np.max(np.abs(res.eigenvalues - np.linalg.eigvalsh(k))) < 1e-12 * np.abs(k).max()
    assert res.eigenvalues is res.eigenvalues  # computed once
    stage = parallel_stage(n=4)
    welded = [Force("stage_mid", (0.5, -1.0))]
    fast, slow = both(stage, welded)
    eager = problem_for(stage, welded).verify(
        fast.q_vector, stage.parameters(), np.array([0.5, -1.0]), stage.stiffness_scale())
    assert fast.solver.method == "newton"
    assert np.allclose(fast.eigenvalues, eager.eigenvalues, rtol=1e-12, atol=0.0)
    assert np.allclose(fast.eigenvalues, slow.eigenvalues, rtol=1e-6)


def test_a_result_reads_its_poses_as_a_read_only_mapping_of_the_answer():
    chain, loads = finger(), finger_loads(True)
    res = solve_equilibrium(chain, loads)
    frames, points, _ = chain.model().evaluate(res.q_vector, chain.parameters())
    assert dict(res.frames) == frames and dict(res.points) == points
    assert res.frames.copy() == frames and (res.points | {}) == points  # as a mappingproxy
    assert list(res.frames) == list(frames) and len(res.points) == len(points)
    assert res.frames[next(iter(frames))] is res.frames[next(iter(frames))]
    with pytest.raises(TypeError):
        res.points["tip"] = None
    with pytest.raises(KeyError):
        res.frames["no such frame"]


def test_just_past_the_euler_load_newton_finds_the_pitchfork_branch_of_the_elastica():
    # Load factor 1 + d above the model's own critical load: the straight column is a
    # saddle, and the buckled branch has the elastica's tip rotation sqrt(8 d) (P / P_cr =
    # 1 + theta^2 / 8 + ...). The trial leaving the saddle starts 0.1 rad away from a
    # minimum whose Hessian is nearly singular (eigenvalue ~ d): Newton needs some 30 steps
    # there, and IPOPT, taking over, stopped at an imprecise point that still passed the
    # gradient test.
    chain = cantilever(n=4)
    critical = buckling_loads(chain, [Force("tip", (-1.0, 0.0))]).load_factors[0]
    for d in (1e-9, 2.15e-9, 1e-8):
        res = solve_equilibrium(chain, [Force("tip", (-critical * (1 + d), 0.0))])
        assert res.converged and res.stable and res.solver.status == NEWTON_STATUS
        assert abs(res.points["tip"].angle) == pytest.approx(math.sqrt(8 * d), rel=1e-3)


def test_a_kept_result_owns_its_arrays_not_the_kernel_output_behind_them():
    # What a result keeps is its own: q split out of the kernel's state (q and multipliers),
    # the stiffness its eigenvalues come from out of the stacked [D^-1/2 K D^-1/2, K], so a
    # list of results keeps no more than it needs.
    res = solve_equilibrium(cantilever(n=6), [Force("tip", (0.2, 2.0))])
    assert res.solver.method == "newton"
    assert res.q_vector.base is None and res.verification.stiffness.base is None
