"""Spatial designs with rotation targets (a point's rotation matrix entry, its quaternion,
its angle about a world axis: sc_casadi/analysis/design/quantities.py), each against a
closed form that holds at large rotation: a straight rod under an end torque twists
uniformly, theta = T L / GJ; under an end moment about z it bends into a circular arc,
theta = M L / EI_z."""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sc_casadi import (
    SpatialChain,
    SpatialFlexure,
    SpatialMoment,
    SpatialPoint,
    Target,
    optimize_design,
)
from sc_casadi.cli import main
from sc_casadi.errors import ModelError
from sc_casadi.model.spatial import torsion_constant

L, E, NU, W, T = 0.05, 2.0e11, 0.3, 0.01, 1.0e-3


def blade(n=3):
    return SpatialChain([SpatialFlexure.from_section("blade", L, E, W, T, nu=NU, n=n)],
                        points={"tip": SpatialPoint("blade")})


def test_gj_for_a_30_degree_tip_twist_under_an_end_torque_is_t_l_over_theta():
    torque, twist = 0.1, 30.0
    res = optimize_design(blade(), [SpatialMoment("tip", (torque, 0.0, 0.0))],
                          {"elements.blade.GJ": (0.005, 0.05, 0.02)},
                          [Target.equal("points.tip.angle_x_deg", twist)])
    assert res.verified, res.message
    assert res.values["elements.blade.GJ"] == pytest.approx(torque * L / math.radians(twist),
                                                            rel=1e-9)
    # the optimum's tip turns about x only, by the target, as the results write it
    pose = res.resolved[0].points["tip"].as_dict()
    c, s = math.cos(math.radians(twist)), math.sin(math.radians(twist))
    expected = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    assert np.abs(np.array(pose["rotation"]) - expected).max() < 1e-9


@pytest.mark.parametrize("quantity, value", [
    ("points.tip.rotation[1][0]", math.sin(math.pi / 3)),  # R_10 = sin(theta)
    ("points.tip.quaternion[3]", math.sin(math.pi / 6)),  # z = sin(theta / 2)
    ("points.tip.angle_z_deg", 60.0),
])
def test_ei_z_for_a_60_degree_tip_rotation_under_an_end_moment_is_m_l_over_theta(quantity,
                                                                                value):
    moment, theta = 3.0, math.pi / 3
    res = optimize_design(blade(), [SpatialMoment("tip", (0.0, 0.0, moment))],
                          {"elements.blade.EI_z": (0.1, 0.5, 0.2)},
                          [Target.equal(quantity, value)])
    assert res.verified, res.message
    assert res.values["elements.blade.EI_z"] == pytest.approx(moment * L / theta, rel=1e-8)
    q = res.resolved[0].points["tip"].as_dict()["quaternion"]
    assert q == pytest.approx([math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2)], abs=1e-9)


@pytest.mark.parametrize("quantity", ["points.tip.rotation[3][0]", "points.tip.angle_deg",
                                      "points.tip.quaternion[4]", "points.tip.angle_x"])
def test_a_rotation_component_that_is_not_one_is_refused_naming_the_components(quantity):
    with pytest.raises(ModelError, match=r"rotation\[I\]\[J\].*quaternion\[K\].*angle_x_deg"):
        optimize_design(blade(), [SpatialMoment("tip", (0.1, 0.0, 0.0))],
                        {"elements.blade.GJ": (0.005, 0.05, 0.02)},
                        [Target.equal(quantity, 1.0)])


FILE = """
name: blade-twist
model:
  space: spatial
  chain: [{flexure: {name: blade, length: 0.05, E: 2.0e11, nu: 0.3, width: 0.01,
                     thickness: 1.0e-3, n: 3}}]
  points: {tip: {frame: blade}}
loads: [{moment: {frame: tip, value: [2.0, 0.0, 0.0]}}]
analyses:
  - design:
      variables:
        model.chain[0].flexure.width: {min: 0.005, max: 0.02}
      targets:
        - {quantity: "points.tip.rotation[2][1]", value: 0.5}
        - {quantity: points.tip.angle_x_deg, min: 10.0}
"""


@pytest.mark.slow
def test_a_files_blade_width_for_a_30_degree_twist_inverts_the_saint_venant_series(tmp_path):
    # R_21 = sin(theta) = 0.5: theta = 30 degrees = T L / (G J(w, t)), J the documented
    # torsion constant; its width by brentq
    path = tmp_path / "twist.yaml"
    path.write_text(FILE)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-plots"]) == 0
    d = json.loads((out / "results.json").read_text())["analyses"][0]
    assert d["verified"], d["message"]
    g = E / (2 * (1 + NU))
    w = brentq(lambda w: g * torsion_constant(w, T) - 2.0 * L / (math.pi / 6), 0.005, 0.02,
               xtol=1e-15)
    assert d["variables"]["model.chain[0].flexure.width"] == pytest.approx(w, rel=1e-8)
    tip = d["cases"][0]["points"]["tip"]
    assert tip["rotation"][2][1] == pytest.approx(0.5, abs=1e-9)
