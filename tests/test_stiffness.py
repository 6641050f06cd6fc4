"""Tangent and Cartesian stiffness, each claim against a closed form or a re-solve."""

import json
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Link, Moment, Pin, Point, solve_equilibrium
from sc_casadi.analysis.buckling import buckling_loads
from sc_casadi.analysis.stiffness import StiffnessResult, pose_jacobian_function, tangent_stiffness
from sc_casadi.errors import ModelError
from sc_casadi.model.loads import load_values
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.path import Solved, equilibrium_result


def cantilever(n=3, length=1.0, EI=1.0, **kw):
    return Chain([Flexure("beam", length=length, EI=EI, n=n, **kw)],
                 points={"tip": Point("beam", (0.0, 0.0))})


def axial(chain, P):
    """Equilibrium under a tip force P along the axis (P > 0 compression)."""
    return solve_equilibrium(chain, [Force("tip", (-P, 0.0))])


def beam_column_tip_compliance(P, length=1.0, EI=1.0):
    """Lateral tip compliance of a cantilever beam-column under axial load P (P > 0 compresses).

    Compression: (tan kL - kL) / (P k); tension: (kL - tanh kL) / (|P| k); k = sqrt(|P|/EI).
    """
    k = math.sqrt(abs(P) / EI)
    if P > 0:
        return (math.tan(k * length) - k * length) / (P * k)
    return (k * length - math.tanh(k * length)) / (-P * k)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
@pytest.mark.parametrize("length, EI", [(1.0, 1.0), (0.02, 2e-4)])
def test_unloaded_tip_angle_compliance_for_a_moment_is_L_over_EI(n, length, EI):
    """q_0 is the tip angle and K = (EI/L) diag(1, 1/3, ...): C_angle,angle = L/EI exactly."""
    st = tangent_stiffness(solve_equilibrium(cantilever(n, length, EI)), at="tip")
    assert st.cartesian_compliance[2, 2] == pytest.approx(length / EI, rel=1e-13)


@pytest.mark.parametrize("n", [2, 3, 5])
@pytest.mark.parametrize("length, EI", [(1.0, 1.0), (0.02, 2e-4)])
def test_unloaded_lateral_tip_compliance_is_linear_beam_L3_over_3EI_for_n_at_least_2(n, length,
                                                                                    EI):
    """The linear-beam curvature P(L - s)/EI is in the basis for n >= 2, so the Ritz answer is
    exact: tip deflection L^3/(3EI) per unit force, tip rotation L^2/(2EI) (Maxwell-Betti)."""
    st = tangent_stiffness(solve_equilibrium(cantilever(n, length, EI)), at="tip")
    c = st.cartesian_compliance
    assert c[1, 1] == pytest.approx(length**3 / (3 * EI), rel=1e-12)
    assert c[1, 2] == pytest.approx(length**2 / (2 * EI), rel=1e-12)
    assert c[2, 1] == pytest.approx(c[1, 2], rel=1e-14)


def test_constant_curvature_model_lateral_compliance_is_L3_over_4EI():
    """n = 1 (an arc): dy/dq0 = L/2 and K = EI/L, so C_yy = L^3/(4EI), 25 % stiffer than a beam."""
    st = tangent_stiffness(solve_equilibrium(cantilever(1, 2.0, 3.0)), at="tip")
    assert st.cartesian_compliance[1, 1] == pytest.approx(8.0 / 12.0, rel=1e-13)


def test_straight_flexure_is_axially_rigid_and_stiffness_is_a_pseudo_inverse():
    """An inextensible straight strip cannot move its tip along its axis to first order:
    C has rank 2, the x row is zero and the reported stiffness inverts C on its range."""
    st = tangent_stiffness(axial(cantilever(4), 1.0), at="tip")
    c, k = st.cartesian_compliance, st.cartesian_stiffness
    assert np.allclose(c[0], 0.0, atol=1e-15) and np.allclose(c[:, 0], 0.0, atol=1e-15)
    assert "rank 2 of 3" in st.message and "pseudo-inverse" in st.message
    assert "along x" in st.message
    assert np.allclose(k[1:, 1:] @ c[1:, 1:], np.eye(2), atol=1e-10)
    assert not st.singular


@pytest.mark.parametrize("P", [2.0, 1.0, -1.0, -5.0])
def test_lateral_compliance_converges_to_beam_column_closed_form_with_n(P):
    """Compression (tan kL - kL)/(P k), tension (kL - tanh kL)/(P k). Measured relative error of
    C_yy at P = 2 (compression): n=2 2.4e-2, n=3 5.0e-4, n=4 3.0e-6, n=6 5e-11, n=8 3e-15 --
    faster than geometric, like the buckling load."""
    exact = beam_column_tip_compliance(P)
    errors = []
    for n in (2, 3, 4, 6, 8):
        st = tangent_stiffness(axial(cantilever(n), P), at="tip")
        errors.append(abs(st.cartesian_compliance[1, 1] / exact - 1))
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[1] < 1e-3          # n = 3, the paper's model
    assert errors[3] < 1e-9          # n = 6
    assert errors[4] < 1e-12         # n = 8


def test_lateral_stiffness_falls_to_zero_as_compression_approaches_critical_and_grows_in_tension():
    """1/C_yy falls monotonically with compression and vanishes linearly at the model's own
    critical load (it is proportional to the smallest eigenvalue of K = A - P B), and grows
    under tension; the closed form does the same at pi^2/4."""
    chain = cantilever(5)
    pcr = buckling_loads(chain, [Force("tip", (-1.0, 0.0))]).critical_load_factor
    fractions = [-2.0, -1.0, 0.0, 0.5, 0.9, 0.99, 0.999]
    stiff = [1.0 / tangent_stiffness(axial(chain, f * pcr), at="tip").cartesian_compliance[1, 1]
             for f in fractions]
    assert all(b < a for a, b in zip(stiff, stiff[1:]))
    assert stiff[2] == pytest.approx(3.0, rel=1e-12)                 # 3 EI / L^3 unloaded
    assert stiff[-1] / stiff[-2] == pytest.approx(0.1, rel=0.02)      # ~ (1 - P / P_cr)
    assert stiff[-1] < 1e-2
    for f, k in zip(fractions, stiff):
        if f != 0.0:
            assert k == pytest.approx(1.0 / beam_column_tip_compliance(f * pcr), rel=1e-3)


def test_stiffness_at_the_critical_load_is_singular():
    """At P = P_cr the straight state has a zero eigenvalue: no compliance, and it says so."""
    chain = cantilever(3)
    pcr = buckling_loads(chain, [Force("tip", (-1.0, 0.0))]).critical_load_factor
    st = tangent_stiffness(axial(chain, pcr), at="tip")
    assert st.singular
    assert st.cartesian_compliance is None and st.cartesian_stiffness is None
    assert "singular" in st.message
    assert abs(st.eigenvalues[0]) < 1e-12
    json.dumps(st.as_dict(), allow_nan=False)


def test_free_pin_reports_singular_stiffness():
    """A pin without a spring and without load is a free mechanism: K = 0."""
    chain = Chain([Pin("hinge"), Link("arm", length=1.0)], points={"end": Point("arm")})
    st = tangent_stiffness(solve_equilibrium(chain), at="end")
    assert st.singular and st.cartesian_stiffness is None
    assert "free mechanism" in st.message


def test_one_coordinate_pin_compliance_is_J_JT_over_k():
    """Pin of stiffness k, link l: J = (0, l, 1) at rest, C = J J^T / k of rank 1."""
    k, length = 4.0, 0.5
    chain = Chain([Pin("hinge", stiffness=k), Link("arm", length=length)],
                  points={"end": Point("arm")})
    st = tangent_stiffness(solve_equilibrium(chain), at="end")
    j = np.array([0.0, length, 1.0])
    assert np.allclose(st.cartesian_compliance, np.outer(j, j) / k, atol=1e-15)
    assert "rank 1 of 3" in st.message and "only 1 coordinate" in st.message
    # the pseudo-inverse: stiffness along the one moving direction j is k / |j|^2
    jh = j / np.linalg.norm(j)
    assert jh @ st.cartesian_stiffness @ jh == pytest.approx(k / (j @ j), rel=1e-12)


def test_compliance_predicts_the_re_solved_response_of_a_bent_flexure():
    """Independent check of C in a bent, loaded state: add a small tip wrench, re-solve the
    equilibrium, compare the pose change with C w (second order in w)."""
    chain = cantilever(4)
    base = [Force("tip", (-0.5, 1.2)), Moment("beam", 0.4)]
    res = solve_equilibrium(chain, base)
    st = tangent_stiffness(res, at="tip")
    assert np.linalg.matrix_rank(st.cartesian_compliance) == 3 and st.message == ""
    assert np.allclose(st.cartesian_stiffness @ st.cartesian_compliance, np.eye(3), atol=1e-10)
    eps = 1e-5
    for w in np.eye(3):
        extra = [Force("tip", (-0.5 + eps * w[0], 1.2 + eps * w[1])),
                 Moment("beam", 0.4 + eps * w[2])]
        moved = solve_equilibrium(chain, extra, initial=res.q)
        a, b = res.points["tip"], moved.points["tip"]
        delta = np.array([b.x - a.x, b.y - a.y, b.angle - a.angle]) / eps
        assert np.allclose(delta, st.cartesian_compliance @ w, atol=1e-4)


def test_frame_name_and_default_give_the_tip_frame():
    chain = cantilever(3)
    res = solve_equilibrium(chain, [Force("tip", (0.0, 0.3))])
    by_point = tangent_stiffness(res, at="tip")
    by_frame = tangent_stiffness(res, at="beam")
    default = tangent_stiffness(res)
    assert default.at == "beam"
    assert np.allclose(by_point.cartesian_compliance, by_frame.cartesian_compliance, atol=1e-15)
    assert np.allclose(default.cartesian_compliance, by_frame.cartesian_compliance, atol=1e-15)


def test_joint_stiffness_is_the_hessian_with_ascending_eigenvalues():
    """Unloaded: K = (EI/L) diag(1, 1/3, 1/5)."""
    st = tangent_stiffness(solve_equilibrium(cantilever(3, 2.0, 6.0)))
    assert np.allclose(st.joint_stiffness, 3.0 * np.diag([1, 1 / 3, 1 / 5]), atol=1e-14)
    assert np.all(np.diff(st.eigenvalues) >= 0)


def test_as_dict_is_json_ready():
    st = tangent_stiffness(axial(cantilever(3), 1.0), at="tip")
    d = st.as_dict()
    assert isinstance(st, StiffnessResult)
    assert set(d) == {"type", "converged", "at", "joint_stiffness", "eigenvalues",
                      "cartesian_stiffness", "cartesian_compliance", "singular", "message"}
    assert d["type"] == "stiffness" and d["converged"] is True
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text)["at"] == "tip"


def test_pose_jacobian_function_is_built_once_per_structure():
    f1 = pose_jacobian_function(cantilever(3, 1.0, 1.0))
    f2 = pose_jacobian_function(cantilever(3, 0.5, 7.0))
    assert f1 is f2
    assert f1.name() == "pose_jacobian" and f1.name_in() == ["q", "p"]
    assert f1.name_out() == ["frames", "points"]
    assert pose_jacobian_function(cantilever(4)) is not f1


def test_bad_inputs_raise_model_error():
    res = solve_equilibrium(cantilever(2))
    with pytest.raises(ModelError, match="no such point or frame"):
        tangent_stiffness(res, at="nowhere")
    with pytest.raises(ModelError, match="EquilibriumResult"):
        tangent_stiffness(object())
    with pytest.raises(ModelError):
        tangent_stiffness(res, at=3)
    assert issubclass(ModelError, ValueError)


def test_the_stiffness_calls_an_equilibrium_unstable_exactly_where_the_one_verdict_does():
    # A straight cantilever column (n = 3) under an axial tip force, held at rest (an
    # equilibrium at any load): below Euler's pi^2/4 stable, above it a saddle. The
    # stiffness's "unstable" note follows the equilibrium's verdict (verify.stability of
    # the scaled Hessian), not a sign test of its own on K.
    chain = cantilever(n=3)
    p, scale = chain.parameters(), chain.stiffness_scale()
    for push in (0.8, 1.2):
        loads = [Force("tip", (-push * math.pi ** 2 / 4, 0.0))]
        result = equilibrium_result(Solved(chain.rest(), 1.0, "held"), chain=chain,
                                    loads=loads, problem=problem_for(chain, loads),
                                    parameters=p, values=load_values(loads), scale=scale)
        assert result.converged and result.stable == (push < 1.0)
        st = tangent_stiffness(result)
        assert st.stable == result.stable and not st.singular
        assert ("unstable" in st.message) == (not result.stable), st.message


@pytest.mark.parametrize("length, EI, k", [(1e-3, 1e6, 0.5), (1e3, 1e-6, 1.0),
                                           (1.0, 1.0, 1e-12)])
def test_a_spring_beside_a_flexure_of_another_scale_has_the_series_compliance(length, EI, k):
    """A pin spring k in series with a flexure: the tip-angle compliance is 1/k + L/EI
    (closed form), whatever the ratio of the two stiffnesses (EI/L = 1e9 against k = 0.5,
    1e-9 against 1, 1 against 1e-12). An unscaled threshold on K (smallest |eigenvalue|
    below 1e-9 of the largest) called each singular; the one verdict, on each coordinate's
    own stiffness, does not. Without the spring the pin is free: singular at every scale."""
    points = {"tip": Point("beam", (0.0, 0.0))}
    chain = Chain([Pin("hinge", stiffness=k), Flexure("beam", length=length, EI=EI, n=3)],
                  points=points)
    st = tangent_stiffness(solve_equilibrium(chain), at="tip")
    assert not st.singular, st.message
    assert st.cartesian_compliance[2, 2] == pytest.approx(1.0 / k + length / EI, rel=1e-9)
    free = Chain([Pin("hinge"), Flexure("beam", length=length, EI=EI, n=3)], points=points)
    st = tangent_stiffness(solve_equilibrium(free), at="tip")
    assert st.singular and st.cartesian_compliance is None
    assert "free mechanism" in st.message


def test_a_saddle_at_the_second_critical_load_has_no_compliance_and_says_so():
    """Held straight at the column's second critical load (buckling_loads' second root) K
    is indefinite with a zero eigenvalue: a direction in the one rule's neutral band on the
    scaled Hessian, so no compliance (it would be ~1e12, round-off); a part in 1e6 above,
    the saddle's linearisation has one."""
    chain = cantilever(3)
    push = [Force("tip", (-1.0, 0.0))]
    second = buckling_loads(chain, push, count=2).load_factors[1]
    p, scale = chain.parameters(), chain.stiffness_scale()
    for f, singular in ((1.0, True), (1 + 1e-6, False)):
        loads = [Force("tip", (-f * second, 0.0))]
        result = equilibrium_result(Solved(chain.rest(), 1.0, "held"), chain=chain,
                                    loads=loads, problem=problem_for(chain, loads),
                                    parameters=p, values=load_values(loads), scale=scale)
        st = tangent_stiffness(result, at="tip")
        assert not result.stable and st.singular == singular, st.message
        assert (st.cartesian_compliance is None) == singular
        assert abs(st.eigenvalues[1]) < (1e-12 if singular else 1e-5)
