"""Verified means right for a spatial flexure with a field held at its rest value (n = 0).

A field with no terms (``n: {twist: 0, ...}``) keeps the strip rigid in it: an
approximation of the strip its stiffnesses describe, not an exact part of the model. The
truncation estimate refines it too (``SpatialFlexure.with_terms``), so an answer said to be
within its tolerance is, against the Kirchhoff rod shot with the same stiffnesses
(:mod:`sc_casadi.reference.rod`); before, its ``n + 2`` kept the field held and the estimate
saw nothing of what holding it cost (a twist of 0.21 rad said to be 5e-9 rad off).
"""

import numpy as np

from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint, solve_equilibrium
from sc_casadi.analysis.defaults import ESTIMATE_FACTOR
from sc_casadi.analysis.spatial import rotation_angle, spatial_truncation
from sc_casadi.model.spatial_loads import SpatialMoment
from sc_casadi.reference.rod import solve_rod


def _strip(n):
    return SpatialFlexure.from_section("b", 0.1, E=2e9, width=0.01, thickness=0.001, nu=0.3,
                                       n=n)


def _errors(n, force, moment):
    """The answer's estimate and its true tip errors (position / L, rotation in rad)
    against the rod, and the peak twist rate's relative error."""
    f = _strip(n)
    chain = SpatialChain([f], points={"tip": SpatialPoint("b")})
    res = solve_equilibrium(chain, [SpatialForce("tip", tuple(force)),
                                    SpatialMoment("tip", tuple(moment))])
    assert res.converged and res.stable
    stiff = (f.GJ, f.EI_y, f.EI_z)
    m0 = np.array(stiff) * f.curvature_numeric(res.q["b"], [0.0])[:, 0]
    ref = solve_rod(f.length, stiff, force=force, moment=moment, conservative_moment=True,
                    m0=m0, num=2001)
    assert ref.success
    tip = res.points["tip"]
    true = {"position": np.linalg.norm(tip.position - ref.tip) / f.length,
            "angle": rotation_angle(tip.rotation, ref.tip_rotation)}
    twist = np.max(np.abs(ref.u[0]))
    true["peaks"] = abs(res.flexures["b"].max_twist_rate - twist) / twist
    return spatial_truncation(res, tolerance=1e-3), true


def test_spatial_answer_with_its_twist_held_is_not_verified_where_the_rod_twists():
    # a narrow strip (EI_y = 100 EI_z) bent both ways and twisted by a tip moment about
    # its axis, its twist held (n = 0): the rod twists 0.2 rad, so the held answer is off
    # by that, and the estimate says so (it was 5e-9 rad, within 1e-3)
    f = _strip((3, 3, 3))
    force = np.array((0.0, 0.5, 0.3)) * f.EI_z / f.length ** 2
    moment = np.array((0.2, 0.0, 0.0)) * f.GJ / f.length
    est, true = _errors((0, 3, 3), force, moment)
    assert true["angle"] > 0.1   # what holding the twist costs
    estimate = {"position": est.max_position / est.length, "angle": est.max_angle,
                "peaks": est.max_stress}
    for key, value in true.items():
        assert value / ESTIMATE_FACTOR <= estimate[key] <= ESTIMATE_FACTOR * value, (
            key, value, estimate[key])
    assert not est.within_tolerance
    assert est.refined.chain.element("b").n == (2, 5, 5)
