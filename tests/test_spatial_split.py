"""Spatial flexures split at the points along them (as planar ones are since #24): each
stretch its own series, the split arc length a parameter. A force or a tendon at an interior
point then converges spectrally in n, as a tip load does, against the shooting references
(sc_casadi.reference.rod: solve_rod with loads along, solve_tendon_rod through disks)."""

import casadi as ca
import numpy as np
import pytest

from sc_casadi import (
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialPoint,
    SpatialTendon,
    solve_equilibrium,
)
from sc_casadi.analysis.spatial import spatial_truncation
from sc_casadi.errors import ModelError
from sc_casadi.plotting.spatial import centre_lines
from sc_casadi.reference.rod import RodTendon, solve_rod, solve_tendon_rod

STIFF = (0.7, 1.3, 1.0)
FORCE = (0.0, 0.6, 0.9)


def _strip(n, points):
    return SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=n)], points=points)


def test_split_strip_is_the_chain_of_its_two_stretches_exactly():
    split = _strip(3, {"mid": SpatialPoint("beam", (0.0, 0.01, 0.02), s=0.4),
                       "tip": SpatialPoint("beam")})
    two = SpatialChain([SpatialFlexure("a", 0.4, *STIFF, n=3),
                        SpatialFlexure("b", 0.6, *STIFF, n=3)],
                       points={"mid": SpatialPoint("a", (0.0, 0.01, 0.02)),
                               "tip": SpatialPoint("b")})
    beam = split.element("beam")
    assert beam.splits == (0.4,) and beam.stretches == 2 and beam.nq == 18
    q = np.random.default_rng(3).normal(size=18) * 0.4
    _, pa, ea = split.model().evaluate(q, split.parameters())
    _, pb, eb = two.model().evaluate(q, two.parameters())
    for name in ("mid", "tip"):
        assert np.abs(pa[name].position - pb[name].position).max() < 1e-14
        assert np.abs(pa[name].rotation - pb[name].rotation).max() < 1e-14
    assert ea == pytest.approx(eb, rel=1e-14)
    # the curvature read per stretch (stress, plots): stretch b's series from s = 0.4 on
    s = np.array([0.1, 0.39, 0.41, 0.9])
    u = beam.curvature_numeric(q, s)
    ua = two.element("a").curvature_numeric(q[:9], s[:2])
    ub = two.element("b").curvature_numeric(q[9:], s[2:] - 0.4)
    assert np.allclose(u, np.c_[ua, ub], rtol=0, atol=1e-14)
    # the 3-D plot's centre line (24 stations per flexure) reads each stretch: at s = 0.5,
    # 0.1 into stretch b, and at the tip
    line = centre_lines(split, q)
    b, frame_a = two.element("b"), two.model().evaluate(q, two.parameters())[0]["a"]
    qs, ps = ca.SX.sym("q", 9), ca.SX.sym("p", b.n_parameters)
    at = ca.Function("at", [qs, ps], [b.pose_at(qs, ps, 0.1)[1]])
    local = np.array(at(q[9:], b.parameters())).ravel()
    half = frame_a.position + frame_a.rotation @ local
    assert np.abs(line[:, 12] - half).max() < 1e-14
    assert np.abs(line[:, -1] - pb["tip"].position).max() < 1e-14


def test_split_arc_length_is_a_parameter_one_graph_for_every_s():
    a = _strip(2, {"mid": SpatialPoint("beam", s=0.3), "tip": SpatialPoint("beam")})
    b = _strip(2, {"mid": SpatialPoint("beam", s=0.7), "tip": SpatialPoint("beam")})
    assert a.structure() == b.structure() and a.model() is b.model()
    ref = SpatialChain([SpatialFlexure("x", 0.7, *STIFF, n=2),
                        SpatialFlexure("y", 0.3, *STIFF, n=2)],
                       points={"mid": SpatialPoint("x"), "tip": SpatialPoint("y")})
    q = np.linspace(-0.5, 0.6, 12)
    got = b.model().evaluate(q, b.parameters())[1]["tip"].position
    assert np.abs(got - ref.model().evaluate(q, ref.parameters())[1]["tip"].position).max() \
        < 1e-14


def test_points_in_the_same_stretch_order_key_the_graph():
    # two splits named in the other order give another structure, not the first's graph
    a = _strip(2, {"p": SpatialPoint("beam", s=0.3), "r": SpatialPoint("beam", s=0.6)})
    b = _strip(2, {"p": SpatialPoint("beam", s=0.6), "r": SpatialPoint("beam", s=0.3)})
    assert a.structure() != b.structure()
    q = np.linspace(-0.4, 0.5, 18)
    pa = a.model().evaluate(q, a.parameters())[1]
    pb = b.model().evaluate(q, b.parameters())[1]
    assert np.abs(pa["p"].position - pb["r"].position).max() < 1e-14


def test_split_flexure_without_its_arc_lengths_is_refused():
    beam = _strip(2, {"mid": SpatialPoint("beam", s=0.5)}).element("beam")
    with pytest.raises(ModelError, match="split arc lengths"):
        beam.transform(np.zeros(beam.nq), beam.parameters())
    with pytest.raises(ModelError, match="must increase strictly inside"):
        SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, splits=(0.5, 0.2))


def test_force_at_an_interior_point_converges_as_fast_as_a_tip_load():
    """Against the shooting rod with the force at s = 0.4: 2.6e-7, 3.0e-9, 2.1e-11 at
    n = 2, 3, 4 (measured), each step at least as large a drop as the tip load's."""
    ref_mid = solve_rod(1.0, STIFF, along=[(0.4, FORCE, (0.0, 0.0, 0.0))])
    ref_tip = solve_rod(1.0, STIFF, force=FORCE)
    assert ref_mid.success and ref_tip.success
    mid, tip = [], []
    for n in (2, 3, 4):
        chain = _strip(n, {"mid": SpatialPoint("beam", s=0.4), "tip": SpatialPoint("beam")})
        res = solve_equilibrium(chain, [SpatialForce("mid", FORCE)])
        assert res.converged and res.stable
        mid.append(np.linalg.norm(res.points["tip"].position - ref_mid.tip))
        assert np.linalg.norm(res.points["mid"].position
                              - ref_mid.p[:, np.argmin(abs(ref_mid.s - 0.4))]) <= 2 * mid[-1]
        one = _strip(n, {"tip": SpatialPoint("beam")})
        res = solve_equilibrium(one, [SpatialForce("tip", FORCE)])
        tip.append(np.linalg.norm(res.points["tip"].position - ref_tip.tip))
    assert mid[-1] < 1e-10
    for k in range(2):
        assert mid[k + 1] / mid[k] < 1.5 * tip[k + 1] / tip[k], (mid, tip)
        assert mid[k + 1] < mid[k] / 50, mid


def test_tendon_through_a_guide_along_the_strip_converges_to_the_disk_routed_rod():
    """A tendon anchored at the base, through a guide at s = 0.5 at an offset and tied at
    the tip: the rod of solve_tendon_rod with disks at 0.5 and 1 (the same straight route),
    against the split strip at n = 2, 3, 5 (measured 2.0e-5, 1.9e-10, 1.5e-15; n = 4 adds
    little to 3, the chord's lever arm being even about each stretch's middle)."""
    offset, tension = (0.05, 0.03), 2.0
    at = (0.0, *offset)
    ref = solve_tendon_rod(1.0, STIFF, [RodTendon(tension, offset)], disks=[0.5, 1.0])
    assert ref.success
    errors = []
    for n in (2, 3, 5):
        chain = _strip(n, {"g0": SpatialPoint("base", at), "g1": SpatialPoint("beam", at, s=0.5),
                           "g2": SpatialPoint("beam", at), "tip": SpatialPoint("beam")})
        res = solve_equilibrium(chain, [SpatialTendon(tension, ("g0", "g1", "g2"))])
        assert res.converged and res.stable
        errors.append(np.linalg.norm(res.points["tip"].position - ref.tip))
    assert np.linalg.norm(ref.tip - [1.0, 0.0, 0.0]) > 0.05   # a large deflection
    assert errors[1] < errors[0] / 1e4 and errors[2] < 1e-13, errors


def test_truncation_estimate_of_a_split_strip_refines_every_stretch():
    chain = _strip(2, {"mid": SpatialPoint("beam", s=0.4), "tip": SpatialPoint("beam")})
    res = solve_equilibrium(chain, [SpatialForce("mid", FORCE)])
    est = spatial_truncation(res)
    assert est.converged
    assert est.refined.chain.element("beam").n == (4, 4, 4)
    assert est.refined.chain.element("beam").splits == (0.4,)
    true = np.linalg.norm(res.points["tip"].position
                          - solve_rod(1.0, STIFF, along=[(0.4, FORCE, (0, 0, 0))]).tip)
    assert true / 2 <= est.points["tip"].position <= 2 * true
