"""Hostile spatial scenario files (issue #27's format): each class of bad input a systematic
mutation of the shipped spatial scenarios found accepted or answered with a misleading
message is refused with an error naming the key path, the line and the fix (exit 2 from the
CLI, no traceback). Validation only: nothing is solved."""

from pathlib import Path

import pytest
from scenario_edits import edited, errors_of

from sc_casadi.cli.main import main
from sc_casadi.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[1]
SPATIAL_SHIPPED = sorted(p for p in (ROOT / "scenarios").glob("*.yaml")
                         if "space: spatial" in p.read_text())

STAGE = """
name: stage
model:
  space: spatial
  base: {x: 0.0, rpy_deg: [0, 0, 0]}
  chain:
    - flexure: {name: lower, length: 1.0, GJ: 1.5, EI_y: 40.0, EI_z: 1.0, n: 2}
    - link: {name: arm, length: 0.1}
  branches:
    - name: upper_chain
      base: {y: 0.3}
      chain:
        - flexure: {name: upper, length: 1.0, GJ: 1.5, EI_y: 40.0, EI_z: 1.0, n: 2}
  points:
    stage_lower: {frame: lower, at: [0.0, 0.3, 0.0]}
    lower_tip: {frame: lower}
    arm_tip: {frame: arm}
    upper_tip: {frame: upper}
    anchor: {frame: base, at: [1.0, 0.15, -0.5]}
    ground: {frame: base, at: [0.0, 0.15, -0.5]}
  springs:
    - {name: support, between: [stage_lower, anchor], stiffness: 10.0}
  closures:
    - {name: stage, between: [stage_lower, upper_tip], kind: weld}
  contacts:
    - {name: stop, point: upper_tip, plane: {through: [0, 0, -0.1], normal: [0, 0, 1]}}
loads:
  - force: {at: upper_tip, value: [0.0, 0.1, 0.0]}
analyses:
  - equilibrium: {}
"""

PLANAR = """
name: planar
model:
  base: {x: 0.0, angle_deg: 0}
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}
    - link: {name: arm, length: 0.2}
    - pin: {name: wrist, stiffness: 1.0}
    - link: {name: hand, length: 0.1}
  points: {tip: {frame: hand}, elbow: {frame: arm}, knuckle: {frame: beam}}
loads:
  - force: {at: tip, value: [0.0, 0.1]}
"""


@pytest.mark.parametrize("edit", [("  space: spatial\n", ""),
                                  ("  space: spatial\n", "  spce: spatial\n"),
                                  ("space: spatial", "space: Spatial"),
                                  ("space: spatial", "space: planar"),
                                  ("space: spatial", "space: 3d")],
                         ids=["missing", "misspelt-key", "capital", "planar", "unknown"])
@pytest.mark.parametrize("path", SPATIAL_SHIPPED, ids=lambda p: p.stem)
def test_a_spatial_file_whose_space_is_missing_or_wrong_is_told_to_write_space_spatial(
        path, edit):
    first = errors_of(edited(path.read_text(), *edit))[0]
    assert first.path in ("model", "model.space") and first.line is not None, first
    assert "written in the spatial format" in str(first) and "space: spatial" in str(first)
    assert "(the first at model.space," not in str(first)  # a spatial key is named


def test_a_misspelt_space_key_also_gets_its_did_you_mean():
    found = errors_of(edited(STAGE, "  space: spatial", "  spce: spatial"))
    assert "space: spatial" in str(found[0])
    assert any(e.path == "model.spce" and "did you mean 'space'" in str(e) for e in found)


def test_a_planar_file_marked_spatial_is_told_to_write_space_planar():
    first = errors_of(edited(PLANAR, "model:\n", "model:\n  space: spatial\n"))[0]
    assert first.path == "model.space" and first.line == 4, first
    assert "written in the planar format" in str(first) and "space: planar" in str(first)


@pytest.mark.parametrize("old, new, path, fix", [
    ("EI_y: 40.0, EI_z: 1.0, n: 2}\n    - link", "EI: 1.0, EI_y: 40.0, n: 2}\n    - link",
     "model.chain[0].flexure.EI", "give EI_z (the planar EI"),
    ("n: 2}\n    - link", "n: 2, segments: 4}\n    - link", "model.chain[0].flexure.segments",
     "always a smooth-curvature one"),
    ("n: 2}\n    - link", "n: 2, quadrature_nodes: 40}\n    - link",
     "model.chain[0].flexure.quadrature_nodes", "give steps instead"),
    ("base: {x: 0.0, rpy_deg: [0, 0, 0]}", "base: {x: 0.0, angle_deg: 30}",
     "model.base.angle_deg", "rpy_deg: [0, 0, angle]"),
    ("base: {y: 0.3}", "base: {y: 0.3, angle_deg: 30}", "model.branches[0].base.angle_deg",
     "rpy_deg: [0, 0, angle]"),
    ("{name: arm, length: 0.1}", "{name: arm, length: 0.1, angle_deg: 30}",
     "model.chain[1].link.angle_deg", "dh"),
    ("kind: weld}", "kind: weld, angle_deg: 10}", "model.closures[0].angle_deg",
     "unloaded mechanism"),
])
def test_a_planar_key_in_a_spatial_model_is_named_as_planar_with_what_to_write(old, new, path,
                                                                               fix):
    found = {e.path: e for e in errors_of(edited(STAGE, old, new))}
    assert path in found, list(found)
    message = str(found[path])
    assert "is a key of the planar format" in message and fix in message, message
    assert found[path].line is not None


@pytest.mark.parametrize("old, new, path", [
    ("EI: 1.0, n: 3}", "EI: 1.0, GJ: 2.0, n: 3}", "model.chain[0].flexure.GJ"),
    ("EI: 1.0, n: 3}", "EI: 1.0, rest_curvature: [0, 0, 1], n: 3}",
     "model.chain[0].flexure.rest_curvature"),
    ("{x: 0.0, angle_deg: 0}", "{x: 0.0, z: 1.0}", "model.base.z"),
    ("{name: wrist, stiffness: 1.0}", "{name: wrist, stiffness: 1.0, axis: [0, 0, 1]}",
     "model.chain[2].pin.axis"),
    ("{name: arm, length: 0.2}", "{name: arm, length: 0.2, dh: {a: 0.2}}",
     "model.chain[1].link.dh"),
])
def test_a_spatial_key_in_a_planar_model_says_to_write_space_spatial(old, new, path):
    found = {e.path: e for e in errors_of(edited(PLANAR, old, new))}
    assert path in found, list(found)
    message = str(found[path])
    assert "is a key of the spatial format" in message and "space: spatial" in message


@pytest.mark.parametrize("old, new, path, words", [
    # two points on one flexure's tip frame
    ("between: [stage_lower, upper_tip], kind: weld", "between: [stage_lower, lower_tip], "
     "kind: weld", "model.closures[0].between", "one rigid body"),
    # a link carries no coordinate: its end is on the body of the flexure before it
    ("between: [stage_lower, upper_tip], kind: weld", "between: [stage_lower, arm_tip], "
     "kind: weld", "model.closures[0].between", "one rigid body"),
    ("between: [stage_lower, upper_tip], kind: weld", "between: [upper_tip, upper_tip], "
     "kind: weld", "model.closures[0].between", "to itself"),
    ("between: [stage_lower, anchor]", "between: [ground, anchor]",
     "model.springs[0].between", "keeps its length"),
    ("point: upper_tip, plane", "point: anchor, plane", "model.contacts[0].point",
     "gap never changes"),
])
def test_a_join_between_points_of_one_rigid_body_is_refused_at_its_key(old, new, path, words):
    found = {e.path: e for e in errors_of(edited(STAGE, old, new))}
    assert path in found, list(found)
    assert words in str(found[path]) and found[path].line is not None


def test_a_planar_closure_between_points_of_one_rigid_body_is_refused_at_its_key():
    text = PLANAR.replace("loads:", "  closures:\n    - {between: [knuckle, elbow], "
                                    "kind: weld}\nloads:")
    found = {e.path: e for e in errors_of(text)}
    assert "one rigid body" in str(found["model.closures[0].between"])
    # across the pin the two bodies move: accepted
    parse_scenario(PLANAR.replace("loads:", "  closures:\n    - {between: [tip, elbow], "
                                            "kind: weld}\nloads:"))


@pytest.mark.parametrize("text, old, new, path", [
    (STAGE, "EI_z: 1.0, n: 2}\n    - link", "EI_z: 1.0, n: auto, tolerance: 1.0e-30}\n"
     "    - link", "model.chain[0].flexure.tolerance"),
    (STAGE, "EI_z: 1.0, n: 2}\n    - link", "EI_z: 1.0, n: auto, tolerance: 1.0e+3}\n"
     "    - link", "model.chain[0].flexure.tolerance"),
    (STAGE, "name: stage\n", "name: stage\naccuracy: {tolerance: 1.0e-300}\n",
     "accuracy.tolerance"),
    (PLANAR, "EI: 1.0, n: 3}", "EI: 1.0, n: auto, tolerance: 1.0e-13}",
     "model.chain[0].flexure.tolerance"),
])
def test_an_accuracy_tolerance_no_solve_can_meet_is_refused_with_its_range(text, old, new,
                                                                          path):
    found = {e.path: e for e in errors_of(edited(text, old, new))}
    assert path in found, list(found)
    assert "must be from 1e-12 to 1" in str(found[path])


def test_the_cli_exits_2_with_the_space_fix_and_no_traceback(tmp_path, capsys):
    f = tmp_path / "s.yaml"
    f.write_text(edited(STAGE, "  space: spatial\n", ""))
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and f"{f}:3: model: this model is written in the spatial" in err


@pytest.mark.parametrize("old, new, path, guess", [
    ("{at: upper_tip, value", "{ta: upper_tip, value", "loads[0].force.ta", "at"),
    ("{frame: base, at: [1.0", "{frame: base, ta: [1.0", "model.points.anchor.ta", "at"),
    ("{name: arm, length: 0.1}", "{name: arm, hd: {a: 0.1}}", "model.chain[1].link.hd", "dh"),
])
def test_a_key_typed_with_two_letters_swapped_gets_its_did_you_mean(old, new, path, guess):
    found = {e.path: e for e in errors_of(edited(STAGE, old, new))}
    assert f"did you mean {guess!r}" in str(found[path]), str(found[path])


@pytest.mark.parametrize("kind", ["weld", "ball"])
def test_a_pin_axis_given_to_a_weld_or_ball_closure_is_refused_not_ignored(kind):
    found = {e.path: e for e in errors_of(edited(STAGE, "kind: weld}",
                                                 f"kind: {kind}, axis: [1, 0, 0]}}"))}
    assert "remove axis, or write kind: pin" in str(found["model.closures[0].axis"])
    parse_scenario(edited(STAGE, "kind: weld}", "kind: pin, axis: [1, 0, 0]}"))


def test_the_cli_prints_the_spatial_format_schema(capsys):
    import json

    from sc_casadi.scenario.spatial import SPATIAL_SCENARIO_SCHEMA

    assert main(["schema", "spatial"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(json.dumps(SPATIAL_SCENARIO_SCHEMA))
    assert "EI_y" in printed["properties"]["model"]["properties"]["chain"]["items"][
        "properties"]["flexure"]["properties"]


KITCHEN = STAGE.replace("    - link: {name: arm, length: 0.1}\n",
                        "    - link: {name: arm, length: 0.1}\n"
                        "    - pin: {name: wrist, axis: [0, 0, 1], stiffness: 1.0}\n")


@pytest.mark.parametrize("old, new, path", [
    ("axis: [0, 0, 1], stiffness", "axis: [0, 0, 0], stiffness", "model.chain[2].pin.axis"),
    ("kind: weld}", "kind: pin, axis: [0, 0, 0]}", "model.closures[0].axis"),
    ("normal: [0, 0, 1]", "normal: [0, 0, 0]", "model.contacts[0].plane.normal"),
])
def test_a_zero_axis_or_normal_is_reported_at_its_own_key(old, new, path):
    found = {e.path: e for e in errors_of(edited(KITCHEN, old, new))}
    assert path in found and "zero" in str(found[path]), list(found)


def test_a_spatial_flexure_with_every_field_at_zero_terms_is_refused_at_n():
    found = {e.path: e for e in errors_of(edited(STAGE, "EI_z: 1.0, n: 2}\n    - link",
                                                 "EI_z: 1.0, n: {twist: 0, y: 0, z: 0}}\n"
                                                 "    - link"))}
    assert "leaves the strip rigid" in str(found["model.chain[0].flexure.n"])
