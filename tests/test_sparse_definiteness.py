"""Issue 26: the sparse formulation's definiteness verdict (the Cholesky test of the reduced
D^-1/2 K D^-1/2 +- EIGEN_TOL I on its banded KKT matrix, at every size) is the dense one
below, at and above DENSE_CHECK_MAX, the size up to which it also forms K densely for the
eigenvalues a result reports."""

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
from sc_casadi.model.loads import load_values
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.sparse import DENSE_CHECK_MAX
from sc_casadi.solve.verify import coordinate_stiffness, stability

LENGTH, EI = 1.0, 1.0
EULER = np.pi ** 2 * EI / (4 * LENGTH ** 2)  # a cantilever column's critical tip force


def column(elements):
    """A cantilever of ``elements`` flexures of n = 3 (3 coordinates each), length 1."""
    return Chain([Flexure(f"f{i}", length=LENGTH / elements, EI=EI, n=3)
                  for i in range(elements)], points={"tip": Point(f"f{elements - 1}")})


def dense_verdict(problem, q, p, lv, scale):
    """``(stable, neutral)`` from the eigenvalues of the exact reduced stiffness scaled by
    the yardsticks (what the nested formulation decides on), formed densely at any size."""
    k, _ = problem.projection(q, p, lv, scale)
    k_el, gw = (np.array(a).ravel() for a in problem.load_measure(q, p, lv))
    d = coordinate_stiffness(k_el, np.hypot(gw, np.diag(k) - k_el))
    s = 1.0 / np.sqrt(d)
    return stability(np.linalg.eigvalsh(k * s[:, None] * s[None, :])[0])


@pytest.mark.parametrize("elements", [DENSE_CHECK_MAX // 3 - 1, DENSE_CHECK_MAX // 3,
                                      DENSE_CHECK_MAX // 3 + 1])
def test_the_sparse_definiteness_verdict_is_the_dense_one_across_the_switch_size(elements):
    # The straight column under an axial tip force is an equilibrium at any load: stable
    # below Euler's load, a saddle above, near it on both sides too; bent by a lateral
    # load it is stable. nq = 3 * elements spans DENSE_CHECK_MAX.
    chain = column(elements)
    assert abs(chain.nq - DENSE_CHECK_MAX) <= 3
    p, scale, rest = chain.parameters(), chain.stiffness_scale(), chain.rest()
    seen = set()
    for fraction in (0.5, 0.98, 1.02, 3.0):
        loads = [Force("tip", (-fraction * EULER, 0.0))]
        problem = problem_for(chain, loads, formulation="sparse")
        lv = load_values(loads)
        check = problem.verify(rest, p, lv, scale, eigenvalues=False)
        assert check.relative <= 1e-12  # straight: an equilibrium
        assert (check.stable, check.neutral) == dense_verdict(problem, rest, p, lv, scale)
        assert check.stable == (fraction < 1.0)
        seen.add(check.stable)
    assert seen == {True, False}


@pytest.mark.parametrize("elements", [3, 30])
def test_the_sparse_verdict_is_the_dense_one_on_bent_columns_and_on_their_saddles(elements):
    # Bent by a tip force past Euler's load with a lateral part, the loaded branch is
    # stable; the straight state under the same load (not balanced: the lateral part) has an
    # indefinite stiffness. Both verdicts agree on both.
    chain = column(elements)
    loads = [Force("tip", (-2.0 * EULER, 0.05 * EULER))]
    res = solve_equilibrium(chain, loads, formulation="sparse")
    assert res.converged and res.stable
    problem = problem_for(chain, loads, formulation="sparse")
    p, scale, lv = chain.parameters(), chain.stiffness_scale(), load_values(loads)
    for q, stable in ((res.q_vector, True), (chain.rest(), False)):
        check = problem.verify(q, p, lv, scale, eigenvalues=False)
        assert check.stable == dense_verdict(problem, q, p, lv, scale)[0] == stable
