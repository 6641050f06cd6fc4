"""The sparse (poses as variables) formulation gives the nested formulation's answers."""

import math

import numpy as np
import pytest
from conftest import cantilever
from finger import finger, finger_loads

from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
from sc_casadi.elastica import solve_elastica
from sc_casadi.loads import load_values
from sc_casadi.sparse import SparseEquilibriumProblem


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
    from sc_casadi.equilibrium import problem_for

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
