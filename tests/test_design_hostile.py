"""Hostile designs (issue 25), by class: each refusal exits 2 in ``validate`` and in ``run``
within a second, at the key path and line; each design with a missed target exits 1 with
``verified: false``."""

import json
import time

import pytest

from sc_casadi.cli.main import main
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.analyses import check_analyses

BASE = """name: hostile
model:
  chain:
    - flexure: {name: strip, length: 0.05, E: 2.0e9, width: 0.01, thickness: 0.001}
    - link: {name: arm, length: 0.02, mass: 0.001, com: [0.01, 0.0]}
  points:
    tip: {frame: arm}
    a0: {frame: base, at: [0.0, 0.004]}
    g1: {frame: strip, s: 0.025}
    g2: {frame: arm, at: [0.0, 0.004]}
LOADS
analyses:
  - design:
      variables:
        VARIABLES
      targets:
        TARGETS
EXTRA"""
TENDON = "loads:\n  - tendon: {tension: 1.0, route: [a0, g2]}"
THICKNESS = "model.chain[0].flexure.thickness: {min: 2.0e-4, max: 2.0e-3}"
ANGLE = "- {quantity: points.tip.angle_deg, value: 20.0}"


def scenario(variables=THICKNESS, targets=ANGLE, loads=TENDON, extra=""):
    return (BASE.replace("VARIABLES", variables).replace("TARGETS", targets)
            .replace("LOADS", loads).replace("EXTRA", extra))


CONTACT = """  contacts:
    - name: wall
      point: tip
      circle: {center: [0.1, 0.0], radius: 0.01}
"""
FLEXURES = "".join(f"    - flexure: {{name: f{i}, length: 0.01, EI: 1.0, n: 10}}\n"
                   for i in range(4))
MANY = "model:\n  chain:\n" + FLEXURES + """  points:
    tip: {frame: f3}
loads:
  - force: {at: tip, value: [0.0, 0.1]}
analyses:
  - design:
      variables:
        model.chain[0].flexure.EI: {min: 0.1, max: 10.0}
      cases: [0.2, 0.4, 0.6, 0.8, 1.0]
      targets:
        - {quantity: points.tip.y, max: 0.001}
      minimize: compliance.tip.y
"""

REFUSED = {
    "negative thickness": (scenario("model.chain[0].flexure.thickness: {min: -1.0e-3, "
                                    "max: 2.0e-3}"), "thickness.min", "greater than 0"),
    "zero thickness": (scenario("model.chain[0].flexure.thickness: {min: 0.0, max: 2.0e-3}"),
                       "thickness.min", "greater than 0"),
    "thickness beyond the number range": (
        scenario("model.chain[0].flexure.thickness: {min: 2.0e-4, max: 1.0e200}"),
        "thickness.max", "1e+100"),
    "negative link length": (scenario("model.chain[1].link.length: {min: -0.01, max: 0.03}"),
                             "length.min", "greater than 0"),
    "negative mass": (scenario("model.chain[1].link.mass: {min: -1.0, max: 1.0}"),
                      "mass.min", "at least 0"),
    "negative tension": (scenario("loads[0].tendon.tension: {min: -5.0, max: 5.0}"),
                         "tension.min", "can only pull"),
    "s below the strip": (scenario("model.points.g1.s: {min: -0.01, max: 0.04}"), "s.min",
                          "s"),
    "s beyond the strip": (scenario("model.points.g1.s: {min: 0.01, max: 0.06}"), "s.max",
                           "s"),
    "file value outside the bounds": (
        scenario("model.chain[0].flexure.thickness: {min: 2.0e-4, max: 5.0e-4}"),
        "flexure.thickness", "its value in the file 0.001 is outside its bounds"),
    "initial outside the bounds": (
        scenario("model.chain[0].flexure.thickness: {min: 2.0e-4, max: 2.0e-3, "
                 "initial: 3.0e-3}"), "flexure.thickness", "initial 0.003 is outside"),
    "target on a base frame": (scenario(targets="- {quantity: frames.base.x, value: 1.0}"),
                               "targets[0].quantity", "constant of this design"),
    "compliance at a base-fixed point": (
        scenario(targets="- {quantity: compliance.a0.y, max: 1.0}"), "targets[0].quantity",
        "its compliance is zero and its stiffness infinite"),
    "stiffness at a base-fixed point": (
        scenario(targets="- {quantity: stiffness.a0.x, min: 1.0}"), "targets[0].quantity",
        "constant of this design"),
    "a number that is not a variable": (
        scenario(targets="- {quantity: \"loads[0].tendon.tension\", value: 2.0}"),
        "targets[0].quantity", "not a variable of this design"),
    "contacts": (scenario().replace("loads:\n", CONTACT + "loads:\n", 1), "model.contacts",
                 "not contacts"),
    "a variant that removes the variable": (
        scenario(extra="variants:\n  - name: ei\n    set:\n      model.chain[0]: {flexure: "
                       "{name: strip, length: 0.05, EI: 1.0e-3}}\n"),
        "flexure.thickness", "in variant 'ei'"),
    "a variant that breaks the bounds": (
        scenario(extra='variants:\n  - {name: thick, set: {"model.chain[0].flexure.thickness":'
                       ' 0.003}}\n'), "flexure.thickness", "in variant 'thick'"),
    "a size bomb": ("name: bomb\n" + MANY, "analyses[0].design", "too large to build"),
    "a design in a grid of many variants": (
        scenario(extra="variants:\n  grid:\n    loads[0].tendon.tension: ["
                       + ", ".join(f"{0.5 + 0.01 * i:.2f}" for i in range(21)) + "]\n"),
        "analyses[0].design", "at most 20 variants with a design"),
}


@pytest.mark.parametrize("case", list(REFUSED), ids=list(REFUSED))
def test_hostile_design_is_refused_in_validate_and_run_within_a_second(case, tmp_path,
                                                                      capsys):
    text, where, words = REFUSED[case]
    path = tmp_path / "hostile.yaml"
    path.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(Exception) as exc:  # noqa: PT011 -- the ScenarioError, checked below
        check_analyses(parse_scenario(text, file=str(path)))
    assert time.perf_counter() - t0 < 1.0
    message = str(exc.value)
    assert type(exc.value).__name__ == "ScenarioError", message
    assert where in exc.value.path or where in message, message
    assert words in message, message
    assert exc.value.line is not None
    for command in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "o"),
                                              "--no-plots", "--quiet"]):
        t0 = time.perf_counter()
        assert main(command) == 2, command
        assert time.perf_counter() - t0 < 1.0, command
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err
    assert not (tmp_path / "o" / "results.json").exists()


MISSED = {
    "contradictory equalities": scenario(
        "loads[0].tendon.tension: {min: 0.0, max: 50.0}",
        "- {quantity: points.tip.angle_deg, value: 30.0}\n"
        "        - {quantity: points.tip.angle_deg, value: 60.0}"),
    "load factor 0": scenario("loads[0].tendon.tension: {min: 0.0, max: 50.0}",
                              "- {quantity: points.tip.angle_deg, value: 30.0}").replace(
        "      targets:", "      cases: [0.0]\n      targets:"),
    "a push needed": scenario("loads[0].tendon.tension: {min: 0.0, max: 50.0}",
                              "- {quantity: points.tip.angle_deg, value: -20.0}"),
    "beyond the variable's reach": scenario(
        "loads[0].tendon.tension: {min: 0.0, max: 0.01, initial: 0.005}",
        "- {quantity: points.tip.angle_deg, value: 60.0}"),
}


@pytest.mark.parametrize("case", list(MISSED), ids=list(MISSED))
def test_design_with_a_missed_target_exits_1_not_verified(case, tmp_path, capsys):
    text = MISSED[case]
    path = tmp_path / "missed.yaml"
    path.write_text(text)
    out = tmp_path / "o"
    assert main(["run", str(path), "--out", str(out), "--no-plots", "--quiet"]) == 1
    (entry,) = json.loads((out / "results.json").read_text())["analyses"]
    assert entry["verified"] is False and entry["converged"] is False
    assert entry["reachable"] is False
    assert "missed by" in entry["message"]
    assert "np.float64" not in entry["message"]


MESSAGE = """name: msg
model:
  chain:
    - flexure: {name: beam, length: 0.05, E: 2.0e9, width: 0.01, thickness: 0.001}
    - link: {name: arm, length: 0.02, angle_deg: 10.0}
  points:
    tip: {frame: arm}
loads:
  - force: {at: tip, value: [0.0, 0.05]}
analyses:
  - design:
      variables:
        model.chain[0].flexure.thickness: {min: 5.0e-4, max: 2.0e-3}
        model.chain[1].link.angle_deg: {min: 0.0, max: 20.0}
      targets:
        - {quantity: points.tip.angle_deg, value: 80.0}
        - {quantity: points.tip.x, value: 0.0}
"""


def test_design_messages_use_the_files_key_paths_and_plain_numbers(tmp_path):
    from sc_casadi.scenario import run_scenario

    (entry,) = run_scenario(parse_scenario(MESSAGE)).results["analyses"]
    message = entry["message"]
    assert not entry["verified"]
    # the closest design at its bounds, named as the file names it, in the file's units
    assert "model.chain[0].flexure.thickness = 0.0005" in message, message
    assert "model.chain[1].link.angle_deg = 20" in message, message
    assert "elements." not in message and "np.float64" not in message


def test_api_start_outside_bounds_message_has_plain_numbers():
    import numpy as np

    from sc_casadi import Force, ModelError, Target, Variable, optimize_design
    from sc_casadi.reference.studies import cantilever

    with pytest.raises(ModelError) as exc:
        optimize_design(cantilever(), [Force("tip", (0.0, 0.1))],
                        [Variable("elements.beam.EI", 2.0, 3.0, initial=np.float64(5e-4))],
                        [Target.equal("points.tip.y", 0.01)])
    assert "its start 0.0005 is outside its bounds [2, 3]" in str(exc.value)
    assert "np.float64" not in str(exc.value)


@pytest.mark.parametrize(("variable", "bounds", "words"), [
    ("elements.strip.thickness", (-1e-3, 2e-3), "> 0"),
    ("elements.strip.EI", (0.0, 1.0), "> 0"),
    ("elements.arm.length", (-0.01, 0.03), "> 0"),
    ("elements.arm.mass", (-1.0, 1.0), ">= 0"),
    ("loads.0.tension", (-5.0, 5.0), "a tendon only pulls"),
    ("points.g1.s", (-0.01, 0.04), "on its strip"),
    ("points.g1.s", (0.01, 0.06), "on its strip"),
    ("elements.arm.com_x", (-1e200, 1.0), "the range the model computes with"),
])
def test_api_design_variable_bounds_outside_the_numbers_domain_are_refused(variable, bounds,
                                                                          words):
    from sc_casadi import ModelError, Target, optimize_design

    sc = parse_scenario(scenario())
    t0 = time.perf_counter()
    with pytest.raises(ModelError) as exc:
        optimize_design(sc.chain, sc.loads, {variable: bounds},
                        [Target.equal("points.tip.angle_deg", 20.0)])
    assert time.perf_counter() - t0 < 1.0
    assert words in str(exc.value) and variable in str(exc.value)


AMBIGUOUS = """name: ambiguous
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0}
    - flexure: {name: outer, length: 1.0, EI: 1.0}
  points:
    tip: {frame: outer}
    beam: {frame: outer, at: [0.5, 0.0]}
loads:
  - LOAD
analyses:
  - ANALYSIS
"""
AMBIGUOUS_KEYS = {
    "moment.frame": ("moment: {frame: beam, value: 0.5}", "equilibrium: {}",
                     "loads[0].moment.frame"),
    "stiffness.at": ("force: {at: tip, value: [0.0, 0.1]}", "stiffness: {at: beam}",
                     "analyses[0].stiffness.at"),
    "sweep.point": ("force: {at: tip, value: [0.0, 0.1]}",
                    "sweep: {load_factor: {from: 0.0, to: 1.0, num: 3}, point: beam}",
                    "analyses[0].sweep.point"),
    "design compliance": (
        "force: {at: tip, value: [0.0, 0.1]}",
        "design:\n      variables:\n        model.chain[0].flexure.EI: {min: 0.5, max: 2.0}\n"
        "      minimize: compliance.beam.y", "analyses[0].design.minimize"),
}


@pytest.mark.parametrize("key", list(AMBIGUOUS_KEYS))
def test_every_key_that_takes_a_point_or_frame_refuses_a_name_that_is_both(key, tmp_path,
                                                                           capsys):
    load, analysis, where = AMBIGUOUS_KEYS[key]
    path = tmp_path / "ambiguous.yaml"
    path.write_text(AMBIGUOUS.replace("LOAD", load).replace("ANALYSIS", analysis))
    for command in (["validate", str(path)],
                    ["run", str(path), "--out", str(tmp_path / "o"), "--no-plots"]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert where in err and "names both a point and a frame" in err, err
