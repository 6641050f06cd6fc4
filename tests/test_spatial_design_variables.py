"""Spatial designs whose variables are links' lengths and Denavit-Hartenberg numbers, pins'
stiffnesses, springs' stiffnesses and bases' poses, by the file's key paths as planar
designs name them (sc_casadi/analysis/design/names.py, model/parameters.py's rebuild), each
against a closed form: a pin of stiffness k about z under an end moment M turns M / k; a
DH link (d, theta, a, alpha) puts its end at (a cos q, a sin q, d); a spring in parallel
with a cantilever adds its stiffness, K_z = 3 EI_y / L^3 + k."""

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from sc_casadi import (
    SpatialBase,
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialLink,
    SpatialMechanism,
    SpatialMoment,
    SpatialPin,
    SpatialPoint,
    SpatialSpring,
    Target,
    optimize_design,
)
from sc_casadi.analysis.design import model_name
from sc_casadi.cli import main
from sc_casadi.errors import ModelError
from sc_casadi.model.parameters import parameter_names, with_parameters
from sc_casadi.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def arm(dh=(0.01, 0.0, 0.08, 0.0)):
    return SpatialChain([SpatialPin("hinge", axis=(0, 0, 1), stiffness=2.0),
                         SpatialLink("arm", dh=dh)], points={"tip": SpatialPoint("arm")},
                        base=SpatialBase())


def test_pin_stiffness_and_dh_numbers_for_a_tip_pose_are_the_closed_forms():
    moment, turn, y, z = 0.5, 30.0, 0.05, 0.02
    res = optimize_design(arm(), [SpatialMoment("tip", (0.0, 0.0, moment))],
                          {"model.chain[0].pin.stiffness": (0.1, 10.0),
                           "model.chain[1].link.dh.a": (0.01, 0.5),
                           "model.chain[1].link.dh.d": (-0.1, 0.1)},
                          [Target.equal("points.tip.angle_z_deg", turn),
                           Target.equal("points.tip.y", y), Target.equal("points.tip.z", z)])
    assert res.verified, res.message
    v = res.values
    assert v["model.chain[0].pin.stiffness"] == pytest.approx(moment / math.radians(turn),
                                                              rel=1e-9)
    assert v["model.chain[1].link.dh.a"] == pytest.approx(y / math.sin(math.radians(turn)),
                                                           rel=1e-9)
    assert v["model.chain[1].link.dh.d"] == pytest.approx(z, rel=1e-9)
    # the optimum's elements carry the numbers (rebuilt from the parameter vector)
    chain = res.resolved[0].chain
    assert chain.element("hinge").stiffness == pytest.approx(moment / math.radians(turn))
    assert chain.element("arm").dh == pytest.approx((z, 0.0, 0.1, 0.0))
    assert chain.element("arm").com is None  # its default com follows the new numbers


def test_a_link_length_and_the_base_pose_for_a_tip_position_are_the_closed_forms():
    # a link given by its length along x after the pin; the base lifted and turned by yaw
    chain = SpatialChain([SpatialPin("hinge", axis=(0, 0, 1), stiffness=2.0),
                          SpatialLink("arm", length=0.08)], points={"tip": SpatialPoint("arm")},
                         base=SpatialBase(z=0.0))
    res = optimize_design(chain, [SpatialMoment("tip", (0.0, 0.0, 0.0))],
                          {"model.chain[1].link.length": (0.01, 0.5),
                           "base.z": (-1.0, 1.0), "base.yaw": (-1.0, 1.0)},
                          [Target.equal("points.tip.x", 0.06), Target.equal("points.tip.y", 0.08),
                           Target.equal("points.tip.z", 0.3)])
    assert res.verified, res.message
    v = res.values
    assert v["model.chain[1].link.length"] == pytest.approx(0.1, rel=1e-9)
    assert v["base.yaw"] == pytest.approx(math.atan2(0.08, 0.06), rel=1e-9)
    assert v["base.z"] == pytest.approx(0.3, rel=1e-9)
    assert res.resolved[0].chain.element("arm").length == pytest.approx(0.1)


def test_a_spring_stiffness_in_parallel_with_a_cantilever_is_the_stiffness_it_adds():
    length, gj, eiy, eiz = 0.05, 0.2, 0.1, 2.0
    beam = SpatialChain([SpatialFlexure("beam", length, gj, eiy, eiz, n=3)],
                        points={"tip": SpatialPoint("beam")})
    mech = SpatialMechanism({"arm": beam},
                            points={"anchor": SpatialPoint("base", (length, 0.0, -0.5))},
                            springs={"s": SpatialSpring("tip", "anchor", 100.0)})
    target = 4000.0
    res = optimize_design(mech, [SpatialForce("tip", (0.0, 0.0, 0.0))],
                          {"springs.s.stiffness": (0.0, 1e4)},
                          [Target.equal("stiffness.tip.z", target)])
    assert res.verified, res.message
    assert res.values["springs.s.stiffness"] == pytest.approx(
        target - 3 * eiy / length ** 3, rel=1e-9)
    assert res.resolved[0].chain.springs["s"].stiffness == pytest.approx(
        res.values["springs.s.stiffness"])
    assert res.resolved[0].chain.springs["s"].rest_length == pytest.approx(0.5)


def test_a_key_in_degrees_or_a_component_out_of_range_is_refused_naming_the_fix():
    with pytest.raises(ModelError, match=r"dh\.theta_deg is in degrees in a file; give the "
                                         r"model's name \(elements\.arm\.theta, radians\)"):
        model_name("model.chain[1].link.dh.theta_deg", arm())
    with pytest.raises(ModelError, match=r"link\.dh has the numbers dh\.d, dh\.theta_deg"):
        model_name("model.chain[1].link.dh.b", arm())
    with pytest.raises(ModelError, match="rpy_deg is in degrees in a file"):
        model_name("model.base.rpy_deg[2]", arm())
    with pytest.raises(ModelError, match=r"its numbers are pin\.stiffness, pin\.rest_angle_deg"):
        model_name("model.chain[0].pin.axis", arm())
    with pytest.raises(ModelError, match=r"leave the domain of elements\.arm\.a \(> 0\)"):
        optimize_design(SpatialChain([SpatialPin("hinge", stiffness=2.0),
                                      SpatialLink("arm", length=0.08)],
                                     points={"tip": SpatialPoint("arm")}),
                        [SpatialMoment("tip", (0.0, 0.0, 0.5))],
                        {"model.chain[1].link.length": (-0.1, 0.5)},
                        [Target.equal("points.tip.y", 0.05)])


FILE = """
name: dh-arm
model:
  space: spatial
  base: {x: 0.0, y: 0.0, z: 0.0, rpy_deg: [0.0, 0.0, 0.0]}
  chain:
    - pin: {name: hinge, axis: [0, 0, 1], stiffness: 2.0}
    - link: {name: arm, dh: {d: 0.01, a: 0.08}}
  points: {tip: {frame: arm}}
loads: [{moment: {frame: tip, value: [0.0, 0.0, 0.5]}}]
analyses:
  - design:
      variables:
        model.chain[0].pin.stiffness: {min: 0.1, max: 10.0}
        model.chain[1].link.dh.theta_deg: {min: -60.0, max: 60.0}
        model.base.z: {min: -1.0, max: 1.0}
      targets:
        - {quantity: frames.hinge.angle_z_deg, value: 30.0}
        - {quantity: points.tip.angle_z_deg, value: 50.0}
        - {quantity: points.tip.z, value: 0.3}
"""


def run(tmp_path, text, *command):
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    out, err = tmp_path / "out", io.StringIO()
    with contextlib.redirect_stdout(err), contextlib.redirect_stderr(err):
        code = main([*command, str(path)] + (["--out", str(out), "--no-plots"]
                                             if command[0] == "run" else []))
    res = out / "results.json"
    return code, json.loads(res.read_text()) if res.exists() else None, err.getvalue()


def test_a_files_pin_dh_and_base_variables_meet_the_closed_forms_in_the_files_units(tmp_path):
    # the pin turns M / k = 30 degrees (its frame), the link's DH theta adds 20 (degrees in
    # the file), the base lifts the tip to z = base z + d
    code, data, text = run(tmp_path, FILE, "run")
    assert code == 0, text
    d = data["analyses"][0]
    assert d["verified"], d["message"]
    v = d["variables"]
    assert v["model.chain[0].pin.stiffness"] == pytest.approx(0.5 / math.radians(30.0),
                                                              rel=1e-9)
    assert v["model.chain[1].link.dh.theta_deg"] == pytest.approx(20.0, rel=1e-9)
    assert v["model.base.z"] == pytest.approx(0.3 - 0.01, rel=1e-9)
    # the optimised scenario writes them at their keys, in the file's units
    optimised = load_scenario(tmp_path / "out" / d["scenario_out"]).chain
    assert optimised.element("arm").dh[1] == pytest.approx(20.0, rel=1e-9)
    assert optimised.element("hinge").stiffness == pytest.approx(
        v["model.chain[0].pin.stiffness"], rel=1e-12)
    assert optimised.base.z == pytest.approx(0.29, rel=1e-9)


@pytest.mark.parametrize("key, words", [
    ("model.chain[1].link.dh.b", "model.chain[1].link.dh has no key 'b'"),
    ("model.chain[0].pin.axis[0]", "not a number of the model or the loads that a design"),
])
def test_a_files_spatial_variable_that_is_not_one_is_refused_at_its_key(tmp_path, key, words):
    code, _, text = run(tmp_path, FILE.replace("model.chain[1].link.dh.theta_deg", key), "validate")
    assert code == 2, text
    assert "analyses[0].design.variables" in text and "Traceback" not in text, text
    assert words in text and "the nearest variables: " in text, text


SPATIAL_SCENARIOS = ["blade-flexure-buckling", "continuum-robot", "cross-axis-hinge",
                     "spatial-parallel-stage"]


@pytest.mark.parametrize("name", SPATIAL_SCENARIOS)
def test_a_shipped_spatial_mechanism_rebuilt_from_its_parameters_is_itself(name):
    # every element, point, spring and base is rebuilt from the parameter vector: its own
    # vector gives the same numbers and structure, and each number moved alone lands in it
    assembly = load_scenario(ROOT / "scenarios" / f"{name}.yaml").chain
    p = np.asarray(assembly.parameters(), dtype=float)
    same = with_parameters(assembly, p)
    assert np.array_equal(np.asarray(same.parameters(), dtype=float), p)
    assert same.structure() == assembly.structure()
    names = parameter_names(assembly)
    for i, n in enumerate(names):
        if n.startswith("constraints.") or n.endswith((".s", "axis_x", "axis_y", "axis_z")):
            continue  # a constraint's numbers stay; an s splits; an axis is normalised
        moved = p.copy()
        moved[i] += 0.125 * max(abs(p[i]), 1.0)
        got = np.asarray(with_parameters(assembly, moved).parameters(), dtype=float)
        assert got == pytest.approx(moved, rel=1e-12, abs=1e-12), n
