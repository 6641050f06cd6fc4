"""Hostile numbers in the analyses' sections, in both formats, that the magnitude rules of the
model (angles within +-MAX_ANGLE_DEG degrees, positions and lengths within MAX_SPAN times the
shortest flexure, loads within MAX_LOAD_SCALE) did not reach: a joint's start coordinates
(``initial``) and a perturbation's amplitude, which are angles in radians; a design's load
cases, which are load factors; a design's bounds taken together (the optimiser can reach any
corner of them, not only each bound alone). Each is refused with an error naming the key
path, the line and the fix (exit 2 from the CLI, no traceback). Also: ``sc-casadi validate``
prints the warnings a run gives before it solves anything, from the one place a run takes
them; and a design that fails before it has a value writes no optimised scenario instead of
crashing (exit 1, not the internal error's 3)."""

import json

import pytest
from scenario_edits import edited, errors_of
from test_scenario_hostile_leftovers import PLANAR, SPATIAL, line_of

from sc_casadi.cli.main import main
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.analyses import check_analyses
from sc_casadi.scenario.analyses.design.optimised import scenario_sets
from sc_casadi.scenario.diagnosis import run_warnings
from sc_casadi.scenario.schema import MAX_ANGLE_DEG, MAX_ANGLE_RAD, SCENARIO_SCHEMA, iter_keys
from sc_casadi.scenario.spatial import SPATIAL_SCENARIO_SCHEMA

BOTH = pytest.mark.parametrize("text", [PLANAR, SPATIAL], ids=["planar", "spatial"])
# A design takes no point contact, and a point at s = 0.5 bounds a flexure's length below.
PLANAR_DESIGN = edited(edited(PLANAR, "  contacts:\n    - {point: tip, circle: {center: "
                              "[2.0, 0.0], radius: 0.1}}\n", ""), "s: 0.5", "s: 0.0")
BOTH_DESIGN = pytest.mark.parametrize("text", [PLANAR_DESIGN, SPATIAL],
                                      ids=["planar", "spatial"])


def with_analyses(text, analyses):
    """``text`` (a file without analyses) with the ``analyses:`` block ``analyses``."""
    return text + "analyses:\n" + analyses


# -- 1. start coordinates and a perturbation's amplitude: the angle rule, in radians -------

def test_the_radian_bound_is_the_degree_bound():
    assert MAX_ANGLE_RAD == pytest.approx(MAX_ANGLE_DEG * 3.141592653589793 / 180, rel=1e-15)


@pytest.mark.parametrize("schema", [SCENARIO_SCHEMA, SPATIAL_SCENARIO_SCHEMA],
                         ids=["planar", "spatial"])
def test_every_start_coordinate_and_amplitude_of_both_formats_is_bounded_and_says_so(schema):
    keys = [(p, s) for p, s in iter_keys(schema)
            if p.endswith(".initial.<name>") or p.endswith("perturbation.amplitude")]
    assert len(keys) >= 4, keys  # equilibrium, stiffness and sweep initial; the amplitude
    for path, sub in keys:
        for one in (sub, sub.get("items") or sub):
            assert (one["minimum"], one["maximum"]) == (-MAX_ANGLE_RAD, MAX_ANGLE_RAD), path
        assert "17453 rad" in sub["description"], path


START_EDITS = [
    ("  - equilibrium: {initial: {wrist: VALUE}}\n", "analyses[0].equilibrium.initial.wrist"),
    ("  - equilibrium: {initial: {wrist: [VALUE]}}\n",
     "analyses[0].equilibrium.initial.wrist[0]"),
    ("  - stiffness: {initial: {wrist: VALUE}}\n", "analyses[0].stiffness.initial.wrist"),
    ("  - sweep: {load_factor: {from: 0, to: 1, num: 2}, initial: {wrist: [VALUE]}}\n",
     "analyses[0].sweep.initial.wrist[0]"),
    ("  - equilibrium: {perturbation: {amplitude: VALUE}}\n",
     "analyses[0].equilibrium.perturbation.amplitude"),
]


@BOTH
@pytest.mark.parametrize("block, path", START_EDITS, ids=[p for _, p in START_EDITS])
@pytest.mark.parametrize("value", ["1.0e300", "-1.0e9", "2.0e4"])
def test_a_start_coordinate_beyond_a_million_degrees_is_refused_at_its_key_with_the_fix(
        text, block, path, value):
    bad = with_analyses(text, block.replace("VALUE", value))
    first = errors_of(bad)[0]
    assert first.path == path, first
    assert first.line == len(bad.splitlines()), first  # the analysis line, the last
    assert "must be from -17453.3 to 17453.3" in str(first), first
    assert "give a start within a few turns" in str(first), first


@BOTH
@pytest.mark.parametrize("block, path", START_EDITS, ids=[p for _, p in START_EDITS])
def test_a_start_of_a_few_turns_is_accepted(text, block, path):
    for value in ("12.5", "-17453.0", "0.0"):
        parse_scenario(with_analyses(text, block.replace("VALUE", value)))


def test_a_variant_setting_a_start_beyond_the_bound_is_refused_at_its_override():
    text = with_analyses(PLANAR, "  - equilibrium: {initial: {wrist: 0.1}}\n") + (
        'variants:\n  - name: far\n    set: {"analyses[0].equilibrium.initial.wrist": '
        '1.0e30}\n')
    first = errors_of(text)[0]
    assert first.path == "variants[0].set.analyses[0].equilibrium.initial.wrist", first
    assert first.line == line_of(text, "1.0e30") and "17453" in str(first)


# -- 2. a design's load cases are load factors ----------------------------------------------

DESIGN = """\
  - design:
      variables:
        VARIABLES
      targets:
        - {quantity: points.tip.y, value: 0.005}
"""


FORCE = "loads[0].force.value[1]: {min: 0.0, max: 0.02}"


def design_text(text, variables, extra=""):
    return with_analyses(text, DESIGN.replace("VARIABLES", "\n        ".join(variables))
                         + extra)


@BOTH_DESIGN
def test_a_design_load_case_beyond_the_models_magnitude_is_refused_at_its_key(text):
    bad = design_text(text, [FORCE],
                      "      cases: [1.0, 1.0e300]\n")
    first = errors_of(bad)[0]
    assert first.path == "analyses[0].design.cases[1]", first
    assert first.line == line_of(bad, "cases:") and "rescale the loads" in str(first), first


@BOTH_DESIGN
def test_a_design_load_case_that_scales_the_loads_past_the_load_rule_is_refused(text):
    bad = design_text(text, [FORCE],
                      "      cases: [1.0, 1.0e30]\n")
    first = errors_of(bad)[0]
    assert first.path == "analyses[0].design.cases[1]", first  # the loads' turn rule
    assert "at load factor 1e+30" in str(first) and "lower the load factor" in str(first), first
    ok = design_text(text, [FORCE],
                     "      cases: [1.0, 2.0]\n")
    check_analyses(parse_scenario(ok))


# -- 3. a design's bounds obey the rule of positions and lengths over their whole box -------

def _design_error(text):
    with pytest.raises(Exception) as info:
        check_analyses(parse_scenario(text))
    return info.value


@pytest.mark.parametrize("text, link", [(PLANAR_DESIGN,
                                         "model.chain[1].link.length"),
                                        (SPATIAL, "model.chain[1].link.dh.a")],
                         ids=["planar", "spatial"])
def test_a_short_flexure_bound_with_a_long_link_bound_is_refused_though_each_alone_passes(
        text, link):
    # flexure length at 1e-4 with the link at 0.5: 5e3 times; the link at 1e3 with the
    # flexure at 1: 1e3 times; both at once, a corner the optimiser may reach: 1e7 times.
    variables = ["model.chain[0].flexure.length: {min: 1.0e-4, max: 1.0}",
                 f"{link}: {{min: 0.1, max: 1.0e3}}"]
    bad = design_text(text, variables)
    exc = _design_error(bad)
    assert exc.path == f"analyses[0].design.variables.{link}", exc
    assert exc.line == line_of(bad, link + ":"), exc
    message = str(exc)
    assert "model.chain[0].flexure.length at min" in message, message
    assert "1e+07 times the shortest flexure's length" in message, message
    assert "narrow the bounds" in message, message
    for each_alone in ([variables[0]], [variables[1]]):
        check_analyses(parse_scenario(design_text(text, each_alone)))
    check_analyses(parse_scenario(design_text(text, [
        "model.chain[0].flexure.length: {min: 1.0e-3, max: 1.0}",
        f"{link}: {{min: 0.1, max: 1.0e2}}"])))


@BOTH_DESIGN
def test_a_signed_position_bound_far_out_on_either_side_counts_at_a_corner(text):
    at = "model.points.tip.at[0]"
    bad = design_text(text, [
        "model.chain[0].flexure.length: {min: 1.0e-4, max: 1.0}",
        f"{at}: {{min: -1.0e3, max: 0.1}}"])
    exc = _design_error(bad)
    assert exc.path == f"analyses[0].design.variables.{at}", exc
    assert "its size 1000 is 1e+07 times" in str(exc), exc


# -- 4. validate prints the warnings a run gives before it solves ---------------------------

TOLERANCE = {"planar": ("n: 3, mass_per_length", "n: 3, tolerance: 1.0e-6, mass_per_length"),
             "spatial": ("n: 2,", "n: 2, tolerance: 1.0e-6,")}


def _with_tolerance(text):
    old, new = TOLERANCE["spatial" if text is SPATIAL else "planar"]
    return edited(text, old, new)


@BOTH_DESIGN
def test_validate_prints_the_tolerance_warning_of_a_fixed_n_flexure(text, tmp_path, capsys):
    path = tmp_path / "tolerance.yaml"
    path.write_text(_with_tolerance(text))
    assert main(["validate", str(path)]) == 0
    err = capsys.readouterr().err
    assert "warning: model.chain[0].flexure.tolerance = 1e-06 has no effect" in err, err
    path.write_text(text)
    assert main(["validate", str(path)]) == 0
    assert "warning" not in capsys.readouterr().err


def test_validate_prints_a_variants_warning_naming_the_variant(tmp_path, capsys):
    text = _with_tolerance(PLANAR) + (
        'variants:\n  - {name: fixed}\n  - name: refined\n'
        '    set: {"model.chain[0].flexure.n": auto}\n')
    path = tmp_path / "variants.yaml"
    path.write_text(text)
    assert main(["validate", str(path)]) == 0
    err = capsys.readouterr().err
    assert "warning: variant 'fixed': model.chain[0].flexure.tolerance" in err, err
    assert "'refined'" not in err, err


def test_validate_and_the_run_give_the_same_warnings_from_one_place(tmp_path, capsys):
    text = """\
name: small
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 3, tolerance: 1.0e-6}
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.1]}}]
"""
    scenario = parse_scenario(text)
    before = run_warnings(scenario)
    assert len(before) == 1 and "has no effect" in before[0], before
    run = run_scenario(scenario).results
    assert run["warnings"][:len(before)] == before, run.get("warnings")
    path = tmp_path / "same.yaml"
    path.write_text(text)
    assert main(["validate", str(path)]) == 0
    printed = [line.removeprefix("warning: ") for line in capsys.readouterr().err.splitlines()
               if line.startswith("warning: ")]
    assert printed == before


# -- 5. a design without a value writes no optimised scenario --------------------------------

def test_the_optimised_scenario_of_a_design_without_a_value_is_refused_with_a_reason():
    data = parse_scenario(PLANAR).data
    with pytest.raises(ValueError, match="the design has no value for it"):
        scenario_sets(data, {"model.chain[2].pin.stiffness": None})
    with pytest.raises(ValueError, match="the design has no value for it"):
        scenario_sets(data, {"model.chain[2].pin.stiffness": float("nan")})
    assert scenario_sets(data, {"model.chain[2].pin.stiffness": 2.0}) == [
        (("model", "chain", 2, "pin", "stiffness"), 2.0)]


CONTACT_DESIGN = """\
name: wrap-unreachable
model:
  chain:
    - flexure: {name: finger, length: 0.06, E: 3.6e9, width: 0.01, thickness: 0.0008, n: 4}
  points:
    pulley: {frame: base, at: [0.072, -0.12]}
    tab: {frame: finger, at: [0.0, -0.0004]}
  contacts:
    - name: object
      flexure: finger
      circle: {center: [0.0, -0.048], radius: 0.048}
loads:
  - tendon: {tension: 1.2, route: [pulley, tab]}
analyses:
  - design:
      variables:
        "model.chain[0].flexure.thickness": {min: 0.0005, max: 0.0008}
      targets:
        - {quantity: contacts.object.wrap_angle_deg, value: 170.0}
"""


def test_a_contact_design_whose_bounds_miss_the_goal_fails_without_an_internal_error(
        tmp_path, capsys):
    path = tmp_path / "wrap.yaml"
    path.write_text(CONTACT_DESIGN)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-plots", "-q"]) == 1
    err = capsys.readouterr().err
    assert "internal error" not in err and "do not bracket the goal" in err, err
    entry = json.loads((out / "results.json").read_text())["analyses"][0]
    assert entry["converged"] is False
    assert entry["variables"] == {"model.chain[0].flexure.thickness": None}
    assert not list(out.glob("*-design.yaml"))  # no optimised scenario without a value


# -- 6. a design's targets obey the rule of their quantity's kind ---------------------------

TARGETS = [
    ("{quantity: points.tip.y, value: 1.0e300}", "analyses[0].design.targets[0].value",
     "its size 1e+300 is 1e+300 times the shortest flexure's length"),
    ("{quantity: frames.arm.x, min: -2.0e6, max: 0.5}", "analyses[0].design.targets[0].min",
     "its size 2e+06 is 2e+06 times"),
    ("{quantity: points.tip.y, fit: [0.001, 1.0e9]}", "analyses[0].design.targets[0].fit[1]",
     "beyond the 1e+06 a model may span"),
]
PLANAR_TARGETS = TARGETS + [
    ("{quantity: points.tip.angle_deg, value: 1.0e12}", "analyses[0].design.targets[0].value",
     "beyond +-1e+06 degrees, the rule of every angle"),
]


def _target_design(text, target, cases=""):
    return with_analyses(text, DESIGN.replace("VARIABLES", FORCE).replace(
        "{quantity: points.tip.y, value: 0.005}", target) + cases)


@pytest.mark.parametrize("text, target, path, reason",
                         [(PLANAR_DESIGN, *t) for t in PLANAR_TARGETS]
                         + [(SPATIAL, *t) for t in TARGETS],
                         ids=[f"planar {t[1]} {t[0][:30]}" for t in PLANAR_TARGETS]
                         + [f"spatial {t[1]} {t[0][:30]}" for t in TARGETS])
def test_a_target_beyond_the_rule_of_its_quantitys_kind_is_refused_at_the_number(
        text, target, path, reason):
    cases = "      cases: [0.5, 1.0]\n" if "fit" in target else ""
    bad = _target_design(text, target, cases)
    exc = _design_error(bad)
    assert exc.path == path and exc.line == line_of(bad, "{quantity:"), exc
    assert reason in str(exc), exc


@BOTH_DESIGN
def test_a_target_within_the_rules_is_accepted(text):
    for target in ("{quantity: points.tip.y, value: 0.005}",
                   "{quantity: frames.arm.x, min: -0.5, max: 1.0e5}"):
        check_analyses(parse_scenario(_target_design(text, target)))
    if text is PLANAR_DESIGN:
        check_analyses(parse_scenario(_target_design(
            text, "{quantity: points.tip.angle_deg, value: 720.0}")))
