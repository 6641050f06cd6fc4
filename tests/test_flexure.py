"""Claims about one smooth-curvature flexure, against closed forms."""

import math

import casadi as ca
import numpy as np
import pytest

from sc_casadi import Flexure, ModelError, Moment, solve_equilibrium
from sc_casadi.model.basis import angle_basis, energy_weights, gauss_legendre, legendre_values
from sc_casadi.reference.studies import cantilever


def tip_pose(flexure, q):
    q_sym = ca.SX.sym("q", flexure.nq)
    f = ca.Function("tip", [q_sym], [ca.vertcat(*flexure.transform(q_sym, flexure.parameters()))])
    return np.array(f(q)).ravel()


def arc_tip(a, length=1.0):
    """Tip of a circular arc of total turn ``a`` (closed form)."""
    if a == 0:
        return np.array([length, 0.0, 0.0])
    return np.array([length * math.sin(a) / a, length * (1 - math.cos(a)) / a, a])


def test_angle_basis_is_the_integral_of_the_legendre_curvature():
    xi = np.linspace(-1, 1, 2001)
    a = angle_basis(5, xi)
    # d(phi)/d(xi) = (1/2) P_k(xi)  <=>  d(phi)/ds = P_k / L
    deriv = np.gradient(a, xi, axis=0)
    assert np.allclose(deriv[5:-5], 0.5 * legendre_values(5, xi)[5:-5], atol=1e-5)
    assert np.allclose(a[0], 0.0)
    assert np.allclose(a[-1], [1, 0, 0, 0, 0], atol=1e-14)  # tip angle is q_0 for every n


def test_paper_three_term_curvature_matches_legendre_form():
    # kappa_3 = q0/L + q1 (2s - L)/L^2 + q2 (6 s^2 - 6 s L + L^2)/L^3  (paper, eq. 3)
    length, s = 2.0, np.linspace(0, 2.0, 7)
    q = np.array([0.3, -0.7, 1.1])
    paper = (q[0] / length + q[1] * (2 * s - length) / length**2
             + q[2] * (6 * s**2 - 6 * s * length + length**2) / length**3)
    ours = legendre_values(3, 2 * s / length - 1) @ q / length
    assert np.allclose(paper, ours)


def test_energy_is_half_EI_integral_of_curvature_squared():
    n, length, ei = 6, 0.7, 3.0
    q = np.array([0.4, -1.2, 0.8, 0.3, -0.5, 0.9])
    x, w = gauss_legendre(40)
    kappa = legendre_values(n, x) @ q / length
    reference = 0.5 * ei * np.sum(w * kappa**2) * length / 2
    flex = Flexure("f", length=length, EI=ei, n=n)
    q_sym = ca.SX.sym("q", n)
    energy = ca.Function("U", [q_sym], [flex.energy(q_sym, flex.parameters())])
    assert float(energy(q)) == pytest.approx(reference, rel=1e-13)
    assert np.allclose(energy_weights(3), [1, 1 / 3, 1 / 5])


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8])
@pytest.mark.parametrize("turn", [0.5, math.pi / 2, math.pi, 2 * math.pi])
def test_every_n_reproduces_the_circular_arc_under_a_pure_moment(n, turn):
    chain = cantilever(n=n)
    res = solve_equilibrium(chain, [Moment("beam", turn)])  # M = turn * EI / L
    assert res.converged and res.stable
    tip = res.points["tip"]
    assert np.allclose([tip.x, tip.y, tip.angle], arc_tip(turn), atol=1e-10)
    assert np.allclose(res.q["beam"][1:], 0.0, atol=1e-10)


@pytest.mark.parametrize("n", [1, 3, 6])
def test_tip_quadrature_is_converged_for_bends_of_three_turns(n):
    """The default Gauss rule agrees with a 400-node rule to ~1e-13 for |phi| up to 6 pi."""
    rng = np.random.default_rng(n)
    coarse = Flexure("f", length=1.0, EI=1.0, n=n)
    fine = Flexure("f", length=1.0, EI=1.0, n=n, quadrature_nodes=400)
    for _ in range(20):
        q = rng.uniform(-1, 1, n) * np.r_[6 * math.pi, np.full(n - 1, 4.0)]
        assert np.allclose(tip_pose(coarse, q), tip_pose(fine, q), atol=2e-13)


def test_discrete_and_prbm_tip_angle_conventions():
    d = Flexure("d", length=1.0, EI=1.0, model="discrete", segments=4)
    q = np.full(4, 0.1)
    x, y, a = tip_pose(d, q)
    assert a == pytest.approx(0.4)
    # half a segment, three whole ones, half a segment
    h = 0.25
    ang = np.cumsum(q)
    assert x == pytest.approx(h / 2 + h * (np.cos(ang[:3]).sum() + 0.5 * np.cos(ang[3])))
    p = Flexure("p", length=1.0, EI=1.0, model="prbm")
    x, y, a = tip_pose(p, [0.5])
    assert (x, y, a) == pytest.approx((0.15 + 0.85 * math.cos(0.5), 0.85 * math.sin(0.5), 0.62))


def test_shape_sample_ends_at_the_symbolic_tip():
    f = Flexure("f", length=0.3, EI=1.0, n=4)
    q = np.array([2.0, -1.0, 0.5, 0.3])
    x, y = f.shape(q, num=51)
    tip = tip_pose(f, q)
    assert (x[-1], y[-1]) == pytest.approx((tip[0], tip[1]), abs=1e-13)
    assert (x[0], y[0]) == (0.0, 0.0)
    steps = np.hypot(np.diff(x), np.diff(y))
    assert steps.sum() == pytest.approx(0.3, rel=1e-3)  # chords of an inextensible strip


def test_section_properties_give_EI():
    f = Flexure.from_section("s", length=0.01, E=2.0e9, width=0.01, thickness=0.00085)
    assert f.EI == pytest.approx(2.0e9 * 0.01 * 0.00085**3 / 12)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"length": 0.0}, "length must be > 0"),
    ({"length": -1.0}, "length must be > 0"),
    ({"EI": math.nan}, "EI must be finite"),
    ({"EI": "stiff"}, "EI must be a number"),
    ({"n": 0}, "n must be between 1 and 40"),
    ({"n": 2.5}, "n must be a whole number"),
    ({"model": "fem"}, "unknown model"),
    ({"model": "discrete", "segments": 10**6}, "segments must be between"),
])
def test_meaningless_flexures_are_refused_with_the_reason(kwargs, fragment):
    args = {"name": "f", "length": 1.0, "EI": 1.0} | kwargs
    with pytest.raises(ModelError, match=fragment):
        Flexure(**args)
