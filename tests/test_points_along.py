"""Points anywhere along a flexure (issue 13): their exact pose, loads and tendon guides on
them, against linear beam theory, the exact elastica and the same flexure split at the
points."""

import math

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
    Tendon,
    solve_equilibrium,
    tangent_stiffness,
)
from sc_casadi.reference.elastica import solve_elastica


@pytest.mark.parametrize("model", ["smooth_curvature", "discrete", "prbm"])
def test_a_point_at_the_full_length_is_the_tip_frame(model):
    f = Flexure("b", 1.3, 1.0, n=6, model=model, segments=8)
    q = np.random.default_rng(1).standard_normal(f.nq) * 0.6
    tip = f.transform(ca.DM(q), ca.DM(f.parameters()))
    at = f.pose_at(ca.DM(q), ca.DM(f.parameters()), 1.3)
    assert np.allclose([float(v) for v in at], [float(v) for v in tip], atol=1e-14)


def test_the_pose_along_a_smooth_flexure_is_its_integrated_centre_line():
    f = Flexure("b", 2.0, 1.0, n=8)
    q = np.array([2.5, -1.0, 0.7, 0.3, -0.2, 0.1, 0.05, -0.02])
    xs, ys = f.shape(q, num=101)
    for i in (10, 37, 50, 99):
        x, y, angle = (float(v) for v in f.pose_at(ca.DM(q), ca.DM(f.parameters()), i / 50))
        assert (x, y) == pytest.approx((xs[i], ys[i]), abs=1e-13)


@pytest.mark.parametrize("formulation", ["nested", "sparse"])
def test_a_mid_span_force_deflects_the_tip_by_linear_beam_theory_exactly(formulation):
    """Tip deflection P a^2 (3L - a) / (6 EI) is a linear functional of a curvature weight
    (L - s) in every basis from n = 2, so the Galerkin answer is exact; the point's own
    P a^3 / (3 EI) has a weight kinked at the point, where the strip is split (issue 24), so
    it is exact too (unsplit it converged as n grew)."""
    length, ei, force, a = 1.0, 1.0, 1e-6, 0.6
    for n in (2, 4, 8):
        chain = Chain([Flexure("beam", length, ei, n=n)],
                      points={"mid": Point("beam", s=a), "tip": Point("beam")})
        eq = solve_equilibrium(chain, [Force("mid", (0.0, force))], formulation=formulation)
        assert eq.converged and eq.stable
        tip = force * a**2 * (3 * length - a) / (6 * ei)
        assert eq.points["tip"].y == pytest.approx(tip, rel=1e-9)
        assert eq.points["mid"].y == pytest.approx(force * a**3 / (3 * ei), rel=1e-9)


def test_a_large_mid_span_force_matches_the_exact_elastica_of_the_loaded_part():
    """Beyond the load the strip is straight, so the exact answer is the elastica of length a
    under a tip force, extended along its tip tangent."""
    length, a, force = 1.0, 0.5, (0.0, 8.0)
    ref = solve_elastica(force, length=a)
    expect = (ref.tip_x + (length - a) * math.cos(ref.tip_angle),
              ref.tip_y + (length - a) * math.sin(ref.tip_angle))
    chain = Chain([Flexure("beam", length, 1.0, n=16)],
                  points={"load": Point("beam", s=a), "tip": Point("beam")})
    eq = solve_equilibrium(chain, [Force("load", force)])
    assert eq.converged and eq.stable
    assert eq.points["load"].x == pytest.approx(ref.tip_x, abs=2e-4)
    assert eq.points["load"].y == pytest.approx(ref.tip_y, abs=2e-4)
    assert math.hypot(eq.points["tip"].x - expect[0], eq.points["tip"].y - expect[1]) < 5e-4
    assert eq.points["tip"].angle == pytest.approx(ref.tip_angle, abs=1e-3)


def guided(n):
    return Chain([Flexure("f", 1.0, 1.0, n=n)],
                 points={"a": Point("base", (0.0, 0.05)), "g1": Point("f", (0.0, 0.05), s=0.3),
                         "g2": Point("f", (0.0, 0.05), s=0.7), "t": Point("f", (0.0, 0.05)),
                         "tip": Point("f")})


def split(n=3):
    return Chain([Flexure("f1", 0.3, 1.0, n=n), Flexure("f2", 0.4, 1.0, n=n),
                  Flexure("f3", 0.3, 1.0, n=n)],
                 points={"a": Point("base", (0.0, 0.05)), "g1": Point("f1", (0.0, 0.05)),
                         "g2": Point("f2", (0.0, 0.05)), "t": Point("f3", (0.0, 0.05)),
                         "tip": Point("f3")})


def test_a_tendon_guided_along_a_flexure_is_the_flexure_split_at_the_guides():
    """The strip is split at the guides (issue 24): with the same n per stretch it is the
    chain of three flexures joined at the guides, to rounding, at every n."""
    route = ["a", "g1", "g2", "t"]
    for n in (3, 6):
        ref = solve_equilibrium(split(n), [Tendon(1.0, route)])
        eq = solve_equilibrium(guided(n), [Tendon(1.0, route)])
        assert eq.converged and eq.stable
        assert math.hypot(eq.points["tip"].x - ref.points["tip"].x,
                          eq.points["tip"].y - ref.points["tip"].y) < 1e-13


def test_the_stiffness_at_a_point_along_a_flexure_is_the_linear_beams_exactly():
    """Compliance at arc length a = L/2 of a cantilever: lateral a^3 / (3 EI), rotational
    a / EI. The point splits the strip (issue 24): the part before it carries a linear
    (force) or constant (moment) curvature, in the span of every stretch's series from n = 2,
    and the part after it none, so both are exact to rounding at every n (unsplit, the
    moment's curvature jump converged as 1/n)."""
    for n in (2, 6, 12):
        chain = Chain([Flexure("beam", 1.0, 1.0, n=n)], points={"mid": Point("beam", s=0.5)})
        c = tangent_stiffness(solve_equilibrium(chain), at="mid").cartesian_compliance
        assert c[1, 1] == pytest.approx(0.5**3 / 3, rel=1e-11)
        assert c[2, 2] == pytest.approx(0.5, rel=1e-11)


def test_a_point_along_needs_a_flexure_and_an_arc_length_within_it():
    beam = Flexure("beam", 1.0, 1.0)
    with pytest.raises(ModelError, match="frame must be a flexure; 'arm' is a link"):
        Chain([beam, Link("arm", 0.5)], points={"p": Point("arm", s=0.2)})
    with pytest.raises(ModelError, match="beyond the length 1.0 of flexure 'beam'"):
        Chain([beam], points={"p": Point("beam", s=1.5)})
    with pytest.raises(ModelError, match="must be >= 0"):
        Point("beam", s=-0.1)


def test_a_moment_at_a_point_along_bends_only_the_part_before_it():
    """A moment M at arc length a: the strip is an arc of radius EI/M up to a and straight
    beyond, so the tip angle is M a / EI exactly; the strip is split at the point (issue
    24), so the arc and the straight part are each in their stretch's span: exact at every
    n, the tip's position too."""
    m, a = 0.8, 0.4
    for n in (4, 12):
        chain = Chain([Flexure("beam", 1.0, 1.0, n=n)],
                      points={"mid": Point("beam", s=a), "tip": Point("beam")})
        eq = solve_equilibrium(chain, [Moment("mid", m)])
        assert eq.converged and eq.stable
        assert eq.points["tip"].angle == pytest.approx(m * a, rel=1e-9)
        chord = 2 * math.sin(m * a / 2) / m
        assert eq.points["tip"].x == pytest.approx(
            chord * math.cos(m * a / 2) + (1 - a) * math.cos(m * a), abs=1e-12)


def test_springs_closures_and_contacts_take_points_along_a_flexure():
    """A cantilever propped at mid-span by a roller (a slider closure on the ground's x axis)
    deflects at its tip by 7 P L^3 / (96 EI) (linear beam theory; the prop kinks the
    curvature, where the strip is split, so n = 4 is within 1e-6, the load's geometric
    nonlinearity); a stiff vertical spring there, long enough to leave the axial motion
    free, props it alike; a disc touching the strip there carries the load as a contact."""
    from sc_casadi import Circle, Closure, Contact, Mechanism, Spring

    beam = Chain([Flexure("beam", 1.0, 1.0, n=4)],
                 points={"mid": Point("beam", s=0.5), "tip": Point("beam")})
    anchor = {"ground": Point("base", (0.5, 0.0))}
    propped = Mechanism({"c": beam}, points=anchor,
                        constraints={"prop": Closure("mid", "ground", kind="slider")})
    eq = solve_equilibrium(propped, [Force("tip", (0.0, 1e-3))])
    assert eq.converged and abs(eq.points["mid"].y) < 1e-10
    assert eq.points["tip"].y == pytest.approx(7e-3 / 96, rel=1e-6)
    sprung = Mechanism({"c": beam}, points={"far": Point("base", (0.5, -100.0))},
                       springs={"s": Spring("mid", "far", 1e6)})
    eq2 = solve_equilibrium(sprung, [Force("tip", (0.0, 1e-3))])
    assert eq2.converged
    assert eq2.points["tip"].y == pytest.approx(eq.points["tip"].y, rel=1e-4)
    touching = Mechanism({"c": beam}, constraints={
        "disc": Contact("mid", Circle((0.5, 0.2), 0.2))})
    eq3 = solve_equilibrium(touching, [Force("tip", (0.0, 1e-2))])
    assert eq3.converged and eq3.reactions["disc"]["active"]
    assert eq3.points["mid"].y == pytest.approx(0.0, abs=1e-9)
