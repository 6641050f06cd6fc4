"""Hostile input of the fourth round: each class of input the last pass found accepted
silently, answered with a meaningless number, failed with a misleading cause, or refused by
one API and not the other, now refused at validation (key path, line, fix; exit 2 from the
CLI, no traceback) or explained, and the Python API refusing what the scenario check
refuses, by the one rule of the model layer."""

from pathlib import Path

import pytest
from scenario_edits import edited, errors_of

from sc_casadi import (
    Chain,
    Circle,
    Flexure,
    Force,
    Link,
    Mechanism,
    Moment,
    Pin,
    Point,
    Spring,
    StripContact,
    solve_contact,
)
from sc_casadi.cli.main import main
from sc_casadi.errors import ModelError, ScCasadiError
from sc_casadi.model.loads import free_pin_moments
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.diagnosis import run_warnings, stall_cause

ROOT = Path(__file__).resolve().parents[1]
MANDREL = (ROOT / "scenarios" / "strip-over-mandrel.yaml").read_text()

PLANAR = """\
name: gravity-arm
model:
  chain:
    - flexure: {name: f, length: 0.1, EI: 1.0, n: 3}
    - link: {name: arm, length: 0.1, com: [0.05, 0.01]}
  points:
    tip: {frame: arm}
loads:
  - gravity: {g: [0.0, -9.81]}
  - force: {at: tip, value: [0.0, -0.1]}
"""

SPATIAL = """\
name: spatial-arm
model:
  space: spatial
  chain:
    - flexure: {name: f, length: 0.1, EI_y: 1.0, EI_z: 1.0, GJ: 1.0, n: 2}
    - link: {name: arm, dh: {a: 0.1}, com: [0.05, 0.0, 0.0]}
  points:
    tip: {frame: arm}
loads:
  - force: {at: tip, value: [0.0, 0.0, 0.1]}
"""

# A link fixed to the base before the flexure, points on the ground and on moving bodies.
STIFF = """\
name: stiff
model:
  chain:
    - link: {name: plinth, length: 0.02}
    - flexure: {name: f, length: 0.1, EI: 1.0, n: 3}
    - link: {name: arm, length: 0.05}
  points:
    tip: {frame: arm}
    anchor: {frame: base, at: [0.0, 0.01]}
    root: {frame: f, s: 0.0}
    mid: {frame: f, s: 0.05}
loads:
  - force: {at: tip, value: [0.0, -0.1]}
analyses:
  - stiffness: {at: tip}
"""

# A free pin between a flexure and a link, the link turned by a moment.
FREE_PIN = """\
name: free-pin
model:
  chain:
    - flexure: {name: f, length: 0.1, EI: 1.0, n: 3}
    - pin: {name: knuckle}
    - link: {name: arm, length: 0.05}
  points:
    tip: {frame: arm}
loads:
  - moment: {frame: arm, value: 0.01}
analyses:
  - equilibrium: {}
"""


def _found(text):
    return {e.path: e for e in errors_of(text)}


def _line(text, needle):
    """The 1-based line of ``text`` that holds ``needle``."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def _validate(text, tmp_path, capsys):
    f = tmp_path / "s.yaml"
    f.write_text(text)
    code = main(["validate", str(f)])
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err
    return code, err, f


# -- 1. a centre of mass without a mass ------------------------------------------------------

@pytest.mark.parametrize("text", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_a_links_com_without_mass_is_refused_saying_give_mass_or_remove_com(text):
    error = _found(text)["model.chain[1].link.com"]
    assert error.line == _line(text, "com:"), error
    assert "give mass beside com, or remove com" in str(error), error
    # with its mass the link is read, its com placing it
    parse_scenario(edited(text, "com:", "mass: 0.01, com:"))


def test_com_without_mass_exits_2_from_the_cli_naming_file_line_and_key(tmp_path, capsys):
    code, err, f = _validate(PLANAR, tmp_path, capsys)
    assert code == 2
    assert f"{f}:{_line(PLANAR, 'com:')}: model.chain[1].link.com: com places" in err, err


# -- 2. an empty Denavit-Hartenberg mapping --------------------------------------------------

def test_an_empty_dh_is_refused_naming_the_four_parameters_while_one_alone_is_read():
    text = edited(SPATIAL, "dh: {a: 0.1}, com: [0.05, 0.0, 0.0]", "dh: {}")
    error = _found(text)["model.chain[1].link.dh"]
    assert error.line == _line(text, "dh: {}"), error
    assert "give at least one of d, theta_deg, a and alpha_deg (the others default to 0)" \
        in str(error), error
    # the parameters default one by one: any one of them alone is a link
    for given in ("d: 0.1", "theta_deg: 30", "a: 0.1", "alpha_deg: 90"):
        parse_scenario(edited(text, "dh: {}", f"dh: {{{given}}}"))


# -- 3. the stiffness of something that cannot move -----------------------------------------

@pytest.mark.parametrize("at, what, how", [
    ("base", "frame", "is the ground"),
    ("plinth", "frame", "is fixed to the ground"),   # a link before the first joint
    ("anchor", "point", "is fixed to the ground"),   # a point on the base frame
    ("root", "point", "is fixed to the ground"),     # the clamp of the first flexure
])
def test_stiffness_at_a_frame_or_point_fixed_to_the_ground_is_refused_listing_the_moving(
        at, what, how):
    text = edited(STIFF, "stiffness: {at: tip}", f"stiffness: {{at: {at}}}")
    error = _found(text)["analyses[0].stiffness.at"]
    assert error.line == _line(text, "stiffness:"), error
    assert f"the {what} {at!r} {how}" in str(error), error
    assert "so it cannot move and its stiffness is not defined" in str(error), error
    assert str(error).endswith("choose a point or frame on a moving body: tip, mid, f, arm")


@pytest.mark.parametrize("at", ["tip", "mid", "f", "arm"])
def test_stiffness_at_a_point_or_frame_on_a_moving_body_is_read(at):
    sc = parse_scenario(STIFF.replace("stiffness: {at: tip}", f"stiffness: {{at: {at}}}"))
    assert sc.analyses[0].options["at"] == at


def test_stiffness_at_the_base_exits_2_from_the_cli(tmp_path, capsys):
    code, err, f = _validate(edited(STIFF, "{at: tip}", "{at: base}"), tmp_path, capsys)
    assert code == 2 and f"{f}:{_line(STIFF, 'stiffness:')}: analyses[0].stiffness.at" in err


# -- 4. a free pin under a moment ------------------------------------------------------------

def test_a_free_pin_under_a_moment_is_warned_of_at_validation_naming_the_pin_and_moment(
        tmp_path, capsys):
    code, err, _ = _validate(FREE_PIN, tmp_path, capsys)
    assert code == 0
    assert ("warning: model.chain[1].pin (pin 'knuckle') is free (no stiffness) and only "
            "moments load the bodies beyond it (loads[0].moment, net 0.01 N m): a free pin "
            "loaded by a moment has no equilibrium") in err, err


def test_a_free_pin_under_a_moment_fails_naming_the_free_pin_not_a_snap_through():
    entry = run_scenario(parse_scenario(FREE_PIN)).results["analyses"][0]
    assert not entry["converged"]
    cause = entry["likely_cause"]
    assert "a free pin loaded by a moment has no equilibrium" in cause, cause
    assert "model.chain[1].pin" in cause and "snap" not in cause, cause
    assert f"likely cause: {cause}" in entry["message"]


@pytest.mark.parametrize("old, new", [
    ("pin: {name: knuckle}", "pin: {name: knuckle, stiffness: 0.1}"),     # a spring holds it
    ("  - moment: {frame: arm, value: 0.01}",                             # a force balances it
     "  - moment: {frame: arm, value: 0.01}\n  - force: {at: tip, value: [0.0, 1.0]}"),
    ("  - moment: {frame: arm, value: 0.01}",                             # the moments cancel
     "  - moment: {frame: arm, value: 0.01}\n  - moment: {frame: knuckle, value: -0.01}"),
    ("  - moment: {frame: arm, value: 0.01}",                             # before the pin
     "  - moment: {frame: f, value: 0.01}"),
])
def test_a_pin_that_a_spring_or_a_force_holds_or_no_net_moment_turns_is_not_warned_of(
        old, new):
    assert not any("free pin" in w for w in run_warnings(parse_scenario(
        edited(FREE_PIN, old, new))))


def test_the_model_finds_a_free_pin_in_a_branch_and_not_where_a_spring_holds_it():
    hand = Chain([Flexure("f", 0.1, 1.0)])
    finger = Chain([Pin("knuckle"), Link("phalanx", 0.05)],
                   points={"nail": Point("phalanx", (0.0, 0.0))})
    loads = [Moment("phalanx", 0.01), Moment("f", 0.5)]
    free = Mechanism({"hand": hand, "finger": finger}, mounts={"finger": "f"},
                     points={"ground": Point("base", (0.0, 0.05))})
    assert free_pin_moments(free, loads) == [("knuckle", 0.01, (0,))]
    held = Mechanism({"hand": hand, "finger": finger}, mounts={"finger": "f"},
                     points={"ground": Point("base", (0.0, 0.05))},
                     springs={"s": Spring("ground", "nail", 10.0)})
    assert free_pin_moments(held, loads) == []
    assert free_pin_moments(free, loads[:1] + [Force("nail", (0.0, 1.0))]) == []


def test_a_path_stalled_at_load_factor_0_is_not_called_a_snap_through():
    # what a spatial model's free pin gets (its moment about the axis turns with the bodies
    # before it, so the pin is not found before solving)
    cause = stall_cause(0.0, 1.0, None)
    assert "snap" not in cause and "a free pin" in cause and "no stiffness" in cause
    assert "snap-through" in stall_cause(0.4, 1.0, None)  # a path that did move: may be


# -- 5. strip contacts: one rule of where they may start, in the model -----------------------

def _strip(center, radius, frame="base"):
    return (Chain([Flexure("strip", 0.1, 0.04, n=4)], points={"tip": Point("strip", (0, 0))}),
            {"mandrel": StripContact("strip", Circle(center, radius, frame=frame))})


def _link(first_link=False, center=(0.15, -0.02)):
    elements = [Flexure("f", 0.1, 1.0, n=4), Link("bar", 0.1)]
    chain = Chain(elements[::-1] if first_link else elements,
                  points={"tip": Point(elements[0 if first_link else 1].name, (0, 0))})
    return chain, {"stop": StripContact("bar", Circle(center, 0.03))}


@pytest.mark.parametrize("make, words", [
    # the mandrel over the clamp (as test_third_round_hostile's scenario)
    (lambda: _strip((0.05, -0.01), 0.08),
     "contact 'mandrel': the clamp of flexure 'strip' (its section at s = 0) is 0.0290098 "
     "inside the surface and on the body the surface is fixed in"),
    (_link, "contact 'stop': the unloaded link 'bar' is 0.01 inside the surface at s = 0.05 "
            "along it; a contact must start open or touching"),
    (lambda: _link(first_link=True, center=(0.15, -0.05)),
     "link 'bar' is on the body the surface is fixed in (frame 'base', no joint between "
     "them), so its gap never changes"),
])
def test_solve_contact_refuses_a_strip_contact_that_cannot_start_as_the_scenario_does(
        make, words):
    chain, contacts = make()
    with pytest.raises(ModelError) as info:
        solve_contact(chain, [Force("tip", (0.0, -0.4))], contacts)
    assert words in str(info.value), info.value
    assert info.value.subject == ("contact", next(iter(contacts)))
    assert isinstance(info.value, ScCasadiError)


def test_the_scenario_check_and_the_solve_give_one_message_for_a_clamp_inside():
    text = edited(MANDREL, "center: [0.0, -0.08]", "center: [0.05, -0.01]")
    sc_error = _found(text)["model.contacts[0]"]
    sc = parse_scenario(MANDREL)
    chain = sc.chain
    contact = sc.contacts["mandrel"]
    moved = StripContact(contact.flexure, Circle((0.05, -0.01), 0.08), contact.stations)
    with pytest.raises(ModelError) as info:
        solve_contact(chain, sc.loads, {"mandrel": moved})
    assert sc_error.reason == str(info.value)
