"""The contact references (sc_casadi/reference/mandrel.py) against closed forms and statics."""

import math

import numpy as np
import pytest

from sc_casadi.reference.mandrel import solve_corner, solve_flat_stop, solve_mandrel


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


@pytest.mark.parametrize("ratio", [1.25, 2.0, 5.0])
def test_mandrel_separation_point_is_the_small_deflection_closed_form(ratio):
    # R = 1000 L: deflections ~ 1e-3 L, the closed form s* = L - EI/(F R) to ~1e-6
    L, EI, R = 1.0, 1.0, 1000.0
    F = ratio * EI / (R * L)
    sol = solve_mandrel(F, L, EI, R)
    assert sol.s_star == pytest.approx(L - EI / (F * R), abs=1e-5)
    assert sol.concentrated == pytest.approx(F, rel=1e-5)
    a = L - sol.s_star
    tip_y = -sol.s_star**2 / (2 * R) - sol.s_star * a / R - F * a**3 / (3 * EI)
    assert sol.tip[1] == pytest.approx(tip_y, rel=1e-4)


def test_mandrel_below_the_contact_force_only_touches_at_the_clamp():
    # contact starts where the free root curvature F x(L) / EI reaches 1/R: find that force
    # from the free elastica's tip (x(L) < L), then just below and just above it
    from sc_casadi.reference.mandrel import free_shape
    L, EI, R = 1.0, 1.0, 0.8
    f = EI / (R * L)
    for _ in range(60):
        f = EI / (R * free_shape((0.0, -f), L, EI)[1](L)[2])
    assert f > EI / (R * L)
    sol = solve_mandrel(0.999 * f, L, EI, R)
    assert sol.s_star == 0.0 and sol.concentrated == 0.0 and sol.clearance >= 0.0
    assert solve_mandrel(1.001 * f, L, EI, R).s_star > 0.0


@pytest.mark.parametrize("force", [3.0, 30.0, 300.0])
def test_mandrel_contact_forces_balance_the_clamp_moment(force):
    # The internal moment at the clamp EI kappa(0) = -EI/R must equal the moment about the
    # clamp of every external force on (0, L]: the tip force, the concentrated force at s*
    # and the pressure T/R along the arc (integrated here over the exact arc).
    L, EI, R = 1.0, 1.0, 0.8
    sol = solve_mandrel(force, L, EI, R)
    tip = np.array(sol.tip[:2])
    moment = cross(tip, (0.0, -force))
    th_star = sol.wrap_angle
    r_star = sol.position(sol.s_star)[0]
    moment += cross(r_star, sol.concentrated_force)
    th = np.linspace(0.0, th_star, 20001)
    r = np.c_[R * np.sin(th), R * np.cos(th) - R]
    nu = np.c_[np.sin(th), np.cos(th)]
    dm = (r[:, 0] * nu[:, 1] - r[:, 1] * nu[:, 0]) * sol.pressure * R
    moment += np.trapezoid(dm, th)
    assert moment == pytest.approx(-EI / R, rel=1e-7)
    # and the forces: tip + contact + clamp (-T, 0) = 0
    assert sol.resultant[0] == pytest.approx(sol.tension, rel=1e-12)
    assert sol.resultant[1] == pytest.approx(force, rel=1e-12)
    assert sol.clearance >= -1e-12 and sol.concentrated > 0 and sol.pressure > 0


def test_mandrel_wraps_most_of_the_length_at_large_force():
    sol = solve_mandrel(300.0, 1.0, 1.0, 0.8)
    assert 0.95 < sol.s_star < 1.0
    assert sol.tension == pytest.approx(300.0 * math.sin(sol.s_star / 0.8))


def test_flat_stop_tip_force_matches_linear_beam_theory():
    # floor 1e-4 L below the clamp, tip force 3x the one that closes the gap: N = F - 3EI h/L^3
    h = 1e-4
    closing = 3 * h
    sol = solve_flat_stop((0.0, -3 * closing), (0.0, -h), (0.0, 1.0))
    assert sol.active and sol.normal_force == pytest.approx(2 * closing, rel=1e-4)
    assert sol.tip[1] == pytest.approx(-h, abs=1e-15)
    assert sol.clearance > 0
    free = solve_flat_stop((0.0, -0.9 * closing), (0.0, -h), (0.0, 1.0))
    assert not free.active and free.normal_force == 0.0


def test_flat_stop_large_deflection_tip_rests_on_a_tilted_line_with_a_push():
    normal = np.array([0.3, 1.0]) / math.hypot(0.3, 1.0)
    sol = solve_flat_stop((0.0, -5.0), (0.5, -0.3), normal)
    assert sol.active and sol.normal_force > 0
    assert normal @ (np.array(sol.tip[:2]) - (0.5, -0.3)) == pytest.approx(0.0, abs=1e-12)


def test_corner_small_deflection_is_the_propped_cantilever():
    F, a, h = 1e-4, 0.5, 1e-5
    sol = solve_corner((0.0, -F), (a, -h))
    expected = (F * a**2 * (3 - a) / 6 - h) * 3 / a**3
    assert sol.normal_force == pytest.approx(expected, rel=1e-5)
    assert sol.s == pytest.approx(a, abs=1e-8)


def test_corner_large_deflection_balances_the_clamp_moment():
    sol = solve_corner((0.0, -3.0), (0.6, -0.2))
    moment = cross(sol.tip[:2], (0.0, -3.0)) + cross((0.6, -0.2), sol.contact_force)
    assert moment == pytest.approx(sol.base_curvature, rel=1e-9)
    normal = np.array([-math.sin(sol.angle_at_contact), math.cos(sol.angle_at_contact)])
    assert np.allclose(sol.contact_force, sol.normal_force * normal, atol=1e-14)
    assert sol.normal_force > 0


def test_circle_touch_balances_the_clamp_moment_and_is_tangent():
    from sc_casadi.reference.mandrel import solve_circle_touch

    center, radius = np.array([0.45, -0.38]), 0.3
    sol = solve_circle_touch((0.0, -5.0), center, radius)
    # the touching point, from the force's direction: on the circle, the force radial
    nu = np.array(sol.contact_force) / sol.normal_force
    point = center + radius * nu
    moment = cross(sol.tip[:2], (0.0, -5.0)) + cross(point, sol.contact_force)
    assert moment == pytest.approx(sol.base_curvature, rel=1e-9)
    assert sol.normal_force > 0 and 0.5 < sol.s < 0.7
