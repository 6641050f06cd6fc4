"""Spatial designs with a stress bound on the equivalent stress sqrt(sigma^2 + 3 tau^2) the
results report (sc_casadi/analysis/design/stress_bound.py), against closed forms and the
shooting rod (sc_casadi/reference/rod.py): a blade's width for a peak bending stress under
a tip force, sigma = 6 F x_tip / (w t^2) at the clamp (6 F L / (w t^2) for a small
deflection); a blade's thickness for a peak torsional stress under an end torque,
sigma_eq = sqrt(3) T k(w, t) / J(w, t) (uniform twist, the Saint-Venant series)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sc_casadi import (
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialMoment,
    SpatialPoint,
    Target,
    optimize_design,
)
from sc_casadi.errors import ModelError, ScenarioError
from sc_casadi.model.spatial import torsion_constant, torsion_stress_factor
from sc_casadi.reference.rod import solve_rod
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.analyses import check_analyses

L, E, NU, W, T = 0.05, 2.0e11, 0.3, 0.01, 1.0e-3
G = E / (2 * (1 + NU))


def blade(n=3, width=W, thickness=T):
    return SpatialChain([SpatialFlexure.from_section("blade", L, E, width, thickness, nu=NU,
                                                     n=n)],
                        points={"tip": SpatialPoint("blade")})


def test_least_blade_width_for_a_peak_bending_stress_is_6_f_x_over_t_squared_at_the_clamp():
    force, sigma = 1.0, 2.0e8
    res = optimize_design(blade(), [SpatialForce("tip", (0.0, force, 0.0))],
                          {"elements.blade.width": (1e-3, 0.05)},
                          [Target.bound("flexures.blade.max_stress", upper=sigma)],
                          minimize="elements.blade.width")
    assert res.verified, res.message
    w = res.values["elements.blade.width"]
    # the bound is active and reported at the results' peak (the clamp)
    report = res.targets[0]
    assert report.active and report.achieved[0] == pytest.approx(sigma, rel=1e-9)
    assert res.resolved[0].as_dict()["flexures"]["blade"]["stress_at_s"] == 0.0
    # the exact rod at that width: the clamp's moment is F times the tip's lever x_tip
    rod = solve_rod(L, (G * torsion_constant(w, T), E * T * w ** 3 / 12, E * w * T ** 3 / 12),
                    force=(0.0, force, 0.0))
    exact = 6 * force * rod.tip[0] / (w * T ** 2)
    estimate = res.accuracy["targets"][0]["estimate"][0]
    assert abs(exact - sigma) <= 2 * estimate < 1e-5 * sigma
    assert w == pytest.approx(6 * force * L / (sigma * T ** 2), rel=1e-3)  # small deflection


def test_least_blade_thickness_for_a_peak_torsional_stress_inverts_the_saint_venant_series():
    torque, sigma = 0.05, 3.0e8

    def peak(t):  # sqrt(3) tau, tau = G k u_x = T k / J
        return math.sqrt(3) * torque * torsion_stress_factor(W, t) / torsion_constant(W, t)

    res = optimize_design(blade(), [SpatialMoment("tip", (torque, 0.0, 0.0))],
                          {"elements.blade.thickness": (2e-4, 3e-3)},
                          [Target.bound("flexures.blade.max_stress", upper=sigma)],
                          minimize="elements.blade.thickness")
    assert res.verified, res.message
    t = brentq(lambda t: peak(t) - sigma, 2e-4, 3e-3, xtol=1e-16)
    assert res.values["elements.blade.thickness"] == pytest.approx(t, rel=1e-8)
    entry = res.resolved[0].as_dict()["flexures"]["blade"]
    assert entry["max_normal_stress"] == pytest.approx(0.0, abs=1e-6 * sigma)


def test_a_bound_on_a_spatial_flexure_without_a_section_is_refused_naming_the_fix():
    chain = SpatialChain([SpatialFlexure("blade", L, 0.2, 0.1, 2.0, n=3)],
                         points={"tip": SpatialPoint("blade")})
    with pytest.raises(ModelError, match=r"flexures\.blade\.max_stress: the flexure needs a "
                                         r"rectangular section \(E, G or nu, width and "
                                         r"thickness"):
        optimize_design(chain, [SpatialForce("tip", (0.0, 1.0, 0.0))],
                        {"elements.blade.EI_z": (0.1, 10.0)},
                        [Target.bound("flexures.blade.max_stress", upper=1e8)])


FILE = """
name: blade-stress
model:
  space: spatial
  chain: [{flexure: {name: blade, length: 0.05, E: 2.0e11, nu: 0.3, width: 0.01,
                     thickness: 1.0e-3, n: 3}}]
  points: {tip: {frame: blade}}
loads: [{force: {at: tip, value: [0.0, 1.0, 0.0]}}]
analyses:
  - design:
      variables:
        model.chain[0].flexure.width: {min: 1.0e-3, max: 0.05}
      minimize: model.chain[0].flexure.width
      targets:
        - {quantity: flexures.blade.max_stress, max: 2.0e8}
"""


def test_a_files_spatial_stress_bound_validates_and_one_without_a_section_is_refused():
    check_analyses(parse_scenario(FILE))
    bare = FILE.replace("E: 2.0e11, nu: 0.3, width: 0.01,\n                     "
                        "thickness: 1.0e-3,", "EI_y: 0.1, EI_z: 2.0, GJ: 0.2,").replace(
        "model.chain[0].flexure.width: {min: 1.0e-3, max: 0.05}",
        "model.chain[0].flexure.EI_z: {min: 0.1, max: 10.0}").replace(
        "minimize: model.chain[0].flexure.width", "minimize: model.chain[0].flexure.EI_z")
    with pytest.raises(ScenarioError) as exc:
        check_analyses(parse_scenario(bare))
    assert exc.value.path == "analyses[0].design.targets[0].quantity"
    assert "needs a rectangular section" in str(exc.value)


@pytest.mark.slow
def test_an_arcs_interior_stress_peak_between_the_samples_is_held_by_an_exchanged_section():
    # a blade with rest curvature 0.9 pi / L (an arc) under a tip force along y: the moment
    # F (x_tip - x(s)) peaks inside, near s = 0.56 L (xi = 0.12, between two samples); the
    # bound holds at the peak of the results' stations after an exchange round, and the
    # shooting rod with the arc's rest curvature at the designed width peaks at the bound
    # within twice the design's estimate
    k0, force, sigma = 0.9 * math.pi / L, 2.0, 1.0e8
    arc = SpatialChain([SpatialFlexure.from_section("blade", L, E, 0.004, T, nu=NU,
                                                    n=(5, 5, 5), rest_curvature=(0, 0, k0))],
                       points={"tip": SpatialPoint("blade")})
    res = optimize_design(arc, [SpatialForce("tip", (0.0, force, 0.0))],
                          {"elements.blade.width": (1.2e-3, 0.05)},
                          [Target.bound("flexures.blade.max_stress", upper=sigma)],
                          minimize="elements.blade.width")
    assert res.verified, res.message
    assert res.exchange_rounds >= 1
    entry = res.resolved[0].as_dict()["flexures"]["blade"]
    assert sigma * (1 - 1e-6) <= entry["max_stress"] <= sigma * (1 + 1e-9)
    assert 0.5 * L < entry["stress_at_s"] < 0.6 * L
    w = res.values["elements.blade.width"]
    rod = solve_rod(L, (G * torsion_constant(w, T), E * T * w ** 3 / 12, E * w * T ** 3 / 12),
                    force=(0.0, force, 0.0), rest=(0.0, 0.0, k0), num=4001)
    exact = float(np.max(E * T / 2 * np.abs(rod.u[2] - k0)))
    assert abs(exact - sigma) <= 2 * res.accuracy["targets"][0]["estimate"][0] < 1e-3 * sigma
