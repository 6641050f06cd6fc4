"""Loads along a flexure (issue 24): the strip split at the load points converges like a
strip loaded at its tip, the truncation estimate covers the peak stress within its
documented factor, and n: auto never says it met a tolerance it missed. Every "true" error
is against the independent numpy/scipy shooting of the exact elastica with the loads along
the strip (sc_casadi.reference.loaded_strip)."""

import dataclasses
import functools
import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Mechanism,
    ModelError,
    Moment,
    Point,
    Target,
    Tendon,
    optimize_design,
    solve_equilibrium,
)
from sc_casadi.analysis.accuracy import (
    ESTIMATE_FACTOR,
    MAX_AUTO_TERMS,
    estimate_truncation,
    solve_to_tolerance,
)
from sc_casadi.model.parameters import parameter_index, parameter_names, with_parameters
from sc_casadi.reference.loaded_strip import solve_loaded_strip
from sc_casadi.scenario import parse_scenario, run_scenario

# Below these the reference's integration (1e-13) and the solver's rounding are the "truth".
POSITION_FLOOR = 1e-10
STRESS_FLOOR = 1e-8

GUIDE = (0.0, 0.05)
# name: (points along the strip, loads on them, the reference's loads)
CASES = {
    "tip force F L^2/EI = 10": (
        {}, lambda: [Force("tip", (0.0, 10.0))], dict(forces=[(1.0, (0.0, 10.0))])),
    "mid-span force": (
        {"mid": Point("b", s=0.5)}, lambda: [Force("mid", (0.0, 10.0)), Force("tip", (3.0, 2.0))],
        dict(forces=[(0.5, (0.0, 10.0)), (1.0, (3.0, 2.0))])),
    "mid-span moment": (
        {"mid": Point("b", s=0.5)}, lambda: [Moment("mid", 2.0), Force("tip", (0.0, 3.0))],
        dict(moments=[(0.5, 2.0)], forces=[(1.0, (0.0, 3.0))])),
    "tendon guided along the strip": (
        {"a": Point("base", GUIDE), "g1": Point("b", GUIDE, s=0.3),
         "g2": Point("b", GUIDE, s=0.7), "t": Point("b", GUIDE)},
        lambda: [Tendon(20.0, ["a", "g1", "g2", "t"])],
        dict(tendons=[(20.0, [("ground", GUIDE), (0.3, GUIDE), (0.7, GUIDE), (1.0, GUIDE)])])),
    # A force against the tip force at mid-span: the bending moment is a tent, its peak (the
    # peak stress) at the kink of the curvature under the force.
    "kink (the peak under a force)": (
        {"mid": Point("b", s=0.5)}, lambda: [Force("mid", (0.0, -8.0)), Force("tip", (0.0, 4.0))],
        dict(forces=[(0.5, (0.0, -8.0)), (1.0, (0.0, 4.0))])),
}


def chain_of(name, n):
    points, _, _ = CASES[name]
    return Chain([Flexure("b", 1.0, 1.0, n=n)], points={**points, "tip": Point("b")})


@functools.cache
def reference(name):
    return solve_loaded_strip(**CASES[name][2])


def solve(name, n):
    return solve_equilibrium(chain_of(name, n), CASES[name][1]())


def true_errors(eq, ref):
    """(tip position, tip angle, relative peak stress) errors of ``eq`` against ``ref``."""
    tip = eq.points["tip"]
    peak = eq.flexures["b"].max_curvature
    return (math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y), abs(tip.angle - ref.tip_angle),
            abs(peak - ref.peak_curvature) / ref.peak_curvature)


def test_the_reference_agrees_with_closed_forms():
    """A moment at mid-span: an arc of curvature M/EI up to it, straight beyond; a small
    force at mid-span: linear beam theory at the tip, P a^2 (3L - a) / (6 EI)."""
    arc = solve_loaded_strip(moments=[(0.4, 0.8)])
    chord = 2 / 0.8 * math.sin(0.16)
    assert arc.tip_angle == pytest.approx(0.32, abs=1e-12)
    assert arc.tip_x == pytest.approx(chord * math.cos(0.16) + 0.6 * math.cos(0.32), abs=1e-11)
    assert arc.peak_curvature == pytest.approx(0.8, abs=1e-12)
    small = solve_loaded_strip(forces=[(0.6, (0.0, 1e-6))])
    assert small.tip_y == pytest.approx(1e-6 * 0.36 * 2.4 / 6, rel=1e-6)


@pytest.mark.parametrize("name", ["mid-span force", "mid-span moment"])
def test_loads_along_a_flexure_converge_spectrally_like_loads_at_its_tip(name):
    """The tip error falls by at least 10 for every 2 terms, from n = 2 until it reaches the
    reference's accuracy, as for a tip force; the peak stress by at least 5."""
    ref = reference(name)
    errors = {n: true_errors(solve(name, n), ref) for n in range(2, 9)}
    checked = 0
    for n in range(2, 7):
        if errors[n][0] > 1e3 * POSITION_FLOOR:
            assert errors[n + 2][0] <= errors[n][0] / 10, (n, errors)
            checked += 1
        if errors[n][2] > 1e2 * STRESS_FLOOR:
            assert errors[n + 2][2] <= errors[n][2] / 5, (n, errors)
    assert checked >= 3
    tip = {n: true_errors(solve("tip force F L^2/EI = 10", n),
                          reference("tip force F L^2/EI = 10")) for n in (3, 7)}
    # At least as fast as the tip force's own convergence over the same terms.
    assert errors[7][0] / errors[3][0] <= tip[7][0] / tip[3][0]


@pytest.mark.parametrize("name", list(CASES))
def test_the_estimate_is_within_its_factor_of_the_true_error_for_positions_and_stress(name):
    """est / true in [1/ESTIMATE_FACTOR, ESTIMATE_FACTOR] (= 2) for the tip position and the
    peak stress, n = 2..5 (the slow run 6..11), wherever the true error is above the
    reference's accuracy (measured, n = 2..11: 0.94-1.13 for positions, 0.71-1.27 for the
    stress)."""
    ref = reference(name)
    checked = 0
    for n in range(2, 6):
        eq = solve(name, n)
        assert eq.converged and eq.stable
        pos, _, stress = true_errors(eq, ref)
        est = estimate_truncation(eq)
        if pos > POSITION_FLOOR:
            ratio = est.points["tip"].position / pos
            assert 1 / ESTIMATE_FACTOR <= ratio <= ESTIMATE_FACTOR, (n, pos, est)
            checked += 1
        if stress > STRESS_FLOOR:
            ratio = est.flexures["b"].max_stress / stress
            assert 1 / ESTIMATE_FACTOR <= ratio <= ESTIMATE_FACTOR, (n, stress, est)
            checked += 1
    assert checked >= 7


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_the_estimate_stays_within_its_factor_up_to_n_11(name):
    ref = reference(name)
    for n in range(6, 12):
        eq = solve(name, n)
        pos, _, stress = true_errors(eq, ref)
        est = estimate_truncation(eq)
        if pos > POSITION_FLOOR:
            assert 1 / ESTIMATE_FACTOR <= est.points["tip"].position / pos <= ESTIMATE_FACTOR
        if stress > STRESS_FLOOR:
            assert 1 / ESTIMATE_FACTOR <= est.flexures["b"].max_stress / stress \
                <= ESTIMATE_FACTOR


def test_the_peak_sits_where_the_exact_one_does():
    """The kink case's peak stress is at the force (s = L/2) in the model and in the
    reference, and a split flexure reports one entry along the whole strip."""
    eq = solve("kink (the peak under a force)", 5)
    ref = reference("kink (the peak under a force)")
    assert ref.peak_s == pytest.approx(0.5, abs=1e-9)
    assert list(eq.flexures) == ["b"] and eq.flexures["b"].at_s == pytest.approx(0.5, abs=1e-12)
    assert eq.flexures["b"].max_curvature == pytest.approx(ref.peak_curvature, rel=2e-4)


# Tolerances from 1e-3 to 1e-8; the default run takes two, the slow run all.
TOLERANCES = [1e-3, pytest.param(1e-4, marks=pytest.mark.slow), 1e-5,
              pytest.param(1e-6, marks=pytest.mark.slow),
              pytest.param(1e-7, marks=pytest.mark.slow),
              pytest.param(1e-8, marks=pytest.mark.slow)]


@pytest.mark.parametrize("tolerance", TOLERANCES)
@pytest.mark.parametrize("name", ["mid-span force", "mid-span moment",
                                  "tendon guided along the strip",
                                  "kink (the peak under a force)"])
def test_n_auto_never_reports_within_a_tolerance_it_misses(name, tolerance):
    """Started at n = 3: where the estimate says within, the true tip position (against L),
    tip angle (rad) and peak stress (relative) are within the tolerance; where it does not,
    it warns. Down to 1e-6 it gets there (below, the 24-term cap may stop it, and it says
    so)."""
    ref = reference(name)
    res, est = solve_to_tolerance(solve(name, 3), tolerance=tolerance)
    pos, ang, stress = true_errors(res, ref)
    n = res.chain.element("b").n
    assert n <= MAX_AUTO_TERMS
    if est.within_tolerance:
        assert pos <= tolerance and ang <= tolerance and stress <= tolerance, (
            n, pos, ang, stress, est)
        assert est.warning == ""
    else:
        assert est.warning.startswith("truncation:") and n + 2 > MAX_AUTO_TERMS
    if tolerance >= 1e-6:
        assert est.within_tolerance, (n, est)


@pytest.mark.slow  # ten refinements (5 s)
def test_n_auto_stops_at_its_cap_and_says_so():
    """A tolerance no n reaches: n stays at most MAX_AUTO_TERMS (24; 23 from n = 3 in steps
    of two) and the estimate is not within it."""
    res, est = solve_to_tolerance(solve("tip force F L^2/EI = 10", 3), tolerance=1e-14)
    assert res.chain.element("b").n == 23
    assert not est.within_tolerance and "above the tolerance 1e-14" in est.warning


def test_the_curvature_is_continuous_at_a_force_and_jumps_by_the_moment_at_a_moment():
    """At a force on the centre line the exact curvature is continuous; the model's jump (a
    free one at every split) falls with n like its error. At a moment M the curvature jumps
    by -M / EI."""
    jumps = []
    for n in (3, 5, 7):
        eq = solve("mid-span force", n)
        e = eq.chain.element("b")
        q = eq.q["b"]
        jumps.append(abs(e.curvature(q, 0.5) - e.curvature(q, 0.5 - 1e-12))
                     / eq.flexures["b"].max_curvature)
    # measured: 1.5e-2, 6.0e-4, 1.9e-5 of the peak (the peak stress is 1e-2, 9e-4, 2e-5 off)
    assert jumps[0] < 0.02 and jumps[1] < jumps[0] / 10 and jumps[2] < jumps[1] / 10
    eq = solve("mid-span moment", 7)
    e, q = eq.chain.element("b"), eq.q["b"]
    ref = reference("mid-span moment")
    assert e.curvature(q, 0.5) - e.curvature(q, 0.5 - 1e-12) == pytest.approx(-2.0, abs=2e-5)
    assert ref.curvature(0.5) == pytest.approx(e.curvature(q, 0.5), abs=2e-5)


def test_a_split_flexure_is_one_flexure_in_results_and_takes_initial_in_the_users_terms():
    """q of a split flexure: n per stretch, base to tip; an initial guess may give the whole
    strip's n terms (as unsplit) and lands on the same answer; shapes run along the whole
    strip."""
    chain = chain_of("mid-span force", 5)
    e = chain.element("b")
    assert e.splits == (0.5,) and e.nq == 10 and chain.nq == 10
    eq = solve("mid-span force", 5)
    assert set(eq.q) == {"b"} and eq.q["b"].size == 10
    assert eq.q["b"][0] + eq.q["b"][5] == pytest.approx(eq.points["tip"].angle, abs=1e-12)
    guess = solve_equilibrium(chain, CASES["mid-span force"][1](),
                              initial={"b": [1.0, -0.3, 0.0, 0.0, 0.0]})
    assert guess.points["tip"].x == pytest.approx(eq.points["tip"].x, abs=1e-12)
    shape = eq.shapes(num=11)["b"]
    assert shape["x"][-1] == pytest.approx(eq.points["tip"].x, abs=1e-12)
    assert shape["angle"][-1] == pytest.approx(eq.points["tip"].angle, abs=1e-12)
    with pytest.raises(ModelError, match="whole-strip terms"):
        solve_equilibrium(chain, [], initial={"b": [0.0, 0.0, 0.0]})


def test_the_whole_strip_terms_convert_exactly_into_stretch_coordinates():
    """A polynomial curvature of degree n - 1 is the same on every stretch: its pose at the
    tip is the unsplit flexure's."""
    plain = Flexure("b", 1.3, 1.0, n=4)
    split = dataclasses.replace(plain, splits=(0.2, 0.9))
    whole = np.array([1.2, -0.7, 0.4, 0.25])
    q = split.stretch_coordinates(whole)
    p = ca.DM([1.3, 1.0, 0.0, 0.2, 0.9])
    a = [float(v) for v in plain.transform(ca.DM(whole), ca.DM(plain.parameters()))]
    b = [float(v) for v in split.transform(ca.DM(q), p)]
    assert np.allclose(a, b, atol=1e-13)
    s = np.linspace(0.0, 1.3, 17)
    assert np.allclose(plain.curvature(whole, s), split.curvature(q, s), atol=1e-12)


def test_a_tendon_guided_strip_is_the_chain_of_its_stretches():
    """The strip split at the guides is, term for term, three flexures joined at the guides."""
    split = Chain([Flexure("f1", 0.3, 1.0, n=5), Flexure("f2", 0.4, 1.0, n=5),
                   Flexure("f3", 0.3, 1.0, n=5)],
                  points={"a": Point("base", GUIDE), "g1": Point("f1", GUIDE),
                          "g2": Point("f2", GUIDE), "t": Point("f3", GUIDE),
                          "tip": Point("f3")})
    three = solve_equilibrium(split, CASES["tendon guided along the strip"][1]())
    one = solve("tendon guided along the strip", 5)
    assert one.points["tip"].x == pytest.approx(three.points["tip"].x, abs=1e-12)
    assert one.points["tip"].y == pytest.approx(three.points["tip"].y, abs=1e-12)
    assert np.allclose(one.q["b"], np.concatenate([three.q[f] for f in ("f1", "f2", "f3")]),
                       atol=1e-10)


@pytest.mark.parametrize("formulation", ["nested", "sparse"])
def test_one_compiled_graph_serves_every_split_arc_length(formulation):
    """The split arc lengths are the points' s entries of the parameter vector: two arc
    lengths, one model (the same cached object), each answer the reference's."""
    chains = {a: Chain([Flexure("b", 1.0, 1.0, n=8)],
                       points={"load": Point("b", s=a), "tip": Point("b")}) for a in (0.3, 0.6)}
    assert chains[0.3].model() is chains[0.6].model()
    for a, chain in chains.items():
        eq = solve_equilibrium(chain, [Force("load", (0.0, 6.0))], formulation=formulation)
        ref = solve_loaded_strip(forces=[(a, (0.0, 6.0))])
        assert math.hypot(eq.points["tip"].x - ref.tip_x, eq.points["tip"].y - ref.tip_y) < 1e-8


def test_a_new_arc_length_moves_the_split_with_its_point():
    chain = chain_of("mid-span force", 4)
    p = chain.parameters()
    p[parameter_index(chain, "points.mid.s")] = 0.7
    moved = with_parameters(chain, p)
    assert moved.element("b").splits == (0.7,)
    assert moved.model() is chain.model()
    eq = solve_equilibrium(moved, CASES["mid-span force"][1]())
    ref = solve_loaded_strip(forces=[(0.7, (0.0, 10.0)), (1.0, (3.0, 2.0))])
    assert math.hypot(eq.points["tip"].x - ref.tip_x, eq.points["tip"].y - ref.tip_y) < 1e-5


def test_a_mechanisms_point_along_a_chains_flexure_splits_it():
    """A point of the mechanism (not of the chain) along the flexure: the chain carries the
    split, the parameter names still match the vector, and the answer is the reference's."""
    beam = Chain([Flexure("b", 1.0, 1.0, n=6)], points={"tip": Point("b")})
    mech = Mechanism({"c": beam}, points={"mid": Point("b", s=0.5)})
    assert mech.element("b").splits == (0.5,)
    assert len(parameter_names(mech)) == mech.parameters().size
    assert with_parameters(mech, mech.parameters()).element("b").splits == (0.5,)
    eq = solve_equilibrium(mech, [Force("mid", (0.0, 10.0)), Force("tip", (3.0, 2.0))])
    ref = reference("mid-span force")
    assert math.hypot(eq.points["tip"].x - ref.tip_x, eq.points["tip"].y - ref.tip_y) < 1e-8


def test_points_at_the_ends_or_at_one_arc_length_split_nothing_new():
    chain = Chain([Flexure("b", 1.0, 1.0, n=3)],
                  points={"root": Point("b", s=0.0), "end": Point("b", s=1.0),
                          "m1": Point("b", s=0.4), "m2": Point("b", (0.0, 0.1), s=0.4)})
    assert chain.element("b").splits == (0.4,)
    eq = solve_equilibrium(chain, [Force("m2", (0.0, 1.0))])
    assert eq.points["end"].x == pytest.approx(eq.frames["b"].x, abs=1e-14)
    assert math.hypot(eq.points["root"].x, eq.points["root"].y) < 1e-15


SPLIT_SWEEP = """
name: split-sweep
model:
  chain:
    - flexure: {name: strip, length: 0.05, E: 200.0e9, width: 0.01, thickness: 0.0003, n: 4}
  points:
    mid: {frame: strip, s: 0.02, at: [0.0, 0.001]}
    tip: {frame: strip}
loads:
  - force: {at: mid, value: [0.0, 12.0]}
  - moment: {frame: tip, value: -0.05}
analyses:
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 6}, point: tip}
"""


def _close(a, b, path=""):
    """Key paths where two results.json trees differ (numbers to 1e-7 relative), solver
    reports aside."""
    own = {"status", "iterations", "load_steps", "gradient_norm", "relative_gradient_norm",
           "solve_path", "method"}
    if isinstance(a, dict):
        return [d for k in a if k not in own for d in _close(a[k], b.get(k), f"{path}.{k}")] \
            + ([path] if set(a) != set(b) else [])
    if isinstance(a, list):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, f"{path}[{i}]")] \
            + ([path] if len(a) != len(b) else [])
    if isinstance(a, float) and isinstance(b, float):
        return [] if math.isclose(a, b, rel_tol=1e-7, abs_tol=1e-12) else [path]
    return [] if a == b else [path]


def test_the_batch_path_gives_a_split_flexures_answer_stress_and_estimate():
    """A sweep of a strip with a force off its centre line at a point along it: the batch
    kernel's cases (their q per stretch, peak stress, and stress estimate) equal the
    single solves', key by key."""
    batch = run_scenario(parse_scenario(SPLIT_SWEEP + "\nsolver: {method: batch}\n")).results
    single = run_scenario(parse_scenario(SPLIT_SWEEP + "\nsolver: {method: ipopt}\n")).results
    sweep = batch["analyses"][0]
    assert sweep["solve_path"]["method"] == "batch" and not sweep["solve_path"]["fallback"]
    last = sweep["cases"][-1]
    assert len(last["q"]["strip"]) == 8 and last["accuracy"]["flexures"]["strip"]["max_stress"] > 0
    assert _close(batch, single) == []


def test_a_stress_bound_on_a_split_flexure_gives_the_exact_elasticas_least_thickness():
    """The design's stress bound on a flexure split at points along it holds on every
    stretch's own series: the least thickness of a strip (0.05 m, E 2 GPa, 10 mm wide) split
    at 1 mm (a bare point) and at 20 mm (a force (0, 0.6) N) with a tip force (-1.5, -0.3) N
    under 40 MPa is the exact elastica's (the reference's thickness whose peak
    E t/2 |kappa|_max is 40 MPa, by root finding: 0.88919077 mm). The peak lies inside the
    second stretch (s 4.4 mm), between its samples: an exchange round holds it. From
    n = 3 with tolerance 1e-6 the design ends at n = 7, 1.7e-8 from the reference
    (n = 3 alone: 7.9e-5 off, n = 5: 1.5e-6)."""
    length, modulus, width, sigma, mid = 0.05, 2e9, 0.01, 4e7, 0.02
    forces = [(mid, (0.0, 0.6)), (length, (-1.5, -0.3))]
    chain = Chain([Flexure.from_section("b", length, modulus, width, 6e-4, n=3)],
                  points={"near": Point("b", s=0.001), "mid": Point("b", s=mid),
                          "tip": Point("b")})
    res = optimize_design(chain, [Force("mid", forces[0][1]), Force("tip", forces[1][1])],
                          {"elements.b.thickness": (2e-4, 2e-3)},
                          [Target.bound("flexures.b.max_stress", upper=sigma)],
                          minimize="elements.b.thickness", tolerance=1e-6)
    assert res.verified and res.converged, res.message
    strip = res.assembly.element("b")
    assert strip.splits == (0.001, mid) and res.exchange_rounds >= 1
    peak = res.resolved[0].flexures["b"]
    assert 0.001 < peak.at_s < mid                        # inside the second stretch
    assert peak.max_stress == pytest.approx(sigma, rel=1e-9)
    report = res.target("flexures.b.max_stress")
    assert report.active and report.achieved[0] == pytest.approx(peak.max_stress, rel=1e-9)

    def excess(t):
        ref = solve_loaded_strip(length, modulus * width * t**3 / 12.0, forces=forces)
        return modulus * t / 2.0 * ref.peak_curvature / sigma - 1.0

    exact = brentq(excess, 5e-4, 1.5e-3, xtol=1e-15, rtol=1e-13)
    assert res.values["elements.b.thickness"] == pytest.approx(exact, rel=1e-6)


def test_a_stress_bound_holds_at_the_exact_elasticas_peak_when_the_split_point_moves():
    """The split's arc length a design variable (the force's point s): the stretches'
    lengths follow it in the NLP. The nearest the 0.6 N force may come to the root of the
    0.9 mm strip within 40 MPa (s 16.4 mm at n = 5) gives the reference the same peak:
    E t/2 |kappa|_max 3.2e-7 below 40 MPa (the design's tolerance 1e-3)."""
    length, modulus, width, t, sigma = 0.05, 2e9, 0.01, 9e-4, 4e7
    chain = Chain([Flexure.from_section("b", length, modulus, width, t, n=5)],
                  points={"near": Point("b", s=0.001), "mid": Point("b", s=0.02),
                          "tip": Point("b")})
    res = optimize_design(chain, [Force("mid", (0.0, 0.6)), Force("tip", (-1.5, -0.3))],
                          {"points.mid.s": (0.01, 0.03)},
                          [Target.bound("flexures.b.max_stress", upper=sigma)],
                          minimize="points.mid.s")
    assert res.verified, res.message
    s = res.values["points.mid.s"]
    assert 0.01 < s < 0.03 and res.assembly.element("b").splits == (0.001, s)
    assert res.targets[0].active
    ref = solve_loaded_strip(length, modulus * width * t**3 / 12.0,
                             forces=[(s, (0.0, 0.6)), (length, (-1.5, -0.3))])
    assert modulus * t / 2.0 * ref.peak_curvature == pytest.approx(sigma, rel=1e-5)
