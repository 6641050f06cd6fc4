"""Contact along flexures (sc_casadi/solve/contact.py) against the exact references of
sc_casadi/reference/mandrel.py and the small-deflection closed form s* = L - EI/(F R)."""

import functools
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Link, Mechanism, Point
from sc_casadi.analysis.contact_accuracy import NOT_MEASURED, contact_truncation
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle, HalfPlane, Polygon
from sc_casadi.model.contact_along import StripContact, surface_gap, surface_normal
from sc_casadi.model.se2 import Pose
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.mandrel import solve_corner, solve_flat_stop, solve_mandrel
from sc_casadi.solve.contact import solve_contact

R = 0.8
BEAM = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
MANDREL = Circle((0.0, -R), R)
APEX = (0.6, -0.2)
WEDGE = Polygon([APEX, (APEX[0] - 0.3, APEX[1] - 0.5), (APEX[0] + 0.3, APEX[1] - 0.5)])


@functools.cache
def mandrel(force, radius=R, method="split"):
    surface = Circle((0.0, -radius), radius)
    return solve_contact(BEAM, [Force("tip", (0.0, -force))],
                         {"mandrel": StripContact("beam", surface)}, method=method)


@functools.cache
def flat_stop():
    return solve_contact(BEAM, [Force("tip", (0.0, -3.0))],
                         {"stop": StripContact("beam", HalfPlane((0.0, -0.3), (0.0, 1.0)))})


@functools.cache
def wedge():
    return solve_contact(BEAM, [Force("tip", (0.0, -3.0))],
                         {"wedge": StripContact("beam", WEDGE)})


def separation(entry):
    """s* of the one contact region that starts at the clamp."""
    (region,) = [r for r in entry["regions"] if r["to_s"] > r["from_s"]]
    assert region["from_s"] == 0.0
    return region["to_s"]


def concentrated_at(entry, s):
    (f,) = [f for f in entry["forces"] if f["kind"] == "concentrated"
            and abs(f["s"] - s) < 1e-12]
    return np.array(f["force"])


def check_mandrel(res, ref, tol):
    entry = res.contacts["mandrel"]
    assert res.converged and res.stable and res.method == "split", res.message
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < tol
    assert abs(tip.angle - ref.tip[2]) < tol
    s_star = separation(entry)
    assert s_star == pytest.approx(ref.s_star, abs=10 * tol)
    p_c = concentrated_at(entry, s_star)
    assert np.allclose(p_c, ref.concentrated_force, rtol=10 * tol, atol=0)
    pressures = {f["pressure"] for f in entry["forces"] if f["kind"] == "distributed"}
    assert len(pressures) == 1 and pressures.pop() == pytest.approx(ref.pressure, rel=10 * tol)
    assert np.allclose(entry["force"], ref.resultant, rtol=10 * tol, atol=0)
    # the set of forces sums to the resultant
    assert np.allclose(np.sum([f["force"] for f in entry["forces"]], axis=0), entry["force"],
                       rtol=1e-12, atol=1e-12)


def test_mandrel_wrapping_a_small_part_matches_the_exact_strip_on_the_arc():
    # F = 3 EI/L^2 on R = 0.8 L: on the mandrel over 42 % of the length
    ref = solve_mandrel(3.0, 1.0, 1.0, R)
    assert 0.4 < ref.s_star < 0.45
    check_mandrel(mandrel(3.0), ref, 1e-5)


def test_mandrel_wrapping_most_of_the_length_matches_the_exact_solution():
    # F = 300 EI/L^2: the strip lies on the mandrel over 98.7 % of its length, in tension
    ref = solve_mandrel(300.0, 1.0, 1.0, R)
    assert ref.s_star > 0.98
    check_mandrel(mandrel(300.0), ref, 1e-7)
    assert mandrel(300.0).contacts["mandrel"]["tension"][0] == pytest.approx(ref.tension,
                                                                             rel=1e-7)


@pytest.mark.slow
def test_mandrel_at_an_intermediate_wrap_matches_the_exact_solution():
    ref = solve_mandrel(30.0, 1.0, 1.0, R)
    check_mandrel(mandrel(30.0), ref, 1e-7)


def test_mandrel_small_deflection_leaves_at_the_closed_form_separation_point():
    # R = 1000 L: s* = L - EI/(F R) and the whole force concentrated there
    radius, force = 1000.0, 2.0e-3
    res = mandrel(force, radius)
    entry = res.contacts["mandrel"]
    assert res.converged, res.message
    s_star = separation(entry)
    assert s_star == pytest.approx(1.0 - 1.0 / (force * radius), abs=1e-4)
    assert np.linalg.norm(concentrated_at(entry, s_star)) == pytest.approx(force, rel=1e-4)
    assert entry["force"][1] == pytest.approx(force, rel=1e-9)


def test_below_the_contact_force_the_strip_is_a_free_cantilever_off_the_mandrel():
    # F L < EI/R: the root curvature stays below 1/R, nothing touches
    res = mandrel(1.0)
    entry = res.contacts["mandrel"]
    assert res.converged and not entry["active"] and entry["forces"] == []
    assert entry["regions"] == [] and entry["force"] == [0.0, 0.0]
    free = solve_elastica(force=(0.0, -1.0))
    assert res.points["tip"].x == pytest.approx(free.tip_x, abs=1e-7)
    assert res.points["tip"].y == pytest.approx(free.tip_y, abs=1e-7)


def test_flat_stop_tip_rests_on_the_line_with_the_exact_normal_force():
    ref = solve_flat_stop((0.0, -3.0), (0.0, -0.3), (0.0, 1.0))
    res = flat_stop()
    entry = res.contacts["stop"]
    assert res.converged and entry["active"]
    assert entry["regions"] == [{"from_s": 1.0, "to_s": 1.0}]
    assert entry["force"][1] == pytest.approx(ref.normal_force, rel=1e-8)
    assert abs(entry["force"][0]) < 1e-8
    assert res.points["tip"].x == pytest.approx(ref.tip[0], abs=1e-9)


def test_polygon_corner_pushes_normal_to_the_strip_where_it_passes_the_vertex():
    ref = solve_corner((0.0, -3.0), APEX)
    res = wedge()
    entry = res.contacts["wedge"]
    assert res.converged and res.method == "split", res.message
    (region,) = entry["regions"]
    assert region["from_s"] == region["to_s"] == pytest.approx(ref.s, abs=1e-7)
    assert np.allclose(entry["force"], ref.contact_force, rtol=1e-7)
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-8


@pytest.mark.parametrize("case", ["mandrel 3", "mandrel 300", "flat stop", "wedge"])
def test_no_section_of_the_strip_enters_the_surface(case):
    res, name, surface = {
        "mandrel 3": (lambda: mandrel(3.0), "mandrel", MANDREL),
        "mandrel 300": (lambda: mandrel(300.0), "mandrel", MANDREL),
        "flat stop": (flat_stop, "stop", HalfPlane((0.0, -0.3), (0.0, 1.0))),
        "wedge": (wedge, "wedge", WEDGE),
    }[case]
    res = res()
    _, xy, _, _ = res.strip(name, 2000)
    gap = surface_gap(surface, xy, Pose())
    assert float(np.min(gap[1:])) >= -1e-9


@pytest.mark.parametrize("case", ["mandrel 3", "mandrel 300", "flat stop", "wedge"])
def test_every_contact_force_pushes_the_strip_off_the_surface(case):
    res, name, surface = {
        "mandrel 3": (lambda: mandrel(3.0), "mandrel", MANDREL),
        "mandrel 300": (lambda: mandrel(300.0), "mandrel", MANDREL),
        "flat stop": (flat_stop, "stop", HalfPlane((0.0, -0.3), (0.0, 1.0))),
        "wedge": (wedge, "wedge", WEDGE),
    }[case]
    res = res()
    entry = res.contacts[name]
    assert entry["forces"]
    s, xy, _, _ = res.strip(name, 4001)
    for f in entry["forces"]:
        assert f.get("pressure", 0.0) >= 0.0
        normal = surface_normal(surface, xy[np.argmin(np.abs(s - f["s"]))], Pose())[0]
        if isinstance(surface, Polygon):  # at the corner: normal to the strip, into its side
            normal = -np.array(WEDGE.vertices).mean(axis=0) + xy[np.argmin(np.abs(s - f["s"]))]
        assert np.dot(f["force"], normal) > 0.0


def test_plain_stations_are_the_baseline_a_few_digits_off_at_the_kink():
    ref = solve_mandrel(3.0, 1.0, 1.0, R)
    res = mandrel(3.0, R, "plain")
    assert res.converged and res.method == "plain"
    tip = res.points["tip"]
    error = math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1])
    split = mandrel(3.0).points["tip"]
    assert error < 1e-3
    assert math.hypot(split.x - ref.tip[0], split.y - ref.tip[1]) < 1e-3 * error
    # stations only: the strip dips into the mandrel between them, the split answer not
    assert 1e-8 < res.penetration < 1e-3
    assert mandrel(3.0).penetration <= 1e-8


@pytest.mark.slow
def test_a_surface_fixed_in_another_bodys_frame_moves_with_it():
    # the mandrel held by a rigid arm of another chain whose base is turned by 30 degrees:
    # the same strip, its clamp turned with it, gives the same separation point
    turn = math.radians(30.0)
    holder = Chain([Link("arm", length=1e-3)], base=Pose(0.0, 0.0, turn))
    beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")},
                 base=Pose(0.0, 0.0, turn))
    mech = Mechanism({"holder": holder, "strip": beam})
    surface = Circle((-1e-3, -R), R, frame="arm")
    push = (3.0 * math.sin(turn), -3.0 * math.cos(turn))
    res = solve_contact(mech, [Force("tip", push)], {"mandrel": StripContact("beam", surface)})
    assert res.converged, res.message
    ref = solve_mandrel(3.0, 1.0, 1.0, R)
    assert separation(res.contacts["mandrel"]) == pytest.approx(ref.s_star, abs=1e-4)


def test_a_start_solved_on_a_strip_of_another_length_gives_this_strips_exact_answer():
    """A neighbour's layout holds arc lengths of the strip it was solved on: started from
    the 1.0-long strip's wrap, the 0.8-long strip is solved anew (it returned the old
    strip's answer), the exact mandrel's to the model's accuracy, as from rest."""
    loads, contacts = [Force("tip", (0.0, -3.0))], {"mandrel": StripContact("beam", MANDREL)}
    short = Chain([Flexure("beam", length=0.8, EI=1.0, n=6)], points={"tip": Point("beam")})
    warm = solve_contact(short, loads, contacts, start=mandrel(3.0))
    cold = solve_contact(short, loads, contacts)
    assert warm.converged and cold.converged
    a, b = warm.points["tip"], cold.points["tip"]
    assert math.hypot(a.x - b.x, a.y - b.y) < 1e-9 and abs(a.angle - b.angle) < 1e-9
    check_mandrel(warm, solve_mandrel(3.0, 0.8, 1.0, R), 1e-6)


def test_a_strip_contact_names_a_smooth_curvature_flexure_or_a_link():
    chain = Chain([Flexure("arm", length=1.0, EI=1.0, model="discrete", segments=8)],
                  points={"tip": Point("arm")})
    with pytest.raises(ModelError, match="'arm' is a flexure"):
        solve_contact(chain, [], {"c": StripContact("arm", MANDREL)})
    with pytest.raises(ModelError, match="'nope' is no element"):
        solve_contact(BEAM, [], {"c": StripContact("nope", MANDREL)})
    with pytest.raises(ModelError, match="frame 'hand'"):
        solve_contact(BEAM, [], {"c": StripContact("beam", Circle((0, 0), 1.0, "hand"))})


def test_a_polygon_is_convex_and_counter_clockwise():
    with pytest.raises(ModelError, match="counter-clockwise"):
        Polygon([(0, 0), (0, 1), (1, 0)])
    with pytest.raises(ModelError, match="convex"):
        Polygon([(0, 0), (2, 0), (1, 0.2), (2, 2), (0, 2)])
    with pytest.raises(ModelError, match="at least 3"):
        Polygon([(0, 0), (1, 0)])


@pytest.mark.slow
def test_truncation_estimate_of_the_separation_point_is_within_a_factor_three_of_its_error():
    # n = 6 leaves s* about 4e-6 L off at F = 3 EI/L^2; n + 2 with the ends solved anew
    # measures it
    res = solve_contact(BEAM, [Force("tip", (0.0, -3.0))],
                        {"mandrel": StripContact("beam", MANDREL)}, truncation=True)
    ref = solve_mandrel(3.0, 1.0, 1.0, R)
    error = abs(separation(res.contacts["mandrel"]) - ref.s_star)
    est = contact_truncation(res)
    assert est["converged"] and error > 1e-7
    assert error / 3 < est["max_boundary"] < 3 * error
    tip = res.points["tip"]
    assert est["max_position"] < 1e-9 and math.hypot(tip.x - ref.tip[0],
                                                     tip.y - ref.tip[1]) < 1e-9


def hard_strip():
    # strip-over-mandrel's hard variant: the strip lies on the mandrel to 0.987 L
    EI = 2e11 * 0.01 * 0.0002 ** 3 / 12
    chain = Chain([Flexure("strip", length=0.1, EI=EI, n=6)], points={"tip": Point("strip")})
    res = solve_contact(chain, [Force("tip", (0.0, -40.0))],
                        {"mandrel": StripContact("strip", Circle((0.0, -0.08), 0.08))},
                        truncation=True)
    return res, solve_mandrel(40.0, 0.1, EI, 0.08)


def test_separation_estimate_below_the_bracket_tolerance_is_measured_within_factor_two():
    # the hard strip leaves the mandrel 1.3 % of L before its tip; n = 6 puts s* 3e-12 L
    # off, far below the bracket search's BOUNDARY_TOL (1e-9 L), where the end of the
    # refined solve stays put: each end is compared at its root of h, so the estimate is
    # measured (not zero by construction) and within ESTIMATE_FACTOR of the true error
    from sc_casadi.analysis.defaults import ESTIMATE_FACTOR
    res, ref = hard_strip()
    est = contact_truncation(res)
    error = abs(separation(res.contacts["mandrel"]) - ref.s_star) / 0.1
    assert res.refined.moved and est["converged"] and 1e-13 < error < 1e-9
    assert error / ESTIMATE_FACTOR <= est["max_boundary"] <= ESTIMATE_FACTOR * error
    assert est["within_tolerance"]


def test_a_refined_solve_that_returns_its_start_unchanged_measures_nothing():
    # a zero estimate by construction is no measurement: NaN values, not within tolerance
    from dataclasses import replace
    res, _ = hard_strip()
    est = contact_truncation(replace(res, refined=replace(res.refined, moved=False)))
    assert est["message"] == NOT_MEASURED and not est["within_tolerance"]
    assert all(math.isnan(est[k]) for k in ("max_position", "max_boundary", "max_stress"))


# -- the scenario format: model.contacts[i] with flexure -------------------------------------
SCENARIO = """name: c
model:
  chain:
    - flexure: {name: strip, length: 1.0, EI: 1.0, n: 6}
    - link: {name: pad, length: 0.1}
  points: {tip: {frame: strip}}
  contacts:
    - name: mandrel
      CONTACT
loads:
  - force: {at: tip, value: [0.0, -3.0]}
analyses:
  - ANALYSIS
"""


def _scenario(contact, analysis="equilibrium: {}"):
    from sc_casadi.scenario import parse_scenario

    return parse_scenario(SCENARIO.replace("CONTACT", contact).replace("ANALYSIS", analysis))


@pytest.mark.parametrize("contact, path, words", [
    ("flexure: strip\n      point: tip\n      circle: {center: [0, -0.8], radius: 0.8}",
     "model.contacts[0]", "exactly one of point"),
    ("flexure: strip", "model.contacts[0]", "exactly one of circle, half_plane or polygon"),
    ("flexure: nope\n      circle: {center: [0, -0.8], radius: 0.8}",
     "model.contacts[0].flexure", "'nope' is no element"),
    ("flexure: strip\n      polygon: {vertices: [[0, 0], [0, 1], [1, 0]]}",
     "model.contacts[0].polygon", "counter-clockwise"),
    ("flexure: strip\n      circle: {center: [0, -0.8], radius: 0.8, frame: hand}",
     "model.contacts[0].circle.frame", "hand"),
])
def test_a_bad_contact_along_a_flexure_names_its_key_path(contact, path, words):
    from sc_casadi.errors import ScenarioError

    with pytest.raises(ScenarioError) as err:
        _scenario(contact)
    assert path in str(err.value) and words in str(err.value)


def test_contact_along_a_flexure_refuses_an_analysis_the_contact_solver_does_not_run():
    from sc_casadi.errors import ScenarioError

    with pytest.raises(ScenarioError, match=r"analyses\[0\].*runs the equilibrium, "
                                            r"stiffness, sweep and design.*not buckling"):
        _scenario("flexure: strip\n      circle: {center: [0, -0.8], radius: 0.8}",
                  "buckling: {}")


def test_scenario_contact_reports_what_the_python_api_does():
    from sc_casadi.scenario import run_scenario

    sc = _scenario("flexure: strip\n      circle: {center: [0, -0.8], radius: 0.8}")
    out = run_scenario(sc)
    entry = out.results["analyses"][0]
    assert entry["converged"]
    c = entry["contacts"]["mandrel"]
    api = mandrel(3.0).contacts["mandrel"]
    assert c["regions"] == api["regions"] and c["force"] == pytest.approx(api["force"])
    # told in the model's own terms: its frames, not the pieces'; no station reactions
    assert {"strip", "pad"} <= set(entry["frames"]) and "strip~0" not in entry["frames"]
    assert not entry.get("reactions")


def test_a_strip_pressed_on_a_cylinder_touches_it_tangentially_at_one_section():
    # a cylinder below the middle of the strip: the strip curves less than it, so it
    # touches at one section, tangent, with a concentrated push (reference: solve_circle_touch)
    from sc_casadi.reference.mandrel import solve_circle_touch

    center, radius = (0.45, -0.38), 0.3
    ref = solve_circle_touch((0.0, -5.0), center, radius)
    res = solve_contact(BEAM, [Force("tip", (0.0, -5.0))],
                        {"cyl": StripContact("beam", Circle(center, radius))})
    entry = res.contacts["cyl"]
    assert res.converged and res.method == "split" and res.penetration <= 1e-12
    (region,) = entry["regions"]
    assert region["from_s"] == region["to_s"] == pytest.approx(ref.s, abs=1e-6)
    assert np.allclose(entry["force"], ref.contact_force, rtol=1e-6)
    tip = res.points["tip"]
    assert math.hypot(tip.x - ref.tip[0], tip.y - ref.tip[1]) < 1e-7


@pytest.mark.slow
def test_a_closing_sweep_follows_the_exact_separation_point_step_by_step():
    from sc_casadi.solve.contact import sweep_contact

    factors = [0.02, 0.3, 0.6, 1.0]  # F = 0.6 (no contact) to 30 EI/L^2
    cases = sweep_contact(BEAM, [Force("tip", (0.0, -30.0))],
                          {"mandrel": StripContact("beam", MANDREL)}, factors)
    for lam, res in zip(factors, cases):
        ref = solve_mandrel(30.0 * lam, 1.0, 1.0, R)
        assert res.converged, (lam, res.message)
        entry = res.contacts["mandrel"]
        if ref.s_star == 0.0:
            assert not entry["active"]
        else:
            assert separation(entry) == pytest.approx(ref.s_star, abs=1e-4)
        assert res.points["tip"].y == pytest.approx(ref.tip[1], abs=1e-8)


def test_scenario_contacts_of_a_link_and_of_two_surfaces_on_one_flexure_run():
    # the pad link against a stop below it, and a second body on the strip (clear of it):
    # the run reports each contact under its own name, as the Python API does
    from sc_casadi.scenario import parse_scenario, run_scenario

    text = SCENARIO.replace("CONTACT", "flexure: strip\n      circle: {center: [0, -0.8], "
                            "radius: 0.8}\n    - name: far\n      flexure: strip\n      circle: "
                            "{center: [0, 5.0], radius: 0.5}\n    - name: stop\n      "
                            "flexure: pad\n      half_plane: {through: [0, -0.55], normal: "
                            "[0, 1]}").replace("ANALYSIS", "equilibrium: {}")
    out = run_scenario(parse_scenario(text))
    entry = out.results["analyses"][0]
    assert entry["converged"], entry["message"]
    c = entry["contacts"]
    assert set(c) == {"mandrel", "far", "stop"}
    assert c["mandrel"]["active"] and not c["far"]["active"] and c["far"]["gap"] > 4.0
    assert c["stop"]["active"] and c["stop"]["forces"][0]["s"] == pytest.approx(0.1)
    pad_end = entry["frames"]["pad"]
    assert pad_end["y"] == pytest.approx(-0.55, abs=1e-9)


def test_contact_truncation_estimate_covers_a_flexure_out_of_contact_within_its_factor():
    # the coarse root flexure (n = 3) never touches; only the beam rests its tip on a stop.
    # The estimate refines every smooth flexure, so it measures the root's truncation: the
    # tip's position and angle estimates lie within ESTIMATE_FACTOR of the true error (a
    # solve with 11 and 12 terms), and the verdict's numbers include the angle and stress.
    from sc_casadi.analysis.defaults import ESTIMATE_FACTOR

    def chain(nr, nb):
        return Chain([Flexure("root", length=0.5, EI=1.0, n=nr),
                      Flexure("beam", length=1.0, EI=1.0, n=nb)], points={"tip": Point("beam")})

    stop = {"stop": StripContact("beam", HalfPlane((0.0, -0.25), (0.0, 1.0)))}
    loads = [Force("tip", (1.0, -3.0))]
    res = solve_contact(chain(3, 6), loads, stop, truncation=True)
    fine = solve_contact(chain(11, 12), loads, stop)
    assert res.converged and fine.converged and res.contacts["stop"]["active"]
    a, b = res.points["tip"], fine.points["tip"]
    est = contact_truncation(res)
    true_position = math.hypot(a.x - b.x, a.y - b.y) / 1.5
    true_angle = abs(a.angle - b.angle)
    assert true_position > 1e-9 and true_angle > 1e-9
    assert true_position / ESTIMATE_FACTOR <= est["max_position"] <= ESTIMATE_FACTOR * true_position
    assert true_angle / ESTIMATE_FACTOR <= est["max_angle"] <= ESTIMATE_FACTOR * true_angle
    assert est["max_stress"] > 0.0 and "every smooth-curvature flexure" in est["method"]
