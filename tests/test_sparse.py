"""The sparse (poses as variables) formulation gives the nested formulation's answers."""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
from sc_casadi.model.loads import load_values
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.studies import cantilever
from sc_casadi.solve.sparse import SparseEquilibriumProblem
from sc_casadi.validation.paper import finger, finger_loads


def segmented_beam(N, n=3, total=1.0):
    els = [Flexure(f"f{i}", length=total / N, EI=1.0, n=n) for i in range(N)]
    return Chain(els, points={"tip": Point(f"f{N - 1}", (0.0, 0.0))})


@pytest.mark.parametrize("pad_force", [False, True])
def test_sparse_and_nested_formulations_agree_on_the_finger(pad_force):
    a = solve_equilibrium(finger(), finger_loads(pad_force), formulation="nested")
    b = solve_equilibrium(finger(), finger_loads(pad_force), formulation="sparse")
    assert b.converged and b.stable
    assert np.allclose(a.q_vector, b.q_vector, atol=1e-9)


def test_a_chain_of_short_flexures_reproduces_the_elastica_of_one_beam():
    """200 SC-3 flexures of length L/200 under a large tip force: one clamped elastica."""
    ref = solve_elastica((-1.0, 4.0))
    res = solve_equilibrium(segmented_beam(200), [Force("tip", (-1.0, 4.0))])
    assert res.converged and res.stable
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y) < 1e-9
    assert tip.angle == pytest.approx(ref.tip_angle, abs=1e-9)


def test_auto_formulation_is_sparse_for_long_chains():
    from sc_casadi.solve.formulation import problem_for

    assert isinstance(problem_for(segmented_beam(30), [Force("tip", (0, 1))]),
                      SparseEquilibriumProblem)


def test_sparse_stability_test_tells_a_saddle_from_a_minimum():
    """Straight column: stable below pi^2/4 EI/L^2, a saddle above (Finsler test)."""
    chain = segmented_beam(8)
    loads = [Force("tip", (-1.0, 0.0))]
    problem = SparseEquilibriumProblem.of(chain, loads)
    p, q, scale = chain.parameters(), chain.rest(), chain.stiffness_scale()
    for factor, stable in ((0.9, True), (1.1, False)):
        v = load_values(loads) * factor * math.pi**2 / 4
        check = problem.verify(q, p, v, scale)
        assert check.relative < 1e-12
        assert check.stable is stable


def test_sparse_path_leaves_the_straight_saddle_for_the_buckled_minimum():
    load = [Force("tip", (-1.5 * math.pi**2 / 4, 0.0))]
    nested = solve_equilibrium(cantilever(n=4), load, formulation="nested")
    sparse = solve_equilibrium(cantilever(n=4), load, formulation="sparse")
    assert sparse.converged and sparse.stable
    assert np.allclose(abs(nested.q_vector), abs(sparse.q_vector), atol=1e-8)


def _mixed_chain():
    from sc_casadi import Link, Pin

    els = [Flexure("a", 0.3, 1.0, n=3), Pin("p", stiffness=2.0), Link("l", 0.2),
           Flexure("b", 0.4, 0.7, n=4), Flexure("c", 0.2, 1.3, model="discrete", segments=5)]
    return Chain(els, points={"mid": Point("l", (0.0, 0.0)), "tip": Point("c", (0.0, 0.0))})


def test_sparse_buckling_route_agrees_with_the_dense_route_on_a_mixed_chain():
    from sc_casadi import buckling_loads
    from sc_casadi.analysis.buckling import _sparse_buckling

    chain = _mixed_chain()
    loads = [Force("tip", (-1.0, 0.2)), Force("mid", (0.3, -0.5))]
    dense = buckling_loads(chain, loads, count=3)
    sparse = _sparse_buckling(chain, tuple(loads), 3, None)
    assert dense.converged and sparse.converged
    assert np.allclose(sparse.load_factors, dense.load_factors, rtol=1e-9)
    assert np.allclose(sparse.negative_load_factors, dense.negative_load_factors, rtol=1e-9)
    for a, b in zip(sparse.modes, dense.modes):
        assert all(np.allclose(a[k], b[k], atol=1e-7) for k in a)


def test_long_column_buckles_at_the_euler_loads():
    """200 SC-3 flexures in series, axial tip load: (2k-1)^2 pi^2/4 (closed form)."""
    from sc_casadi import buckling_loads

    res = buckling_loads(segmented_beam(200), [Force("tip", (-1.0, 0.0))], count=3)
    assert res.converged and "sparse KKT pencil" in res.message
    euler = [(2 * k - 1) ** 2 * math.pi**2 / 4 for k in (1, 2, 3)]
    assert np.allclose(res.load_factors, euler, rtol=1e-9)


def test_long_free_mechanism_is_reported_not_buckled():
    from sc_casadi import Pin, buckling_loads

    chain = segmented_beam(30)
    free = Chain((Pin("free"),) + chain.elements, chain.points)
    res = buckling_loads(free, [Force("tip", (-1.0, 0.0))])
    assert not res.converged and "free mechanism" in res.message


def test_sparse_buckling_drops_spurious_pencil_eigenvalues():
    """A tendon and a moment on a mixed chain: the KKT pencil has near-zero eigenvalues
    that are not buckling loads; the inertia test drops them, leaving the dense roots."""
    from sc_casadi import Link, Moment, Pin, Tendon, buckling_loads
    from sc_casadi.analysis.buckling import _sparse_buckling

    els = [Flexure("f1", 0.3, 1.0, n=3), Link("l1", 0.2, angle_deg=20),
           Pin("pn", stiffness=0.8), Flexure("f2", 0.25, 0.6, model="discrete", segments=6),
           Link("l2", 0.15, angle_deg=-15), Flexure("f3", 0.2, 1.2, n=4)]
    pts = {"a": Point("base", (0.0, 0.05)), "g1": Point("l1", (0.0, 0.03)),
           "g2": Point("l2", (0.0, 0.03)), "g3": Point("f3", (0.0, 0.02)),
           "tip": Point("f3", (0.0, 0.0))}
    chain = Chain(els, points=pts)
    loads = (Tendon(1.0, ("a", "g1", "g2", "g3", "tip")), Moment("f2", 0.2))
    dense, sparse = buckling_loads(chain, loads), _sparse_buckling(chain, loads, 5, None)
    assert sparse.converged
    assert np.allclose(sparse.load_factors, dense.load_factors, rtol=1e-9)
    assert sparse.negative_load_factors.size == dense.negative_load_factors.size


def test_determinant_sign_from_sparse_lu_factors_matches_the_dense_determinant():
    """The bisection's sign of det(K0 + lam K1) from SuperLU (pivots and both permutations'
    parities) against numpy's dense determinant, on random indefinite sparse matrices."""
    import scipy.sparse
    import scipy.sparse.linalg

    from sc_casadi.analysis.buckling_sparse import det_sign as _det_sign

    rng = np.random.default_rng(7)
    for n in (1, 2, 5, 17, 60, 150):
        for _ in range(5):
            a = scipy.sparse.random(n, n, density=min(1.0, 4.0 / n), random_state=rng)
            a = (a + a.T + scipy.sparse.diags(rng.normal(size=n))).tocsc()
            sign = np.sign(np.linalg.slogdet(a.toarray())[0])
            if sign != 0.0:
                assert _det_sign(scipy.sparse.linalg.splu(a)) == sign
