"""Issue 26: definiteness by one method and one threshold at every size.

The sparse formulation decides stability as the nested one does, ``D^-1/2 K D^-1/2 +- eps I``
positive definite (``EIGEN_TOL``), by a Cholesky factorisation read from its banded KKT
matrix (``reduced_definite``) at every size: no eigenvalues below a size and another test
above. The independent references: Euler's closed form P = pi^2 EI / (4 L^2) for the
clamped-free column, and numpy's dense eigenvalues of the same reduced Hessian.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from sc_casadi import Chain, Flexure, Force, Link, Pin, Point, Tendon, solve_equilibrium
from sc_casadi.model.loads import load_values
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.nested import EquilibriumProblem
from sc_casadi.solve.sparse import (
    DENSE_CHECK_MAX,
    SparseEquilibriumProblem,
    _pose_recursion,
    kkt_blocks,
    reduced_definite,
    reduced_diagonal,
)
from sc_casadi.solve.verify import EIGEN_TOL, coordinate_stiffness, factored_stability, stability

EULER = np.pi ** 2 / 4  # a unit clamped-free column's critical tip force (EI = 1, L = 1)


def column(elements):
    """A unit cantilever of ``elements`` flexures of n = 3 (3 coordinates each)."""
    return Chain([Flexure(f"f{i}", length=1.0 / elements, EI=1.0, n=3)
                  for i in range(elements)], points={"tip": Point(f"f{elements - 1}")})


def dense_verdict_margin(problem, q, p, lv, scale):
    """numpy's smallest eigenvalue of the reduced stiffness, formed densely and scaled by
    the nested formulation's yardsticks."""
    k, _ = problem.projection(q, p, lv, scale)
    k_el, gw = (np.array(a).ravel() for a in problem.load_measure(q, p, lv))
    d = coordinate_stiffness(k_el, np.hypot(gw, np.diag(k) - k_el))
    s = 1.0 / np.sqrt(d)
    return np.linalg.eigvalsh(k * s[:, None] * s[None, :])[0]


def dense_verdict(problem, q, p, lv, scale):
    """``(stable, neutral)`` by the one rule from :func:`dense_verdict_margin`."""
    return stability(dense_verdict_margin(problem, q, p, lv, scale))


def _verdicts_near_euler(elements):
    chain = column(elements)
    p, q, scale = chain.parameters(), chain.rest(), chain.stiffness_scale()
    problem = SparseEquilibriumProblem.of(chain, [Force("tip", (-1.0, 0.0))])
    for rel in (1e-6, 1e-4, 1e-2):
        for sign in (-1.0, 1.0):
            lv = load_values([Force("tip", (-(1 + sign * rel) * EULER, 0.0))])
            check = problem.verify(q, p, lv, scale, eigenvalues=False)
            assert check.relative <= 1e-12  # the straight column balances any axial load
            expect = sign < 0  # below Euler's load stable, above a saddle
            assert (check.stable, check.neutral) == (expect, False), (elements, sign, rel)
            assert dense_verdict(problem, q, p, lv, scale) == (expect, False)


@pytest.mark.parametrize("elements", [3, DENSE_CHECK_MAX // 3 - 1, DENSE_CHECK_MAX // 3 + 1])
def test_long_column_just_above_euler_load_is_reported_unstable_at_every_size(elements):
    # 9, 297 and 303 coordinates: below and above the size where the verdict used to switch
    # from eigenvalues to an augmented (Finsler) banded Cholesky, which called the column
    # unstable 1e-4 below Euler's load there. The models' own critical loads are Euler's to
    # 2e-7 (3 elements) and 1e-11 (99, 101), inside the 1e-6 asked.
    _verdicts_near_euler(elements)


@pytest.mark.slow
def test_a_column_of_a_thousand_coordinates_just_above_euler_load_is_reported_unstable():
    _verdicts_near_euler(334)


def test_long_column_just_below_euler_load_solves_straight_and_stable():
    # The user's view of the same: 303 coordinates at 0.9999 of Euler's load were solved
    # straight and reported "unstable (a saddle)"; the straight column is the stable answer.
    chain = column(DENSE_CHECK_MAX // 3 + 1)
    res = solve_equilibrium(chain, [Force("tip", (-(1 - 1e-4) * EULER, 0.0))],
                            formulation="sparse")
    assert res.converged and res.stable, res.message
    assert abs(res.points["tip"].y) < 1e-12 and res.points["tip"].x == pytest.approx(1.0)


def _mixed_chain():
    """Flexures split by points along them, a spring pin, a free pin and a rigid link."""
    chain = Chain([Flexure("a", 0.5, 1.0, n=2), Pin("p", stiffness=0.3), Link("l", 0.2),
                   Flexure("b", 0.5, 1.0, n=4), Pin("free"), Flexure("c", 0.3, 2.0, n=3)],
                  points={"t": Point("c"), "m": Point("a", s=0.2), "mb": Point("b", s=0.3)})
    return chain, [Force("t", (0.3, 1.0)), Force("m", (0.1, 0.2)), Force("mb", (-2.0, 0.5))]


def _long_mixed_chain():
    """150 elements (the compiled recursion's chunks of 64 three times over)."""
    elements = []
    for i in range(50):
        elements += [Flexure(f"a{i}", 0.02, 1.0, n=3), Pin(f"p{i}", stiffness=0.5),
                     Link(f"l{i}", 0.001)]
    return (Chain(elements, points={"t": Point("l49"), "m": Point("a20", s=0.01)}),
            [Force("t", (-0.3, 1.0)), Force("m", (0.1, -0.2))])


@pytest.mark.parametrize("recursion", [True, False])
@pytest.mark.parametrize("build", [_mixed_chain, _long_mixed_chain])
def test_the_banded_factorisation_decides_as_dense_eigenvalues_within_1e_9_of_the_critical_shift(
        recursion, build):
    """At bent, loaded and often indefinite configurations of a mixed chain, the reduced
    Hessian's diagonal and its definiteness after a diagonal shift, read from the KKT blocks,
    are numpy's: PD exactly below the critical shift t* (scipy's generalized eigenvalue of
    K against the shift), at t* (1 +- 1e-9)."""
    chain, loads = build()
    problem = SparseEquilibriumProblem.of(chain, loads)
    rng = np.random.default_rng(7)
    p, lv = chain.parameters(), load_values(loads)
    signs = set()
    for _ in range(12 if chain.nq < 50 else 4):
        q = (0.5 if chain.nq < 50 else 0.05) * rng.standard_normal(chain.nq)
        jac, a_pose, hess = problem._lagrangian(q, p, lv * rng.uniform(0.1, 5.0), 1.0)
        blocks = kkt_blocks(hess, jac, problem._layout)
        rec = _pose_recursion(blocks, problem._layout) if recursion else None
        assert blocks is not None and (rec is not None) == recursion
        k = problem._reduced(jac, a_pose, hess, 1.0)
        diag = reduced_diagonal(blocks, problem._layout, rec)
        assert np.abs(diag - np.diag(k)).max() <= 1e-13 * np.abs(k).max()
        shift = rng.uniform(0.5, 2.0, chain.nq)
        t = scipy.linalg.eigh(k, np.diag(shift), eigvals_only=True)[0]
        signs.add(t > 0)
        for f in (1 - 1e-9, 1 + 1e-9):
            trial = t * f if t > 0 else t * (2 - f)
            assert reduced_definite(blocks, problem._layout, trial * shift, rec) == (trial < t)
    assert signs == {True, False}  # definite and indefinite configurations both met


def test_loads_coupling_distant_elements_get_the_same_verdict_densely():
    # A tendon from the first flexure's middle to the tip of eight couples elements further
    # apart than BAND_MAX: the verdict is the same Cholesky test on the dense reduced
    # Hessian, against numpy's eigenvalues; the tendon compresses the strip between its
    # ends like a column (stable at a low tension, not at a high one).
    chain = Chain([Flexure(f"f{i}", 0.125, 1.0, n=3) for i in range(8)],
                  points={"m": Point("f0", s=0.05), "tip": Point("f7")})
    p, q, scale = chain.parameters(), chain.rest(), chain.stiffness_scale()
    seen = set()
    for tension in (0.5, 50.0):
        loads = [Tendon(tension=tension, route=("m", "tip"))]
        problem = SparseEquilibriumProblem.of(chain, loads)
        lv = load_values(loads)
        jac, _, hess = problem._lagrangian(q, p, lv, 1.0)
        assert kkt_blocks(hess, jac, problem._layout) is None
        check = problem.verify(q, p, lv, scale)
        assert (check.stable, check.neutral) == dense_verdict(problem, q, p, lv, scale)
        seen.add(check.stable)
    assert seen == {True, False}


@pytest.mark.parametrize("elements", [4, DENSE_CHECK_MAX // 3 + 2])
def test_a_free_pin_that_no_load_reaches_is_neutral_at_every_size(elements):
    # A free pin carrying an unloaded link at the tip of a bent column: its stiffness and
    # its load measure are zero, so D^-1/2 K D^-1/2 is singular: stable and neutral, as the
    # nested formulation (4 elements) and numpy's eigenvalues (both sizes) say.
    chain = Chain([Flexure(f"f{i}", 1.0 / elements, 1.0, n=3) for i in range(elements)]
                  + [Pin("free"), Link("tail", 0.1)],
                  points={"t": Point(f"f{elements - 1}")})
    loads = [Force("t", (0.0, 0.5))]
    p, scale, lv = chain.parameters(), chain.stiffness_scale(), load_values(loads)
    q = problem_for(chain, loads, formulation="nested").minimise(
        chain.rest(), p, lv, scale)[0] if elements < 10 else None
    sparse = SparseEquilibriumProblem.of(chain, loads)
    if q is None:
        q = sparse.minimise(chain.rest(), p, lv, scale)[0]
    check = sparse.verify(q, p, lv, scale, eigenvalues=False)
    assert check.relative <= 1e-7
    assert (check.stable, check.neutral) == (True, True)
    assert dense_verdict(sparse, q, p, lv, scale) == (True, True)
    if elements < 10:
        nested = EquilibriumProblem.of(chain, loads).verify(q, p, lv, scale)
        assert (nested.stable, nested.neutral) == (True, True)


def test_a_tendon_guided_along_neighbouring_flexures_gets_the_same_verdict_by_elimination():
    # Guides along every flexure couple each element's coordinates to the next one's (not
    # through a pose alone; a guide's element to the one after next): the general block
    # elimination decides, O(N), as numpy's eigenvalues of the dense reduced Hessian do,
    # stable under a tip force below Euler's load and not above.
    chain = Chain([Flexure(f"f{i}", 0.2, 1.0, n=3) for i in range(5)],
                  points={**{f"g{i}": Point(f"f{i}", (0.0, 0.02), s=0.1) for i in range(5)},
                          "tip": Point("f4", (0.0, 0.02))})
    p, q, scale = chain.parameters(), chain.rest(), chain.stiffness_scale()
    seen = set()
    route = tuple(f"g{i}" for i in range(5)) + ("tip",)
    for push in (0.5, 3.0):  # a tip force of 0.5 and 3 times Euler's load beside the tendon
        loads = [Tendon(tension=1.0, route=route), Force("tip", (-push * EULER, 0.0))]
        problem = SparseEquilibriumProblem.of(chain, loads)
        lv = load_values(loads)
        res = problem.minimise(q, p, lv, scale)[0] if push < 1 else q
        jac, _, hess = problem._lagrangian(res, p, lv, 1.0)
        blocks = kkt_blocks(hess, jac, problem._layout)
        assert blocks is not None and _pose_recursion(blocks, problem._layout) is None
        check = problem.verify(res, p, lv, scale)
        assert (check.stable, check.neutral) == dense_verdict(problem, res, p, lv, scale)
        seen.add(check.stable)
    assert seen == {True, False}


def _one_rule_by(problem, q, p, lv, scale, recursion):
    """``(stable, neutral)`` by the one rule's shifts (``+- EIGEN_TOL D``, at the objective
    scale) through the compiled recursion or, without it, the numpy block elimination."""
    d, _, (s, _, _, _, blocks, rec) = problem._yardstick(q, p, lv, scale)
    assert blocks is not None and rec is not None  # where both apply
    shift = EIGEN_TOL * d / s
    return factored_stability(lambda sign: reduced_definite(
        blocks, problem._layout, sign * shift, rec if recursion else None))


def test_the_compiled_recursion_and_the_numpy_elimination_give_one_verdict_where_both_apply():
    # Where every element couples to the one before through its pose alone, both
    # factorisations apply: the same shifts (the one rule's +- EIGEN_TOL D), the same
    # verdict, and numpy's dense eigenvalues' (stable, a saddle a part in 1e6 either side
    # of Euler's load; neutral for a free pin no load reaches; bent mixed chains).
    cases = []
    for elements in (3, 40):
        chain = column(elements)
        for f in (1 - 1e-6, 1 + 1e-6):
            cases.append((chain, [Force("tip", (-f * EULER, 0.0))], chain.rest()))
    # the band's edges: the straight column where its smallest scaled eigenvalue is
    # +-0.5 and +-2 EIGEN_TOL (neutral, neutral, stable, unstable), the load found by brentq
    chain = column(3)
    problem = SparseEquilibriumProblem.of(chain, [Force("tip", (-1.0, 0.0))])
    p, scale = chain.parameters(), chain.stiffness_scale()

    for target in (0.5, -0.5, 2.0, -2.0):
        f = scipy.optimize.brentq(lambda f, t=target: dense_verdict_margin(
            problem, chain.rest(), p, np.array([-f * EULER, 0.0]), scale) - t * EIGEN_TOL,
            0.9, 1.1, xtol=1e-15)
        cases.append((chain, [Force("tip", (-f * EULER, 0.0))], chain.rest()))
    pinned = Chain([Flexure(f"f{i}", 0.25, 1.0, n=3) for i in range(4)]
                   + [Pin("free"), Link("tail", 0.1)], points={"t": Point("f3")})
    loads = [Force("t", (0.0, 0.5))]
    q = SparseEquilibriumProblem.of(pinned, loads).minimise(
        pinned.rest(), pinned.parameters(), load_values(loads), pinned.stiffness_scale())[0]
    cases.append((pinned, loads, q))
    rng = np.random.default_rng(3)
    for build in (_mixed_chain, _long_mixed_chain):
        chain, loads = build()
        cases += [(chain, loads, 0.3 * rng.standard_normal(chain.nq)) for _ in range(3)]
    seen = set()
    for chain, loads, q in cases:
        problem = SparseEquilibriumProblem.of(chain, loads)
        p, lv, scale = chain.parameters(), load_values(loads), chain.stiffness_scale()
        verdict = _one_rule_by(problem, q, p, lv, scale, recursion=True)
        assert verdict == _one_rule_by(problem, q, p, lv, scale, recursion=False)
        assert verdict == dense_verdict(problem, q, p, lv, scale)
        seen.add(verdict)
    assert seen == {(True, False), (False, False), (True, True)}
