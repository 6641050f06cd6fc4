"""One rest state for every user of a spatial model (sc_casadi/model/spatial.py:
SpatialModel.rest_q, rest_rotation): each element at its rest coordinates, a pin at its
rest angle (``rest_angle_deg``, a parameter a design may vary), a flexure at its rest
curvature (q = 0 of its series). It is ``assembly.rest()`` (where a solve starts and the
potentials are zero), and it is what the format's moment picks its body direction b from
(b normal to the moment's axis n at rest, the body's rest axis least aligned with n: see
sc_casadi/model/spatial_loads.py, SpatialMoment) and what the design's rotations from rest
(``rotation_angle_deg``, ``body_angle_*``) start from. (The rest rotation was taken at q = 0,
a pin at angle 0 whatever its rest angle: a moment after a pin with a rest angle followed
another body direction, and the same mechanism written with the rest angle on the base had
another answer.)

The closed form: a pin about z (stiffness k, rest angle theta0), a moment M about the axis
n = (sin beta, 0, cos beta). The pin's body turns by psi about z from rest; the moment's
potential is -M phi(psi), phi the angle about n from the projection of b0 to that of
Rz(psi) b0 (b0 = e - (e . n) n, e the body's rest axis least aligned with n, here z for
theta0 = 50 deg, beta = 60 deg, where at the angle 0 it would be the rest y). The
equilibrium minimises k psi^2 / 2 - M phi(psi), found here by a root of its slope in
numpy/scipy (brentq on its derivative), apart from the package.
"""

import math

import casadi as ca
import numpy as np
import pytest
from rotations import rot
from scipy.optimize import brentq

from sc_casadi import (
    SpatialBase,
    SpatialChain,
    SpatialClosure,
    SpatialFlexure,
    SpatialLink,
    SpatialMechanism,
    SpatialMoment,
    SpatialPin,
    SpatialPoint,
    solve_equilibrium,
)
from sc_casadi.analysis.spatial import rotation_change_angles

K, M, THETA0, BETA = 1.0, 0.8, 50.0, 60.0
N = np.array([math.sin(math.radians(BETA)), 0.0, math.cos(math.radians(BETA))])


def pin_arm(rest_deg=THETA0, yaw=0.0, flexure=False):
    tail = (SpatialFlexure("blade", 0.05, 0.004, 0.02, 0.01, n=2, steps=2) if flexure
            else SpatialLink("arm", length=0.1))
    return SpatialChain([SpatialPin("swing", (0.0, 0.0, 1.0), stiffness=K,
                                    rest_angle_deg=rest_deg), tail],
                        points={"tip": SpatialPoint(tail.name)},
                        base=SpatialBase(rpy_deg=(0.0, 0.0, yaw)))


def swing_from_rest(theta0_deg):
    """psi where k psi = M dphi/dpsi, b0 from the body's rest axes Rz(theta0). The body
    turns about z, so b = Rz(psi) b0 moves by z x b and the projection's angle about n by
    dphi/dpsi = z . n - (b . n)(b_p . z) / |b_p|^2 (b_p = b - (b . n) n)."""
    rest = rot("z", math.radians(theta0_deg))
    e = min((rest[:, i] for i in range(3)), key=lambda a: abs(a @ N))
    b0 = e - (e @ N) * N
    z = np.array([0.0, 0.0, 1.0])

    def balance(psi):
        b = rot("z", psi) @ b0
        bp = b - (b @ N) * N
        return K * psi - M * (z @ N - (b @ N) * (bp @ z) / (bp @ bp))

    return brentq(balance, 0.0, 2.5, xtol=1e-15)


def test_a_moment_after_a_pin_with_a_rest_angle_picks_b_from_the_pins_rest_not_angle_0():
    res = solve_equilibrium(pin_arm(), [SpatialMoment("swing", tuple(M * N))])
    assert res.converged and res.stable, res.message
    psi = float(res.q["swing"][0]) - math.radians(THETA0)
    assert psi == pytest.approx(swing_from_rest(THETA0), abs=1e-9)
    # the case tells the rests apart: at the angle 0 the least aligned axis is y, at the
    # pin's rest z (the rest at q = 0 gave psi = 1.0986 here)
    at_0, at_rest = (rot("z", math.radians(a)).T @ N for a in (0.0, THETA0))
    assert np.argmin(np.abs(at_0)) == 1 and np.argmin(np.abs(at_rest)) == 2


@pytest.mark.parametrize("flexure", [False, True])
def test_a_rest_angle_on_the_pin_or_the_same_turn_on_the_base_is_one_mechanism(flexure):
    loads = [SpatialMoment("tip", tuple(M * 0.05 * N))]
    on_pin = solve_equilibrium(pin_arm(flexure=flexure), loads)
    on_base = solve_equilibrium(pin_arm(rest_deg=0.0, yaw=THETA0, flexure=flexure), loads)
    assert on_pin.converged and on_base.converged, (on_pin.message, on_base.message)
    assert float(on_pin.q["swing"][0]) == pytest.approx(
        float(on_base.q["swing"][0]) + math.radians(THETA0), abs=1e-9)
    for name in on_pin.q:
        if name != "swing":
            np.testing.assert_allclose(on_pin.q[name], on_base.q[name], atol=1e-9)
    np.testing.assert_allclose(on_pin.points["tip"].rotation, on_base.points["tip"].rotation,
                               atol=1e-9)
    np.testing.assert_allclose(on_pin.eigenvalues, on_base.eigenvalues, rtol=1e-7, atol=1e-12)
    # the rotation from rest is the same turn in both
    a, b = rotation_change_angles(on_pin, "tip"), rotation_change_angles(on_base, "tip")
    for key, value in a.items():
        assert b[key] == pytest.approx(value, abs=1e-7), key


def test_the_models_rest_is_the_assemblys_rest_with_each_pin_at_its_rest_angle():
    chain = pin_arm(flexure=True)
    model = chain.model()
    rest = ca.Function("rest", [model.p], [model.rest_q])(chain.parameters())
    np.testing.assert_allclose(rest.full().ravel(), chain.rest(), atol=0)
    assert chain.rest()[0] == pytest.approx(math.radians(THETA0), rel=1e-15)
    r0 = ca.Function("r0", [model.p], [model.rest_rotation("tip")])(chain.parameters())
    np.testing.assert_allclose(np.array(r0), rot("z", math.radians(THETA0)), atol=1e-15)


def test_a_mechanisms_rest_is_its_assemblys_rest_with_each_pin_at_its_rest_angle():
    # two chains, each with a pin at its own rest angle, their tips welded: the stacked rest
    # of the mechanism's model, and the rest rotation of a point after the second pin
    def arm(name, rest_deg, y):
        return SpatialChain([SpatialPin(f"{name}_pin", (0.0, 0.0, 1.0), stiffness=K,
                                        rest_angle_deg=rest_deg),
                             SpatialFlexure(name, 0.05, 0.004, 0.02, 0.01, n=2, steps=2)],
                            points={f"{name}_tip": SpatialPoint(name)},
                            base=SpatialBase(y=y))
    mech = SpatialMechanism({"a": arm("lower", 20.0, 0.0), "b": arm("upper", -35.0, 0.03)},
                            constraints={"join": SpatialClosure("lower_tip", "upper_tip",
                                                                "ball")})
    model = mech.model()
    rest = ca.Function("rest", [model.p], [model.rest_q])(mech.parameters())
    np.testing.assert_allclose(rest.full().ravel(), mech.rest(), atol=0)
    assert {round(math.degrees(a), 9) for a in mech.rest()} >= {20.0, -35.0}
    r0 = ca.Function("r0", [model.p], [model.rest_rotation("upper_tip")])(mech.parameters())
    np.testing.assert_allclose(np.array(r0), rot("z", math.radians(-35.0)), atol=1e-15)
