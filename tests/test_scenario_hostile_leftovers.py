"""Hostile scenario files the fuzz review left accepted, in both formats: angles and positions
around 1e30, non-finite numbers, two gravity loads that silently add up, and a flexure
tolerance that has no effect without ``n: auto``. Each bad file is refused with an error
naming the key path, the line and the fix (exit 2 from the CLI, no traceback), or, for the
tolerance, warned about in results.json. Validation only, except one tiny run."""

import pytest
from scenario_edits import edited, errors_of

from sc_casadi.cli.main import main
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.diagnosis import file_warnings
from sc_casadi.scenario.schema import MAX_ANGLE_DEG, MAX_SPAN, SCENARIO_SCHEMA, iter_keys
from sc_casadi.scenario.spatial import SPATIAL_SCENARIO_SCHEMA

PLANAR = """\
name: hostile
model:
  base: {x: 0.0, y: 0.0, angle_deg: 0}
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3, mass_per_length: 0.01}
    - link: {name: arm, length: 0.5, angle_deg: 0, mass: 0.02, com: [0.25, 0.0]}
    - pin: {name: wrist, stiffness: 1.0, rest_angle_deg: 0}
  points:
    tip: {frame: wrist, at: [0.0, 0.0]}
    mid: {frame: beam, s: 0.5}
    anchor: {frame: leg}
  springs:
    - {between: [tip, mid], stiffness: 1.0, rest_length: 0.5}
  closures:
    - {between: [tip, anchor], kind: weld, angle_deg: 0}
  branches:
    - name: other
      base: {x: 0.0, y: 0.2, angle_deg: 0}
      chain:
        - flexure: {name: leg, length: 1.0, EI: 1.0}
  contacts:
    - {point: tip, circle: {center: [2.0, 0.0], radius: 0.1}}
loads:
  - force: {at: tip, value: [0.0, 0.01]}
  - gravity: {g: [0.0, -9.81]}
"""

SPATIAL = """\
name: hostile
model:
  space: spatial
  base: {x: 0.0, y: 0.0, z: 0.0, rpy_deg: [0, 0, 0]}
  chain:
    - flexure: {name: beam, length: 1.0, GJ: 1.5, EI_y: 40.0, EI_z: 1.0, n: 2,
                mass_per_length: 0.01}
    - link: {name: arm, dh: {d: 0.0, theta_deg: 0, a: 0.5, alpha_deg: 0}}
    - pin: {name: wrist, stiffness: 1.0, rest_angle_deg: 0}
  points:
    tip: {frame: wrist, at: [0.0, 0.0, 0.0]}
loads:
  - force: {at: tip, value: [0.0, 0.01, 0.0]}
  - gravity: {g: [0.0, 0.0, -9.81]}
"""


def line_of(text, fragment):
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def test_the_two_base_files_are_valid():
    parse_scenario(PLANAR)
    parse_scenario(SPATIAL)


# -- 1. angles: within +-MAX_ANGLE_DEG degrees, in one rule ----------------------------------

@pytest.mark.parametrize("schema", [SCENARIO_SCHEMA, SPATIAL_SCENARIO_SCHEMA],
                         ids=["planar", "spatial"])
def test_every_angle_key_of_both_formats_is_bounded_and_says_so(schema):
    keys = [(p, s) for p, s in iter_keys(schema) if p.endswith("_deg")]
    assert len(keys) >= 7
    for path, sub in keys:
        one = sub["items"] if sub.get("type") == "array" else sub
        assert (one["minimum"], one["maximum"]) == (-MAX_ANGLE_DEG, MAX_ANGLE_DEG), path
        assert f"{MAX_ANGLE_DEG:g} degrees" in sub["description"], path


PLANAR_ANGLES = [
    ("base: {x: 0.0, y: 0.0, angle_deg: 0}", "model.base.angle_deg"),
    ("length: 0.5, angle_deg: 0", "model.chain[1].link.angle_deg"),
    ("rest_angle_deg: 0", "model.chain[2].pin.rest_angle_deg"),
    ("kind: weld, angle_deg: 0", "model.closures[0].angle_deg"),
    ("y: 0.2, angle_deg: 0", "model.branches[0].base.angle_deg"),
]
SPATIAL_ANGLES = [
    ("rpy_deg: [0, 0, 0]", "model.base.rpy_deg[1]"),
    ("theta_deg: 0", "model.chain[1].link.dh.theta_deg"),
    ("alpha_deg: 0", "model.chain[1].link.dh.alpha_deg"),
    ("rest_angle_deg: 0", "model.chain[2].pin.rest_angle_deg"),
]


def _angle_edit(old, value):
    if old.startswith("rpy_deg"):
        return f"rpy_deg: [0, {value}, 0]"
    return old.replace("_deg: 0", f"_deg: {value}")


@pytest.mark.parametrize("text, old, path", [(PLANAR, o, p) for o, p in PLANAR_ANGLES]
                         + [(SPATIAL, o, p) for o, p in SPATIAL_ANGLES],
                         ids=[p for _, p in PLANAR_ANGLES] + ["spatial " + p
                                                              for _, p in SPATIAL_ANGLES])
@pytest.mark.parametrize("value", ["1e30", "-2.0e6"])
def test_an_angle_beyond_a_million_degrees_is_refused_at_its_key_with_the_fix(
        text, old, path, value):
    bad = edited(text, old, _angle_edit(old, value))
    first = errors_of(bad)[0]
    assert first.path == path and first.line == line_of(text, old), first
    assert "must be from -1e+06 to 1e+06" in str(first) and "modulo 360" in str(first)


@pytest.mark.parametrize("text, old", [(PLANAR, o) for o, _ in PLANAR_ANGLES]
                         + [(SPATIAL, o) for o, _ in SPATIAL_ANGLES])
def test_an_angle_of_a_million_degrees_or_several_turns_is_accepted(text, old):
    for value in ("1.0e6", "-1.0e6", "720.0"):
        parse_scenario(edited(text, old, _angle_edit(old, value)))


def test_a_variant_setting_an_angle_beyond_the_bound_is_refused_at_its_override_line():
    text = PLANAR + 'variants:\n  - name: turned\n    set: {"model.base.angle_deg": 1.0e30}\n'
    first = errors_of(text)[0]
    assert first.path == "variants[0].set.model.base.angle_deg", first
    assert first.line == line_of(text, "model.base.angle_deg") and "modulo 360" in str(first)


# -- 1. positions and lengths: within MAX_SPAN times the shortest flexure -------------------

PLANAR_SPANS = [
    ("base: {x: 0.0,", "base: {x: 1.0e30,", "model.base.x"),
    ("tip: {frame: wrist, at: [0.0, 0.0]}", "tip: {frame: wrist, at: [0.0, 1.0e30]}",
     "model.points.tip.at[1]"),
    ("length: 0.5, angle_deg", "length: 1.0e30, angle_deg", "model.chain[1].link.length"),
    ("com: [0.25, 0.0]", "com: [-1.0e30, 0.0]", "model.chain[1].link.com[0]"),
    ("rest_length: 0.5", "rest_length: 1.0e30", "model.springs[0].rest_length"),
    ("y: 0.2,", "y: -1.0e30,", "model.branches[0].base.y"),
    ("center: [2.0, 0.0]", "center: [2.0e30, 0.0]", "model.contacts[0].circle.center[0]"),
    ("radius: 0.1", "radius: 1.0e30", "model.contacts[0].circle.radius"),
    ("name: leg, length: 1.0", "name: leg, length: 1.0e30",
     "model.branches[0].chain[0].flexure.length"),
]
SPATIAL_SPANS = [
    ("z: 0.0,", "z: 1.0e30,", "model.base.z"),
    ("d: 0.0,", "d: 1.0e30,", "model.chain[1].link.dh.d"),
    ("a: 0.5,", "a: 1.0e30,", "model.chain[1].link.dh.a"),
    ("at: [0.0, 0.0, 0.0]", "at: [0.0, 0.0, 1.0e30]", "model.points.tip.at[2]"),
]


@pytest.mark.parametrize("text, old, new, path", [(PLANAR, *s) for s in PLANAR_SPANS]
                         + [(SPATIAL, *s) for s in SPATIAL_SPANS],
                         ids=[s[2] for s in PLANAR_SPANS] + ["spatial " + s[2]
                                                             for s in SPATIAL_SPANS])
def test_a_position_or_length_far_beyond_the_shortest_flexure_is_refused_at_its_key(
        text, old, new, path):
    bad = edited(text, old, new)
    first = errors_of(bad)[0]
    assert first.path == path and first.line == line_of(bad, new), first
    message = str(first)
    assert f"beyond the {MAX_SPAN:g} a model may span" in message
    assert (f"shortest flexure's length (model.chain[0].flexure.length = 1, line "
            f"{line_of(text, '- flexure')})") in message, message
    assert "check the number" in message


@pytest.mark.parametrize("text, old, new", [(PLANAR, "base: {x: 0.0,", "base: {x: 1.0e6,"),
                                            (SPATIAL, "z: 0.0,", "z: -1.0e6,")],
                         ids=["planar", "spatial"])
def test_a_position_at_the_span_bound_is_accepted(text, old, new):
    parse_scenario(edited(text, old, new))


def test_the_span_is_relative_to_the_shortest_flexure_so_a_rescaled_model_is_accepted():
    scaled = PLANAR.replace("length: 1.0, EI", "length: 1.0e-3, EI").replace("s: 0.5",
                                                                             "s: 0.0005")
    first = errors_of(edited(scaled, "base: {x: 0.0,", "base: {x: 1.5e3,"))[0]
    assert first.path == "model.base.x" and "1.5e+06 times" in str(first), first
    parse_scenario(edited(scaled, "base: {x: 0.0,", "base: {x: 0.9e3,"))
    # A section's width or thickness is not a position: a slender-strip warning's, not this.
    parse_scenario(PLANAR.replace("length: 1.0, EI: 1.0, n: 3",
                                  "length: 1.0, E: 1.0e30, width: 1.0e7, thickness: 1.0e-4, "
                                  "n: 3"))


def test_a_rigid_mechanism_spans_by_its_shortest_link():
    text = """\
name: rigid
model:
  base: {x: 1.0e30}
  chain:
    - pin: {name: hinge, stiffness: 1.0}
    - link: {name: arm, length: 2.0}
  points: {tip: {frame: arm}}
loads: [{force: {at: tip, value: [0.0, 0.01]}}]
"""
    first = errors_of(text)[0]
    assert first.path == "model.base.x" and first.line == 3, first
    assert "shortest link's length (model.chain[1].link.length = 2" in str(first)


def test_a_variant_moving_the_base_beyond_the_span_is_refused_at_its_override_line():
    text = PLANAR + 'variants:\n  - name: far\n    set: {"model.base.x": 1.0e30}\n'
    first = errors_of(text)[0]
    assert first.path == "variants[0].set.model.base.x", first
    assert first.line == line_of(text, '"model.base.x"')


# -- non-finite numbers: refused everywhere ----------------------------------------------------

@pytest.mark.parametrize("text, old, path", [
    (PLANAR, "base: {x: 0.0,", "model.base.x"),
    (PLANAR, "value: [0.0, 0.01]", "loads[0].force.value[1]"),
    (PLANAR, "rest_angle_deg: 0", "model.chain[2].pin.rest_angle_deg"),
    (SPATIAL, "rpy_deg: [0, 0, 0]", "model.base.rpy_deg[1]"),
    (SPATIAL, "GJ: 1.5", "model.chain[0].flexure.GJ"),
    (SPATIAL, "theta_deg: 0", "model.chain[1].link.dh.theta_deg"),
], ids=lambda v: v if isinstance(v, str) and v.startswith(("model", "loads")) else "")
@pytest.mark.parametrize("value", [".inf", "-.inf", ".nan", "1e400"])
def test_a_non_finite_number_is_refused_at_its_key_in_both_formats(text, old, path, value):
    if old.startswith("rpy_deg"):
        new = f"rpy_deg: [0, {value}, 0]"
    elif old.startswith("value"):
        new = f"value: [0.0, {value}]"
    elif old.startswith("base"):
        new = f"base: {{x: {value},"
    else:
        new = old.rsplit(" ", 1)[0] + " " + value
    first = errors_of(edited(text, old, new))[0]
    assert first.path == path and first.line == line_of(text, old), first
    assert "finite number" in str(first)


def test_a_non_finite_override_or_grid_value_is_refused_at_its_line():
    text = PLANAR + 'variants:\n  - name: bad\n    set: {"model.base.x": .nan}\n'
    first = errors_of(text)[0]
    assert first.path == "variants[0].set.model.base.x", first
    assert first.line == line_of(text, ".nan"), first
    text = PLANAR + 'variants:\n  grid:\n    "model.base.x": [0.0, .inf]\n'
    first = errors_of(text)[0]
    assert first.path == "variants.grid.model.base.x[1]", first
    assert first.line == line_of(text, ".inf"), first


# -- 2. gravity: one load ------------------------------------------------------------------

@pytest.mark.parametrize("text, second", [
    (PLANAR, "  - gravity: {g: [0.0, -1.0]}\n"),
    (SPATIAL, "  - gravity: {g: [0.0, -1.0, 0.0]}\n"),
], ids=["planar", "spatial"])
def test_a_second_gravity_load_is_refused_naming_both(text, second):
    bad = text + second
    first = errors_of(bad)[0]
    assert first.path == "loads[2].gravity" and first.line == len(bad.splitlines()), first
    message = str(first)
    assert f"loads[1].gravity (line {line_of(text, '- gravity')})" in message, message
    assert "give one gravity load with their sum as g" in message


def test_a_variant_adding_a_second_gravity_load_is_refused():
    text = PLANAR + ('variants:\n  - name: twice\n    set: {"loads[0]": {gravity: '
                     '{g: [1.0, 0.0]}}}\n')
    first = errors_of(text)[0]
    assert first.path == "loads[1].gravity" and "second gravity load" in str(first), first
    assert f"in variant 'twice' (variants[0], line {line_of(text, 'name: twice')})" in str(
        first), first


# -- 3. a tolerance without n: auto: a warning -------------------------------------------------

AUTO = PLANAR.replace("n: 3, mass_per_length", "n: auto, tolerance: 1.0e-6, mass_per_length")


def test_a_variant_fixing_n_over_an_auto_flexure_warns_that_its_tolerance_has_no_effect():
    text = AUTO + ('variants:\n  - name: auto\n  - name: n3\n    set: '
                   '{"model.chain[0].flexure.n": 3}\n')
    sc = parse_scenario(text)  # not refused: a shipped pattern (s-shaped-guided-flexure)
    auto, n3 = (v.scenario for v in sc.variants)
    assert file_warnings(auto.data) == []
    found = file_warnings(n3.data)
    assert len(found) == 1 and found[0].startswith(
        "model.chain[0].flexure.tolerance = 1e-06 has no effect: the flexure has n = 3"), found
    assert "give n: auto" in found[0]


@pytest.mark.parametrize("text, old, new, words", [
    (PLANAR, "n: 3, mass", "n: 3, tolerance: 1.0e-4, mass", "n = 3"),
    (PLANAR, "n: 3, mass", "tolerance: 1.0e-4, mass", "the default n = 3"),
    (SPATIAL, "n: 2,", "n: 2, tolerance: 1.0e-4,", "n = 2"),
], ids=["planar", "planar-default-n", "spatial"])
def test_a_flexure_with_a_tolerance_and_a_fixed_n_warns(text, old, new, words):
    sc = parse_scenario(edited(text, old, new))
    found = file_warnings(sc.data)
    assert len(found) == 1 and f"the flexure has {words}," in found[0], found


def test_the_tolerance_warning_reaches_results_json():
    text = """\
name: fixed-n
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0, n: 3, tolerance: 1.0e-6}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.01]}}]
accuracy: {estimate: false}
"""
    results = run_scenario(parse_scenario(text)).results
    assert results["converged"]
    assert any(w.startswith("model.chain[0].flexure.tolerance = 1e-06 has no effect")
               for w in results.get("warnings", [])), results.get("warnings")


# -- the CLI: exit 2, no traceback ---------------------------------------------------------------

@pytest.mark.parametrize("old, new", [
    ("base: {x: 0.0, y: 0.0, angle_deg: 0}", "base: {x: 0.0, y: 0.0, angle_deg: 1e30}"),
    ("base: {x: 0.0,", "base: {x: 1.0e30,"),
    ("  - gravity: {g: [0.0, -9.81]}\n", "  - gravity: {g: [0.0, -9.81]}\n"
                                         "  - gravity: {g: [0.0, -9.81]}\n"),
], ids=["angle", "span", "gravity"])
def test_the_cli_refuses_them_with_exit_2_and_no_traceback(tmp_path, capsys, old, new):
    path = tmp_path / "bad.yaml"
    path.write_text(edited(PLANAR, old, new))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml:" in err and "Traceback" not in err
