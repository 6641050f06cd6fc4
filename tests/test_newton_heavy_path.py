"""The Newton path of a heavy step (a spatial flexure's exact Hessian through its Magnus
steps, above ``HEAVY_STEP_INSTRUCTIONS``): its answer carried in the path kernel by one
function that evaluates the Hessian once for the step and the answer, and the span walked in
``FIRST_INCREMENTS`` increments before the ``SUBSTEPS`` ones."""

import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Point,
    SpatialForce,
    Tendon,
    solve_equilibrium,
)
from sc_casadi.reference.studies import cantilever, spatial_cantilever
from sc_casadi.solve import newton
from sc_casadi.solve.counting import counted
from sc_casadi.solve.formulation import problem_for


@pytest.fixture(scope="module")
def problem():
    chain = spatial_cantilever()
    return chain, problem_for(chain, [SpatialForce("tip", (0.0, 1.0, 0.0))])


def test_shared_step_and_answer_give_the_increment_and_sc_answer_bit_for_bit(problem):
    chain, pr = problem
    step, answer = pr.step_and_answer
    p, lv = chain.parameters(), np.array([0.3, -1.1, 0.7])
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = 0.4 * rng.standard_normal(chain.nq)
        for shared, apart in ((step(q, p, lv), pr.increment(q, p, lv)),
                              (answer(q, p, lv, 2.0), pr._answer_function(q, p, lv, 2.0))):
            for a, b in zip(shared, apart):
                assert np.array_equal(np.array(a), np.array(b))


def test_the_heavy_path_kernel_holds_the_hessian_once_and_carries_the_answer(problem):
    _, pr = problem
    solver = pr.newton
    assert pr.increment.n_instructions() > newton.HEAVY_STEP_INSTRUCTIONS
    assert solver.measures and solver.first == newton.FIRST_INCREMENTS
    # Step and answer each hold the exact Hessian (some 216,000 instructions): apart, the
    # kernel's C would hold it twice; shared, it holds it once.
    own = newton.code_instructions(pr.increment)
    assert newton.code_instructions(pr.increment, pr._answer_function) > 1.9 * own
    assert own < newton.code_instructions(*pr.step_and_answer) < 1.1 * own


def test_a_planar_cantilever_keeps_its_substeps_alone():
    chain = cantilever(n=4)
    pr = problem_for(chain, [Force("tip", (0.0, 1.0))])
    assert pr.increment.n_instructions() < newton.HEAVY_STEP_INSTRUCTIONS
    assert pr.newton.first == 0


def _substeps_only(pr):
    frames, length = pr.motion_functions()
    return newton.Kernel(newton.newton_path(pr.increment, pr.nq, frames, length,
                                            answer=pr._answer_function, chord=pr.chord),
                         compile_after=0)


def _hessians(pr, first, force):
    """Exact Hessians and chord steps the path from rest takes (counted, solve.counting)."""
    frames, length = pr.motion_functions()
    steps, step = counted(pr.increment)
    chords, chord = counted(pr.chord)
    kernel = newton.newton_path(step, pr.nq, frames, length, first=first, chord=chord)
    lv = np.array(force)
    kernel(spatial_cantilever().rest(), spatial_cantilever().parameters(), 0 * lv, lv, 1.0)
    return steps.calls, chords.calls


# Steps, chord steps among them (tests/test_chord_step.py): 7, 11 and 12, each time 2 of
# them exact Hessians (a chord costs a sixteenth of one); the SUBSTEPS walk takes 10 to 13
# steps, 8 of them exact Hessians.
@pytest.mark.parametrize("force", [(0.0, 0.3, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.4)])
def test_a_load_the_two_increments_carry_is_solved_in_fewer_steps_to_the_same_answer(
        problem, force):
    chain, pr = problem
    p, lv = chain.parameters(), np.array(force)
    q0 = chain.rest()
    old = _substeps_only(pr)(q0, p, 0 * lv, lv, 1.0, 1.0)
    q, _, ok, steps, measures = pr.newton.path(q0, p, 0 * lv, lv, warm=True)
    assert ok and old[1][0] > 0.5
    assert steps < old[2][0]
    hessians, _ = _hessians(pr, newton.FIRST_INCREMENTS, force)
    walked, _ = _hessians(pr, 0, force)
    assert 3 * hessians < walked
    assert np.max(np.abs(q - old[0])) < 1e-12
    # The carried answer is sc_answer at the answer, bit for bit.
    for a, b in zip(measures, pr._answer_function(q, p, lv, 1.0)):
        assert np.array_equal(a, np.array(b).ravel(order="F"))


def test_where_the_two_increments_move_too_far_the_substeps_give_the_old_answer_bit_for_bit(
        problem):
    chain, pr = problem
    p, lv = chain.parameters(), np.array([0.0, 6.0, 0.0])  # the tip turns some 1.2 rad
    q0 = chain.rest()
    old = _substeps_only(pr)(q0, p, 0 * lv, lv, 1.0, 1.0)
    q, _, ok, steps, _ = pr.newton.path(q0, p, 0 * lv, lv, warm=True)
    assert ok and old[1][0] > 0.5
    assert np.array_equal(q, old[0])  # the fallback is the SUBSTEPS walk from x0
    assert steps > old[2][0]  # and the failed first try's steps are counted


@pytest.mark.parametrize("force", [(0.0, 0.3, 0.0), (0.0, 1.0, 0.4), (0.0, 6.0, 0.0)])
def test_the_heavy_newton_path_answers_what_ipopt_alone_answers(force):
    chain, loads = spatial_cantilever(), [SpatialForce("tip", force)]
    fast = solve_equilibrium(chain, loads)
    slow = solve_equilibrium(chain, loads, method="ipopt")
    assert fast.solver.method == "newton" and slow.solver.method == "ipopt"
    assert fast.converged and fast.stable and slow.converged and slow.stable
    assert np.max(np.abs(fast.q_vector - slow.q_vector)) < 1e-9


def test_a_heavy_planar_step_keeps_its_substeps_and_shares_its_answer():
    # A tendon guided along a strip split at its guides: a planar step above the limit.
    guides = {f"g{i}": Point("beam", at=(0.0, 0.05), s=i / 4) for i in (1, 2, 3)}
    guides["tip"] = Point("beam", at=(0.0, 0.05))
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=4)], points=guides)
    pr = problem_for(chain, [Tendon(1.0, tuple(guides))])
    assert pr.increment.n_instructions() > newton.HEAVY_STEP_INSTRUCTIONS
    assert pr.newton.first == 0 and pr.newton.measures
