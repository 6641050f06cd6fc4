"""The truncation estimate's refined solve (``n + 2`` on finer Magnus steps, started from
the coarse answer padded with zeros) is answered by the compiled Newton path, and its
answer is IPOPT's from the same start.

The refined model of two strips at ``n = 3`` joined by a Denavit-Hartenberg link, a point
along the first (which splits it in two stretches), has 45 coordinates, above
``NEWTON_MAX_NQ``: it had no Newton kernel, and IPOPT answered after 22 s of ``nlpsol``
construction. Its step (an exact Hessian through the Magnus steps, 8.7 M instructions)
carries the symbolic factorisation (77,000) easily, so the kernel is built
(:func:`~sc_casadi.solve.newton.newton_affordable`) and converges in 4 steps. A planar
chain of as many coordinates, whose step is light, keeps IPOPT.
"""

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Point,
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialPoint,
    solve_equilibrium,
)
from sc_casadi.analysis.spatial import rotation_angle, spatial_truncation
from sc_casadi.model.loads import load_values
from sc_casadi.model.spatial import SpatialLink
from sc_casadi.model.spatial_loads import SpatialGravity, SpatialMoment
from sc_casadi.scenario import load_scenario
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.newton import NEWTON_MAX_NQ, NEWTON_STATUS
from sc_casadi.solve.path import LoadPath

ROOT = Path(__file__).resolve().parent.parent


def _padded(coarse, fine_chain):
    """The coarse answer's coordinates for the refined chain, new terms at zero."""
    chain = coarse.chain
    return {name: (fine_chain.element(name).padded(q, chain.element(name))
                   if chain.element(name).kind == "flexure" else q)
            for name, q in coarse.q.items()}


def _assert_refined_is_newtons_and_ipopts(res):
    est = spatial_truncation(res)
    assert est.converged
    fine = est.refined
    assert fine.solver.method == "newton" and fine.solver.status == NEWTON_STATUS
    by_ipopt = LoadPath(fine.chain, res.loads, method="ipopt").solve(
        initial=_padded(res, fine.chain), load_factor=res.load_factor)
    assert by_ipopt.converged and by_ipopt.solver.method == "ipopt"
    length = fine.chain.characteristic_length()
    for name, q in fine.q.items():
        assert np.max(np.abs(q - by_ipopt.q[name]), initial=0.0) <= 1e-9, name
    for name, point in fine.points.items():
        other = by_ipopt.points[name]
        assert np.linalg.norm(point.position - other.position) / length <= 1e-9, name
        assert rotation_angle(point.rotation, other.rotation) <= 1e-9, name
    return fine


@pytest.mark.slow
def test_refined_solve_of_a_two_strip_dh_chain_takes_the_newton_path_and_equals_ipopt():
    # the chain of tests/test_spatial_verified_claims.py: sections 4 : 1 and 1 : 3, rest
    # curvature and twist, a point along the first strip, oblique tip force and moment,
    # self weight
    f1 = SpatialFlexure.from_section("b1", 0.1, E=2e9, width=0.004, thickness=0.001, nu=0.3,
                                     n=3, rest_curvature=(2.0, -3.0, 4.0), mass_per_length=1.0)
    f2 = SpatialFlexure.from_section("b2", 0.08, E=1e9, width=0.001, thickness=0.003, nu=0.4,
                                     n=3, rest_curvature=(-1.0, 5.0, 2.0), mass_per_length=1.0)
    soft, total = f1.EI_z, 0.18
    chain = SpatialChain([f1, SpatialLink("l", dh=(0.01, 35.0, 0.03, -60.0)), f2],
                         points={"tip": SpatialPoint("b2"), "knee": SpatialPoint("b1"),
                                 "along": SpatialPoint("b1", s=0.04)})
    res = solve_equilibrium(chain, [
        SpatialForce("tip", tuple(np.array((0.2, -0.6, 0.4)) * soft / total ** 2)),
        SpatialMoment("tip", tuple(np.array((-0.1, 0.3, 0.2)) * soft / total)),
        SpatialGravity(tuple(np.array((0.0, 0.0, -1.5)) * soft / total ** 3))])
    assert res.converged and res.stable
    fine = _assert_refined_is_newtons_and_ipopts(res)
    assert fine.chain.nq > NEWTON_MAX_NQ  # the case: above the plain limit


@pytest.mark.slow
def test_refined_solve_of_a_single_strip_with_a_moment_and_gravity_takes_the_newton_path():
    f = SpatialFlexure.from_section("b", 0.1, E=2e9, width=0.004, thickness=0.001, nu=0.3,
                                    n=3, rest_curvature=(1.0, -2.0, 3.0), mass_per_length=1.0)
    length = f.length
    chain = SpatialChain([f], points={"tip": SpatialPoint("b")})
    res = solve_equilibrium(chain, [
        SpatialMoment("tip", tuple(np.array((0.2, -0.4, 0.5)) * f.EI_z / length)),
        SpatialGravity(tuple(np.array((0.3, 0.0, -1.2)) * f.EI_z / length ** 3))])
    assert res.converged and res.stable
    _assert_refined_is_newtons_and_ipopts(res)


def test_a_planar_chain_above_newton_max_nq_with_a_light_step_keeps_ipopt():
    # 45 coordinates on three flexures (nested), a step of some thousands of instructions:
    # its symbolic factorisation would be most of it, so no Newton kernel
    chain = Chain([Flexure(f"f{i}", length=0.3, EI=1.0, n=15) for i in range(3)],
                  points={"tip": Point("f2")})
    loads = [Force("tip", (0.0, 0.5))]
    problem = problem_for(chain, loads)
    assert chain.nq > NEWTON_MAX_NQ and not problem.sparse
    assert problem.newton is None
    res = solve_equilibrium(chain, loads)
    assert res.converged and res.solver.method == "ipopt"


@pytest.mark.slow
def test_the_nlp_of_a_heavy_structure_gives_ipopt_the_derivatives_of_its_own_objective():
    # a spatial strip's Hessian is heavy: IPOPT's gradient and Hessian of the Lagrangian
    # come from the problem's frozen Functions, and are those of the NLP's objective (by
    # CasADi's own differentiation of it) at a bent, twisted point, weights not one
    f = SpatialFlexure.from_section("b", 0.1, E=2e9, width=0.004, thickness=0.001, nu=0.3,
                                    n=3, rest_curvature=(1.0, -2.0, 3.0), mass_per_length=1.0)
    chain = SpatialChain([f], points={"tip": SpatialPoint("b")})
    loads = [SpatialForce("tip", (0.3, -0.2, 0.5)),
             SpatialGravity((0.0, 0.0, -2.0))]
    problem = problem_for(chain, loads)
    nlp, given = problem.frozen_nlp()
    assert set(given) == {"grad_f", "jac_g", "hess_lag"}
    rng = np.random.default_rng(4)
    w = 10 ** rng.uniform(-1, 1, chain.nq)
    x = (chain.rest() + rng.normal(size=chain.nq) * 5.0) * w
    par = np.concatenate([chain.parameters(), load_values(loads), [7.0], w])
    assert par.size == nlp["p"].numel()
    objective = ca.Function("f", [nlp["x"], nlp["p"]], [nlp["f"], ca.gradient(nlp["f"], nlp["x"]),
                                                       ca.hessian(nlp["f"], nlp["x"])[0]])
    value, gradient, hessian = (np.array(a) for a in objective(x, par))
    f0, g = (np.array(a) for a in given["grad_f"](x, par))
    h = np.array(given["hess_lag"](x, par, 2.0, np.zeros(0)))
    assert f0 == pytest.approx(value, rel=1e-12)
    assert np.max(np.abs(g - gradient)) <= 1e-10 * np.max(np.abs(gradient))
    assert np.max(np.abs(h - 2.0 * np.triu(hessian))) <= 1e-10 * np.max(np.abs(hessian))
    assert np.max(np.abs(np.tril(h, -1))) == 0.0  # the upper triangle IPOPT reads


@pytest.mark.slow
def test_refined_solve_of_the_welded_cross_axis_hinge_takes_the_kkt_newton_path():
    # the shipped cross-axis pivot (two blades, a weld closing the loop): its refined model
    # has 40 coordinates and 6 multipliers, above NEWTON_MAX_NQ together, and a heavy step
    # (it had no KKT Newton kernel: IPOPT answered)
    sc = load_scenario(ROOT / "scenarios" / "cross-axis-hinge.yaml")
    res = solve_equilibrium(sc.chain, sc.loads)
    assert res.converged and res.stable
    fine = _assert_refined_is_newtons_and_ipopts(res)
    assert fine.chain.nq + problem_for(fine.chain, sc.loads).nc > NEWTON_MAX_NQ
