"""A design can never certify the model's own error: every flexure model but the exact one
is estimated, or its estimate is not taken.

The discrete model (N rigid segments) is compared with itself at 2N segments (its error falls
as 1/N^2, its peak stress's as 1/N: the change is 3/4 and 1/2 of the error, so the estimate
is twice the change, ``SEGMENT_EXTRAPOLATION``); the PRBM has no refinement, so no estimate
is taken and its answer is never said within tolerance; only a mechanism with no flexure
(rigid links and pins) is exact and keeps a zero estimate. The true errors are against the
exact elastica (:mod:`sc_casadi.reference.elastica`).
"""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Link, Moment, Pin, Point, solve_equilibrium
from sc_casadi.analysis.accuracy import estimate_truncation, solve_to_tolerance
from sc_casadi.model.flexure import MAX_SEGMENTS
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.loaded_strip import solve_loaded_strip
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.batchrun import accuracy_entries, batch_accuracy
from sc_casadi.solve.batch import BatchSolver


def discrete(segments, length=1.0):
    return Chain([Flexure("b", length, 1.0, model="discrete", segments=segments)],
                 points={"tip": Point("b")})


def loads_of(force, moment):
    return [Force("tip", force)] + ([Moment("tip", moment)] if moment else [])


def true_errors(res, force, moment):
    """The tip position, tip angle and relative peak-stress errors of a one-flexure answer
    against the exact elastica."""
    ref = solve_elastica(force=force, moment=moment)
    tip = res.points["tip"]
    peak = float(np.max(np.abs(ref.sample(20001)["kappa"])))
    got = res.chain.element("b").peak_curvature(res.q["b"])[0]
    return (math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y), abs(tip.angle - ref.tip_angle),
            abs(got - peak) / peak)


@pytest.mark.parametrize("force, moment, segments", [
    ((0.0, 5.0), 0.0, 8), ((0.0, 5.0), 0.0, 16), ((-2.0, 3.0), 0.5, 16)])
def test_a_discrete_flexures_estimate_is_within_a_factor_two_of_its_error_against_the_elastica(
        force, moment, segments):
    # measured: tip position and angle 1.50 to 1.503 times the true error, peak stress
    # 1.01 to 1.05 times it
    res = solve_equilibrium(discrete(segments), loads_of(force, moment))
    est = estimate_truncation(res)
    assert est.converged and est.message == ""
    pos, ang, stress = true_errors(res, force, moment)
    for estimate, true in ((est.points["tip"].position, pos),
                           (est.flexures["b"].tip.position, pos),
                           (est.flexures["b"].tip.angle, ang),
                           (est.max_stress, stress)):
        assert 0.5 <= estimate / true <= 2.0, (estimate, true)
    assert est.flexures["b"].n == segments   # a discrete flexure reports its segments
    assert est.refined.chain.element("b").segments == 2 * segments


def test_a_discrete_answer_off_by_more_than_its_tolerance_is_not_said_within_it():
    """16 segments under F L^2/EI = 5: the tip 1.1e-3 L off the elastica (the peak stress
    5 %); the estimate was zero, within 1e-3."""
    res = solve_equilibrium(discrete(16), loads_of((0.0, 5.0), 0.0))
    pos, _, stress = true_errors(res, (0.0, 5.0), 0.0)
    assert pos > 1e-3 and stress > 1e-3
    est = estimate_truncation(res, tolerance=1e-3)
    assert est.converged and not est.within_tolerance
    assert "discrete flexure 'b', 16 segments" in est.warning
    assert "give it more segments" in est.warning


def test_a_discrete_answer_said_within_tolerance_is_within_it_against_the_elastica():
    """A tip moment bends the strip into an arc: 32 segments put its tip 7.8e-5 L off; the
    estimate (1.2e-4, held with its factor 2) says it is within 3e-4, and it is."""
    res = solve_equilibrium(discrete(32), loads_of((0.0, 0.0), 1.0))
    pos, ang, stress = true_errors(res, (0.0, 0.0), 1.0)
    est = estimate_truncation(res, tolerance=3e-4)
    assert est.within_tolerance
    assert pos <= 3e-4 and ang <= 3e-4 and stress <= 3e-4
    assert not estimate_truncation(res, tolerance=1e-4).within_tolerance


@pytest.mark.parametrize("batched", [False, True])
def test_a_prbm_answer_is_never_said_within_tolerance(batched):
    chain = Chain([Flexure("a", 0.5, 1.0, n=5), Flexure("p", 0.5, 1.0, model="prbm")],
                  points={"tip": Point("p")})
    loads = [Force("tip", (0.0, 0.05))]      # a small load: its estimate was zero, within
    if batched:
        batch = BatchSolver(chain, loads, compile=False).solve(np.array([[0.0, 0.05]]))
        est = batch_accuracy(batch, 1e-3)[0]
    else:
        est = estimate_truncation(solve_equilibrium(chain, loads), tolerance=1e-3)
    assert not est.converged and not est.within_tolerance
    assert "flexure 'p': the PRBM model's error is not estimated" in est.message
    assert "use model smooth_curvature for a verified answer" in est.message


def test_a_mixed_mechanism_refines_every_refinable_flexure_single_and_batch_alike():
    chain = Chain([Flexure("a", 0.5, 1.0, n=3), Flexure("d", 0.5, 1.0, model="discrete",
                                                        segments=8)],
                  points={"tip": Point("d")})
    loads = [Force("tip", (0.0, 5.0))]
    est = estimate_truncation(solve_equilibrium(chain, loads), tolerance=1e-3)
    fine = est.refined.chain
    assert (fine.element("a").n, fine.element("d").segments) == (5, 16)
    assert set(est.flexures) == {"a", "d"} and not est.within_tolerance
    batch = BatchSolver(chain, loads, compile=False).solve(np.array([[0.0, 5.0]]))
    other = batch_accuracy(batch, 1e-3)[0]
    assert other.max_position == pytest.approx(est.max_position, rel=1e-6)
    assert other.max_stress == pytest.approx(est.max_stress, rel=1e-6)
    # n: auto raises the smooth flexure's n, not in vain for the discrete one's error: it
    # stops, and says which flexure is off
    res, auto = solve_to_tolerance(solve_equilibrium(chain, loads), tolerance=1e-3)
    assert not auto.within_tolerance and "discrete flexure 'd'" in auto.warning
    assert res.chain.element("d").segments == 8


def test_a_discrete_flexure_that_cannot_double_its_segments_has_no_estimate():
    res = solve_equilibrium(discrete(MAX_SEGMENTS // 2 + 1), loads_of((0.0, 1.0), 0.0))
    est = estimate_truncation(res)
    assert not est.converged and not est.within_tolerance
    assert "discrete flexure 'b' cannot be refined to twice its segments" in est.message
    assert f"give at most {MAX_SEGMENTS // 2} segments" in est.message


@pytest.mark.parametrize("batched", [False, True])
def test_a_discrete_flexure_with_a_force_along_it_has_no_estimate(batched):
    """A force at s = 0.3 falls between the springs at 4.8 segments' length from the clamp
    with 16 segments, 9.6 with 32: the first-order error's coefficient moves with that
    fraction, and the tip angle changes by less than a quarter of its error (an eighth,
    measured) from 16 to 32 segments: doubling does not estimate it."""
    ref = solve_loaded_strip(forces=[(0.3, (0.0, 5.0))])
    loads = [Force("p", (0.0, 5.0))]
    angles = {}
    for n in (16, 32):
        chain = Chain([Flexure("b", 1.0, 1.0, model="discrete", segments=n)],
                      points={"p": Point("b", s=0.3), "tip": Point("b")})
        res = solve_equilibrium(chain, loads)
        angles[n] = res.points["tip"].angle
    assert abs(angles[16] - angles[32]) < 0.25 * abs(angles[16] - ref.tip_angle)
    chain = Chain([Flexure("b", 1.0, 1.0, model="discrete", segments=16)],
                  points={"p": Point("b", s=0.3), "tip": Point("b")})
    if batched:
        batch = BatchSolver(chain, loads, compile=False).solve(np.array([[0.0, 5.0]]))
        est = batch_accuracy(batch, 1e-3)[0]
    else:
        est = estimate_truncation(solve_equilibrium(chain, loads), tolerance=1e-3)
    assert not est.converged and not est.within_tolerance
    assert "discrete flexure 'b' has point 'p' along it" in est.message, est.message


def test_a_mechanism_of_rigid_links_and_pins_keeps_its_zero_estimate():
    chain = Chain([Pin("p", stiffness=2.0), Link("l", length=1.0)],
                  points={"tip": Point("l")})
    est = estimate_truncation(solve_equilibrium(chain, [Force("tip", (0.0, 0.5))]))
    assert est.converged and est.within_tolerance and est.max_position == 0.0
    assert "rigid links and pins" in est.message


STRIP = """name: strip
model:
  chain:
    - flexure: {{name: strip, length: 0.05, E: 2.0e9, width: 0.01, thickness: 0.001, {model}}}
  points:
    tip: {{frame: strip}}
loads:
  - force: {{at: tip, value: [0.0, 0.5]}}
analyses:
  - design:
      variables:
        model.chain[0].flexure.thickness: {{min: 2.0e-4, max: 2.0e-3}}
      targets:
        - {{quantity: points.tip.y, value: 0.025}}
"""


@pytest.mark.parametrize("model, why", [
    # refined 8 -> 256 segments (some 5 minutes), its peak stress still 0.23 % off by its
    # estimate, beyond what 1e-3 allows: tests/test_design_accuracy.py has the fast ones
    pytest.param("model: discrete, segments: 8",
                 "discrete flexure 'strip', 256 segments", marks=pytest.mark.slow),
    ("model: prbm", "the PRBM model's error is not estimated")], ids=["discrete", "prbm"])
def test_a_design_of_a_discrete_or_prbm_flexure_is_not_verified_within_its_models_error(
        model, why):
    """A strip's thickness chosen to put its tip 25 mm up under 0.5 N (F L^2/EI some 3),
    with 8 segments (its tip off by 1.9e-4 m, 0.37 % of L, by the estimate) or a PRBM:
    the design was verified, its estimate zero. Now the discrete strip's segments are
    doubled to the most its estimate can double again (256), where its stress is still
    above the tolerance, and the PRBM is not refined: neither is verified, and each says
    why no refinement is left."""
    entry = run_scenario(parse_scenario(STRIP.format(model=model))).results["analyses"][0]
    assert not entry["verified"] and not entry["accuracy"]["within_tolerance"]
    assert why in entry["message"], entry["message"]
    assert "not refined further" in entry["message"], entry["message"]


SMOOTH = Flexure("a", 0.5, 1.0, n=3)
COARSE = Flexure("d", 0.5, 1.0, model="discrete", segments=8)


@pytest.mark.parametrize("batched", [False, True])
@pytest.mark.parametrize("elements, method", [
    ([SMOOTH], "n against n + 2"),
    ([COARSE], "N against 2N segments, every change times SEGMENT_EXTRAPOLATION = 2"),
    ([SMOOTH, COARSE], "n against n + 2 terms in smooth-curvature flexure 'a' and N against "
                       "2N segments in discrete flexure 'd', solved together, every change "
                       "times SEGMENT_EXTRAPOLATION = 2"),
    ([SMOOTH, Flexure("p", 0.5, 1.0, model="prbm")],
     "none: the model's error is not estimated (the message says why)")],
    ids=["smooth", "discrete", "mixed", "prbm"])
def test_the_accuracy_method_says_what_was_compared_per_flexure_kind(elements, method,
                                                                     batched):
    """results.json's ``accuracy.method`` said "n against n + 2" where a discrete flexure
    was compared with twice its segments and every change doubled. What it says is what the
    estimate did: the refined model's segments and terms, and the factor on the change."""
    chain = Chain(elements, points={"tip": Point(elements[-1].name)})
    loads = [Force("tip", (0.0, 2.0))]
    res = solve_equilibrium(chain, loads)
    est = estimate_truncation(res, tolerance=1e-3)
    if batched:
        batch = BatchSolver(chain, loads, compile=False).solve(np.array([[0.0, 2.0]]))
        entry = batch_accuracy(batch, 1e-3)[0].as_dict()
        assert accuracy_entries(batch, 1e-3)[0][0]["method"] == method
    else:
        entry = est.as_dict()
    assert entry["method"] == method
    if not est.converged:
        return
    fine = est.refined
    tip, ftip = res.points["tip"], fine.points["tip"]
    change = math.hypot(tip.x - ftip.x, tip.y - ftip.y)
    doubled = "SEGMENT_EXTRAPOLATION = 2" in method
    assert est.points["tip"].position == pytest.approx((2.0 if doubled else 1.0) * change,
                                                       rel=1e-12)
    for e in elements:
        if e.model == "discrete":
            assert fine.chain.element(e.name).segments == 2 * e.segments
        else:
            assert fine.chain.element(e.name).n == e.n + 2


def test_a_contact_answer_with_a_discrete_flexure_is_never_said_within_tolerance():
    """The refined contact solve gives the smooth-curvature flexures two terms more only: a
    discrete flexure elsewhere was compared with itself, its error read as none (said within
    1e-4 here, the tip 2.7e-4 L off the mechanism with that flexure smooth, n = 10)."""
    from sc_casadi import Circle, StripContact, contact_truncation, solve_contact

    def chain(first):
        return Chain([first, Flexure("beam", length=1.0, EI=1.0, n=6)],
                     points={"tip": Point("beam")})

    loads = [Force("tip", (0.0, -3.0))]
    contacts = {"mandrel": StripContact("beam", Circle((0.5, -1.2), 0.8))}
    res = solve_contact(chain(Flexure("d", 0.5, 0.1, model="discrete", segments=8)), loads,
                        contacts, truncation=True)
    ref = solve_contact(chain(Flexure("d", 0.5, 0.1, n=10)), loads, contacts)
    assert res.converged and ref.converged
    a, b = res.equilibrium.points["tip"], ref.equilibrium.points["tip"]
    off = math.hypot(a.x - b.x, a.y - b.y) / res.assembly.characteristic_length()
    assert off > 1e-4, off
    est = contact_truncation(res, 1e-4)
    assert not est["converged"] and not est["within_tolerance"]
    assert "discrete flexure 'd'" in est["message"], est["message"]


def test_a_contact_design_with_a_discrete_flexure_is_not_verified_within_its_models_error():
    """The design with contacts checks its answer against n + 2 in the smooth-curvature
    flexures only: a discrete flexure was compared with itself and the design verified."""
    from sc_casadi import Circle, StripContact, Target, optimize_design

    chain = Chain([Flexure("d", 0.5, 1.0, model="discrete", segments=8),
                   Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
    res = optimize_design(chain, [Force("tip", (0.0, -3.0))], {"elements.beam.EI": (0.5, 2.0)},
                          [Target.equal("contacts.mandrel.contact_length", 0.15)],
                          contacts={"mandrel": StripContact("beam", Circle((0.5, -0.8), 0.8))})
    assert res.solved, res.message
    assert not res.verified and not res.accuracy["within_tolerance"]
    assert "discrete flexure 'd'" in res.message, res.message
