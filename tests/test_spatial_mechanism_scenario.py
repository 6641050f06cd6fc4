"""The spatial mechanism keys of the scenario format (model.branches, springs, closures,
contacts with model.space: spatial): bad input names the key path and the fix, and a file
builds the mechanism the Python API builds."""

import numpy as np
import pytest

from sc_casadi.errors import ScenarioError
from sc_casadi.model.spatial_mechanism import SpatialMechanism
from sc_casadi.scenario import parse_scenario

STAGE = """
name: stage-3d
model:
  space: spatial
  chain:
    - flexure: {name: lower, length: 1.0, GJ: 1.5, EI_y: 40.0, EI_z: 1.0, n: 2}
  branches:
    - name: upper_chain
      base: {y: 0.3}
      chain:
        - flexure: {name: upper, length: 1.0, GJ: 1.5, EI_y: 40.0, EI_z: 1.0, n: 2}
  points:
    stage_lower: {frame: lower, at: [0.0, 0.3, 0.0]}
    upper_tip: {frame: upper}
    anchor: {frame: base, at: [1.0, 0.15, -0.5]}
  springs:
    - {name: support, between: [stage_lower, anchor], stiffness: 10.0}
  closures:
    - {name: stage, between: [stage_lower, upper_tip], kind: pin, axis: [0, 0, 1]}
  contacts:
    - {name: stop, point: upper_tip, plane: {through: [0, 0, -0.1], normal: [0, 0, 1]}}
loads:
  - force: {at: upper_tip, value: [0.0, 0.1, 0.0]}
analyses:
  - equilibrium: {}
"""


def test_a_spatial_file_with_branches_springs_closures_and_contacts_builds_the_mechanism():
    sc = parse_scenario(STAGE)
    mech = sc.chain
    assert isinstance(mech, SpatialMechanism)
    assert mech.mounts["upper_chain"] == "base"
    assert mech.constraints["stage"].kind == "pin"
    assert mech.constraints["stop"].surface.normal == (0.0, 0.0, 1.0)
    # the spring's rest length is the points' distance in the unloaded mechanism
    assert mech.springs["support"].rest_length == pytest.approx(np.hypot(0.15, 0.5))
    _, points, _ = mech.model().evaluate(mech.rest(), mech.parameters())
    assert np.allclose(points["upper_tip"].position, [1.0, 0.3, 0.0])


@pytest.mark.parametrize("edit, path, words", [
    (("between: [stage_lower, upper_tip]", "between: [stage_lower, upper_tips]"),
     "model.closures[0].between[1]", "upper_tip"),
    (("kind: pin", "kind: hinge"), "model.closures[0].kind", "ball"),
    (("axis: [0, 0, 1]", "axis: [0, 0, 0]"), "model.closures[0]", "axis is zero"),
    (("plane: {through", "sphere: {center: [0, 0, 1], radius: 0.1}, plane: {through"),
     "model.contacts[0]", "exactly one of plane or sphere"),
    (("point: upper_tip, plane", "point: top, plane"), "model.contacts[0].point",
     "upper_tip"),
    (("normal: [0, 0, 1]}", "normal: [0, 0, 1], frame: nowhere}"),
     "model.contacts[0].plane.frame", "lower"),
    (("      base: {y: 0.3}", "      mount: nowhere\n      base: {y: 0.3}"),
     "model.branches[0].mount", "lower"),
    (("stiffness: 10.0}", "stiffness: -1.0}"), "model.springs[0].stiffness", "0"),
    (("name: support,", "name: stage,"), "model.closures[0]", "another spring"),
    (("- name: upper_chain", "- name: lower"), "model.chain[0].flexure.name",
     "already used by model.branches[0]"),
    (("through: [0, 0, -0.1]", "through: [0, 0, 0.1]"), "model.contacts[0]",
     "inside the surface"),
])
def test_bad_spatial_mechanism_input_names_the_key_path_and_the_fix(edit, path, words):
    text = STAGE.replace(*edit)
    assert text != STAGE
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    found = [info.value] + list(getattr(info.value, "more", []) or [])
    messages = " | ".join(str(e) for e in found)
    assert path in messages, messages
    assert words in messages, messages
