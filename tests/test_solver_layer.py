"""One solver layer: every analysis asks problem_for for its formulation, every formulation
keeps the Formulation protocol, and one verdict (verify.py) judges every answer."""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point, buckling_loads, solve_equilibrium
from sc_casadi.analysis import buckling as buckling_module
from sc_casadi.analysis import stiffness as stiffness_module
from sc_casadi.analysis.buckling import stiffness_curve
from sc_casadi.analysis.buckling_path import buckling_path
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.reference.studies import cantilever, constrained_column
from sc_casadi.solve import continuation as continuation_module
from sc_casadi.solve.batch import BatchSolver
from sc_casadi.solve.constrained import ConstrainedProblem
from sc_casadi.solve.formulation import Formulation, problem_for
from sc_casadi.solve.nested import EquilibriumProblem
from sc_casadi.solve.sparse import SparseEquilibriumProblem
from sc_casadi.solve.verify import (
    CONTINUATION_TOL,
    EIGEN_TOL,
    GRADIENT_TOL,
    UNVERIFIABLE,
    Verification,
    balanced,
    stability,
    verdict,
)

EULER = math.pi**2 / 4


def long_beam(count=30, n=2):
    """``count`` flexures in series, one unit long: "auto" solves it sparse."""
    els = [Flexure(f"f{i}", length=1.0 / count, EI=1.0, n=n) for i in range(count)]
    return Chain(els, points={"tip": Point(f"f{count - 1}", (0.0, 0.0))})


class Spy:
    """``problem_for`` that records what it was asked and what it gave."""

    def __init__(self, real):
        self.real, self.calls = real, []

    def __call__(self, chain, loads, *args, **kwargs):
        problem = self.real(chain, loads, *args, **kwargs)
        self.calls.append((kwargs, type(problem).__name__))
        return problem


@pytest.fixture
def spy(monkeypatch):
    def install(module):
        s = Spy(problem_for)
        monkeypatch.setattr(module, "problem_for", s)
        return s
    return install


def test_every_formulation_keeps_the_formulation_protocol():
    load = [Force("tip", (0.0, 1.0))]
    problems = [problem_for(cantilever(n=3), load), problem_for(long_beam(), load),
                problem_for(constrained_column("slider", 3), [Force("tip", (-1.0, 0.0))])]
    assert [type(p) for p in problems] == [EquilibriumProblem, SparseEquilibriumProblem,
                                           ConstrainedProblem]
    for problem in problems:
        assert isinstance(problem, Formulation)


def test_problem_for_never_gives_the_sparse_formulation_to_an_analysis_needing_the_hessian():
    load = [Force("tip", (0.0, 1.0))]
    assert isinstance(problem_for(long_beam(), load, hessian=True), EquilibriumProblem)
    with pytest.raises(Exception, match="dense Hessian"):
        problem_for(long_beam(), load, formulation="sparse", hessian=True)


def test_buckling_asks_problem_for_its_formulation(spy):
    s = spy(buckling_module)
    push = [Force("tip", (-1.0, 0.0))]
    buckling_loads(cantilever(n=3), push)
    buckling_loads(long_beam(), push, count=1)
    buckling_loads(constrained_column("slider", 3), push)
    assert [name for _, name in s.calls] == ["EquilibriumProblem", "SparseEquilibriumProblem",
                                            "ConstrainedProblem"]
    s.calls.clear()
    stiffness_curve(long_beam(), push, [0.0, 1.0])
    assert s.calls and all(kw.get("hessian") for kw, _ in s.calls)
    branch = spy(continuation_module)  # buckling_path walks the solver layer's Branch
    buckling_path(cantilever(n=3), push, max_factor=1.5 * EULER, num=4)
    assert branch.calls and all(kw.get("hessian") for kw, _ in branch.calls)
    assert all(name == "EquilibriumProblem" for _, name in s.calls)


def test_stiffness_asks_problem_for_its_formulation(spy):
    s = spy(stiffness_module)
    res = solve_equilibrium(long_beam(), [Force("tip", (0.0, 0.5))])
    tangent_stiffness(res, at="tip")
    assert [name for _, name in s.calls] == ["SparseEquilibriumProblem"]


def test_stiffness_of_a_sparse_chain_uses_the_reduced_hessian_and_matches_nested():
    chain, load = long_beam(), [Force("tip", (0.0, 0.5))]
    res = solve_equilibrium(chain, load)
    assert res.converged and res.stable
    sparse = tangent_stiffness(res, at="tip")
    problem = problem_for(chain, load, formulation="nested")
    k = np.array(problem.hessian(res.q_vector, chain.parameters(), np.array([0.0, 0.5])))
    k = 0.5 * (k + k.T)
    assert np.max(np.abs(sparse.joint_stiffness - k)) <= 1e-12 * np.max(np.abs(k))
    # The sparse problem's projection is what the stiffness used: no nested Hessian built.
    reduced, basis = problem_for(chain, load).projection(
        res.q_vector, chain.parameters(), np.array([0.0, 0.5]), chain.stiffness_scale())
    assert basis is None and np.array_equal(reduced, sparse.joint_stiffness)
    assert not sparse.singular and sparse.converged
    jac = stiffness_module.pose_jacobian_function(chain)(res.q_vector, chain.parameters())[1]
    jac = np.array(jac)[:3]
    assert np.allclose(sparse.cartesian_compliance, jac @ np.linalg.solve(k, jac.T),
                       rtol=1e-10, atol=1e-14)


def test_rest_pencils_of_every_formulation_give_the_euler_load():
    push = [Force("tip", (-1.0, 0.0))]
    chain = long_beam(count=30, n=3)
    dense = buckling_loads(chain, push, count=2)  # "auto": the sparse KKT pencil
    nested = buckling_module.rest_pencil(chain, push, hessian=True)
    assert not nested.sparse and nested.basis is None
    assert buckling_module.rest_pencil(chain, push).sparse
    lam = np.sort(np.linalg.eigvals(-np.linalg.solve(nested.k0, nested.k1)).real)
    lam = np.sort(1.0 / lam[lam > 1e-9])[:2]
    assert np.allclose(dense.load_factors, lam, rtol=1e-8)
    assert abs(dense.critical_load_factor / EULER - 1) < 1e-6


def test_the_constrained_rest_pencil_lives_on_the_null_space_of_the_constraints():
    pencil = buckling_module.rest_pencil(constrained_column("slider", 3),
                                         [Force("tip", (-1.0, 0.0))])
    z = pencil.basis
    assert z is not None and pencil.k0.shape == (z.shape[1], z.shape[1])
    assert np.allclose(z.T @ z, np.eye(z.shape[1]))
    assert pencil.violation <= 1e-12


def test_one_verdict_thresholds_for_single_solves_and_the_batch_kernel():
    rel = np.array([0.0, GRADIENT_TOL, 2 * GRADIENT_TOL, np.nan, np.inf])
    assert balanced(rel).tolist() == [True, True, False, False, False]
    assert balanced(CONTINUATION_TOL, CONTINUATION_TOL) and not balanced(2 * CONTINUATION_TOL,
                                                                         CONTINUATION_TOL)
    # The one rule's three bands, elementwise and for one number alike.
    smallest = [2 * EIGEN_TOL, EIGEN_TOL, 0.0, -0.5 * EIGEN_TOL, -EIGEN_TOL, -1.0, np.nan]
    stable, neutral = stability(np.array(smallest))
    assert stable.tolist() == [True, True, True, True, False, False, False]
    assert neutral.tolist() == [False, True, True, True, False, False, False]
    assert [stability(x) for x in smallest] == list(zip(stable.tolist(), neutral.tolist()))
    for r in rel:
        check = Verification(r, r, True, False, np.zeros(0), None)
        assert verdict(check, None, np.zeros(1)).converged == bool(balanced(r))
    assert not verdict(UNVERIFIABLE, None, np.zeros(1)).converged


def test_the_batch_kernel_and_a_single_solve_agree_on_their_verdict():
    chain, load = cantilever(n=3), [Force("tip", (0.0, 1.0))]
    batch = BatchSolver(chain, load, compile=False)
    out = batch.sweep([0.5, 1.0])
    single = solve_equilibrium(chain, load)
    assert bool(out.converged[-1]) == single.converged
    assert bool(balanced(out.relative_gradient_norm).all())
    assert bool(stability(out.min_pivot)[0].all()) == bool(out.stable.all())
