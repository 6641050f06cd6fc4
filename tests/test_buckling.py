"""Buckling loads, modes and the loaded path, each against a closed form or an elliptic integral."""

import json
import math

import numpy as np
import pytest
from numpy.polynomial import legendre as npleg
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from sc_casadi import (
    Chain,
    EquilibriumProblem,
    Flexure,
    Force,
    Link,
    Moment,
    Pin,
    Point,
    Tendon,
    solve_equilibrium,
    sweep_equilibrium,
)
from sc_casadi.analysis.buckling import (
    BucklingResult,
    buckling_loads,
    stiffness_curve,
)
from sc_casadi.analysis.buckling_path import PathResult, buckling_path
from sc_casadi.errors import LoadError, ModelError
from sc_casadi.model.loads import load_values

EULER = math.pi**2 / 4  # P L^2 / EI of the clamped-free column
AXIAL = [Force("tip", (-1.0, 0.0))]


def cantilever(n=3, length=1.0, EI=1.0, **kw):
    return Chain([Flexure("beam", length=length, EI=EI, n=n, **kw)],
                 points={"tip": Point("beam", (0.0, 0.0))})


def elastica_column(P, length=1.0, EI=1.0):
    """Post-buckled clamped-free column under an axial tip force P (Euler's elastica).

    With k = sin(alpha/2) (alpha the tip angle), sqrt(P L^2/EI) = K(k), tip x = L(2E(k)/K(k) - 1)
    and |tip y| = 2 k L / K(k); scipy's ellipk/ellipe take m = k^2.
    """
    root = math.sqrt(P * length**2 / EI)
    m = brentq(lambda m: ellipk(m) - root, 0.0, 1.0 - 1e-15, xtol=1e-15)
    k = math.sqrt(m)
    return 2 * math.asin(k), length * (2 * ellipe(m) / ellipk(m) - 1), 2 * k * length / ellipk(m)


# -- the paper's table and convergence ------------------------------------------------------
def test_two_parameter_buckling_load_is_2_4860():
    """Paper: n = 2 gives 2.4860..., +0.75 % over Euler."""
    res = buckling_loads(cantilever(2), AXIAL)
    assert res.critical_load_factor == pytest.approx(2.4859617, abs=1e-7)
    assert res.critical_load_factor / EULER - 1 == pytest.approx(0.0075, abs=5e-5)
    assert res.converged and res.message == ""


def test_three_parameter_buckling_load_is_2_4677():
    """Paper: n = 3 gives 2.4677..., +0.02 % over Euler (measured +0.0137 %)."""
    res = buckling_loads(cantilever(3), AXIAL)
    assert res.critical_load_factor == pytest.approx(2.4677382, abs=1e-7)
    assert 0 < res.critical_load_factor / EULER - 1 < 2e-4


def test_buckling_load_converges_to_euler_faster_than_geometrically():
    """Relative excess over pi^2/4, measured: n=2 7.52e-3, n=3 1.37e-4, n=4 1.37e-6,
    n=5 8.61e-9, n=6 3.75e-11, n=8 at rounding (1e-15). Successive ratios 55, 100, 159, 230,
    i.e. e(n+1) ~ e(n) / (6.4 (n+1)^2): super-geometric (spectral) convergence, as expected of a
    Ritz method whose exact mode (curvature ~ cos(pi s / 2L)) is an entire function. Always
    from above (a Ritz bound)."""
    errs = [buckling_loads(cantilever(n), AXIAL).critical_load_factor / EULER - 1
            for n in range(2, 7)]
    assert all(e > 0 for e in errs)
    ratios = [a / b for a, b in zip(errs, errs[1:])]
    assert all(b > a for a, b in zip(ratios, ratios[1:]))          # accelerating
    for n, r in zip(range(2, 6), ratios):
        assert 5.5 * (n + 1) ** 2 < r < 7.5 * (n + 1) ** 2
    assert abs(buckling_loads(cantilever(8), AXIAL).critical_load_factor / EULER - 1) < 1e-13


def test_higher_roots_approach_odd_squares_of_pi_over_two():
    """The k-th root tends to (2k-1)^2 pi^2/4 (higher Euler modes), each from above."""
    res = buckling_loads(cantilever(10), AXIAL, count=3)
    exact = np.array([1, 9, 25]) * EULER
    rel = res.load_factors / exact - 1
    assert np.all(rel >= -1e-14)
    assert rel[0] < 1e-14 and rel[1] < 1e-11 and rel[2] < 1e-7
    coarse = buckling_loads(cantilever(6), AXIAL, count=3).load_factors / exact - 1
    assert np.all(coarse > rel)


def test_cantilever_mode_is_the_legendre_projection_of_the_euler_mode():
    """Euler mode curvature ~ cos(pi s / 2L); its Legendre coefficients (2k+1) int kappa P_k ds,
    scaled to q_0 = 1, match the computed null vector (n=8: 2e-10)."""
    n = 8
    x, w = npleg.leggauss(40)
    kappa = np.cos(np.pi * (x + 1) / 4)
    q = np.array([(2 * k + 1) / 2 * np.sum(w * kappa * npleg.legval(x, np.eye(n)[k]))
                  for k in range(n)])
    mode = buckling_loads(cantilever(n), AXIAL).modes[0]["beam"]
    assert np.max(np.abs(mode - q / q[0])) < 1e-9


def test_si_units_give_the_dimensional_euler_load():
    """L = 20 mm, EI = 2e-4 N m^2: P_cr = pi^2 EI / (4 L^2) = pi^2/8 N."""
    res = buckling_loads(cantilever(6, length=0.02, EI=2e-4), AXIAL)
    assert res.critical_load_factor == pytest.approx(math.pi**2 * 2e-4 / (4 * 0.02**2), rel=1e-10)
    unit = buckling_loads(cantilever(6), AXIAL).critical_load_factor
    assert res.critical_load_factor == pytest.approx(unit * 2e-4 / 0.02**2, rel=1e-12)


def test_discrete_flexure_buckles_near_euler_converging_as_one_over_N_squared():
    """Rigid segments with midpoint springs: measured relative error -3.21e-3 (N=8), -8.03e-4,
    -2.01e-4, -5.02e-5 (N=64): from below, each doubling divides it by 4.00 (1/N^2)."""
    errs = [buckling_loads(cantilever(model="discrete", segments=N), AXIAL)
            .critical_load_factor / EULER - 1 for N in (8, 16, 32, 64)]
    assert all(e < 0 for e in errs)
    for a, b in zip(errs, errs[1:]):
        assert a / b == pytest.approx(4.0, rel=0.01)
    assert abs(errs[-1]) < 6e-5


def test_prbm_buckling_load_is_k_theta():
    """PRBM 1R: V = gamma K_theta EI/(2L) q^2 + P (L - gamma L + gamma L cos q), so
    P_cr = K_theta EI / L^2 = 2.65 (gamma cancels), 7.4 % above Euler."""
    res = buckling_loads(cantilever(model="prbm", length=2.0, EI=3.0), AXIAL)
    assert res.critical_load_factor == pytest.approx(2.65 * 3.0 / 4.0, rel=1e-13)


def test_pin_column_critical_load_is_k_over_l():
    """Rigid link l on a pin with spring k, axial end force: V = k q^2/2 + P l cos q,
    K = k - P l, P_cr = k / l, a single root; mode = the pin angle."""
    k, length = 3.0, 0.4
    chain = Chain([Pin("hinge", stiffness=k), Link("arm", length=length)],
                  points={"end": Point("arm", (0.0, 0.0))})
    res = buckling_loads(chain, [Force("end", (-1.0, 0.0))])
    assert res.critical_load_factor == pytest.approx(k / length, rel=1e-14)
    assert res.load_factors.size == 1 and res.negative_load_factors.size == 0
    assert res.modes[0]["hinge"].tolist() == [1.0]
    assert "no root" not in res.message


def test_two_link_column_roots_are_three_minus_plus_root_five_over_two():
    """Two unit links on unit springs, axial end force: V = (q1^2 + q2^2)/2
    + P (cos q1 + cos(q1 + q2)), K = [[1 - 2P, -P], [-P, 1 - P]], det = 1 - 3P + P^2."""
    chain = Chain([Pin("p1", stiffness=1.0), Link("l1", length=1.0),
                   Pin("p2", stiffness=1.0), Link("l2", length=1.0)],
                  points={"end": Point("l2", (0.0, 0.0))})
    res = buckling_loads(chain, [Force("end", (-1.0, 0.0))])
    exact = [(3 - math.sqrt(5)) / 2, (3 + math.sqrt(5)) / 2]
    assert np.allclose(res.load_factors, exact, rtol=1e-14, atol=0)
    # first mode: (1 - 2P) v1 = P v2  ->  v2 / v1 = 1/P - 2 = (sqrt 5 - 1)/2, 1 / golden ratio
    m = res.modes[0]
    assert m["p1"][0] == 1.0
    assert m["p2"][0] == pytest.approx((math.sqrt(5) - 1) / 2, rel=1e-12)


def test_tendon_anchored_at_the_base_buckles_the_flexure_at_pi_squared():
    """A tendon from the clamp to the tip pushes the tip towards the base: a force directed at
    a fixed point a distance c behind the tip buckles a cantilever where
    tan kL = kL (1 - c/L) (beam-column with the lateral component P w(L)/c); c = L gives
    kL = pi, P = pi^2 EI/L^2, four times Euler; the higher roots are (j pi)^2 (n = 8: the
    second is 4.6e-8 high)."""
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=8)],
                  points={"tip": Point("beam", (0.0, 0.0)), "anchor": Point("base", (0.0, 0.0))})
    res = buckling_loads(chain, [Tendon(1.0, ("anchor", "tip"))], count=2)
    assert res.critical_load_factor == pytest.approx(math.pi**2, rel=1e-9)
    assert 0 < res.load_factors[1] / (4 * math.pi**2) - 1 < 1e-7


# -- the two routes, any chain ---------------------------------------------------------------
def multi_joint():
    chain = Chain(
        [Flexure("a", length=1.0, EI=1.0, n=3), Link("l1", length=0.3),
         Pin("p", stiffness=2.0, rest_angle_deg=10.0), Link("l2", length=0.5, angle_deg=-20.0),
         Flexure("b", length=0.7, EI=0.5, n=2)],
        points={"mid": Point("l1", (0.1, 0.05)), "tip": Point("b", (0.0, 0.0))},
    )
    loads = [Force("mid", (0.8, 0.1)), Force("tip", (-1.0, 0.2))]
    return chain, loads


def test_root_find_and_eigenvalue_routes_agree_on_a_multi_joint_chain():
    """Two flexures, a sprung pin with a rest angle, forces at two points: every root of
    det K (inertia bracket + casadi Newton) matches 1/mu of -K_el^-1 K_load to 1e-9 (measured
    ~1e-15), on both sides; every mode is a null vector of K(lambda)."""
    chain, loads = multi_joint()
    res = buckling_loads(chain, loads, count=chain.nq)
    assert res.converged
    assert res.load_factors.size >= 2 and res.negative_load_factors.size >= 1
    assert np.allclose(res.load_factors, res.eigenvalue_load_factors, rtol=1e-9, atol=0)
    assert np.allclose(res.negative_load_factors, res.eigenvalue_negative_load_factors,
                       rtol=1e-9, atol=0)
    assert np.all(np.diff(res.load_factors) > 0)
    assert np.all(np.diff(-res.negative_load_factors) > 0)
    problem = EquilibriumProblem.of(chain, loads)
    _, kel, kl = (np.array(m) for m in problem.stiffness(chain.rest(), chain.parameters(),
                                                         load_values(loads)))
    for lam, mode in zip(np.r_[res.load_factors, res.negative_load_factors],
                         res.modes + res.negative_modes):
        v = chain.stack(mode, default=np.zeros(chain.nq))
        assert np.linalg.norm((kel + lam * kl) @ v) < 1e-10 * np.linalg.norm(kel) * np.max(abs(v))
        assert np.max(np.abs(v)) == pytest.approx(1.0) and v[np.argmax(np.abs(v))] > 0
    assert "do work at rest" in res.message      # lateral components: a linearised estimate


def test_all_roots_below_max_factor_are_returned():
    chain, loads = multi_joint()
    every = buckling_loads(chain, loads, count=chain.nq)
    bound = float(every.load_factors[1]) * 1.01
    res = buckling_loads(chain, loads, max_factor=bound)
    assert np.allclose(res.load_factors, every.load_factors[:2], rtol=1e-12)
    assert res.max_factor == bound


def test_tension_has_no_positive_buckling_load_and_buckles_when_reversed():
    """An answer, not a failure: critical None, converged True, and the reversed pattern's
    root is the compressive Euler load."""
    res = buckling_loads(cantilever(3), [Force("tip", (1.0, 0.0))])
    assert res.critical_load_factor is None and res.converged
    assert "tension" in res.message
    assert res.negative_load_factors[0] == pytest.approx(-2.4677382, abs=1e-7)
    d = res.as_dict()
    assert d["critical_load_factor"] is None and d["converged"] is True
    json.dumps(d, allow_nan=False)


def test_no_root_below_a_low_bound_says_so():
    res = buckling_loads(cantilever(3), AXIAL, max_factor=2.0)
    assert res.critical_load_factor is None and res.converged
    assert "below max_factor = 2" in res.message


def test_free_mechanism_has_no_buckling_load_and_says_why():
    chain = Chain([Pin("hinge"), Link("arm", length=1.0)], points={"end": Point("arm")})
    res = buckling_loads(chain, [Force("end", (-1.0, 0.0))])
    assert res.critical_load_factor is None and not res.converged
    assert "free mechanism" in res.message and "hinge" in res.message


def test_stiffness_curve_determinant_is_the_product_over_roots():
    """det K(lam) / det K_el = prod (1 - lam / lam_i) over all roots (both signs)."""
    chain, loads = multi_joint()
    res = buckling_loads(chain, loads, count=chain.nq)
    roots = np.r_[res.load_factors, res.negative_load_factors]
    lam = np.linspace(-1.0, 3.0, 9)
    f, mins, dets = stiffness_curve(chain, loads, lam)
    assert np.allclose(dets, [np.prod(1 - x / roots) for x in lam], rtol=1e-9, atol=1e-12)
    stable = (lam > res.negative_load_factors[0]) & (lam < res.load_factors[0])
    assert np.all((mins > 0) == stable) and np.all(dets[stable] > 0)
    _, mins, dets = stiffness_curve(cantilever(3), AXIAL, [0.0, 2.4677381625245727, 3.0])
    assert dets[0] == 1.0 and abs(dets[1]) < 1e-12 and dets[2] < 0 and mins[2] < 0


def test_bad_arguments_raise_value_errors():
    with pytest.raises(ModelError):
        buckling_loads(cantilever(2), AXIAL, max_factor=-1.0)
    with pytest.raises(ModelError):
        buckling_loads(cantilever(2), AXIAL, count=0)
    with pytest.raises(ModelError):
        buckling_loads(cantilever(2), AXIAL, max_factor=float("nan"))
    with pytest.raises(LoadError):
        buckling_loads(cantilever(2), [Force("nowhere", (-1.0, 0.0))])
    with pytest.raises(ModelError):
        buckling_path(cantilever(2), AXIAL, max_factor=0.0)
    with pytest.raises(ModelError):
        buckling_path(cantilever(2), AXIAL, max_factor=3.0, num=1)
    with pytest.raises(ModelError):
        buckling_path(cantilever(2), AXIAL, max_factor=3.0, perturbation=-0.1)
    rigid = Chain([Link("arm", length=1.0)], points={"end": Point("arm")})
    with pytest.raises(ModelError, match="no joint coordinates"):
        buckling_path(rigid, [Force("end", (-1.0, 0.0))], max_factor=1.0)
    assert "no joint coordinates" in buckling_loads(rigid, [Force("end", (-1.0, 0.0))]).message


def test_buckling_result_as_dict_is_json_ready():
    res = buckling_loads(cantilever(3), AXIAL)
    d = res.as_dict()
    assert isinstance(res, BucklingResult)
    assert set(d) == {"type", "converged", "critical_load_factor", "load_factors",
                      "negative_load_factors", "eigenvalue_load_factors", "modes", "message"}
    assert d["type"] == "buckling" and list(d["modes"][0]) == ["beam"]
    assert json.loads(json.dumps(d, allow_nan=False))["critical_load_factor"] == pytest.approx(
        2.4677382, abs=1e-7)


# -- past buckling -----------------------------------------------------------------------------
@pytest.mark.parametrize("ratio", [1.5, 3.0])
@pytest.mark.parametrize("n, tol_deg, tol_pos", [(6, 1e-4, 1e-5), (8, 1e-5, 1e-6)])
def test_post_buckled_cantilever_from_rest_is_stable_and_matches_the_elastica(ratio, n, tol_deg,
                                                                            tol_pos):
    """Loading from rest past P_cr the solver leaves the straight saddle and lands on the bent
    stable branch; measured errors at 3 x P_cr: n=6 2.6e-5 deg / 4e-6 L, n=8 2.2e-6 deg / 1e-7 L."""
    P = ratio * EULER
    alpha, tx, ty = elastica_column(P)
    res = solve_equilibrium(cantilever(n), [Force("tip", (-P, 0.0))])
    assert res.converged and res.stable
    assert math.degrees(abs(res.frames["beam"].angle)) == pytest.approx(math.degrees(alpha),
                                                                       abs=tol_deg)
    assert res.points["tip"].x == pytest.approx(tx, abs=tol_pos)
    assert abs(res.points["tip"].y) == pytest.approx(ty, abs=tol_pos)


def test_buckling_path_detects_the_bifurcation_at_euler_and_the_stable_post_buckled_branch():
    """n = 8: the straight state loses stability at 2.4674011 (a pitchfork: the axial load does
    no first-order work along the mode); the post-buckled branch matches the elastica."""
    path = buckling_path(cantilever(8), AXIAL, max_factor=3 * EULER, num=25)
    assert isinstance(path, PathResult) and path.converged
    assert len(path.critical_points) == 1
    cp = path.critical_points[0]
    assert cp.kind == "bifurcation" and cp.refined
    assert cp.load_factor == pytest.approx(EULER, rel=1e-12)
    assert cp.load_sensitivity == 0.0
    assert path.min_eigenvalues[0] > 0 and path.min_eigenvalues[-1] < 0
    assert path.negative_counts[0] == 0 and path.negative_counts[-1] == 1
    assert all(abs(c.q_vector).max() == 0.0 for c in path.cases)   # the straight branch is kept
    assert not path.cases[-1].stable
    assert path.post_buckled.stable and path.post_buckled.converged
    assert np.all(path.post_buckled_load_factors > EULER)
    for lam, case in zip(path.post_buckled_load_factors, path.post_buckled_cases):
        alpha, tx, _ = elastica_column(lam)
        assert abs(case.frames["beam"].angle) == pytest.approx(alpha, abs=1e-6)
        assert case.points["tip"].x == pytest.approx(tx, abs=1e-6)
    d = path.as_dict()
    assert d["critical_points"][0]["kind"] == "bifurcation"
    json.dumps(d, allow_nan=False)


def test_pin_column_path_bifurcates_at_k_over_l_and_post_buckles_to_q_over_sin_q():
    """Post-buckled pin column: k q = P l sin q, i.e. q / sin q = P l / k."""
    k, length = 2.0, 0.5
    chain = Chain([Pin("hinge", stiffness=k), Link("arm", length=length)],
                  points={"end": Point("arm", (0.0, 0.0))})
    path = buckling_path(chain, [Force("end", (-1.0, 0.0))], max_factor=3 * k / length, num=13)
    (cp,) = path.critical_points
    assert cp.kind == "bifurcation" and cp.load_factor == pytest.approx(k / length, rel=1e-12)
    for lam, case in zip(path.post_buckled_load_factors, path.post_buckled_cases):
        q = abs(case.q["hinge"][0])
        assert case.stable and q / math.sin(q) == pytest.approx(lam * length / k, rel=1e-9)


def test_reversed_pattern_path_buckles_at_the_negative_root():
    """A tension pattern followed to negative load factors is a compression: it bifurcates at
    the negative root of the linear analysis (the straight path is exact here)."""
    tension = [Force("tip", (1.0, 0.0))]
    root = buckling_loads(cantilever(4), tension).negative_load_factors[0]
    path = buckling_path(cantilever(4), tension, max_factor=-4.0, num=9)
    (cp,) = path.critical_points
    assert cp.kind == "bifurcation" and cp.load_factor == pytest.approx(root, rel=1e-12)
    assert path.post_buckled.stable and np.all(path.post_buckled_load_factors < root)


def test_imperfect_multi_joint_path_has_no_critical_point_and_stays_stable():
    """Lateral force components: the loaded path bends from the start (no bifurcation) and,
    here, below the linearised estimate's first root, stays stable."""
    chain, loads = multi_joint()
    lam1 = buckling_loads(chain, loads).critical_load_factor
    path = buckling_path(chain, loads, max_factor=0.5 * lam1, num=6)
    assert path.converged and not path.critical_points
    assert all(c.stable for c in path.cases) and path.post_buckled is None


def test_curling_under_tension_has_a_limit_point_where_the_loaded_path_snaps():
    """Tip tension with a clockwise tip moment (ratio 1 : -1) curls the strip until the branch
    folds (n = 3, near load factor 4.8636) and snaps into a loop. Independent checks: the
    core's adaptive minimiser sweep reports its snap-through there; at the refined point the
    gradient vanishes and K is singular along a mode the load works on."""
    chain = cantilever(3)
    loads = [Force("tip", (1.0, 0.0)), Moment("beam", -1.0)]
    path = buckling_path(chain, loads, max_factor=8.0, num=33)
    (cp,) = path.critical_points
    assert cp.kind == "limit point" and cp.refined and cp.load_sensitivity > 0.1
    sweep = sweep_equilibrium(chain, loads, np.linspace(0, 8, 17))
    snaps = [float(e.split()[-1]) for c in sweep.cases for e in c.events if "snap" in e]
    assert snaps and snaps[0] == pytest.approx(cp.load_factor, abs=1e-3)
    problem = EquilibriumProblem.of(chain, loads)
    lv = load_values(loads) * cp.load_factor
    q = cp.equilibrium.q_vector
    assert np.max(np.abs(np.array(problem.gradient(q, chain.parameters(), lv)))) < 1e-10
    assert np.min(np.abs(np.linalg.eigvalsh(np.array(problem.hessian(q, chain.parameters(),
                                                                      lv))))) < 1e-9
    before = [c for f, c in zip(path.load_factors, path.cases) if f < cp.load_factor][-1]
    after = [c for f, c in zip(path.load_factors, path.cases) if f > cp.load_factor][0]
    assert before.frames["beam"].angle_deg > -180 and after.frames["beam"].angle_deg < -300
    assert any("snapped" in e for e in after.events)
    assert all(c.stable for c in path.cases)          # the loaded path is stable throughout
    assert path.post_buckled is None and "no bifurcation" in path.message


def test_a_numerically_zero_load_pattern_has_no_critical_factor_and_is_explained():
    """A subnormal load (1e-318) would put the critical factor beyond floating point."""
    res = buckling_loads(cantilever(3), [Force("tip", (-1e-318, 0.0))])
    assert res.critical_load_factor is None and res.converged
    assert "treated as zero" in res.message
