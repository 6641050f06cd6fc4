"""Design and inverse statics (sc_casadi.analysis.design) against closed forms and brute force.

Each test is named after the claim it checks.
"""


import json
import math
import re
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Link,
    ModelError,
    Moment,
    Point,
    ScenarioError,
    Spring,
    Target,
    Variable,
    optimize_design,
    solve_equilibrium,
    solve_inverse,
)
from sc_casadi.analysis.design import STRESS_SAMPLES, with_design
from sc_casadi.analysis.design import driver as design_module  # where the rounds are read
from sc_casadi.cli.main import main as cli_main
from sc_casadi.model.constraints import Contact, HalfPlane
from sc_casadi.model.loads import Tendon, load_values
from sc_casadi.model.mechanism import Mechanism
from sc_casadi.model.parameters import parameter_names, with_parameters
from sc_casadi.model.stress import flexure_stress
from sc_casadi.reference.studies import cantilever, parallel_stage
from sc_casadi.scenario import parse_scenario, results_json, run_scenario
from sc_casadi.scenario.analyses import kind
from sc_casadi.scenario.outputs import write_outputs
from sc_casadi.scenario.results import validate_results
from sc_casadi.scenario.yamlio import edit_yaml
from sc_casadi.solve.formulation import problem_for
from sc_casadi.validation.paper import finger, finger_loads


def test_ei_for_a_target_small_load_tip_deflection_is_PL3_over_3delta():
    P, L, delta = 1e-5, 1.5, 2e-6
    res = optimize_design(cantilever(length=L), [Force("tip", (0.0, P))],
                          {"elements.beam.EI": (1e-3, 1e3)},
                          [Target.equal("points.tip.y", delta)])
    assert res.converged and res.verified and res.solved and res.status == "ok"
    assert res.values["elements.beam.EI"] == pytest.approx(P * L**3 / (3 * delta), rel=1e-8)
    report = res.target("points.tip.y")
    assert report.achieved[0] == pytest.approx(delta, rel=1e-10) and report.active
    assert res.resolved[0].points["tip"].y == pytest.approx(delta, rel=1e-8)
    summary = json.loads(json.dumps(res.as_dict()))
    assert summary["status"] == "ok" and summary["targets"][0]["quantity"] == "points.tip.y"
    assert summary["targets"][0]["case"] is None and summary["targets"][0]["value"] == delta
    assert len(res.history["objective"]) == res.iterations + 1


def test_thinnest_section_meets_the_stress_limit_with_the_stress_constraint_active():
    P, w, sigma = 2.0, 0.01, 4e8
    beam = Flexure.from_section("beam", length=0.04, E=2e11, width=w, thickness=1e-3, n=8)
    chain = Chain([beam], points={"tip": Point("beam")})
    res = optimize_design(chain, [Force("tip", (0.0, P))],
                          {"elements.beam.thickness": (5e-5, 2e-3)},
                          [Target.bound("flexures.beam.max_stress", upper=sigma)],
                          minimize="elements.beam.thickness")
    assert res.converged
    t = res.values["elements.beam.thickness"]
    x_tip = res.equilibria[0].points["tip"].x          # the root moment's lever, deflected
    assert 6 * P * x_tip / (w * t**2) == pytest.approx(sigma, rel=1e-6)
    report = res.targets[0]
    assert report.active and report.achieved[0] == pytest.approx(sigma, rel=1e-9)
    best = res.assembly.element("beam")
    assert best.c == pytest.approx(t / 2) and best.EI == pytest.approx(2e11 * w * t**3 / 12)
    exact = flexure_stress(best, res.resolved[0].q["beam"])
    assert exact.max_stress == pytest.approx(sigma, rel=1e-9) and exact.at_s == 0.0
    assert res.exchange_rounds == 0                        # the root is a fixed sample
    assert STRESS_SAMPLES == 33                            # the module docstring says so


def _distal_design(stress_limit):
    """The thinnest distal strip of the finger within ``stress_limit`` with the tension that
    turns the pad to 140 deg (the tutorial's design): its stress peaks inside the strip."""
    return optimize_design(finger(), finger_loads(True),
                           {"elements.distal.thickness": (3e-4, 2e-3),
                            "loads.0.tension": (0.0, 30.0)},
                           [Target.equal("points.pad.angle_deg", 140.0),
                            Target.bound("flexures.distal.max_stress", upper=stress_limit)],
                           minimize="elements.distal.thickness")


def test_an_interior_stress_peak_holds_the_bound_exactly_where_the_samples_alone_exceed_it(
        monkeypatch):
    sigma = 4e7
    res = _distal_design(sigma)
    assert res.converged and res.exchange_rounds >= 1
    distal = res.assembly.element("distal")
    exact = flexure_stress(distal, res.resolved[0].q["distal"])   # ends and d kappa/ds = 0
    xi = 2 * exact.at_s / distal.length - 1
    samples = np.linspace(-1.0, 1.0, STRESS_SAMPLES)
    assert -1 < xi < 1 and np.min(np.abs(samples - xi)) > 1e-2   # not an end, not a sample
    assert exact.max_stress == pytest.approx(sigma, rel=1e-9)
    report = res.target("flexures.distal.max_stress")
    assert report.active and report.achieved[0] == pytest.approx(exact.max_stress, rel=1e-9)
    # The same design with the samples alone (no exchange round): the peak between them is
    # over the bound -- what the exchanged section removes.
    monkeypatch.setattr(design_module, "EXCHANGE_ROUNDS", 0)
    sampled = _distal_design(sigma)
    peak = flexure_stress(sampled.assembly.element("distal"), sampled.resolved[0].q["distal"])
    assert sampled.exchange_rounds == 0 and peak.max_stress > sigma * (1 + 1e-5)
    assert not sampled.converged and "exceeds the bound" in sampled.message


def _at_design_n(chain, res):
    """``chain`` with each smooth flexure at the ``n`` the design ``res`` verified."""
    n = res.accuracy["n"]
    return chain.with_elements(lambda e: replace(e, n=n[e.name]) if e.name in n else e)


def test_tendon_tension_for_a_target_pad_angle_matches_bisection_on_the_plain_solver():
    route = finger_loads(False)[0].route
    goal = math.radians(140.0)
    res = solve_inverse(finger(), finger_loads(False), {"loads.0.tension": (0.0, 30.0)},
                        {"points.pad.angle_deg": math.degrees(goal)})
    assert res.converged and res.reachable and res.message == ""
    # The finger's n = 3 is not accurate here (its proximal peak curvature 7.9e-4 off, x2
    # above 1e-3), so the design is verified at n = 5: bisection on the plain solver at the
    # n it was verified at (at n = 3 bisection gives 7.2635316, 5.8e-7 above the n = 9
    # tension 7.26352737526; at n = 5 9e-11 above).
    assert res.accuracy["refinements"] >= 1
    chain = _at_design_n(finger(), res)

    def pad_angle(tension):
        return solve_equilibrium(chain, [Tendon(tension, route)]).points["pad"].angle

    lo, hi = 0.0, 10.0                       # 90 deg at rest, 160 deg at 10 N
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pad_angle(mid) < goal else (lo, mid)
    assert res.values["loads.0.tension"] == pytest.approx(0.5 * (lo + hi), rel=1e-8)
    assert res.loads[0][0].tension == res.values["loads.0.tension"]
    assert res.resolved[0].points["pad"].angle == pytest.approx(goal, abs=1e-9)


def test_flexure_length_for_a_target_stage_stiffness_is_the_cube_root_of_24EI_over_k():
    k, EI = 30.0, 1.0
    res = optimize_design(parallel_stage(EI=EI), [],
                          {("elements.lower.length", "elements.upper.length"): (0.3, 3.0)},
                          [Target.equal("stiffness.stage_mid.y", k)])
    assert res.converged
    L = res.values["elements.lower.length"]
    assert L == pytest.approx((24 * EI / k) ** (1 / 3), rel=1e-9)
    assert res.assembly.element("upper").length == L          # tied: one length
    assert res.target("stiffness.stage_mid.y").achieved[0] == pytest.approx(k, rel=1e-9)


def test_spring_stiffness_for_a_target_tip_stiffness_adds_to_the_beams_3EI_over_L3():
    beam = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
    mech = Mechanism({"cantilever": beam}, points={"anchor": Point("base", (1.0, -1.0))},
                     springs={"s": Spring("tip", "anchor", 5.0)})
    res = optimize_design(mech, [], {"springs.s.stiffness": (0.0, 100.0)},
                          [Target.equal("stiffness.tip.y", 10.0)])
    assert res.converged
    assert res.values["springs.s.stiffness"] == pytest.approx(10.0 - 3.0, rel=1e-9)
    assert res.assembly.springs["s"].stiffness == res.values["springs.s.stiffness"]


def test_link_length_for_a_target_tip_deflection_solves_the_linear_beam_quadratic():
    # A flexure (L, EI) then a rigid link a, a small force P at the link's end:
    # y = P / EI (L^3 / 3 + a L^2 + a^2 L); y = 1.08333 P gives a = 0.5 for L = EI = 1.
    P = 1e-5
    chain = Chain([Flexure("beam", 1.0, 1.0, n=3), Link("arm", 0.2)],
                  points={"tip": Point("arm")})
    res = optimize_design(chain, [Force("tip", (0.0, P))], {"elements.arm.length": (0.05, 2)},
                          [Target.equal("points.tip.y", P * (1 / 3 + 0.5 + 0.25))])
    assert res.converged
    assert res.values["elements.arm.length"] == pytest.approx(0.5, rel=1e-7)
    assert res.assembly.element("arm").length == res.values["elements.arm.length"]


def _finger_misfit(chain, loads, goal):
    pad = solve_equilibrium(chain, loads).points["pad"]
    return sum(((a - g) / abs(g)) ** 2 for a, g in zip((pad.x, pad.y, pad.angle), goal))


def test_two_variable_finger_design_is_no_worse_than_a_grid_search_and_near_its_best():
    # Fit the pad pose of another finger (a thicker distal flexure, 8 N): three targets,
    # two variables (the tension and the proximal EI), so the best fit misses.
    other = finger().with_elements(lambda e: Flexure.from_section(
        "distal", length=0.010, E=2.0e9, width=0.01, thickness=0.0009)
        if e.name == "distal" else e)
    route = finger_loads(False)[0].route
    pad = solve_equilibrium(other, [Tendon(8.0, route)]).points["pad"]
    goal = (pad.x, pad.y, pad.angle)
    # The same relative misfit in the results' units: the angle in degrees.
    targets = [Target.fit(f"points.pad.{a}", [g]) for a, g in
               zip(("x", "y", "angle_deg"), (pad.x, pad.y, math.degrees(pad.angle)))]
    res = optimize_design(finger(), finger_loads(False),
                          {"loads.0.tension": (4.0, 12.0), "elements.proximal.EI":
                           (5e-4, 2e-3)}, targets)
    assert res.converged
    tensions, stiffnesses = np.linspace(4.0, 12.0, 9), np.linspace(5e-4, 2e-3, 9)
    grid = np.array([[_finger_misfit(with_parameters(finger(), _with_ei(ei)),
                                     [Tendon(t, route)], goal) for ei in stiffnesses]
                     for t in tensions])
    # The objective is that misfit (each target relative to its goal, one case).
    assert res.objective == pytest.approx(_finger_misfit(res.assembly, res.loads[0], goal),
                                          rel=1e-6)
    assert res.objective <= grid.min() * (1 + 1e-9)
    assert res.objective > 0                                    # the targets cannot all be met
    i, j = np.unravel_index(np.argmin(grid), grid.shape)
    assert abs(res.values["loads.0.tension"] - tensions[i]) <= tensions[1] - tensions[0]
    assert abs(res.values["elements.proximal.EI"] - stiffnesses[j]) <= (
        stiffnesses[1] - stiffnesses[0])


def _with_ei(ei):
    p = finger().parameters()
    p[parameter_names(finger()).index("elements.proximal.EI")] = ei
    return p


def test_target_multiplier_is_the_derivative_of_the_optimum_against_finite_differences():
    P, L, delta = 1e-5, 1.0, 2e-6

    def best_ei(d):
        res = optimize_design(cantilever(length=L), [Force("tip", (0.0, P))],
                              {"elements.beam.EI": (1e-3, 1e3)},
                              [Target.equal("points.tip.y", d)], minimize="elements.beam.EI")
        return res

    res = best_ei(delta)
    h = 1e-4 * delta
    fd = (best_ei(delta + h).objective - best_ei(delta - h).objective) / (2 * h)
    mult = res.targets[0].multiplier[0]
    assert mult == pytest.approx(fd, rel=1e-6)
    assert mult == pytest.approx(-P * L**3 / (3 * delta**2), rel=1e-6)


def test_stress_bound_multiplier_is_the_derivative_of_the_thinnest_section():
    def thinnest(sigma):
        beam = Flexure.from_section("beam", length=0.04, E=2e11, width=0.01,
                                    thickness=1e-3, n=6)
        return optimize_design(Chain([beam], points={"tip": Point("beam")}),
                               [Force("tip", (0.0, 1.0))],
                               {"elements.beam.thickness": (5e-5, 2e-3)},
                               [Target.bound("flexures.beam.max_stress", upper=sigma)],
                               minimize="elements.beam.thickness")

    sigma, h = 3e8, 3e4
    fd = (thinnest(sigma + h).objective - thinnest(sigma - h).objective) / (2 * h)
    assert thinnest(sigma).targets[0].multiplier[0] == pytest.approx(fd, rel=1e-5)


def test_full_space_derivatives_match_finite_differences():
    res = optimize_design(finger(), finger_loads(True),
                          {"loads.0.tension": (1.0, 20.0), "elements.distal.thickness":
                           (4e-4, 2e-3), "points.t1.at_y": (0.002, 0.008)},
                          [Target.equal("points.pad.angle_deg", math.degrees(2.5)),
                           Target.bound("flexures.distal.max_stress", upper=1e8),
                           Target.bound("compliance.tip.y", upper=0.05)],
                          minimize=[("elements.distal.thickness", 1.0), ("energy", 1.0)])
    assert res.converged
    nlp, x, pv = res.problem.nlp, res.nlp_point["x"], res.nlp_point["p"]
    exact = ca.Function("derivatives", [nlp["x"], nlp["p"]],
                        [ca.jacobian(nlp["g"], nlp["x"]), ca.gradient(nlp["f"], nlp["x"])])
    jac, grad = (np.array(a, dtype=float) for a in exact(x, pv))
    fun = res.problem.functions
    rng = np.random.default_rng(1)
    for i in rng.choice(x.size, size=min(12, x.size), replace=False):
        h = 1e-6 * max(1.0, abs(x[i]))
        up, down = x.copy(), x.copy()
        up[i] += h
        down[i] -= h
        (fu, gu), (fd, gd) = fun(up, pv), fun(down, pv)
        dg = (np.array(gu) - np.array(gd)).ravel() / (2 * h)
        df = float(fu - fd) / (2 * h)
        assert np.allclose(dg, jac[:, i], rtol=1e-5, atol=1e-6 * max(1.0, np.abs(jac).max()))
        assert df == pytest.approx(grad[i], rel=1e-5, abs=1e-8)


def test_force_deflection_curve_fit_over_load_cases_recovers_the_stiffness():
    forces = (0.2, 0.5, 1.0)                              # large deflection: not linear
    truth = cantilever(EI=2.0)
    curve = [solve_equilibrium(truth, [Force("tip", (0.0, f))]).points["tip"].y
             for f in forces]
    res = optimize_design(cantilever(EI=1.0), variables={"elements.beam.EI": (0.1, 10.0)},
                          targets=[Target.fit("points.tip.y", curve)],
                          cases=[[Force("tip", (0.0, f))] for f in forces])
    assert res.converged and len(res.equilibria) == len(res.resolved) == 3
    assert res.values["elements.beam.EI"] == pytest.approx(2.0, rel=1e-8)
    assert res.objective == pytest.approx(0.0, abs=1e-14)
    assert res.targets[0].achieved == pytest.approx(curve, rel=1e-8)


def test_the_full_space_jacobian_grows_linearly_with_the_load_cases():
    def nonzeros(ncases):
        forces = np.linspace(0.2, 1.0, ncases)
        res = optimize_design(cantilever(n=6), variables={"elements.beam.EI": (0.1, 10.0)},
                              targets=[Target.fit("points.tip.y", 0.1 * forces)],
                              cases=[[Force("tip", (0.0, f))] for f in forces])
        nlp = res.problem.nlp
        lam = ca.SX.sym("lam", nlp["g"].numel())
        lagrangian = nlp["f"] + ca.dot(lam, nlp["g"])
        hess = ca.hessian(lagrangian, nlp["x"])[0]
        return ca.jacobian(nlp["g"], nlp["x"]).nnz(), hess.nnz(), int(hess[0, 0].nnz())

    (j1, h1, dd), (j4, h4, _) = nonzeros(1), nonzeros(4)
    assert j4 == 4 * j1           # each case's block and its column of the shared variable
    assert h4 == 4 * (h1 - dd) + dd   # block arrow: no case couples to another


def test_inverse_statics_takes_the_least_effort_when_the_loads_are_redundant():
    # A tip force and a tip moment, both free, one target: linear beam theory
    # y = a fy + b M, a = L^3/3EI, b = L^2/2EI. The least effort (fy/2)^2 + M^2 (each load
    # over its largest bound) subject to it: fy = 4 a y / (4 a^2 + b^2), M = b y / (...).
    y, a, b = 1e-5, 1 / 3, 1 / 2
    res = solve_inverse(cantilever(), [Force("tip", (0.0, 0.0)), Moment("beam", 0.0)],
                        {"loads.0.fy": (-2.0, 2.0), "loads.1.value": (-1.0, 1.0)},
                        {"points.tip.y": y})
    assert res.converged and res.reachable
    assert res.values["loads.0.fy"] == pytest.approx(4 * a * y / (4 * a * a + b * b), rel=1e-6)
    assert res.values["loads.1.value"] == pytest.approx(b * y / (4 * a * a + b * b), rel=1e-6)


def test_unreachable_target_is_reported_with_the_closest_reachable_pose():
    res = solve_inverse(cantilever(), [Force("tip", (0.0, 0.1))], {"loads.0.fy": (0.0, 1.0)},
                        {"points.tip.y": 0.9})
    assert not res.reachable
    assert "points.tip.y = 0.9 missed by" in res.message and "cannot all be met" in res.message
    assert res.values["loads.0.fy"] == pytest.approx(1.0, abs=1e-9)   # at its bound
    closest = solve_equilibrium(cantilever(), [Force("tip", (0.0, 1.0))]).points["tip"].y
    assert res.targets[0].achieved[0] == pytest.approx(closest, rel=1e-8)
    # the closest pose is an equilibrium, but a missed target is not a verified design
    assert res.resolved[0].converged and not res.verified and not res.converged


def test_contradictory_targets_without_an_objective_meet_in_the_least_squares_compromise():
    # Two goals a and b for the one tip height: least squares of the relative misses,
    # ((y - a)/a)^2 + ((y - b)/b)^2, is least at y = (1/a + 1/b) / (1/a^2 + 1/b^2).
    a, b = 0.10, 0.15
    y = (1 / a + 1 / b) / (1 / a**2 + 1 / b**2)
    res = optimize_design(cantilever(), [Force("tip", (0.0, 0.3))],
                          {"elements.beam.EI": (0.1, 10.0)},
                          [Target.equal("points.tip.y", a),
                           Target.equal("points.tip.y", b, label="again")])
    # a compromise misses both targets: solved, not reachable, not verified
    assert res.solved and not res.verified and not res.converged and not res.reachable
    first, second = res.targets
    assert (first.kind, first.goal, second.name, second.goal) == ("equal", a, "again", b)
    assert first.achieved[0] == pytest.approx(y, rel=1e-9)
    assert res.resolved[0].points["tip"].y == pytest.approx(y, rel=1e-9)
    assert first.miss == pytest.approx(y - a, rel=1e-8) and not first.active
    assert second.miss == pytest.approx(b - y, rel=1e-8)
    assert "cannot all be met" in res.message
    assert f"points.tip.y = 0.1 missed by {y - a:.3g}" in res.message
    assert f"again = 0.15 missed by {b - y:.3g}" in res.message


def test_required_stability_margin_caps_a_column_load_at_its_closed_form():
    # n = 1: the tip angle q, V = EI q^2 / 2L + P L (1 - q^2 / 6) + ..., so
    # K = EI/L - P L / 3 and the margin K / (EI/L) = 1 - P L^2 / (3 EI) >= 0.5: P <= 1.5.
    res = optimize_design(cantilever(n=1), [Force("tip", (-0.1, 0.0))],
                          {"loads.0.fx": (-5.0, 0.0)}, [], minimize="loads.0.fx",
                          stability_margin=0.5)
    assert res.converged and res.verified
    assert res.values["loads.0.fx"] == pytest.approx(-1.5, rel=1e-9)


def _margin(chain, loads):
    eq = solve_equilibrium(chain, loads)
    return problem_for(chain, loads).verify(eq.q_vector, chain.parameters(),
                                            load_values(loads), chain.stiffness_scale()).margin


def test_required_stability_margin_matches_bisection_on_the_plain_solvers_margin():
    chain = cantilever(n=3)
    res = optimize_design(chain, [Force("tip", (-0.1, 0.0))], {"loads.0.fx": (-5.0, 0.0)},
                          [], minimize="loads.0.fx", stability_margin=0.5)
    assert res.converged
    lo, hi = -2.4, 0.0          # straight column: margin near 0 below Euler's load, 1 at 0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _margin(chain, [Force("tip", (mid, 0.0))]) >= 0.5 else (mid, hi)
    assert res.values["loads.0.fx"] == pytest.approx(hi, rel=1e-7)


def test_stability_margin_of_a_constrained_mechanism_is_checked_at_verification():
    # Closures: the margin is not a constraint of the NLP but is checked at the optimum.
    # The stage moves by F / (12 EI_lower / L^3 + 12 EI_upper / L^3): 1e-3 at EI_lower = 1.5.
    kw = {"variables": {"elements.lower.EI": (0.5, 2.0)},
          "targets": [Target.equal("points.stage_mid.y", 0.15 + 1e-3)]}
    loads = [Force("stage_mid", (0.0, 0.03))]
    ok = optimize_design(parallel_stage(), loads, stability_margin=1e-3, **kw)
    assert ok.verified and ok.values["elements.lower.EI"] == pytest.approx(1.5, rel=1e-5)
    strict = optimize_design(parallel_stage(), loads, stability_margin=0.999, **kw)
    assert strict.solved and not strict.verified and strict.status == "failed"
    assert "stability margin" in strict.message


def test_an_optimum_on_a_branch_loading_does_not_reach_is_not_verified_and_names_the_case():
    # A post-buckled column (2.4 x Euler's load): the optimiser keeps case 0 on the upper
    # branch while pushing its lateral force down to -0.5; loaded from rest with that force
    # the column buckles the other way. Case 1 (below Euler's load) has one equilibrium.
    cases = [[Force("tip", (-6.0, 0.01))], [Force("tip", (-1.0, 0.01))]]
    res = optimize_design(cantilever(n=4), variables={"cases.0.loads.0.fy": (-0.5, 0.5)},
                          targets=[Target.bound("points.tip.y", lower=0.7, case=0)],
                          minimize="cases.0.loads.0.fy", cases=cases)
    assert res.solved and res.equilibria[0].converged and res.equilibria[0].stable
    assert res.values["cases.0.loads.0.fy"] == pytest.approx(-0.5)
    assert not res.verified and not res.converged and res.status == "failed"
    assert "case 0: loading from rest at the optimum reaches another branch" in res.message
    assert "case 1" not in res.message
    assert res.resolved[0].points["tip"].y < 0 < res.equilibria[0].points["tip"].y
    assert res.loads[1][0].value == (-1.0, 0.01)


def test_with_parameters_is_the_inverse_of_parameters():
    for assembly in (finger(), parallel_stage()):
        p = assembly.parameters() * 1.01
        rebuilt = with_parameters(assembly, p)
        assert np.allclose(rebuilt.parameters(), p)
        assert rebuilt.structure() == assembly.structure()
        assert len(parameter_names(assembly)) == p.size


def test_invalid_designs_raise_model_errors_that_name_the_fix():
    with pytest.raises(ModelError, match="elements.beam.E'"):
        optimize_design(cantilever(), [], {"elements.beam.E": (1, 2)}, [])
    with pytest.raises(ModelError, match="a stress is a bound"):
        Target.equal("flexures.beam.max_stress", 1e8)
    for old, new in (("stress.beam", "flexures.beam.max_stress"),
                     ("points.tip.angle", "points.tip.angle_deg"),
                     ("compliance.tip.yy", "compliance.tip.y")):
        with pytest.raises(ModelError, match=f"write {new}"):
            optimize_design(cantilever(), [], {"elements.beam.EI": (0.5, 2.0)},
                            [Target.equal(old, 0.1)])
    with pytest.raises(ModelError, match="section variable"):
        optimize_design(cantilever(), [], {"elements.beam.thickness": (1e-4, 1e-3)}, [])
    with pytest.raises(ModelError, match="outside its bounds"):
        optimize_design(cantilever(), [], [Variable("elements.beam.EI", 2.0, 3.0)], [])
    with pytest.raises(ModelError, match="unknown quantity"):
        optimize_design(cantilever(), [], {"elements.beam.EI": (0.5, 2.0)},
                        [Target.equal("tip.y", 0.1)])
    contact = Mechanism({"arm": cantilever()},
                        constraints={"floor": Contact("tip", HalfPlane((0.0, -0.5), (0, 1)))})
    with pytest.raises(ModelError, match="contacts"):
        optimize_design(contact, [], {"elements.beam.EI": (0.5, 2.0)}, [])
    with pytest.raises(ModelError, match="set the same number"):
        beam = Flexure.from_section("beam", length=0.05, E=2e11, width=0.01, thickness=1e-3)
        optimize_design(Chain([beam], points={"tip": Point("beam")}), [],
                        {"elements.beam.thickness": (1e-4, 2e-3),
                         "elements.beam.EI": (1e-3, 1.0)}, [])


DESIGN_SCENARIO = """name: thinnest-strip
model:
  chain:
    - flexure: {name: beam, length: 0.04, E: 2.0e+11, width: 0.01, thickness: 0.001, n: 8}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [0.0, 2.0]}
analyses:
  - design:
      variables:
        model.chain[0].flexure.thickness: {min: 5.0e-05, max: 0.002}
      targets:
        - {quantity: flexures.beam.max_stress, max: 4.0e+08}
      minimize: model.chain[0].flexure.thickness
"""


def test_a_design_analysis_in_a_scenario_gives_the_api_optimum_and_valid_results():
    run = run_scenario(parse_scenario(DESIGN_SCENARIO))
    data = json.loads(results_json(run.results))
    validate_results(data)
    (entry,) = data["analyses"]
    beam = Flexure.from_section("beam", length=0.04, E=2e11, width=0.01, thickness=1e-3, n=8)
    api = optimize_design(Chain([beam], points={"tip": Point("beam")}),
                          [Force("tip", (0.0, 2.0))], {"elements.beam.thickness": (5e-5, 2e-3)},
                          [Target.bound("flexures.beam.max_stress", upper=4e8)],
                          minimize="elements.beam.thickness")
    assert entry["converged"] and entry["verified"] and entry["targets"][0]["active"]
    assert entry["variables"]["model.chain[0].flexure.thickness"] == pytest.approx(
        api.values["elements.beam.thickness"], rel=1e-12)
    lines = kind("design").summary_lines(entry, "m", "N")
    assert lines[0].startswith("design: converged") and "verified" in lines[0]
    assert any("model.chain[0].flexure.thickness" in line for line in lines)


def test_a_yaml_design_with_contradictory_value_targets_reports_each_miss():
    text = DESIGN_SCENARIO.replace(
        "        - {quantity: flexures.beam.max_stress, max: 4.0e+08}\n"
        "      minimize: model.chain[0].flexure.thickness\n",
        "        - {quantity: points.tip.y, value: 0.010}\n"
        "        - {quantity: points.tip.y, value: 0.015}\n")
    data = json.loads(results_json(run_scenario(parse_scenario(text)).results))
    validate_results(data)
    (entry,) = data["analyses"]
    a, b = 0.010, 0.015
    y = (1 / a + 1 / b) / (1 / a**2 + 1 / b**2)
    assert entry["solved"] and not entry["converged"] and not entry["verified"]
    assert not entry["reachable"]
    first, second = entry["targets"]
    assert (first["kind"], first["value"], second["value"]) == ("equal", a, b)
    assert first["achieved"][0] == pytest.approx(y, rel=1e-9)
    assert first["miss"] == pytest.approx(y - a, rel=1e-8)
    assert second["miss"] == pytest.approx(b - y, rel=1e-8)
    assert entry["cases"][0]["points"]["tip"]["y"] == pytest.approx(y, rel=1e-9)
    assert "cannot all be met" in entry["message"] and "missed by" in entry["message"]
    lines = kind("design").summary_lines(entry, "m", "N")
    assert any("note: the targets cannot all be met" in line for line in lines)


def test_a_design_target_with_both_value_and_bounds_fails_its_analysis_with_the_fix():
    text = DESIGN_SCENARIO.replace("{quantity: flexures.beam.max_stress, max: 4.0e+08}",
                                   "{quantity: points.tip.y, value: 0.001, max: 0.002}")
    (entry,) = run_scenario(parse_scenario(text)).results["analyses"]
    assert not entry["converged"] and "give value, or min and/or max" in entry["message"]
    assert "analyses[0].design.targets[0]" in entry["message"] and ":14:" in entry["message"]


# -- load factors as cases, callables, the YAML kind's cases, fits and output ---------------

def test_load_factor_cases_scale_a_load_value_variable_and_recover_the_curve_force():
    # The curve of a tip force 1.0 at factors 0.2, 0.5, 1 (large deflection); the variable is
    # the force at factor 1, each case taking its factor times it.
    factors = (0.2, 0.5, 1.0)
    curve = [solve_equilibrium(cantilever(), [Force("tip", (0.0, f))]).points["tip"].y
             for f in factors]
    res = optimize_design(cantilever(), [Force("tip", (0.0, 0.4))],
                          {"loads.0.fy": (0.0, 5.0)}, [Target.fit("points.tip.y", curve)],
                          cases=factors)
    assert res.converged and res.load_factors == factors
    assert res.values["loads.0.fy"] == pytest.approx(1.0, rel=1e-8)
    assert [ld[0].value[1] for ld in res.loads] == pytest.approx(list(factors), rel=1e-8)
    assert res.targets[0].achieved == pytest.approx(curve, rel=1e-8)
    assert res.start_values["loads.0.fy"] == 0.4 and len(res.initial) == 3
    with pytest.raises(ModelError, match="not a mix"):
        optimize_design(cantilever(), [], {"elements.beam.EI": (0.1, 10.0)},
                        cases=[0.5, [Force("tip", (0.0, 1.0))]])


def test_a_callable_target_gives_the_linear_beam_EI_as_the_named_quantity_does():
    P, L, delta = 1e-5, 1.5, 2e-6
    model = cantilever(length=L).model()
    tip_y = ca.Function("tip_y", [model.q, model.p], [model.points["tip"][1]])
    res = optimize_design(cantilever(length=L), [Force("tip", (0.0, P))],
                          {"elements.beam.EI": (1e-3, 1e3)},
                          [Target.equal(lambda q, p, v: tip_y(q, p), delta)])
    assert res.converged
    assert res.values["elements.beam.EI"] == pytest.approx(P * L**3 / (3 * delta), rel=1e-8)


def test_with_design_rebuilds_the_optimum_from_its_values():
    beam = Flexure.from_section("beam", length=0.04, E=2e11, width=0.01, thickness=1e-3, n=8)
    chain = Chain([beam], points={"tip": Point("beam")})
    res = optimize_design(chain, [Force("tip", (0.0, 2.0))],
                          {"elements.beam.thickness": (5e-5, 2e-3), "loads.0.fy": (1.0, 3.0)},
                          [Target.bound("flexures.beam.max_stress", upper=4e8)],
                          minimize=[("elements.beam.thickness", 1.0), ("loads.0.fy", -1e-3)])
    again, loads = with_design(chain, [Force("tip", (0.0, 2.0))], res.values)
    assert np.allclose(again.parameters(), res.assembly.parameters(), rtol=1e-14)
    assert again.element("beam").c == pytest.approx(res.assembly.element("beam").c, rel=1e-14)
    assert load_values(loads) == pytest.approx(load_values(res.loads[0]), rel=1e-14)


CURVE_SCENARIO = """name: curve-fit
# a comment kept in the optimised file
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 6}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [0.0, 1.0]}
analyses:
  - design:
      variables:
        model.chain[0].flexure.EI: {min: 0.1, max: 10.0}
      cases: [0.2, 0.5, 1.0]
      targets:
        - {quantity: points.tip.y, fit: FIT}
        - {quantity: points.tip.angle_deg, max: 60.0, case: 2}
"""


def test_a_yaml_design_over_load_factors_fits_the_force_deflection_curve_of_the_api():
    factors = (0.2, 0.5, 1.0)
    truth = cantilever(EI=2.0, n=6)
    curve = [solve_equilibrium(truth, [Force("tip", (0.0, f))]).points["tip"].y
             for f in factors]
    sc = parse_scenario(CURVE_SCENARIO.replace("FIT", json.dumps(curve)))
    run = run_scenario(sc)
    data = json.loads(results_json(run.results))
    validate_results(data)
    (entry,) = data["analyses"]
    assert entry["converged"] and entry["load_factors"] == list(factors)
    assert entry["variables"]["model.chain[0].flexure.EI"] == pytest.approx(2.0, rel=1e-8)
    assert [c["load_factor"] for c in entry["cases"]] == list(factors)
    assert [c["points"]["tip"]["y"] for c in entry["cases"]] == pytest.approx(curve, rel=1e-8)
    fit, bound = entry["targets"]                      # in file order
    assert fit["kind"] == "fit" and fit["fit"] == pytest.approx(curve)
    assert bound["quantity"] == "points.tip.angle_deg" and bound["case"] == 2
    assert bound["cases"] == [2] and bound["max"] == 60.0 and bound["min"] is None
    lines = kind("design").summary_lines(entry, "m", "N")
    assert any("model.chain[0].flexure.EI" in ln and "1" in ln and "2" in ln for ln in lines)
    assert any("fit" in ln for ln in lines) and any("<= 60" in ln for ln in lines)


def test_the_optimised_scenario_keeps_the_file_and_reruns_to_the_optimum(tmp_path):
    sc = parse_scenario(CURVE_SCENARIO.replace("FIT", "[0.05, 0.12, 0.22]"))
    results = run_scenario(sc).results
    assert write_outputs(sc, results, tmp_path) == ["01-design.yaml"]
    (entry,) = results["analyses"]
    text = (tmp_path / entry["scenario_out"]).read_text()
    head, rest = text.split("\nname:")[1].split("\n", 1)
    assert "# a comment kept in the optimised file" in text and "design" not in rest
    # Its own name, so that its run writes its own folder, not its parent's.
    assert head.split("#")[0].strip() == f"{sc.name}-01-design"
    optimised = parse_scenario(text)
    assert optimised.name == f"{sc.name}-01-design"
    again = run_scenario(optimised).results["analyses"]
    assert [a["load_factor"] for a in again] == [0.2, 0.5, 1.0]
    for a, c in zip(again, entry["cases"]):
        assert a["points"]["tip"]["y"] == pytest.approx(c["points"]["tip"]["y"], abs=1e-12)


def _design_message(text):
    """The message of the (failed) design analysis of scenario ``text``."""
    (entry,) = run_scenario(parse_scenario(text)).results["analyses"]
    assert not entry["converged"]
    return entry["message"]


def test_a_design_variable_that_is_no_key_path_of_the_file_names_the_nearest_ones():
    typo = _design_message(DESIGN_SCENARIO.replace("model.chain[0].flexure.thickness: {",
                                                   "model.chain[0].flexure.thicknes: {"))
    assert "analyses[0].design.variables.model.chain[0].flexure.thicknes" in typo
    assert ":12:" in typo and "did you mean 'thickness'?" in typo
    assert "the nearest variables: model.chain[0].flexure.thickness" in typo
    old = _design_message(DESIGN_SCENARIO.replace("model.chain[0].flexure.thickness: {",
                                                  "elements.beam.thickness: {"))
    assert "write its key path in this scenario, model.chain[0].flexure.thickness" in old
    fixed = _design_message(DESIGN_SCENARIO.replace("model.chain[0].flexure.thickness: {",
                                                    "model.chain[0].flexure.n: {"))
    assert "not a number of the model or the loads that a design can vary" in fixed
    assert "the nearest variables: model.chain[0].flexure." in fixed
    missing = _design_message(DESIGN_SCENARIO.replace("model.chain[0].flexure.thickness: {",
                                                      "model.chain[3].flexure.thickness: {"))
    assert "model.chain has 1 item, so there is no model.chain[3]" in missing


def test_validate_names_a_design_variable_that_is_no_key_path_and_an_unknown_quantity(
        tmp_path, capsys):
    # sc-casadi validate catches them (exit 2) with the file, line, key path and fix, the
    # messages the analysis fails with when run; the file as written is valid.
    for name, text, line, path, fix in (
            ("variable.yaml", DESIGN_SCENARIO.replace("model.chain[0].flexure.thickness: {",
                                                      "model.chain[0].flexure.thicknes: {"),
             12, "analyses[0].design.variables.model.chain[0].flexure.thicknes",
             "the nearest variables: model.chain[0].flexure.thickness"),
            ("quantity.yaml", DESIGN_SCENARIO.replace("{quantity: flexures.beam.max_stress,",
                                                      "{quantity: tip.y,"),
             14, "analyses[0].design.targets[0].quantity",
             "unknown quantity 'tip.y'; use points.N.x|y|angle_deg")):
        file = tmp_path / name
        file.write_text(text)
        assert cli_main(["validate", str(file)]) == 2
        err = capsys.readouterr().err
        assert f"{file}:{line}: {path}" in err and fix in err
        assert err.splitlines()[0] == "error: " + _design_message(text).replace(
            "<scenario>", str(file))
    good = tmp_path / "good.yaml"
    good.write_text(DESIGN_SCENARIO)
    assert cli_main(["validate", str(good)]) == 0


def test_the_old_spellings_of_a_design_say_what_to_write():
    for old, new in (("{min: 5.0e-05, max: 0.002}", "{lower: 5.0e-05, max: 0.002}"),
                     ("{quantity: flexures.beam.max_stress, max: 4.0e+08}",
                      "{quantity: flexures.beam.max_stress, upper: 4.0e+08}"),
                     ("{quantity: flexures.beam.max_stress, max: 4.0e+08}",
                      "{quantity: points.tip.y, equal: 0.001}")):
        with pytest.raises(ScenarioError) as err:
            parse_scenario(DESIGN_SCENARIO.replace(old, new))
        word = {"lower": "min", "upper": "max", "equal": "value"}[
            next(w for w in ("lower", "upper", "equal") if w in new)]
        assert f"write {word}: instead" in str(err.value) and err.value.line in (12, 14)
    stress = _design_message(DESIGN_SCENARIO.replace("flexures.beam.max_stress",
                                                     "stress.beam"))
    assert "targets[0].quantity" in stress and "write flexures.beam.max_stress" in stress
    value = _design_message(DESIGN_SCENARIO.replace("flexures.beam.max_stress, max:",
                                                    "flexures.beam.max_stress, value:"))
    assert "a stress is a bound" in value and "max:" in value


INTERFACE = Path(__file__).parent / "data" / "interface.md"
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_the_interface_design_snippet_runs_as_written_on_the_finger(tmp_path):
    # interface.md's Design block, verbatim, under the shipped designed finger's model and
    # loads (a proximal flexure by its section, a tendon). Minimising the proximal thickness
    # drives it to its bound (the stress bound stays inactive there), and the tension is the
    # one that turns the pad to 120 deg at that thickness: bisection on the plain solver.
    snippet = re.search(r"### Design\n```yaml\n(.*?)```", INTERFACE.read_text(), re.S).group(1)
    finger = (SCENARIOS / "designed-finger.yaml").read_text()
    text = ("name: interface-design\n" + finger[finger.index("model:"):
                                                 finger.index("analyses:")] + snippet)
    sc = parse_scenario(text)
    results = run_scenario(sc).results
    assert write_outputs(sc, results, tmp_path) == ["01-design.yaml"]
    data = json.loads(results_json(results))
    validate_results(data)
    (entry,) = data["analyses"]
    assert {"type", "converged", "verified", "variables", "targets", "objective", "cases",
            "scenario_out", "message"} <= set(entry)
    assert entry["type"] == "design" and entry["converged"] and entry["verified"]
    assert entry["message"] == ""
    thickness, tension = (entry["variables"][k] for k in (
        "model.chain[0].flexure.thickness", "loads[0].tendon.tension"))
    assert len(entry["variables"]) == 2 and thickness == pytest.approx(1.0e-4, rel=1e-9)
    assert entry["objective"] == pytest.approx(thickness, rel=1e-12)
    angle, stress = entry["targets"]
    assert (angle["quantity"], angle["case"], angle["value"]) == ("points.pad.angle_deg",
                                                                  None, 120.0)
    assert angle["achieved"] == pytest.approx([120.0], abs=1e-9)
    assert stress["quantity"] == "flexures.proximal.max_stress" and stress["max"] == 1.0e8
    assert stress["achieved"][0] < 1.0e8 and not stress["active"]
    (case,) = entry["cases"]
    assert case["points"]["pad"]["angle_deg"] == pytest.approx(120.0, abs=1e-9)
    # The file's n = 3 is not accurate at the optimum (the case's estimate), so the design
    # is verified at the n it reports (5): bisection at that n (at n = 3 bisection gives
    # 0.012566197, 1.2e-6 above the n = 9 tension 0.0125661823505; at n = 5 2.4e-10 above).
    n = entry["accuracy"]["n"]
    assert entry["accuracy"]["within_tolerance"] and entry["accuracy"]["refinements"] >= 1
    thin = sc.chain.with_elements(lambda e: Flexure.from_section(
        e.name, length=e.length, E=e.E, width=0.01, thickness=1.0e-4, n=n[e.name])
        if e.name == "proximal" else replace(e, n=n[e.name]) if e.name in n else e)
    route = sc.loads[0].route

    def pad_angle(tension):
        solved = solve_equilibrium(thin, [Tendon(tension, route)])
        assert solved.converged  # (from about 0.1 N the 0.1 mm strip curls past 228 deg)
        return solved.points["pad"].angle_deg

    lo, hi = 0.0, 0.05
    assert pad_angle(lo) < 120.0 < pad_angle(hi)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pad_angle(mid) < 120.0 else (lo, mid)
    assert tension == pytest.approx(0.5 * (lo + hi), rel=1e-7)
    # The optimised scenario runs as is: the pad at 120 deg; the design's last comment
    # went with it.
    optimised = (tmp_path / entry["scenario_out"]).read_text()
    assert "  - equilibrium: {}\n" in optimised and "minimise" not in optimised
    again = run_scenario(parse_scenario(optimised))
    (eq,) = again.results["analyses"]
    assert eq["points"]["pad"]["angle_deg"] == pytest.approx(120.0, abs=1e-9)


def test_edit_yaml_changes_the_values_and_keeps_every_other_character():
    text = ("# head\nmodel:\n  base: {x: 0.0}   # keep\n  chain:\n    - flexure: {EI: 1.0}\n"
            "analyses:\n  - design:\n      variables: {a: 1}\n  - stiffness: {}\n")
    out = edit_yaml(text, sets=[(("model", "base", "x"), 0.25), (("model", "base", "y"), 1.5),
                                (("model", "chain", 0, "flexure", "EI"), 2.0)],
                    items=[(("analyses", 0), [{"equilibrium": {}},
                                              {"equilibrium": {"load_factor": 0.5}}])])
    assert out == ("# head\nmodel:\n  base: {x: 0.25, y: 1.5}   # keep\n  chain:\n"
                   "    - flexure: {EI: 2.0}\nanalyses:\n  - equilibrium: {}\n"
                   "  - equilibrium: {load_factor: 0.5}\n  - stiffness: {}\n")
    with pytest.raises(ValueError, match=r"model.chain\[3\]"):
        edit_yaml(text, sets=[(("model", "chain", 3, "flexure"), 1.0)])


def test_a_replaced_list_item_takes_the_comment_of_its_last_line_with_it():
    # interface.md's design block ends on `minimize: ...  # optional: ...`: that comment
    # speaks of the design, not of the equilibrium that replaces it.
    text = ("analyses:\n  - design:\n      variables: {a: 1}\n"
            "      minimize: a  # optional: a quantity to minimise\n"
            "  - stiffness: {}   # kept\n")
    out = edit_yaml(text, items=[(("analyses", 0), [{"equilibrium": {}}])])
    assert out == "analyses:\n  - equilibrium: {}\n  - stiffness: {}   # kept\n"
    one = edit_yaml("analyses:\n  - design: {a: 1}  # the design\n",
                    items=[(("analyses", 0), [{"equilibrium": {}}])])
    assert one == "analyses:\n  - equilibrium: {}\n"


def test_the_design_figures_draw_both_shapes_and_the_iterations():
    sc = parse_scenario(CURVE_SCENARIO.replace("FIT", "[0.05, 0.12, 0.22]"))
    (entry,) = run_scenario(sc).results["analyses"]
    shapes, history = [make() for make in kind("design").plots(sc, entry, "t")]
    # undeformed + per case: start and optimum (one flexure each)
    assert len(shapes.axes[0].lines) >= 1 + 2 * 3
    top, bottom = history.axes
    assert len(top.lines[0].get_xdata()) == len(entry["history"]["objective"])
    assert bottom.get_yscale() == "log"


# -- the file's key paths in the Python API (issue 26, one vocabulary) -------------------------

def _two_flexure_finger():
    from sc_casadi import Link, Tendon

    prox = Flexure.from_section("proximal", 0.012, 2e9, 0.01, 8.5e-4)
    dist = Flexure.from_section("distal", 0.010, 2e9, 0.01, 8.5e-4)
    chain = Chain([prox, Link("proximal_link", 0.045), dist, Link("distal_link", 0.03)],
                  points={"pad": Point("distal_link"), "t0": Point("base", (-0.005, 0.005)),
                          "t1": Point("proximal", (0.0, 0.005)),
                          "t4": Point("distal", (0.022, 0.005))})
    return chain, [Tendon(2.0, ["t0", "t1", "t4"])]


@pytest.mark.parametrize(("key_path", "name"), [
    ("model.chain[2].flexure.thickness", "elements.distal.thickness"),
    ("model.chain[0].flexure.EI", "elements.proximal.EI"),
    ("model.chain[1].link.length", "elements.proximal_link.length"),
    ("model.points.t1.at[1]", "points.t1.at_y"),
    ("loads[0].tendon.tension", "loads.0.tension"),
])
def test_a_design_variable_by_its_file_key_path_is_the_same_design_as_by_its_name(key_path,
                                                                                  name):
    from sc_casadi.analysis.design import model_name

    chain, loads = _two_flexure_finger()
    assert model_name(key_path, chain, loads) == name
    start = {"elements.distal.thickness": 8.5e-4,
             "elements.proximal.EI": 2e9 * 0.01 * 8.5e-4**3 / 12,
             "elements.proximal_link.length": 0.045, "points.t1.at_y": 0.005,
             "loads.0.tension": 2.0}[name]
    bounds = (0.5 * start, 2.0 * start)
    target = [Target.equal("points.pad.angle_deg", 60.0)]
    by_path = optimize_design(chain, loads, {key_path: bounds}, target)
    by_name = optimize_design(chain, loads, {name: bounds}, target)
    assert list(by_path.values) == [key_path] and list(by_name.values) == [name]
    assert by_path.values[key_path] == pytest.approx(by_name.values[name], rel=1e-10)
    assert by_path.verified == by_name.verified


@pytest.mark.parametrize(("key_path", "words"), [
    ("model.chain[1].flexure.thickness", "element 1 is the link 'proximal_link'"),
    ("model.chain[9].flexure.EI", "the chain has 4 elements"),
    ("model.chain[1].link.angle_deg", "in degrees in a file"),
    ("loads[0].force.value[0]", "load 0 is a tendon"),
    ("loads[3].tendon.tension", "no load"),
    ("model.chain[0].flexure.thickness]", "not a key path"),
])
def test_a_wrong_key_path_in_the_api_names_the_fix(key_path, words):
    from sc_casadi import ModelError

    chain, loads = _two_flexure_finger()
    with pytest.raises(ModelError) as exc:
        optimize_design(chain, loads, {key_path: (1e-4, 1.0)},
                        [Target.equal("points.pad.angle_deg", 60.0)])
    assert words in str(exc.value)
