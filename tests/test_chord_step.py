"""The chord step of the Newton path (:func:`~sc_casadi.solve.newton.chord_step`): once a
Newton step is at most ``CHORD_START``, steps on that step's Cholesky factor with a new
gradient, where a Newton step costs at least ``CHORD_MIN_RATIO`` of them (an exact Hessian
through a spatial flexure's Magnus steps). Its claims: the same answers as Newton's to
round-off, fewer exact Hessians, a chord that does not shrink the step handing back to
Newton, and the structures that take it."""

import casadi as ca
import numpy as np
import pytest

from sc_casadi import (
    Force,
    SpatialForce,
    solve_equilibrium,
)
from sc_casadi.reference.studies import cantilever, spatial_cantilever
from sc_casadi.solve import newton
from sc_casadi.solve.counting import counted
from sc_casadi.solve.export import equilibrium_function
from sc_casadi.solve.formulation import problem_for

# Spans from rest: in plane, out of plane, both, and one the two first increments cannot
# take (the tip turns some 1.2 rad: the SUBSTEPS increments run).
LOADS = [(0.0, 1.0, 0.0), (0.0, 0.0, 0.2), (0.3, 2.0, -2.0), (1.0, 4.0, 3.0), (0.0, 6.0, 0.0)]


@pytest.fixture(scope="module")
def problem():
    chain = spatial_cantilever()
    return chain, problem_for(chain, [SpatialForce("tip", (0.0, 1.0, 0.0))])


def _kernels(pr):
    """The heavy path kernel with the chord and without, each step (and chord) counted."""
    frames, length = pr.motion_functions()
    out = {}
    for use in (False, True):
        steps, step = counted(pr.increment)
        chords, chord = counted(pr.chord)
        kernel = newton.newton_path(step, pr.nq, frames, length,
                                    first=newton.FIRST_INCREMENTS,
                                    chord=chord if use else None)
        out[use] = (kernel, steps, chords)
    return out


def test_a_spatial_flexure_takes_the_chord_and_a_planar_chain_does_not(problem):
    _, pr = problem
    assert pr.chord is not None and pr.chord.name() == "sc_chord_step"
    # 140,691 instructions against 13,846 (the Hessian by the chain rule through the steps,
    # model.spatial_derivatives): 10 chord steps a Newton step.
    assert newton.code_instructions(pr.increment) > 10 * newton.code_instructions(pr.chord)
    planar = problem_for(cantilever(n=4), [Force("tip", (0.0, 1.0))])
    assert planar.chord is None  # 3,000 against 1,100: Newton alone
    assert "factor" in planar.increment.name_out()


def test_the_chord_step_on_the_factor_at_its_own_point_is_the_newton_step(problem):
    chain, pr = problem
    rng = np.random.default_rng(3)
    p = chain.parameters()
    for _ in range(3):
        q, lv = 0.3 * rng.standard_normal(chain.nq), rng.standard_normal(3)
        x_newton, size, _, factor = pr.increment(q, p, lv)
        x_chord, chord_size = pr.chord(q, p, lv, factor)
        assert np.allclose(np.array(x_chord), np.array(x_newton), rtol=0, atol=1e-13)
        assert float(chord_size) == pytest.approx(float(size), rel=1e-12)


@pytest.mark.parametrize("force", LOADS)
def test_the_chord_path_gives_newtons_answer_to_round_off_with_fewer_exact_hessians(
        problem, force):
    chain, pr = problem
    p, q0, lv = chain.parameters(), chain.rest(), np.array(force)
    answers = {}
    for use, (kernel, steps, chords) in _kernels(pr).items():
        x, ok, _, _ = kernel(q0, p, 0 * lv, lv, 0.0)
        assert float(ok) > 0.5
        answers[use] = (np.array(x).ravel(), steps.calls, chords.calls)
    (q_n, hessians_n, none), (q_c, hessians_c, chord_steps) = answers[False], answers[True]
    assert none == 0 and chord_steps > 0
    assert np.max(np.abs(q_c - q_n)) < 1e-13
    # Every increment that converges after two Newton steps saves at least one Hessian.
    assert hessians_c <= hessians_n - 1
    # The work: a chord step is a sixteenth of a Newton step here.
    assert hessians_c + chord_steps / 10 < hessians_n


def test_the_benchmark_cantilever_takes_two_exact_hessians_fewer(problem):
    # benchmarks/spatial.py's case (F = EI/L^2 in plane from rest): Newton's steps 0.5,
    # 0.038, 2e-4, 5e-9 in the second increment become 0.5, 0.038 and chords.
    chain, pr = problem
    kernels = _kernels(pr)
    lv = np.array([0.0, 1.0, 0.0])
    counts = {}
    for use, (kernel, steps, _) in kernels.items():
        kernel(chain.rest(), chain.parameters(), 0 * lv, lv, 0.0)
        counts[use] = steps.calls
    assert counts[True] <= counts[False] - 2


def test_a_chord_that_does_not_shrink_the_step_hands_back_to_newton():
    # V = cosh(q) - 2 q (its minimum at asinh 2): a chord on a factor scaled by 10 is a
    # step a tenth long, which shrinks the next by only 0.9: it is not taken, and Newton
    # converges. The answer is Newton's, within round-off.
    q, p, lv = ca.SX.sym("x", 1), ca.SX.sym("p", 1), ca.SX.sym("loads", 1)
    v = ca.cosh(q) - 2 * lv * q
    step = newton.newton_step(q, p, lv, v)
    r = ca.SX.sym("factor", ca.Sparsity.upper(1))
    grad = ca.gradient(v, q)
    poor = ca.Function("sc_chord_step", [q, p, lv, r],
                       newton.damped(q, grad / (100 * r ** 2)),
                       ["x", "p", "loads", "factor"], ["x_next", "step"])
    frames = ca.Function("f", [ca.SX.sym("q", 1), ca.SX.sym("p", 1)], [ca.SX.zeros(3, 1)])
    length = ca.Function("l", [ca.SX.sym("p", 1)], [ca.SX(1.0)])
    chords, counted_poor = counted(poor)
    kernel = newton.newton_path(step, 1, frames, length, substeps=1, iterations=12,
                                chord=counted_poor)
    x, ok, iterations, _ = kernel(0.0, 0.0, 1.0, 1.0, 0.0)
    assert float(ok) > 0.5
    assert float(x) == pytest.approx(np.arcsinh(2.0), abs=1e-15)
    # Each chord after a Newton step at most CHORD_START is tried once and refused.
    assert 0 < chords.calls < int(iterations)


def test_a_verified_spatial_solve_through_the_chord_matches_the_exported_kernel(problem):
    # The single solve (its compiled path kernel, with the chord) and the C export's
    # kernel (structured, its own chord on the same rule) give one answer.
    chain, _ = problem
    loads = [SpatialForce("tip", (0.3, 2.0, -2.0))]
    result = solve_equilibrium(chain, loads)
    assert result.converged and result.solver.method == "newton"
    exported = equilibrium_function(chain, loads)
    q, rel, _, _, ok, _ = exported(chain.rest(), chain.parameters(),
                                   np.array([0.3, 2.0, -2.0]), np.zeros(3), 0.0)
    assert float(ok) > 0.5 and float(rel) < 1e-12
    assert np.max(np.abs(np.array(q).ravel() - result.q_vector)) < 1e-12
