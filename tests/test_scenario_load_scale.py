"""The loads' turn rule (``scenario/build.py``, ``MAX_LOAD_TURN``): a load whose turn at rest
stiffness (a moment's M L/EI, a force's F L^2/EI, a tendon's tension x offset x L/EI,
gravity's weight x lever x L/EI; L/EI summed over the flexures from the base to the load, a
spatial flexure's softest of EI_y, EI_z, GJ) passes the angle rule's 17,453 rad at the largest
load factor the file applies is refused, in both formats, at the key at fault (the load, or
the load factor's key), with the measured size and the fix. The former rule bounded the
loads' work by 1e20 times the stiffness, the overflow of floating point, so a load factor of
4e18 on the cross-axis hinge ran 259 s before it failed and a sweep of the mandrel strip to
1e6 ran 96 s: each case below passed it. Large but physical loads (a strip rolled into ten
turns) still validate."""

import math
import time
from pathlib import Path

import pytest
from scenario_edits import edited, errors_of

from sc_casadi.cli.main import main
from sc_casadi.errors import ScenarioError
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.build import MAX_LOAD_TURN, load_scale, load_turns
from sc_casadi.scenario.schema import MAX_ANGLE_RAD

ROOT = Path(__file__).resolve().parents[1]

PLANAR = """\
name: load-scale
model:
  chain:
    - flexure: {name: strip, length: 1.0, EI: 1.0, n: 3}
  points:
    tip: {frame: strip}
    g0: {frame: base, at: [0.0, 0.01]}
    g1: {frame: strip, at: [0.0, 0.01]}
loads:
  - LOAD
"""

SPATIAL = """\
name: load-scale
model:
  space: spatial
  chain:
    - flexure: {name: strip, length: 1.0, GJ: 1.0, EI_y: 1.0e4, EI_z: 1.0e4, n: 2}
  points:
    tip: {frame: strip}
    g0: {frame: base, at: [0.0, 0.01, 0.0]}
    g1: {frame: strip, at: [0.0, 0.01, 0.0]}
loads:
  - LOAD
"""

FORMATS = {"planar": PLANAR, "spatial": SPATIAL}
# Each load at a turn of about 1e5 rad (the spatial strip's softest stiffness is its twist,
# GJ/L = 1, its bendings 1e4 as stiff), 5.7 times the bound, and a tenth of it legitimate.
LOADS = {
    "force": ({"planar": "force: {at: tip, value: [0.0, VALUE]}",
               "spatial": "force: {at: tip, value: [0.0, 0.0, VALUE]}"}, "F L^2/EI"),
    "moment": ({"planar": "moment: {frame: strip, value: VALUE}",
                "spatial": "moment: {frame: strip, value: [0.0, 0.0, VALUE]}"}, "M L/EI"),
    "tendon": ({"planar": "tendon: {tension: TENSION, route: [g0, g1]}",
                "spatial": "tendon: {tension: TENSION, route: [g0, g1]}"}, "T d L/EI"),
}


def file_with(fmt, kind, value):
    # A tendon's guides sit 0.01 off the centre line: its tension is 100 times the turn.
    load = LOADS[kind][0][fmt].replace("TENSION", repr(100 * float(value))).replace(
        "VALUE", value)
    return FORMATS[fmt].replace("LOAD", load)


def gravity_file(fmt, g):
    text = edited(FORMATS[fmt], "n: 3}" if fmt == "planar" else "n: 2}",
                  ("n: 3" if fmt == "planar" else "n: 2") + ", mass_per_length: 1.0}")
    vector = f"[0.0, -{g}]" if fmt == "planar" else f"[0.0, 0.0, -{g}]"
    return text.replace("LOAD", f"gravity: {{g: {vector}}}")


def line_of(text, fragment):
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def old_rule_passes(text):
    """Whether the former rule (the loads' work over the chain's length per unit of its
    stiffness scale within 1e20) lets ``text`` through: each refused case here did."""
    import sc_casadi.scenario.build as build

    saved, build.MAX_LOAD_TURN = build.MAX_LOAD_TURN, math.inf
    try:
        scenario = parse_scenario(text)
    finally:
        build.MAX_LOAD_TURN = saved
    factors = [1.0]  # the former rule's factors, as it collected them
    for a in scenario.analyses:
        o = a.options
        factors += list(o.get("load_factors") or ()) + [(o.get("path") or {}).get("max_factor")]
        if a.kind == "design":
            factors += list(o.get("cases") or ())
        if a.kind in ("equilibrium", "stiffness"):
            factors.append(o.get("load_factor"))
    factors = [abs(float(f)) for f in factors if f is not None]
    return load_scale(scenario.chain, scenario.loads, max(factors)) <= 1e20


# -- each kind of load, both formats ----------------------------------------------------------

@pytest.mark.parametrize("fmt", ["planar", "spatial"])
@pytest.mark.parametrize("kind", ["force", "moment", "tendon"])
def test_a_load_turning_its_flexure_past_the_angle_rule_is_refused_at_its_key(fmt, kind):
    text = file_with(fmt, kind, "1.0e5")
    assert old_rule_passes(text)
    first = errors_of(text)[0]
    assert first.path == f"loads[0].{kind}", first
    assert first.line == line_of(text, f"{kind}:"), first
    measure = LOADS[kind][1]
    assert f"{measure} = 1e+05 rad" in str(first), first
    assert "17,453 rad (2,778 turns)" in str(first) and "check the load's value" in str(first)
    assert "flexure 'strip', EI/L = 1)" in str(first), first  # the spatial one's twist, GJ/L


@pytest.mark.parametrize("fmt", ["planar", "spatial"])
@pytest.mark.parametrize("kind", ["force", "moment", "tendon"])
def test_the_same_load_at_a_tenth_of_the_bound_is_valid(fmt, kind):
    parse_scenario(file_with(fmt, kind, "1.7e3"))


@pytest.mark.parametrize("fmt", ["planar", "spatial"])
def test_gravity_whose_weight_turns_the_strip_past_the_angle_rule_is_refused(fmt):
    text = gravity_file(fmt, "1.0e5")
    assert old_rule_passes(text)
    first = errors_of(text)[0]
    assert first.path == "loads[0].gravity", first
    assert "m g L^2/EI = 1e+05 rad" in str(first), first
    parse_scenario(gravity_file(fmt, "1.0e3"))


def test_the_bound_is_the_angle_rule():
    assert MAX_LOAD_TURN == MAX_ANGLE_RAD
    below = PLANAR.replace("LOAD", f"moment: {{frame: strip, value: {0.999 * MAX_ANGLE_RAD}}}")
    above = PLANAR.replace("LOAD", f"moment: {{frame: strip, value: {1.001 * MAX_ANGLE_RAD}}}")
    parse_scenario(below)
    assert errors_of(above)[0].path == "loads[0].moment"


# -- large but physical loads -----------------------------------------------------------------

@pytest.mark.parametrize("fmt", ["planar", "spatial"])
def test_a_strip_rolled_into_ten_full_turns_is_valid(fmt):
    # M = 2 pi EI / L rolls a strip into one full circle; ten turns are M L/EI = 62.8 rad.
    value = 20 * math.pi
    text = FORMATS[fmt].replace("LOAD", LOADS["moment"][0][fmt].replace("VALUE", repr(value)))
    scenario = parse_scenario(text + "analyses:\n  - sweep: {load_factor: {from: 0.1, to: "
                              "5.0, num: 3}}\n")  # fifty turns at the sweep's end
    (measure, turn, element), = load_turns(scenario.chain, scenario.loads, 5.0)
    assert (measure, element.name) == ("M L/EI", "strip")
    assert turn == pytest.approx(100 * math.pi, rel=1e-12)


def test_a_tip_force_of_a_thousand_times_ei_over_l_squared_is_valid():
    parse_scenario(file_with("planar", "force", "1.0e3"))


# -- which flexures a load turns --------------------------------------------------------------

CHAIN = """\
name: two
model:
  chain:
    - flexure: {name: stiff, length: 1.0, EI: 1.0e6}
    - flexure: {name: soft, length: 1.0, EI: 1.0}
loads:
  - moment: {frame: FRAME, value: 1.0e5}
"""


def test_a_moment_turns_only_the_flexures_between_the_base_and_its_body():
    # On the body after the stiff flexure, the soft one beyond it carries nothing: 0.1 rad.
    parse_scenario(CHAIN.replace("FRAME", "stiff"))
    first = errors_of(CHAIN.replace("FRAME", "soft"))[0]
    assert first.path == "loads[0].moment" and "M L/EI = 1e+05 rad" in str(first), first
    assert "flexure 'soft', EI/L = 1)" in str(first), first


def test_flexures_in_series_add_their_turns():
    # Four strips, each turned 5,000 rad by a tip moment: 20,000 rad in all, past the bound.
    chain = "".join(f"    - flexure: {{name: f{i}, length: 1.0, EI: 1.0}}\n" for i in range(4))
    text = (f"name: four\nmodel:\n  chain:\n{chain}loads:\n"
            f"  - moment: {{frame: f3, value: 5000.0}}\n")
    first = errors_of(text)[0]
    assert "M L/EI = 2e+04 rad" in str(first), first
    parse_scenario(text.replace("5000.0", "4000.0"))


# -- the load factors of every analysis, design case and variant -----------------------------

FORCE_ONE = {fmt: file_with(fmt, "force", "1.0") for fmt in FORMATS}
FACTORS = [
    ("  - equilibrium: {load_factor: 1.0e5}\n", "analyses[0].equilibrium.load_factor"),
    ("  - stiffness: {at: tip, load_factor: 1.0e5}\n", "analyses[0].stiffness.load_factor"),
    ("  - sweep: {load_factor: {from: 0.0, to: 1.0e5, num: 3}}\n",
     "analyses[0].sweep.load_factor.to"),
    ("  - sweep: {load_factor: {from: -1.0e5, to: 1.0, num: 3}}\n",
     "analyses[0].sweep.load_factor.from"),
    ("  - buckling: {path: {max_factor: 1.0e5}}\n", "analyses[0].buckling.path.max_factor"),
    ("  - design:\n      variables:\n        loads[0].force.value[0]: {min: 0.0, max: 0.1}\n"
     "      targets:\n        - {quantity: points.tip.x, value: 0.9}\n"
     "      cases: [1.0, 1.0e5]\n", "analyses[0].design.cases[1]"),
]


@pytest.mark.parametrize("fmt", ["planar", "spatial"])
@pytest.mark.parametrize("block, path", FACTORS, ids=[p for _, p in FACTORS])
def test_a_load_factor_that_turns_the_strip_past_the_bound_is_refused_at_its_key(
        fmt, block, path):
    text = FORCE_ONE[fmt] + "analyses:\n" + block
    assert old_rule_passes(text)
    first = errors_of(text)[0]
    assert first.path == path, first
    assert first.line == line_of(text, "1.0e5"), first
    assert f"the force of loads[0].force (line {line_of(text, 'force:')})" in str(first), first
    assert "F L^2/EI = 1e+05 rad" in str(first) and "at load factor 1e+05" in str(first)
    assert "lower the load factor" in str(first), first
    parse_scenario(text.replace("1.0e5", "1.0e3"))


@pytest.mark.parametrize("fmt", ["planar", "spatial"])
def test_a_variant_setting_a_load_factor_past_the_bound_is_refused_at_its_override(fmt):
    text = FORCE_ONE[fmt] + (
        "analyses:\n  - equilibrium: {load_factor: 1.0}\n"
        'variants:\n  - {name: ok, set: {"analyses[0].equilibrium.load_factor": 2.0}}\n'
        '  - {name: far, set: {"analyses[0].equilibrium.load_factor": 1.0e5}}\n')
    assert old_rule_passes(text)
    first = errors_of(text)[0]
    assert first.path == "variants[1].set.analyses[0].equilibrium.load_factor", first
    assert first.line == line_of(text, "1.0e5") and "F L^2/EI = 1e+05 rad" in str(first)


@pytest.mark.parametrize("fmt", ["planar", "spatial"])
def test_a_grid_point_that_softens_the_strip_past_the_bound_is_refused_at_its_values(fmt):
    key = "model.chain[0].flexure." + ("EI" if fmt == "planar" else "GJ")
    text = FORCE_ONE[fmt] + f'variants:\n  grid:\n    "{key}": [1.0, 1.0e-5]\n'
    assert old_rule_passes(text.replace("[1.0, 1.0e-5]", "[1.0e-5]"))
    first = errors_of(text)[0]
    # The grid changes the flexure, so the error is the load's, in the variant's words.
    assert first.path == "loads[0].force", first
    assert (f"in variant '{key.split('.')[-1]}1e-05' (variants.grid (variant 1), line "
            f"{line_of(text, 'grid:')})") in str(first), first
    assert "F L^2/EI = 1e+05 rad" in str(first), first
    parse_scenario(text.replace("1.0e-5", "1.0e-2"))


# -- the two reported runs stop at validation -------------------------------------------------

REPORTED = [
    ("cross-axis-hinge.yaml", "  - equilibrium: {}\n", "  - equilibrium: {load_factor: 4e18}\n",
     "analyses[0].equilibrium.load_factor", "M L/EI = 4e+18 rad"),
    ("strip-closing-on-mandrel.yaml", "to: 1.0, num: 16", "to: 1.0e6, num: 16",
     "analyses[0].sweep.load_factor.to", "F L^2/EI = 1.5e+07 rad"),
]


@pytest.mark.parametrize("name, old, new, path, size", REPORTED,
                         ids=[r[0] for r in REPORTED])
def test_the_reported_runs_stop_at_validation_with_exit_two(
        tmp_path, capsys, name, old, new, path, size):
    # These ran 259 s (the hinge at load factor 4e18) and 96 s (the sweep to 1e6) to fail.
    text = edited((ROOT / "scenarios" / name).read_text(), old, new)
    assert old_rule_passes(text)
    scenario = tmp_path / name
    scenario.write_text(text)
    for args in (["validate", str(scenario)],
                 ["run", str(scenario), "--out", str(tmp_path / "out"), "--no-plots"]):
        start = time.process_time()
        code = main(args)
        seconds = time.process_time() - start
        err = capsys.readouterr().err
        assert code == 2, err
        assert f":{line_of(text, new.strip()[:30])}: {path}:" in err, err
        assert size in err and "lower the load factor" in err, err
        assert "Traceback" not in err
        assert seconds < 10.0, (args[0], seconds)
    assert not (tmp_path / "out" / "results.json").exists()


@pytest.mark.parametrize("fmt", ["planar", "spatial"])
def test_a_design_whose_bounds_reach_a_load_past_the_bound_at_a_corner_is_refused(fmt):
    # Each bound alone keeps the tip force within the rule (1e3 on EI/L = 1, 1 on 1e-3); the
    # corner of the largest force on the softest strip turns it 1e6 rad.
    from sc_casadi.scenario.analyses import check_analyses

    stiffness = "EI" if fmt == "planar" else "GJ"
    text = FORCE_ONE[fmt] + (
        "analyses:\n  - design:\n      variables:\n"
        "        loads[0].force.value[0]: {min: 0.0, max: 1.0e3}\n"
        f"        model.chain[0].flexure.{stiffness}: {{min: 1.0e-3, max: 1.0}}\n"
        "      targets:\n        - {quantity: points.tip.x, value: 0.9}\n")
    assert old_rule_passes(text)
    with pytest.raises(ScenarioError) as info:
        check_analyses(parse_scenario(text))
    first = info.value
    assert first.path == "analyses[0].design.variables.loads[0].force.value[0]", first
    assert first.line == line_of(text, "loads[0].force.value[0]"), first
    assert (f"with loads[0].force.value[0] at max, model.chain[0].flexure.{stiffness} at min"
            in str(first)) and "F L^2/EI = 1e+06 rad" in str(first), first
    assert "narrow the bounds" in str(first), first
    check_analyses(parse_scenario(text.replace("1.0e-3", "0.1")))  # 1e4 rad at the corner


def test_the_measure_is_one_walk_over_a_five_thousand_element_chain():
    # The largest chain a file may give (MAX_ELEMENTS): each load's turn in one walk (a path
    # of elements per frame took 91 s here), and against its sums in closed form.
    from sc_casadi.model.assembly import Chain, Point
    from sc_casadi.model.flexure import Flexure
    from sc_casadi.model.loads import Gravity, Tendon

    n = 5000
    chain = Chain([Flexure(f"f{i}", 0.01, 1.0, mass_per_length=1.0) for i in range(n)],
                  points={f"p{i}": Point(f"f{i}", (0.0, 0.001)) for i in range(0, n, 3)})
    start = time.process_time()
    (_, tendon, _), (_, weight, _) = load_turns(
        chain, [Tendon(1.0, tuple(chain.points)), Gravity((0.0, -1.0))])
    assert time.process_time() - start < 2.0
    # The tendon: T d times the compliance under its farthest guide (on f4998).
    assert tendon == pytest.approx(1.0 * 0.001 * 4999 * 0.01, rel=1e-12)
    # Gravity: each strip's weight 0.01 at lever 0.01 (b + 1) on compliance 0.01 (b + 1).
    assert weight == pytest.approx(1e-6 * n * (n + 1) * (2 * n + 1) / 6, rel=1e-12)
