"""The spatial scenario format (model: {space: spatial}): validation with key paths, the
run and results.json, and the planar answer from a planar scenario written as a spatial one."""

import json
import math

import numpy as np
import pytest

from sc_casadi.errors import ScenarioError
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.results import validate_results

PLANAR = """
name: planar-beam
model:
  chain:
    - flexure: {name: beam, length: 0.6, EI: 1.0, n: 4}
    - link: {name: arm, length: 0.2}
  points: {tip: {frame: arm, at: [0.0, 0.01]}}
loads:
  - force: {at: tip, value: [0.5, 1.2]}
  - moment: {frame: arm, value: 0.1}
analyses:
  - equilibrium: {}
"""

SPATIAL = """
name: spatial-beam
model:
  space: spatial
  chain:
    - flexure: {name: beam, length: 0.6, GJ: 0.7, EI_y: 3.0, EI_z: 1.0,
                n: {twist: 2, y: 2, z: 4}}
    - link: {name: arm, length: 0.2}
  points: {tip: {frame: arm, at: [0.0, 0.01, 0.0]}}
loads:
  - force: {at: tip, value: [0.5, 1.2, 0.0]}
  - moment: {frame: arm, value: [0.0, 0.0, 0.1]}
analyses:
  - equilibrium: {}
"""

BLADE = """
name: blade
model:
  space: spatial
  base: {x: 0.1, y: 0.0, z: 0.0, rpy_deg: [0, 0, 90]}
  chain:
    - flexure: {name: blade, length: 0.05, E: 2.0e11, nu: 0.3, width: 0.01,
                thickness: 0.0005, n: 3, allowable_stress: 4.0e8}
    - link: {name: arm, dh: {theta_deg: 90, a: 0.02}}
  points: {tip: {frame: arm}, mid: {frame: blade, s: 0.025, at: [0, 0.001, 0]}}
loads:
  - force: {at: tip, value: [0.0, 0.0, 0.2]}
  - tendon: {tension: 1.0, route: [mid, tip]}
analyses:
  - equilibrium: {}
  - stiffness: {at: tip}
  - buckling: {count: 2}
  - sweep: {load_factor: {from: 0, to: 1, num: 4}}
"""


def test_a_planar_scenario_written_as_spatial_gives_the_planar_answer_to_1e10():
    planar = run_scenario(parse_scenario(PLANAR)).results["analyses"][0]
    spatial = run_scenario(parse_scenario(SPATIAL)).results["analyses"][0]
    assert planar["converged"] and spatial["converged"]
    a, b = planar["points"]["tip"], spatial["points"]["tip"]
    assert abs(a["x"] - b["x"]) < 1e-10 and abs(a["y"] - b["y"]) < 1e-10
    assert b["z"] == 0.0
    rot = np.array(b["rotation"])
    assert abs(math.degrees(math.atan2(rot[1][0], rot[0][0])) - a["angle_deg"]) < 1e-8
    assert np.abs(np.array(planar["q"]["beam"]) - spatial["q"]["beam"][4:]).max() < 1e-9
    assert planar["energy"] == pytest.approx(spatial["energy"], rel=1e-10)


def test_spatial_run_writes_xyz_rotation_quaternion_6x6_stiffness_and_valid_results():
    results = run_scenario(parse_scenario(BLADE)).results
    validate_results(json.loads(json.dumps(results)))
    eq, st, bk, sw = results["analyses"]
    assert all(e["converged"] for e in (eq, st, bk, sw))
    tip = eq["points"]["tip"]
    assert set(tip) == {"x", "y", "z", "rotation", "quaternion"}
    assert tip["z"] > 0  # the force is out of the strip's compliant plane, lifts it
    assert len(st["cartesian_stiffness"]) == 6 and len(st["cartesian_stiffness"][0]) == 6
    assert eq["flexures"]["blade"]["safety_factor"] > 0
    assert eq["accuracy"]["converged"]
    assert len(sw["curve"]["z"]) == 4 and sw["curve"]["displacement"][0] == 0.0
    assert bk["critical_load_factor"] is not None


@pytest.mark.parametrize("edit, path, words", [
    (("EI_y: 3.0", "EI: 3.0"), "model.chain[0].flexure", "EI"),
    (("[0.5, 1.2, 0.0]", "[0.5, 1.2]"), "loads[0].force.value", "3"),
    (("n: {twist: 2, y: 2, z: 4}", "n: {twist: 2, bend: 2}"), "model.chain[0].flexure.n",
     "bend"),
    (("at: tip, value", "at: tips, value"), "loads[0].force.at", "tip"),
    (("space: spatial", "space: spherical"), "model.space", "spatial"),
    (("frame: arm, value: [0.0, 0.0, 0.1]", "frame: nowhere, value: [0.0, 0.0, 0.1]"),
     "loads[1].moment.frame", "arm"),
])
def test_bad_spatial_input_is_an_error_naming_the_key_path_and_the_fix(edit, path, words):
    text = SPATIAL.replace(*edit)
    assert text != SPATIAL
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    found = [info.value] + list(getattr(info.value, "more", []) or [])
    messages = " | ".join(str(e) for e in found)
    assert path in messages, messages
    assert words in messages, messages


def test_a_spatial_flexure_takes_one_stiffness_form_only():
    text = SPATIAL.replace("GJ: 0.7,", "GJ: 0.7, E: 1.0,")
    with pytest.raises(ScenarioError, match="EI_y, EI_z and GJ, or as E"):
        parse_scenario(text)
