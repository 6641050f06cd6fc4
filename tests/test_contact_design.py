"""Design with contact along a flexure (sc_casadi/analysis/design/contact.py, run by
optimize_design with contacts and by the file's design analysis; design_wrap its thin form):
the stiffness that lays a strip on a mandrel to a target separation point, against the
small-deflection closed form s* = L - EI/(F R) (so EI = (L - s*) F R) and the exact strip on
the arc (sc_casadi/reference/mandrel.py); the shipped finger shaped to wrap a cylinder
against the exact tendon finger (sc_casadi/reference/tendon_wrap.py); verified at n and
n + 2."""

import math
from pathlib import Path

import pytest
from scipy.optimize import brentq

from sc_casadi import Chain, Flexure, Force, Point, Target, optimize_design
from sc_casadi.analysis.contact_design import design_wrap
from sc_casadi.cli.main import main
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle
from sc_casadi.model.contact_along import StripContact
from sc_casadi.reference.mandrel import solve_mandrel
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.analyses import check_analyses


def make(ei):
    return Chain([Flexure("beam", length=1.0, EI=ei, n=6)], points={"tip": Point("beam")})


def mandrel(radius):
    return {"mandrel": StripContact("beam", Circle((0.0, -radius), radius))}


def test_optimize_design_by_key_path_lays_a_strip_on_a_large_mandrel_at_the_closed_form_ei():
    # R = 20 L, F = 0.1 EI0/L^2: the strip turns 0.025 rad on the mandrel (small deflection)
    force, radius, s_star = 0.1, 20.0, 0.5
    res = optimize_design(make(1.0), [Force("tip", (0.0, -force))],
                          {"model.chain[0].flexure.EI": (0.9, 1.1)},
                          [Target.equal("contacts.mandrel.separation", s_star),
                           Target.bound("points.tip.y", lower=-0.05)],
                          contacts=mandrel(radius), tolerance=1e-6)
    assert res.reachable and res.verified, res.message
    ei = res.values["model.chain[0].flexure.EI"]
    assert ei == pytest.approx((1.0 - s_star) * force * radius, rel=1e-3)
    # the exact strip on the arc with the designed EI leaves the mandrel at the target
    assert solve_mandrel(force, 1.0, ei, radius).s_star == pytest.approx(s_star, abs=1e-6)
    # solved to a hundredth of the tolerance, and the same with n + 2 terms
    sep, tip = res.targets
    assert abs(sep.achieved[0] - s_star) <= 1e-8
    assert abs(res.accuracy["targets"][0]["refined"][0] - s_star) <= 1e-6
    # the bound is reported at the answer: the tip of the exact solution
    assert tip.achieved[0] == pytest.approx(solve_mandrel(force, 1.0, ei, radius).tip[1],
                                            abs=1e-6)
    assert res.resolved[0].converged and res.resolved[0].stable


@pytest.mark.slow
def test_a_strip_designed_to_wrap_a_mandrel_far_has_the_exact_solutions_ei():
    # large deflection: R = 0.8 L, F = 3; the EI that leaves it at s* = 0.6 L from the exact
    # solution by a scalar root find (scipy brentq on reference/mandrel.py)
    force, radius, s_star = 3.0, 0.8, 0.6
    exact = brentq(lambda ei: solve_mandrel(force, 1.0, ei, radius).s_star - s_star, 0.3, 2.0,
                   xtol=1e-13)
    d = design_wrap(make, [Force("tip", (0.0, -force))], mandrel(radius), "mandrel",
                    "separation", s_star, (0.5, 1.2))
    assert d.verified, d.message
    assert d.value == pytest.approx(exact, rel=1e-4)
    assert abs(d.achieved_n2 - s_star) < 1e-4  # the truncation: n + 2 moves s* by 5e-6 L


@pytest.mark.slow
def test_a_strip_designed_to_a_wrap_angle_turns_that_angle_on_the_mandrel():
    force, radius, angle = 3.0, 0.8, 0.5
    d = design_wrap(make, [Force("tip", (0.0, -force))], mandrel(radius), "mandrel",
                    "wrap_angle", angle, (0.5, 1.2))
    assert d.verified, d.message
    ref = solve_mandrel(force, 1.0, d.value, radius)
    assert ref.s_star / radius == pytest.approx(angle, abs=1e-5)


def test_a_wrap_the_bounds_do_not_bracket_is_unreachable_and_says_which_way():
    # EI from 0.9 to 1.1 at F = 0.1, R = 20: s* from 0.55 to 0.45; 0.9 is out of reach
    d = design_wrap(make, [Force("tip", (0.0, -0.1))], mandrel(20.0), "mandrel", "separation",
                    0.9, (0.9, 1.1))
    assert not d.reachable and not d.verified
    assert "do not bracket" in d.message and "widen the bounds" in d.message
    assert math.isnan(d.value)


def test_design_wrap_refuses_a_bad_quantity_contact_or_bounds():
    loads, contacts = [Force("tip", (0.0, -0.1))], mandrel(20.0)
    with pytest.raises(ModelError, match="quantity must be one of"):
        design_wrap(make, loads, contacts, "mandrel", "grip", 0.5, (0.9, 1.1))
    with pytest.raises(ModelError, match="no contact 'disc'"):
        design_wrap(make, loads, contacts, "disc", "separation", 0.5, (0.9, 1.1))
    with pytest.raises(ModelError, match="lower < upper"):
        design_wrap(make, loads, contacts, "mandrel", "separation", 0.5, (1.1, 0.9))


def test_the_tip_force_designed_for_a_peak_contact_force_gives_the_exact_mandrels_force():
    # R = 2 L, EI = 1: the tip force (a load variable) for which the mandrel's concentrated
    # force where the strip leaves it, F cos(theta*), is 1 EI/L^2; the contact length is
    # bounded and reported at the answer; both against the exact strip on the arc
    radius = 2.0
    res = optimize_design(make(1.0), [Force("tip", (0.0, -1.0))], {"loads.0.fy": (-1.5, -0.8)},
                          [Target.equal("contacts.mandrel.peak_force", 1.0),
                           Target.bound("contacts.mandrel.contact_length", upper=0.6)],
                          contacts=mandrel(radius))
    assert res.verified, res.message
    ref = solve_mandrel(-res.values["loads.0.fy"], 1.0, 1.0, radius)
    assert ref.concentrated == pytest.approx(1.0, abs=1e-6)
    assert res.targets[1].achieved[0] == pytest.approx(ref.s_star, abs=1e-6)
    assert res.targets[1].achieved[0] < 0.6 and not res.targets[1].active


@pytest.mark.slow
def test_the_tip_force_designed_for_a_contact_resultant_gives_the_exact_mandrels_resultant():
    radius = 2.0
    res = optimize_design(make(1.0), [Force("tip", (0.0, -1.0))], {"loads.0.fy": (-1.5, -0.8)},
                          [Target.equal("contacts.mandrel.resultant", 1.0)],
                          contacts=mandrel(radius))
    assert res.verified, res.message
    ref = solve_mandrel(-res.values["loads.0.fy"], 1.0, 1.0, radius)
    assert math.hypot(*ref.resultant) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.slow
def test_a_contact_design_whose_bound_fails_at_the_answer_is_not_verified_and_says_so():
    # the separation s* = 0.5 is met, but the tip cannot be above -0.001 there (it is near
    # -0.0125): the bound is checked at the answer, not enforced
    res = optimize_design(make(1.0), [Force("tip", (0.0, -0.1))], {"elements.beam.EI": (0.9, 1.1)},
                          [Target.equal("contacts.mandrel.separation", 0.5),
                           Target.bound("points.tip.y", lower=-0.001)],
                          contacts=mandrel(20.0))
    assert res.solved and res.reachable and not res.verified
    assert "a target is not met: points.tip.y" in res.message


def test_a_design_with_contacts_refuses_what_it_cannot_solve_naming_the_fix():
    loads, contacts = [Force("tip", (0.0, -0.1))], mandrel(20.0)
    goal = Target.equal("contacts.mandrel.separation", 0.5)
    with pytest.raises(ModelError, match="one mapping per load case"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, 1.1)}, [goal],
                        cases=[1.0, 2.0], contacts=[contacts])
    with pytest.raises(ModelError, match="case 2 is not a load case"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, 1.1)},
                        [Target.equal("contacts.mandrel.separation", 0.5, case=2)],
                        cases=[1.0, 2.0], contacts=contacts)
    with pytest.raises(ModelError, match="takes no minimize"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, 1.1)}, [goal],
                        minimize="points.tip.y", contacts=contacts)
    with pytest.raises(ModelError, match="finite bounds"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, math.inf)}, [goal],
                        contacts=contacts)
    with pytest.raises(ModelError, match="at least one goal with a value"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, 1.1)},
                        [Target.bound("contacts.mandrel.separation", upper=0.5)],
                        contacts=contacts)
    with pytest.raises(ModelError, match=r"contacts\.NAME\.separation\|contact_length"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, 1.1)},
                        [Target.equal("contacts.mandrel.grip", 0.5)], contacts=contacts)
    with pytest.raises(ModelError, match="no contact 'disc'"):
        optimize_design(make(1.0), loads, {"elements.beam.EI": (0.9, 1.1)},
                        [Target.equal("contacts.disc.separation", 0.5)], contacts=contacts)


FINGER = Path(__file__).resolve().parents[1] / "scenarios" / "finger-shaped-to-wrap.yaml"


CONTACT_DESIGN = FINGER.read_text()

REFUSED = {
    "a stability margin": (CONTACT_DESIGN.replace(
        "      targets:", "      stability_margin: 0.1\n      targets:"),
        "analyses[0].design.stability_margin", "takes no stability_margin"),
    "a minimize": (CONTACT_DESIGN.replace(
        "      targets:", "      minimize: flexures.finger.max_curvature\n      targets:"),
        "analyses[0].design.minimize", "takes no minimize"),
    "no value": (CONTACT_DESIGN.replace("wrap_angle_deg, value: 40.0", "wrap_angle_deg, min: 40.0"),
                 "analyses[0].design.targets", "give at least one"),
    "a bad contact goal": (CONTACT_DESIGN.replace("wrap_angle_deg", "grip"),
                           "analyses[0].design.targets[0].quantity",
                           "contacts.NAME.separation|contact_length"),
    "a point contact": (CONTACT_DESIGN.replace(
        "      circle: {center: [0.0, -0.048], radius: 0.048}\n",
        "      circle: {center: [0.0, -0.048], radius: 0.048}\n"
        "    - {name: stop, point: tip, circle: {center: [0.1, 0.0], radius: 0.01}}\n"),
        "model.contacts[1]", "not contacts at a point"),
}


@pytest.mark.parametrize("case", list(REFUSED), ids=list(REFUSED))
def test_a_contact_design_the_driver_cannot_solve_is_refused_at_its_key_path_and_line(
        case, tmp_path, capsys):
    text, where, words = REFUSED[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(Exception) as exc:  # noqa: PT011 -- the ScenarioError, checked below
        check_analyses(parse_scenario(text, file=str(path)))
    message = str(exc.value)
    assert type(exc.value).__name__ == "ScenarioError", message
    assert where in (exc.value.path or ""), (exc.value.path, message)
    assert words in message and exc.value.line is not None, message
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_a_contact_design_file_with_two_variables_two_values_and_two_cases_validates():
    # several variables, value goals and load cases are solved by the least-squares path
    text = CONTACT_DESIGN.replace(
        '        "model.chain[0].flexure.thickness": {min: 0.0005, max: 0.0008}\n',
        '        "model.chain[0].flexure.thickness": {min: 0.0005, max: 0.0008}\n'
        '        "loads[0].tendon.tension": {min: 0.5, max: 2.0}\n').replace(
        "max_stress, max: 1.0e8}", "max_stress, max: 1.0e8}\n"
        "        - {quantity: contacts.object.separation, value: 0.03, case: 1}").replace(
        "      targets:", "      cases: [0.8, 1.0]\n      targets:")
    check_analyses(parse_scenario(text))
