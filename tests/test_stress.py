"""Bending strain and stress from the model's exact curvature, against closed forms."""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Moment, Point, solve_equilibrium
from sc_casadi.model.stress import flexure_stress

E, WIDTH, THICK, LENGTH = 2.0e11, 0.01, 5.0e-4, 0.05  # a 50 x 10 x 0.5 mm steel strip


def strip(n, **kw):
    return Flexure.from_section("strip", length=LENGTH, E=E, width=WIDTH, thickness=THICK,
                                n=n, **kw)


@pytest.mark.parametrize("load", [0.5, 2.0, 5.0])
def test_clamp_stress_of_a_cantilever_under_a_tip_force_is_six_p_x_tip_over_w_t2(load):
    """The moment at the clamp is the force times the tip's lever arm at any deflection, so
    sigma_max = 6 P x_tip / (w t^2) at s = 0; the SC-8 model meets it to 1e-4."""
    f = strip(8)
    force = load * f.EI / LENGTH**2
    chain = Chain([f], points={"tip": Point("strip")})
    eq = solve_equilibrium(chain, [Force("tip", (0.0, force))])
    assert eq.converged and eq.stable
    st = flexure_stress(f, eq.q["strip"])
    expected = 6 * force * eq.points["tip"].x / (WIDTH * THICK**2)
    assert st.at_s == 0.0
    assert st.max_stress == pytest.approx(expected, rel=1e-4)
    assert st.max_strain == pytest.approx(expected / E, rel=1e-4)


@pytest.mark.parametrize("n", [1, 3, 6])
def test_a_pure_moment_gives_the_uniform_stress_m_c_over_i(n):
    f = strip(n)
    moment = 0.8 * f.EI / LENGTH  # bends the strip by 0.8 rad
    eq = solve_equilibrium(Chain([f]), [Moment("strip", moment)])
    st = flexure_stress(f, eq.q["strip"])
    inertia = WIDTH * THICK**3 / 12
    assert st.max_stress == pytest.approx(moment * (THICK / 2) / inertia, rel=1e-10)
    assert np.allclose(st.curvature, moment / f.EI, rtol=1e-9)


def test_the_peak_curvature_is_exact_where_it_lies_inside_the_flexure():
    """kappa = (1/L)(0.5 - P_2(xi)) peaks at mid-length with 1/L, above its ends' 0.5/L."""
    f = Flexure("b", length=2.0, EI=1.0, n=3)
    kmax, at_s = f.peak_curvature([0.5, 0.0, -1.0])
    assert kmax == pytest.approx(0.5) and at_s == pytest.approx(1.0)
    dense = np.abs(f.curvature([0.5, 0.0, -1.0], np.linspace(0, 2, 100001))).max()
    assert kmax == pytest.approx(dense, rel=1e-12)


def test_safety_factor_and_the_flag_above_the_allowable():
    f = strip(3, allowable_stress=1.0e8)
    below = flexure_stress(f, [0.01, 0.0, 0.0])  # sigma = E c q0 / L = 1e7
    above = flexure_stress(f, [0.2, 0.0, 0.0])   # 2e8
    assert below.safety_factor == pytest.approx(10.0) and not below.over_allowable
    assert above.safety_factor == pytest.approx(0.5) and above.over_allowable


def test_without_a_section_only_the_curvature_is_reported():
    st = flexure_stress(Flexure("b", 1.0, 1.0), [math.pi / 2, 0.0, 0.0])
    assert st.max_curvature == pytest.approx(math.pi / 2)
    assert st.max_strain is None and st.max_stress is None and st.safety_factor is None
    assert not st.over_allowable and st.note == ""


def test_the_equivalent_models_report_their_spring_moments_with_a_note():
    """Discrete: spring i carries (EI/h) q_i, so kappa = q_i / h at it; PRBM: the pivot's
    gamma K_theta EI Theta / L over EI."""
    d = Flexure("d", length=1.0, EI=1.0, model="discrete", segments=4)
    st = flexure_stress(d, [0.1, 0.4, 0.2, 0.0])
    assert st.max_curvature == pytest.approx(0.4 / 0.25) and st.at_s == pytest.approx(0.375)
    assert "discrete" in st.note
    p = Flexure("p", length=1.0, EI=1.0, model="prbm")
    st = flexure_stress(p, [0.5])
    assert st.max_curvature == pytest.approx(0.85 * 2.65 * 0.5) and "PRBM" in st.note
