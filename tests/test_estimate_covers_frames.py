"""The truncation estimate covers every pose an answer reports: its named points AND every
element's frame, planar and spatial, single solves and the batch path.

results.json reports, per equilibrium entry, both ``points`` and ``frames``; the estimate's
``max_position`` and ``max_angle`` (and so ``within_tolerance``) were taken over the named
points only (the frames only where there were none). A rigid arm beyond the flexure's tip
carries the tip's angle error out over its length: its distal frame is further off than
the tip point the loads act at, and the verdict did not see it. Held against the exact
elastica (:mod:`sc_casadi.reference.elastica`) and the Kirchhoff rod shot by
:mod:`sc_casadi.reference.rod`, the arm's end placed rigidly on their tips.
"""

import math

import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Link,
    Point,
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialPoint,
    solve_equilibrium,
)
from sc_casadi.analysis.accuracy import estimate_truncation, within_tolerance
from sc_casadi.analysis.defaults import ESTIMATE_FACTOR
from sc_casadi.analysis.spatial import rotation_angle, spatial_truncation
from sc_casadi.model.spatial import SpatialLink
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.rod import solve_rod
from sc_casadi.scenario import parse_scenario, run_scenario

ARM = 6.0  # the rigid arm beyond the flexure's tip, six flexure lengths


def _within_factor(estimate, true):
    return true / ESTIMATE_FACTOR <= estimate <= ESTIMATE_FACTOR * true


def test_planar_estimate_covers_the_arm_frame_further_off_than_every_point():
    force = (0.0, 3.0)
    chain = Chain([Flexure("beam", 1.0, 1.0, n=3), Link("arm", ARM)],
                  points={"tip": Point("beam")})
    res = solve_equilibrium(chain, [Force("tip", force)])
    assert res.converged
    ref = solve_elastica(force=force)
    end = (ref.tip_x + ARM * math.cos(ref.tip_angle), ref.tip_y + ARM * math.sin(ref.tip_angle))
    tip, arm = res.points["tip"], res.frames["arm"]
    true_tip = math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y)
    true_arm = math.hypot(arm.x - end[0], arm.y - end[1])
    assert true_arm > 2 * ESTIMATE_FACTOR * true_tip   # the frame is the pose furthest off
    est = estimate_truncation(res)
    assert est.converged
    assert _within_factor(est.max_position, true_arm)   # was the tip's: 5x below
    # each table's own numbers, the verdict's maximum over both
    assert _within_factor(est.points["tip"].position, true_tip)
    assert _within_factor(est.frames["arm"].position, true_arm)
    assert est.max_position == max(e.position for t in (est.points, est.frames)
                                   for e in t.values())
    assert set(est.frames) == set(res.frames) and set(est.points) == set(res.points)


def test_spatial_estimate_covers_the_arm_frame_further_off_than_every_point():
    stiff = (0.7, 1.3, 1.0)  # GJ, EI_y, EI_z
    force = (0.0, 1.5, 0.8)
    chain = SpatialChain([SpatialFlexure("b", 1.0, *stiff, n=(2, 2, 2)),
                          SpatialLink("arm", length=ARM)], points={"tip": SpatialPoint("b")})
    res = solve_equilibrium(chain, [SpatialForce("tip", force)])
    assert res.converged
    ref = solve_rod(1.0, stiff, force=force, num=401)
    assert ref.success, ref.residual
    end = ref.tip + ref.tip_rotation[:, 0] * ARM     # the arm along the tip's own x axis
    tip, arm = res.points["tip"], res.frames["arm"]
    true_tip = np.linalg.norm(tip.position - ref.tip)
    true_arm = np.linalg.norm(arm.position - end)
    assert true_arm > 2 * ESTIMATE_FACTOR * true_tip
    est = spatial_truncation(res)
    assert est.converged
    assert _within_factor(est.max_position, true_arm)   # was the tip's: 7x below
    assert _within_factor(est.points["tip"].position, true_tip)
    assert _within_factor(est.frames["arm"].position, true_arm)
    assert _within_factor(est.frames["arm"].angle,
                          rotation_angle(arm.rotation, ref.tip_rotation))
    assert set(est.frames) == set(res.frames) and set(est.points) == set(res.points)


PLANAR = """
name: arm
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0, n: 3}}, {link: {name: arm, length: 6.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 3.0]}}]
"""
SPATIAL = """
name: arm
model:
  space: spatial
  chain: [{flexure: {name: b, length: 1.0, EI_y: 1.3, EI_z: 1.0, GJ: 0.7, n: 2}},
          {link: {name: arm, length: 6.0}}]
  points: {tip: {frame: b}}
loads: [{force: {at: tip, value: [0.0, 1.5, 0.8]}}]
"""
EQUILIBRIUM = "analyses: [{equilibrium: {}}]\n"
SWEEP = ("analyses: [{sweep: {load_factor: {from: 0.25, to: 1.0, num: 4}, point: tip}}]\n"
         "solver: {method: batch}\n")


def _entries(results):
    for analysis in results["analyses"]:
        yield from analysis.get("cases", [analysis])


@pytest.mark.parametrize("analysis", [EQUILIBRIUM, SWEEP], ids=["single", "batch"])
@pytest.mark.parametrize("model", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_results_json_verdict_covers_every_reported_point_and_frame(model, analysis):
    results = run_scenario(parse_scenario(model + analysis)).results
    entries = list(_entries(results))
    assert entries
    for entry in entries:
        acc = entry["accuracy"]
        assert acc["converged"]
        # one table per kind, every pose the entry reports in it
        assert set(acc["points"]) == set(entry["points"])
        assert set(acc["frames"]) == set(entry["frames"])
        poses = [*acc["points"].values(), *acc["frames"].values()]
        assert acc["max_position"] == max(p["position"] for p in poses)
        assert acc["max_angle_deg"] == max(p["angle_deg"] for p in poses)
        # the arm's frame, not the tip point, is the largest
        assert acc["max_position"] == acc["frames"]["arm"]["position"] > \
            acc["points"]["tip"]["position"]
        length = 1.0 + ARM
        assert acc["within_tolerance"] == within_tolerance(
            True, acc["max_position"], math.radians(acc["max_angle_deg"]), acc["tolerance"],
            length, acc["max_stress"])


@pytest.mark.parametrize("model", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_position_verdict_is_false_where_only_the_arm_frame_is_above_the_tolerance(model):
    """At a tolerance between the points' and the frames' bound on their position errors,
    the verdict on the positions fails, through the arm's frame alone (the old one passed:
    its max_position was the tip point's). Angles and peak stresses are set aside here:
    in every case looked at (tip forces and moments, n 3 to 9, arms, coarse quadrature and
    Magnus steps) the peak-stress estimate was at least 7x the worst pose's, so a frame alone
    never decides the whole verdict; the positions' part of it is what this holds."""
    results = run_scenario(parse_scenario(model + EQUILIBRIUM)).results
    acc = results["analyses"][0]["accuracy"]
    length = 1.0 + ARM
    points = max(p["position"] for p in acc["points"].values()) / length
    frames = max(p["position"] for p in acc["frames"].values()) / length
    tol = ESTIMATE_FACTOR * math.sqrt(points * frames)   # above every point, below the arm
    assert ESTIMATE_FACTOR * points < tol < ESTIMATE_FACTOR * frames
    assert not within_tolerance(True, acc["max_position"], 0.0, tol, length, 0.0)
