"""The truncation estimate (n against n + 2) against the true error from the exact elastica,
and n: auto meeting its tolerance (issue 13)."""

import math

import pytest

from sc_casadi import (
    Chain,
    Closure,
    Flexure,
    Force,
    Mechanism,
    Moment,
    Point,
    solve_equilibrium,
)
from sc_casadi.analysis.accuracy import estimate_truncation, prbm_warning, solve_to_tolerance
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.studies import parallel_stage, parallel_stage_elastica

# Below this the elastica's own tolerance and the solver's round-off dominate the "truth".
FLOOR = 1e-9


def cantilever_case(n, force=20.0):
    ref = solve_elastica((0.0, force))
    chain = Chain([Flexure("b", 1.0, 1.0, n=n)], points={"tip": Point("b")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, force))])
    return res, "tip", (ref.tip_x, ref.tip_y)


def guided_case(n, force=20.0):
    """The tip held at zero angle, free to move: an S-shape whose inflection at mid-length
    makes each half a cantilever of L/2 under the force (the exact answer: twice its tip)."""
    half = solve_elastica((0.0, force), length=0.5)
    beam = Chain([Flexure("b", 1.0, 1.0, n=n)], points={"tip": Point("b")})
    mech = Mechanism({"c": beam}, points={"anchor": Point("base")},
                     constraints={"guide": Closure("tip", "anchor", kind="angle")})
    return (solve_equilibrium(mech, [Force("tip", (0.0, force))]), "tip",
            (2 * half.tip_x, 2 * half.tip_y))


def stage_case(n, force=4.0):
    ref = parallel_stage_elastica(force)
    res = solve_equilibrium(parallel_stage(n=n), [Force("stage_mid", (0.0, force))])
    return res, "stage_mid", (ref.x, ref.y)


# The parallel stage (two flexures refined up to n = 12, its exact elastica a shooting
# solve per n) is the study's long case: in the slow run.
@pytest.mark.parametrize("case", [cantilever_case, guided_case,
                                  pytest.param(stage_case, marks=pytest.mark.slow)])
def test_the_estimate_is_within_a_factor_of_two_of_the_true_error_for_n_2_to_10(case):
    checked = 0
    for n in range(2, 11):
        res, point, exact = case(n)
        assert res.converged and res.stable
        true = math.hypot(res.points[point].x - exact[0], res.points[point].y - exact[1])
        est = estimate_truncation(res)
        assert est.converged
        if true > FLOOR:
            assert true / 2 <= est.points[point].position <= 2 * true, (n, true, est)
            checked += 1
    assert checked >= 4


def test_the_s_shaped_guided_flexure_is_off_by_1_5_percent_with_n_3_and_the_estimate_says_so():
    res, point, exact = guided_case(3)
    true = math.hypot(res.points[point].x - exact[0], res.points[point].y - exact[1])
    est = estimate_truncation(res)
    assert true == pytest.approx(0.0146, abs=2e-4)
    assert not est.within_tolerance and "raise n, or give n: auto" in est.warning
    assert est.points[point].position == pytest.approx(true, rel=0.01)


@pytest.mark.parametrize("tolerance", [1e-4, 1e-7])
def test_n_auto_meets_its_tolerance_against_the_exact_elastica(tolerance):
    res, point, exact = guided_case(3)
    res, est = solve_to_tolerance(res, tolerance=tolerance)
    true = math.hypot(res.points[point].x - exact[0], res.points[point].y - exact[1])
    assert est.within_tolerance
    assert true <= tolerance
    assert res.chain.element("b").n > 3


def test_n_auto_raises_only_the_flexure_that_needs_it():
    """A long soft flexure bent hard and a short stiff one barely loaded: only the first
    gains terms (the stiff one's stress moves with the soft one's tip: 4.7e-4 when the soft
    one has n = 5, its own truncation 6.7e-7)."""
    chain = Chain([Flexure("soft", 1.0, 1.0, n=3), Flexure("stiff", 0.2, 1e4, n=3)],
                  points={"tip": Point("stiff")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, 20.0))])
    res, est = solve_to_tolerance(res, tolerance=1e-5)
    assert est.within_tolerance
    assert res.chain.element("soft").n > 3 and res.chain.element("stiff").n == 3


def test_a_prbm_flexure_has_no_estimate_and_under_a_moment_warns():
    """The PRBM has no refinement: its error is not estimated (not a zero one), and under a
    moment, off its calibration, it warns."""
    prbm = Chain([Flexure("p", 1.0, 1.0, model="prbm")], points={"tip": Point("p")})
    est = estimate_truncation(solve_equilibrium(prbm, [Force("tip", (0.0, 0.5))]))
    assert not est.converged and not est.within_tolerance
    assert "PRBM model's error is not estimated" in est.message
    assert prbm_warning(prbm, [Moment("p", 0.3)]).startswith("PRBM flexure 'p' under a moment")
    assert prbm_warning(prbm, [Force("tip", (0.0, 0.5))]) == ""


def test_a_moment_along_a_flexure_is_exact_at_every_n_and_its_estimate_says_so():
    """A moment at a point along the strip makes its curvature jump there; the strip is split
    at the point (issue 24), so the arc before it and the straight part after it are in
    every stretch's span: no truncation, no note, the estimate zero to rounding."""
    chain = Chain([Flexure("b", 1.0, 1.0, n=4)],
                  points={"mid": Point("b", s=0.4), "tip": Point("b")})
    est = estimate_truncation(solve_equilibrium(chain, [Moment("mid", 0.8)]))
    assert est.message == "" and est.within_tolerance
    assert est.max_position < 1e-13 and est.max_stress < 1e-12
