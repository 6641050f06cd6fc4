"""The truncation estimate covers every reaction an answer reports (closures' and contacts'
force and moment, a contact's normal force), planar and spatial, single solves and the batch
path, each relative to the structure's force scale (``accuracy.force_scale``), and its
verdict holds them to the tolerance.

The verdict covered reactions only through the peak-stress estimate. Held here against
independent references: the exact elastica of a propped cantilever (the roller's force found
by shooting, :mod:`sc_casadi.reference.elastica`) and the Kirchhoff rod of a spatial one whose
tip rests on a plane (the normal force among the shooting's unknowns,
:func:`sc_casadi.reference.rod.integrate_rod`).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, root

from sc_casadi import (
    Chain,
    Closure,
    Flexure,
    Force,
    Mechanism,
    Moment,
    Point,
    SpatialChain,
    SpatialFlexure,
    SpatialPoint,
    solve_equilibrium,
)
from sc_casadi.analysis.accuracy import (
    REACTION_FLOOR,
    estimate_entries,
    estimate_truncation,
    force_scale,
    reaction_errors,
    truncation_warning,
    within_tolerance,
)
from sc_casadi.analysis.defaults import ESTIMATE_FACTOR
from sc_casadi.analysis.spatial import spatial_truncation
from sc_casadi.model.spatial_constraints import SpatialContact, SpatialPlane
from sc_casadi.model.spatial_loads import SpatialMoment
from sc_casadi.model.spatial_mechanism import SpatialMechanism
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.rod import axis_moment, integrate_rod
from sc_casadi.scenario import parse_scenario, run_scenario

MOMENT = 2.0                       # M L / EI: the propped cantilever bends hard
SPATIAL_MOMENT = (0.1, 0.2, 0.6)   # about x, y, z: bent in both planes and twisted
STIFF = (0.7, 1.3, 1.0)            # GJ, EI_y, EI_z


def _within_factor(estimate, true, factor=ESTIMATE_FACTOR):
    return true / factor <= estimate <= factor * true


def _propped(n):
    """A cantilever (L = EI = 1) whose tip rides on a roller along the ground's x axis."""
    beam = Chain([Flexure("beam", length=1.0, EI=1.0, n=n)], points={"tip": Point("beam")})
    return Mechanism({"c": beam}, points={"anchor": Point("base", (1.0, 0.0))},
                     constraints={"roller": Closure("tip", "anchor", kind="slider")})


@pytest.fixture(scope="module")
def roller_reference():
    """The roller's force of the exact elastica: the tip force (0, R) that, with the tip
    moment, brings the tip back to y = 0."""
    return brentq(lambda r: solve_elastica(force=(0.0, r), moment=MOMENT).tip_y, -6.0, -0.5,
                  xtol=1e-15)


@pytest.mark.parametrize("n", [3, 4, 5])
def test_planar_roller_force_estimate_within_factor_two_of_its_true_error_against_the_elastica(
        n, roller_reference):
    mech = _propped(n)
    loads = [Moment("beam", MOMENT)]
    res = solve_equilibrium(mech, loads)
    assert res.converged
    est = estimate_truncation(res)
    assert est.converged
    got = res.reactions["roller"]
    true = math.hypot(got["force"][0], got["force"][1] - roller_reference)
    scale = float(force_scale(mech, loads, reactions=(est.refined.reactions,))[0])
    assert scale == pytest.approx(abs(roller_reference), rel=1e-4)   # the roller's, > M / L
    assert true > 1e-10                   # well above the reference's own accuracy
    assert _within_factor(est.reactions["roller"].force * scale, true)
    assert est.max_reaction == est.reactions["roller"].largest()
    # a slider carries no moment, in both answers: no error
    assert est.reactions["roller"].moment == 0.0


def _plane_propped(n):
    beam = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=n)],
                        points={"tip": SpatialPoint("beam")})
    stop = SpatialContact("tip", SpatialPlane((1.0, 0.0, 0.0), (0.0, -1.0, 0.0)))
    return SpatialMechanism({"arm": beam}, constraints={"stop": stop})


@pytest.fixture(scope="module")
def plane_reference():
    """The rod shot from its clamp: unknowns its base moment and the plane's normal force N
    (the tip force (0, -N, 0)); the tip moment is the applied one (the model's conservative
    moment about its fixed axis, :func:`~sc_casadi.reference.rod.axis_moment`) and the tip
    on the plane."""
    moment = np.asarray(SPATIAL_MOMENT)
    applied = axis_moment(moment, np.eye(3))

    def residual(x):
        _, p, rot, m = integrate_rod(1.0, STIFF, x[:3], (0.0, -x[3], 0.0), num=2, rtol=1e-13,
                                     atol=1e-16)
        return np.r_[m[:, -1] - applied(rot[-1]), p[1, -1]]

    sol = root(residual, np.r_[moment + [0.0, 0.0, -0.9], 0.9], method="hybr",
               options={"xtol": 1e-15})
    assert np.max(np.abs(residual(sol.x))) < 1e-12
    return sol.x[3]


@pytest.mark.parametrize("n", [3, 4])
def test_spatial_plane_contact_force_estimate_within_factor_two_of_its_true_error_against_the_rod(
        n, plane_reference):
    mech = _plane_propped(n)
    loads = [SpatialMoment("beam", SPATIAL_MOMENT)]
    res = solve_equilibrium(mech, loads)
    assert res.converged
    est = spatial_truncation(res)
    assert est.converged
    got = res.reactions["stop"]
    true_force = float(np.linalg.norm(np.subtract(got["force"], (0.0, -plane_reference, 0.0))))
    true_normal = abs(got["normal_force"] - plane_reference)
    scale = float(force_scale(mech, loads, reactions=(est.refined.reactions,))[0])
    assert true_force > 1e-10
    e = est.reactions["stop"]
    assert _within_factor(e.force * scale, true_force)
    assert _within_factor(e.normal_force * scale, true_normal)
    assert e.moment == 0.0                # a contact carries no moment
    assert est.max_reaction == e.largest()


def test_reaction_error_alone_above_the_tolerance_makes_the_verdict_false():
    """At n = 3 the roller's force is further off (relative to the force scale) than every
    pose (as a fraction of the length, and in rad): at a tolerance between the two bounds
    the poses' verdict holds and the reactions' does not, so ``within_tolerance`` is now
    false where, on the poses, it was true. The peak stress is set aside, as in
    tests/test_estimate_covers_frames.py: in every case looked at (planar rollers under tip
    and mid-span forces and moments, spatial ball, pin and weld closures and plane contacts,
    n 3 to 10, coarse Magnus steps) the peak-stress estimate was 10 to 1e5 times the
    reactions', so a reaction alone never decides the whole verdict of a real answer;
    the reactions' part of it is what this holds, on a real estimate."""
    res = solve_equilibrium(_propped(3), [Moment("beam", MOMENT)])
    est = estimate_truncation(res)
    poses = max(est.max_position / est.length, est.max_angle)
    assert est.max_reaction > 1.4 * poses   # 3.8e-5 against 2.5e-5 L
    tol = ESTIMATE_FACTOR * math.sqrt(poses * est.max_reaction)
    assert ESTIMATE_FACTOR * poses < tol < ESTIMATE_FACTOR * est.max_reaction
    assert within_tolerance(True, est.max_position, est.max_angle, tol, est.length, 0.0)
    assert not within_tolerance(True, est.max_position, est.max_angle, tol, est.length, 0.0,
                                est.max_reaction)
    # the results.json entry and the warning say so, naming the reaction
    entry = estimate_entries([True], [""], {}, {}, [est.max_position], [est.max_angle], tol,
                             [est.length], [0.0], None,
                             [{k: v.as_dict() for k, v in est.reactions.items()}],
                             [est.max_reaction], method=est.method)[0]
    assert entry["within_tolerance"] is False
    assert entry["reactions"]["roller"]["force"] == est.max_reaction
    line = truncation_warning(est.max_position, est.max_angle, tol, est.length, (), 0.0,
                              est.max_reaction, "roller")
    assert "reaction 'roller'" in line


def test_whole_verdict_and_n_auto_include_the_reactions(roller_reference):
    """The estimate's own verdict is the AND of every part, the reactions' included, and
    n: auto stops only where the roller's force is within the tolerance (its true error
    against the elastica too)."""
    from sc_casadi.analysis.accuracy import solve_to_tolerance
    res = solve_equilibrium(_propped(3), [Moment("beam", MOMENT)])
    tol = 1e-6
    final, est = solve_to_tolerance(res, tolerance=tol)
    assert est.within_tolerance
    assert est.within_tolerance == within_tolerance(
        est.converged, est.max_position, est.max_angle, tol, est.length, est.max_stress,
        est.max_reaction)
    scale = float(force_scale(final.chain, final.loads, reactions=(est.refined.reactions,))[0])
    assert abs(final.reactions["roller"]["force"][1] - roller_reference) / scale <= tol


def test_no_loads_give_zero_reaction_errors_and_no_division():
    mech = _propped(3)
    res = solve_equilibrium(mech, [Moment("beam", 0.0)])
    est = estimate_truncation(res)
    assert est.converged and est.within_tolerance
    assert est.max_reaction == 0.0
    assert est.reactions["roller"].force == 0.0 and est.reactions["roller"].moment == 0.0
    # the force scale is the floor, never zero where there is a flexure
    assert force_scale(mech, [Moment("beam", 0.0)]).tolist() == [REACTION_FLOOR * 1.0]
    # a zero scale (no flexure, no load) gives zero, not a division error
    zero = {"r": {"force": [0.0, 0.0], "moment": 0.0, "normal_force": 0.0}}
    got = reaction_errors(zero, zero, 0.0, 1.0)["r"]
    assert (got.force, got.moment, got.normal_force) == (0.0, 0.0, 0.0)
    # no reactions: an empty table and zero
    free = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
    est = estimate_truncation(solve_equilibrium(free, [Force("tip", (0.0, 1.0))]))
    assert dict(est.reactions) == {} and est.max_reaction == 0.0
    assert est.as_dict()["reactions"] == {} and est.as_dict()["max_reaction"] == 0.0


PLANAR = f"""
name: propped
model:
  chain: [{{flexure: {{name: beam, length: 1.0, EI: 1.0, n: 4}}}}]
  points: {{tip: {{frame: beam}}, anchor: {{frame: base, at: [1.0, 0.0]}}}}
  closures: [{{name: roller, between: [tip, anchor], kind: slider}}]
loads: [{{moment: {{frame: beam, value: {MOMENT}}}}}]
"""
EQUILIBRIUM = "analyses: [{equilibrium: {}}]\n"
SWEEP = ("analyses: [{sweep: {load_factor: {from: 0.5, to: 1.0, num: 3}, point: tip}}]\n"
         "solver: {method: batch}\n")


def _entries(results):
    for analysis in results["analyses"]:
        yield from analysis.get("cases", [analysis])


@pytest.mark.parametrize("analysis", [EQUILIBRIUM, SWEEP], ids=["single", "batch"])
def test_results_json_accuracy_reports_every_reaction_and_holds_its_verdict(analysis):
    results = run_scenario(parse_scenario(PLANAR + analysis)).results
    entries = list(_entries(results))
    assert entries
    for entry in entries:
        acc = entry["accuracy"]
        assert acc["converged"]
        assert set(acc["reactions"]) == set(entry["reactions"]) == {"roller"}
        assert acc["max_reaction"] == max(max(r.values()) for r in acc["reactions"].values())
        assert acc["max_reaction"] > 0.0
        assert acc["within_tolerance"] == within_tolerance(
            True, acc["max_position"], math.radians(acc["max_angle_deg"]), acc["tolerance"],
            1.0, acc["max_stress"], acc["max_reaction"])
    # the batch path's numbers are the single estimate's (one implementation)
    if analysis == SWEEP:
        assert {e["solver"]["status"] for e in entries} == {"batch_newton"}
        last = entries[-1]["accuracy"]
        single = estimate_truncation(solve_equilibrium(_propped(4), [Moment("beam", MOMENT)]))
        assert last["max_reaction"] == pytest.approx(single.max_reaction, rel=1e-6)
