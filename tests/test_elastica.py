"""Tests of the exact elastica reference, each against an independent reference.

The references are closed forms (circular arcs, linear beam theory, the elliptic-integral
solutions of Bisshopp & Drucker and of the Euler elastica, Jacobi elliptic functions) evaluated
with scipy.special, and a shooting method written here with scipy.integrate.solve_ivp and
scipy.optimize.brentq. None of them calls the module under test.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipe, ellipeinc, ellipj, ellipk, ellipkinc, eval_legendre

from sc_casadi.reference.elastica import (
    ElasticaError,
    ElasticaSolution,
    solve_elastica,
    solve_elastica_for_tip_angle,
)

TOL = 1e-8  # tip position (in units of L) and angle (rad); the module aims at ~1e-9
EULER = math.pi**2 / 4  # buckling load of the cantilever, in EI/L^2


# ----------------------------------------------------------------------------------------------
# Independent references


def bisshopp_drucker(alpha):
    """Cantilever with a tip force P perpendicular to its undeformed axis, alpha = P L^2/EI.

    Returns (x/L, delta/L, theta0): horizontal tip position, tip deflection along the force,
    tip rotation. With 1 + sin(theta) = 2 k^2 sin^2(psi), k^2 = (1 + sin(theta0))/2:
    sqrt(alpha) = K(k) - F(psi1, k), x/L = sqrt(2 sin(theta0)/alpha),
    delta/L = 1 - 2 (E(k) - E(psi1, k))/sqrt(alpha), sin(psi1) = 1/(k sqrt 2).
    """

    def parts(theta0):
        m = (1.0 + math.sin(theta0)) / 2.0
        return m, math.asin(1.0 / math.sqrt(1.0 + math.sin(theta0)))

    def f(theta0):
        m, psi1 = parts(theta0)
        return ellipk(m) - ellipkinc(psi1, m) - math.sqrt(alpha)

    theta0 = brentq(f, 1e-12, math.pi / 2, xtol=1e-15, rtol=1e-15, maxiter=500)
    m, psi1 = parts(theta0)
    x = math.sqrt(2.0 * math.sin(theta0) / alpha)
    delta = 1.0 - 2.0 * (ellipe(m) - ellipeinc(psi1, m)) / math.sqrt(alpha)
    return x, delta, theta0


def euler_elastica(alpha):
    """First post-buckled mode of a cantilever under an axial compressive tip force.

    alpha = P L^2/EI > pi^2/4. sqrt(alpha) = K(k), tip angle 2 asin(k), x/L = 2E(k)/K(k) - 1,
    y/L = 2k/K(k). Returns (m = k^2, x/L, y/L, tip angle).
    """
    m = brentq(lambda m: ellipk(m) - math.sqrt(alpha), 0.0, 1.0 - 1e-15, xtol=1e-16, maxiter=500)
    k = math.sqrt(m)
    K = ellipk(m)
    return m, 2.0 * ellipe(m) / K - 1.0, 2.0 * k / K, 2.0 * math.asin(k)


def euler_elastica_shape(alpha, s):
    """Shape of the first post-buckled mode (L = EI = 1) from Jacobi elliptic functions.

    sin(phi/2) = k sn(lam s), kappa = 2 k lam cn(lam s), y = 2k (1 - cn(lam s))/lam,
    x = (2 E(am(lam s), k) - lam s)/lam, lam = sqrt(alpha) = K(k).
    """
    m = euler_elastica(alpha)[0]
    k, lam = math.sqrt(m), math.sqrt(alpha)
    sn, cn, _, am = ellipj(lam * s, m)
    return {
        "phi": 2.0 * np.arcsin(k * sn),
        "kappa": 2.0 * k * lam * cn,
        "x": (2.0 * ellipeinc(am, m) - lam * s) / lam,
        "y": 2.0 * k * (1.0 - cn) / lam,
    }


def _rhs_from_tip(P, direction):
    """Elastica ODE in tau = 1 - s (L = EI = 1): phi, kappa, x - x_tip, y - y_tip."""

    def rhs(_, u):
        phi, kappa = u[0], u[1]
        return [-kappa, -P * math.sin(phi - direction), -math.cos(phi), -math.sin(phi)]

    return rhs


def scipy_paper_mode(tip_angle, direction, moment=0.0, dP=0.1, P_max=50.0):
    """Smallest P >= 0 with phi(0) = 0 when shooting from the tip, by solve_ivp + brentq.

    Returns (P, x_tip, y_tip).
    """

    def from_tip(P):
        sol = solve_ivp(
            _rhs_from_tip(P, direction),
            (0.0, 1.0),
            [tip_angle, moment, 0.0, 0.0],
            method="DOP853",
            rtol=1e-13,
            atol=1e-13,
        )
        return sol.y[:, -1]

    g_prev, P_prev = from_tip(0.0)[0], 0.0
    P = dP
    while P <= P_max:
        g = from_tip(P)[0]
        if g * g_prev < 0.0:
            break
        g_prev, P_prev = g, P
        P += dP
    else:
        raise AssertionError("reference found no root")
    P_root = brentq(lambda q: from_tip(q)[0], P_prev, P, xtol=1e-14, rtol=1e-15)
    base = from_tip(P_root)
    return P_root, -base[2], -base[3]


def scipy_forward_from_base(sol: ElasticaSolution):
    """Integrate from the clamped base with kappa(0) = sol.base_curvature (any L, EI).

    Returns the tip state (x, y, phi, kappa) of the independent integration.
    """
    L, EI = sol.length, sol.EI
    fx, fy = sol.force

    def rhs(_, u):
        x, y, phi, kappa = u
        return [math.cos(phi), math.sin(phi), kappa, (fx * math.sin(phi) - fy * math.cos(phi)) / EI]

    out = solve_ivp(
        rhs, (0.0, L), [0.0, 0.0, 0.0, sol.base_curvature], method="DOP853", rtol=1e-13, atol=1e-13
    )
    return out.y[:, -1]


# ----------------------------------------------------------------------------------------------
# Closed forms


@pytest.mark.parametrize("a", [0.3, 1.0, math.pi / 2, math.pi, 1.5 * math.pi, 2.0 * math.pi])
def test_pure_tip_moment_gives_circular_arc(a):
    sol = solve_elastica(moment=a)  # L = EI = 1, so a = M L / EI
    assert sol.tip_x == pytest.approx(math.sin(a) / a, abs=TOL)
    assert sol.tip_y == pytest.approx((1.0 - math.cos(a)) / a, abs=TOL)
    assert sol.tip_angle == pytest.approx(a, abs=TOL)
    assert sol.base_curvature == pytest.approx(a, abs=TOL)
    shape = sol.sample(9)
    np.testing.assert_allclose(shape["kappa"], a, atol=TOL)
    np.testing.assert_allclose(shape["phi"], a * shape["s"], atol=TOL)
    np.testing.assert_allclose(shape["x"], np.sin(a * shape["s"]) / a, atol=TOL)
    np.testing.assert_allclose(shape["y"], (1.0 - np.cos(a * shape["s"])) / a, atol=TOL)


def test_full_circle_moment_closes_the_loop():
    L, EI = 2.0, 3.0
    sol = solve_elastica(moment=2.0 * math.pi * EI / L, length=L, EI=EI)  # M L / EI = 2 pi
    assert abs(sol.tip_x) < TOL * L and abs(sol.tip_y) < TOL * L
    assert sol.tip_angle == pytest.approx(2.0 * math.pi, abs=TOL)
    assert sol.base_curvature == pytest.approx(2.0 * math.pi / L, abs=TOL)


def test_small_transverse_load_matches_linear_beam_theory():
    rel_errors = []
    for P in (0.01, 0.05, 0.1):
        sol = solve_elastica(force=(0.0, P))
        err_y = sol.tip_y / (P / 3.0) - 1.0  # deflection P L^3 / (3 EI)
        err_angle = sol.tip_angle / (P / 2.0) - 1.0  # tip angle P L^2 / (2 EI)
        err_short = (1.0 - sol.tip_x) / (P**2 / 15.0) - 1.0  # shortening int (y')^2/2
        for err in (err_y, err_angle, err_short):
            assert abs(err) <= 0.25 * P**2 + 1e-7
        rel_errors.append((err_y, err_angle))
    # the error is second order in P: halving P quarters it
    for k in range(2):
        ratio = rel_errors[2][k] / rel_errors[1][k]
        assert ratio == pytest.approx((0.1 / 0.05) ** 2, rel=0.02)


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0, 10.0])
def test_large_transverse_load_matches_elliptic_integral_solution(alpha):
    x, delta, theta0 = bisshopp_drucker(alpha)
    sol = solve_elastica(force=(0.0, -alpha))  # downwards, loaded from rest
    assert sol.tip_x == pytest.approx(x, abs=TOL)
    assert sol.tip_y == pytest.approx(-delta, abs=TOL)
    assert sol.tip_angle == pytest.approx(-theta0, abs=TOL)
    # the other sign of the force mirrors the shape
    up = solve_elastica(force=(0.0, alpha))
    assert up.tip_y == pytest.approx(delta, abs=TOL)
    assert up.tip_angle == pytest.approx(theta0, abs=TOL)


@pytest.mark.parametrize(("factor", "guess"), [(1.2, 1.0), (2.0, 2.0)])
def test_post_buckled_axial_compression_matches_elliptic_integral_solution(factor, guess):
    alpha = factor * EULER
    _, x, y, tip_angle = euler_elastica(alpha)
    assert abs(tip_angle - guess) < 0.4  # the guess is rough, not the answer
    sol = solve_elastica(force=(-alpha, 0.0), tip_angle_guess=guess)
    assert sol.tip_x == pytest.approx(x, abs=TOL)
    assert sol.tip_y == pytest.approx(y, abs=TOL)
    assert sol.tip_angle == pytest.approx(tip_angle, abs=TOL)
    assert sol.base_curvature == pytest.approx(
        2.0 * math.sqrt(euler_elastica(alpha)[0]) * math.sqrt(alpha), abs=TOL
    )
    mirrored = solve_elastica(force=(-alpha, 0.0), tip_angle_guess=-guess)
    assert mirrored.tip_y == pytest.approx(-y, abs=TOL)


def test_axial_compression_loaded_from_rest_stays_straight():
    sol = solve_elastica(force=(-2.0 * EULER, 0.0))
    assert (sol.tip_x, sol.tip_y, sol.tip_angle) == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)


def test_sampled_shape_matches_jacobi_elliptic_closed_form():
    alpha = 2.0 * EULER
    shape = solve_elastica(force=(-alpha, 0.0), tip_angle_guess=2.0).sample(41)
    np.testing.assert_allclose(shape["s"], np.linspace(0.0, 1.0, 41), atol=1e-15)
    ref = euler_elastica_shape(alpha, shape["s"])
    for key in ("phi", "kappa", "x", "y"):
        np.testing.assert_allclose(shape[key], ref[key], atol=TOL, err_msg=key)


def scipy_stability_margin(sol: ElasticaSolution, num=400):
    """Smallest Jacobi field value on [0, L] (L = EI = 1), from the tip with solve_ivp.

    The second variation of the potential is int EI h'^2 + (fx cos phi + fy sin phi) h^2 ds
    with h(0) = 0; it is positive definite iff the Jacobi field EI h'' = (fx cos phi +
    fy sin phi) h with the free-end conditions h(L) = 1, h'(L) = 0 has no zero on [0, L].
    Also returns the base angle phi(0) of the same integration (an equilibrium check).
    """
    fx, fy = sol.force

    def rhs(_, u):  # tau = L - s: phi, kappa, h, h'
        phi, kappa, h, dh = u
        c = fx * math.cos(phi) + fy * math.sin(phi)
        return [-kappa, -(fx * math.sin(phi) - fy * math.cos(phi)), -dh, -c * h]

    tau = np.linspace(0.0, 1.0, num)
    out = solve_ivp(
        rhs,
        (0.0, 1.0),
        [sol.tip_angle, sol.moment, 1.0, 0.0],
        t_eval=tau,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    return out.y[2].min(), out.y[0, -1]


@pytest.mark.parametrize(
    ("force", "moment"),
    [
        ((-10.0, 0.5), -0.3),  # compressed past buckling, bent the other way by the moment
        ((-30.0, 1.0), 0.0),  # far past buckling, slightly off axis
        ((-3.0, -0.3), 1.2),
        ((0.0, -10.0), 0.0),
        ((-3.77, -1.01), 0.0),  # case B, theta = 105 deg: bends the other way from rest
    ],
)
def test_loading_from_rest_ends_on_a_stable_equilibrium(force, moment):
    sol = solve_elastica(force, moment)
    margin, base_angle = scipy_stability_margin(sol)
    assert abs(base_angle) < TOL  # an equilibrium, by an independent integration
    assert margin > 0.0  # and a stable one (no conjugate point)


def scipy_residual_roots(force, moment, tip_angles):
    """Sign changes of phi(0) over a grid of tip angles, shooting from the tip with solve_ivp."""
    fx, fy = force

    def residual(phi_tip):
        def rhs(_, u):
            return [-u[1], -(fx * math.sin(u[0]) - fy * math.cos(u[0]))]

        out = solve_ivp(rhs, (0.0, 1.0), [phi_tip, moment], method="DOP853", rtol=1e-12, atol=1e-12)
        return out.y[0, -1]

    r = np.array([residual(t) for t in tip_angles])
    return tip_angles[:-1][np.sign(r[:-1]) != np.sign(r[1:])]


def test_loading_path_with_a_snap_raises_and_a_guess_finds_the_far_equilibrium():
    force, moment = (0.0, 6.0), -4.0  # the moment bends it down, the force lifts the tip
    with pytest.raises(ElasticaError, match="limit point"):
        solve_elastica(force, moment)
    # independent check of the limit point: the branch from rest (tip angle -lam at small
    # load lam) meets another one and both disappear between load factors 0.78 and 0.85
    grid = np.linspace(-3.5, 0.5, 81)
    before = scipy_residual_roots((0.0, 0.78 * 6.0), 0.78 * moment, grid)
    assert len(before) == 2 and np.all((before > -1.7) & (before < -1.0))
    assert len(scipy_residual_roots((0.0, 0.85 * 6.0), 0.85 * moment, grid)) == 0
    # at full load the equilibrium that remains is wound the other way, past -3 pi / 2
    far = solve_elastica(force, moment, tip_angle_guess=-5.0)
    assert far.tip_angle < -1.5 * math.pi
    x, y, phi, kappa = scipy_forward_from_base(far)
    assert (x, y, phi, kappa) == pytest.approx(
        (far.tip_x, far.tip_y, far.tip_angle, moment), abs=TOL
    )


# ----------------------------------------------------------------------------------------------
# The paper's mode: tip angle and force direction given, force magnitude found


@pytest.mark.parametrize("direction_deg", [0.0, 45.0, 150.0, 270.0])
def test_paper_mode_recovers_the_moment_only_case(direction_deg):
    sol = solve_elastica_for_tip_angle(math.pi / 2, math.radians(direction_deg), moment=math.pi / 2)
    assert sol.force_magnitude == pytest.approx(0.0, abs=1e-9)
    a = math.pi / 2
    assert sol.tip_x == pytest.approx(math.sin(a) / a, abs=TOL)
    assert sol.tip_y == pytest.approx((1.0 - math.cos(a)) / a, abs=TOL)
    assert sol.tip_angle == pytest.approx(a, abs=1e-12)


@pytest.mark.parametrize("theta_deg", [20.0, 60.0, 105.0])
def test_paper_mode_force_only_case_b(theta_deg):
    direction = math.radians(90.0 + theta_deg)
    sol = solve_elastica_for_tip_angle(math.pi / 2, direction)
    P = sol.force_magnitude
    assert sol.force == pytest.approx((P * math.cos(direction), P * math.sin(direction)), abs=1e-15)
    assert sol.tip_angle == pytest.approx(math.pi / 2, abs=1e-12)
    # independent reference: shooting with solve_ivp and brentq
    P_ref, x_ref, y_ref = scipy_paper_mode(math.pi / 2, direction)
    assert P == pytest.approx(P_ref, rel=1e-9)
    assert sol.tip_x == pytest.approx(x_ref, abs=TOL)
    assert sol.tip_y == pytest.approx(y_ref, abs=TOL)
    # the forward solve at the returned force agrees, selecting the branch by its tip angle
    forward = solve_elastica(sol.force, tip_angle_guess=math.pi / 2)
    assert (forward.tip_x, forward.tip_y, forward.tip_angle) == pytest.approx(
        (sol.tip_x, sol.tip_y, sol.tip_angle), abs=TOL
    )
    rest = solve_elastica(sol.force)  # loading from rest
    if theta_deg < 90.0:
        assert (rest.tip_x, rest.tip_y, rest.tip_angle) == pytest.approx(
            (sol.tip_x, sol.tip_y, sol.tip_angle), abs=TOL
        )
    else:  # the compressive part exceeds the buckling load: from rest it bends the other way
        assert rest.tip_angle < 0.0
    # ... and whichever branch, the solution is an equilibrium by an independent integration
    for s in (sol, rest):
        x, y, phi, kappa = scipy_forward_from_base(s)
        assert (x, y, phi, kappa) == pytest.approx((s.tip_x, s.tip_y, s.tip_angle, 0.0), abs=TOL)


def test_paper_mode_combined_moment_and_force_case_c():
    direction = math.radians(90.0 + 60.0)
    sol = solve_elastica_for_tip_angle(math.pi / 2, direction, moment=-math.pi / 2)
    P_ref, x_ref, y_ref = scipy_paper_mode(math.pi / 2, direction, moment=-math.pi / 2)
    assert sol.force_magnitude == pytest.approx(P_ref, rel=1e-9)
    assert (sol.tip_x, sol.tip_y) == pytest.approx((x_ref, y_ref), abs=TOL)


def test_paper_mode_raises_when_no_force_up_to_max_force_bends_it_there():
    with pytest.raises(ElasticaError, match="no force magnitude"):
        solve_elastica_for_tip_angle(math.pi / 2, math.radians(150.0), max_force=1.0)
    assert issubclass(ElasticaError, ValueError)


# ----------------------------------------------------------------------------------------------
# Legendre projection


@pytest.mark.parametrize("a", [0.5, math.pi, 2.0 * math.pi])
def test_legendre_coefficients_of_an_arc(a):
    q = solve_elastica(moment=a).legendre_coefficients(8)
    np.testing.assert_allclose(q, [a, 0, 0, 0, 0, 0, 0, 0], atol=1e-10)


def test_legendre_coefficients_of_linear_curvature():
    # linear theory: kappa = P (L - s)/EI, so q = P L^2/EI (1/2, -1/2, 0, ...) up to O(P^3)
    P = 1e-4
    q = solve_elastica(force=(0.0, P)).legendre_coefficients(6)
    np.testing.assert_allclose(q / P, [0.5, -0.5, 0, 0, 0, 0], atol=1e-7)


def test_legendre_coefficients_match_jacobi_elliptic_curvature():
    alpha = 2.0 * EULER
    q = solve_elastica(force=(-alpha, 0.0), tip_angle_guess=2.0).legendre_coefficients(10)

    def kappa(s):
        return euler_elastica_shape(alpha, np.asarray(s))["kappa"]

    ref = [
        (2 * k + 1)
        * quad(
            lambda s, k=k: kappa(s) * eval_legendre(k, 2 * s - 1),
            0,
            1,
            epsabs=1e-13,
            epsrel=1e-13,
            limit=200,
        )[0]
        for k in range(10)
    ]
    np.testing.assert_allclose(q, ref, atol=1e-9)
    assert q[0] == pytest.approx(euler_elastica(alpha)[3], abs=TOL)  # q_0 is the tip angle


def test_legendre_coefficients_first_is_the_elliptic_tip_angle():
    q = solve_elastica(force=(0.0, -5.0)).legendre_coefficients(4)
    assert q[0] == pytest.approx(-bisshopp_drucker(5.0)[2], abs=TOL)


# ----------------------------------------------------------------------------------------------
# Units


def test_si_units_give_the_nondimensional_shape_scaled():
    L, EI = 0.25, 0.02  # m, N m^2
    p_nd, m_nd = (1.5, -3.0), 0.7
    si = solve_elastica(
        force=(p_nd[0] * EI / L**2, p_nd[1] * EI / L**2), moment=m_nd * EI / L, length=L, EI=EI
    )
    nd = solve_elastica(force=p_nd, moment=m_nd)
    assert (si.tip_x / L, si.tip_y / L, si.tip_angle) == pytest.approx(
        (nd.tip_x, nd.tip_y, nd.tip_angle), abs=1e-12
    )
    assert si.base_curvature * L == pytest.approx(nd.base_curvature, abs=1e-10)
    a, b = si.sample(11), nd.sample(11)
    for key, scale in (("s", L), ("x", L), ("y", L), ("phi", 1.0), ("kappa", 1.0 / L)):
        np.testing.assert_allclose(a[key], scale * b[key], atol=1e-12 * max(1, scale))
    np.testing.assert_allclose(si.legendre_coefficients(5), nd.legendre_coefficients(5), atol=1e-12)
    # the SI solution is an equilibrium by an independent integration in SI units
    x, y, phi, kappa = scipy_forward_from_base(si)
    assert (x / L, y / L, phi, kappa * L) == pytest.approx(
        (nd.tip_x, nd.tip_y, nd.tip_angle, m_nd), abs=TOL
    )
    # paper mode: the force magnitude scales with EI / L^2
    direction = math.radians(150.0)
    si_p = solve_elastica_for_tip_angle(math.pi / 2, direction, length=L, EI=EI)
    nd_p = solve_elastica_for_tip_angle(math.pi / 2, direction)
    assert si_p.force_magnitude == pytest.approx(nd_p.force_magnitude * EI / L**2, rel=1e-10)
    assert si_p.tip_x == pytest.approx(nd_p.tip_x * L, abs=1e-12)


def test_invalid_input_is_rejected():
    with pytest.raises(ValueError, match="length"):
        solve_elastica(length=-1.0)
    with pytest.raises(ValueError, match="EI"):
        solve_elastica(EI=0.0)
    with pytest.raises(ValueError, match="force"):
        solve_elastica(force=(1.0,))
    with pytest.raises(ValueError):
        solve_elastica(moment=1.0).sample(1)
