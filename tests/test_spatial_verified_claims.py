"""Verified means right on the spatial model, over adversarial (random but seeded) cases.

Every number a spatial answer reports is held against the independent Kirchhoff-rod
shooting reference (:mod:`sc_casadi.reference.rod`, its tip moment the model's conservative
moment about a fixed axis, ``axis_moment``): cantilevers with random ``GJ : EI_y : EI_z``
(a rectangular section up to 20 : 1 in width, so ``EI_y / EI_z`` up to 400), random rest
curvature and rest twist, a tip force and a tip moment in random directions and the strip's
self weight in a random direction, bent from a little up to past 90 degrees and twisted.

* The truncation estimate (``n`` against ``n + 2``) is within ``ESTIMATE_FACTOR`` of the
  true error of the tip position, the tip rotation and the worst peak (bending curvature,
  twist rate, normal, shear and equivalent stress, written out here from the reference's
  curvatures), so that an answer said to be within a tolerance is (checked at every
  tolerance from 1e-2 to 1e-8); the same for a two-strip Denavit-Hartenberg chain with a
  point along a strip (the rods shot together across the link), and for ``n: auto`` at
  1e-4 (both in the slow run).
* The reported quaternion is the rod's rotation's, up to the sign every unit quaternion
  carries, to half the rotation's error, rolled up to a half turn (where ``w`` changes
  sign).
* The 6 x 6 compliance of a bent, twisted strip (``tangent_stiffness``) is the finite
  difference of the rod's tip pose (x, y, z and the world rotation vector) under small
  extra tip forces and world moments.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm, logm
from scipy.optimize import root

from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint, solve_equilibrium
from sc_casadi.analysis.defaults import ESTIMATE_FACTOR
from sc_casadi.analysis.spatial import rotation_angle, spatial_to_tolerance, spatial_truncation
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.model.se3 import quaternion
from sc_casadi.model.spatial import SpatialLink, torsion_stress_factor
from sc_casadi.model.spatial_loads import SpatialGravity, SpatialMoment
from sc_casadi.reference.rod import axis_moment, integrate_rod, solve_rod

TOLERANCES = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8)


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _case(seed):
    """A random strip (a rectangular section: E, width, thickness, nu) and its loads."""
    rng = np.random.default_rng(seed)
    length = 10 ** rng.uniform(-1, 0.5)
    thick = length * 10 ** rng.uniform(-3, -1.5)
    sec = {"E": 10 ** rng.uniform(8, 11), "thickness": thick,
           "width": thick * 10 ** rng.uniform(-1.3, 1.3), "nu": rng.uniform(0.0, 0.45)}
    rest = rng.normal(size=3) * rng.uniform(0.0, 1.5) / length
    f = SpatialFlexure.from_section("b", length, n=3, rest_curvature=tuple(rest),
                                    mass_per_length=1.0, **sec)
    soft = min(f.EI_y, f.EI_z)
    force = _unit(rng) * rng.uniform(0.2, 2.0) * soft / length ** 2
    moment = _unit(rng) * rng.uniform(0.0, 1.5) * min(f.GJ, soft) / length
    weight = _unit(rng) * rng.uniform(0.0, 2.0) * soft / length ** 3
    return f, force, moment, weight


def _solve(f, force, moment, weight):
    chain = SpatialChain([f], points={"tip": SpatialPoint("b")})
    return solve_equilibrium(chain, [SpatialForce("tip", tuple(force)),
                                     SpatialMoment("tip", tuple(moment)),
                                     SpatialGravity(tuple(weight))])


def _reference(f, res, force, moment, weight):
    rest = np.asarray(f.rest_curvature)
    stiff = np.array((f.GJ, f.EI_y, f.EI_z))
    start = stiff * (f.curvature_numeric(res.q["b"], [0.0])[:, 0] - rest)
    ref = solve_rod(f.length, tuple(stiff), force=force, moment=moment, rest=tuple(rest),
                    conservative_moment=True, m0=start, num=4001, distributed=weight)
    assert ref.success, ref.residual
    return ref


def _reference_peaks(f, ref):
    """The peaks of the rod's curvatures, the stress written out (model/spatial.py's
    documented equivalent stress sqrt(sigma^2 + 3 tau^2), sigma both bendings at a corner)."""
    u = ref.u - np.asarray(f.rest_curvature)[:, None]
    sigma = f.E * (np.abs(u[1]) * f.width / 2 + np.abs(u[2]) * f.thickness / 2)
    tau = f.G * np.abs(u[0]) * torsion_stress_factor(f.width, f.thickness)
    return {"max_curvature": np.max(np.hypot(u[1], u[2])),
            "max_twist_rate": np.max(np.abs(u[0])),
            "max_normal_stress": np.max(sigma), "max_shear_stress": np.max(tau),
            "max_stress": np.max(np.sqrt(sigma ** 2 + 3 * tau ** 2))}


# seeds whose tips turn 0.74 to 2.95 rad (past 90 degrees), rest curvature up to 2.6 / L,
# sections EI_y : EI_z 215 : 1 (1), 2.7 : 1 (3), 1 : 4.5 (6); in the slow run 1 : 17 (13,
# turned 2.95 rad) and 75 : 1 (14)
SEEDS = (1, 3, 6, pytest.param(13, marks=pytest.mark.slow),
         pytest.param(14, marks=pytest.mark.slow))


def check_verdict(res, true, length):
    """The estimate of ``res`` against its ``true`` errors (position / length, angle in
    rad, worst relative peak), at every tolerance of TOLERANCES (its numbers do not depend
    on the tolerance): neither optimistic nor pessimistic by more than its factor; where it
    says within the tolerance, every true error within it, and where not, one above a
    factor squared below it."""
    solved = spatial_truncation(res)
    assert solved.converged
    for tol in TOLERANCES:
        est = replace(solved, tolerance=tol)
        estimate = {"position": est.max_position / length, "angle": est.max_angle,
                    "peaks": est.max_stress}
        for key, value in true.items():
            assert value / ESTIMATE_FACTOR <= estimate[key] <= ESTIMATE_FACTOR * value, (
                key, value, estimate[key])
        if est.within_tolerance:   # verified: every reported number within the tolerance
            assert max(true.values()) <= tol, (tol, true)
        else:
            assert max(true.values()) > tol / ESTIMATE_FACTOR ** 2, (tol, true)


@pytest.mark.parametrize("seed", SEEDS)
def test_spatial_verified_answer_is_within_its_tolerance_for_random_twisted_strips(seed):
    f, force, moment, weight = _case(seed)
    res = _solve(f, force, moment, weight)
    assert res.converged
    ref = _reference(f, res, force, moment, weight)
    tip, length = res.points["tip"], f.length
    true = {"position": np.linalg.norm(tip.position - ref.tip) / length,
            "angle": rotation_angle(tip.rotation, ref.tip_rotation)}
    peaks = res.flexures["b"]
    true["peaks"] = max(abs(getattr(peaks, k) - v) / v
                        for k, v in _reference_peaks(f, ref).items())
    check_verdict(res, true, length)


def _quaternion_error(qa, qb):
    qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    return min(np.linalg.norm(qa - qb), np.linalg.norm(qa + qb))


@pytest.mark.parametrize("turn", [0.3, 0.75, 1.0 - 1e-7, 1.0, 1.0 + 1e-7])
def test_spatial_quaternion_is_the_rod_rotation_up_to_sign_rolled_to_half_a_turn(turn):
    # a tip moment in the compliant plane plus an out-of-plane force: bent both ways and
    # twisted, the tip turned by about `turn` half turns (at 1 the quaternion's w changes
    # sign); stiff out of plane and in torsion (GJ = 0.8, EI_y = 2 EI_z loses the in-plane
    # roll-up's stability under this moment near 0.7 half turns, the rod's shooting too)
    stiff = (6.0, 10.0, 1.0)
    f = SpatialFlexure("b", 1.0, *stiff, n=3)
    moment = np.array((0.0, 0.0, math.pi * turn))
    force = np.array((0.0, 0.0, 0.05))
    chain = SpatialChain([f], points={"tip": SpatialPoint("b")})
    res = solve_equilibrium(chain, [SpatialForce("tip", tuple(force)),
                                    SpatialMoment("tip", tuple(moment))])
    assert res.converged and res.stable
    ref = solve_rod(1.0, stiff, force=force, moment=moment, conservative_moment=True,
                    m0=np.array(stiff) * f.curvature_numeric(res.q["b"], [0.0])[:, 0], num=3)
    assert ref.success
    tip = res.points["tip"]
    q = np.asarray(tip.quaternion)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-14 and q[0] >= 0.0
    assert np.allclose(q, quaternion(tip.rotation), rtol=0, atol=1e-15)
    angle = rotation_angle(tip.rotation, ref.tip_rotation)
    est = spatial_truncation(res, tolerance=1e-6)
    # |q_a -+ q_b| = 2 sin(angle / 4): the quaternion's error is half the rotation's
    assert _quaternion_error(q, quaternion(ref.tip_rotation)) <= 0.5 * angle * (1 + 1e-6) + 1e-15
    assert angle <= ESTIMATE_FACTOR * est.max_angle


def _vee(a):
    return np.array([a[2, 1], a[0, 2], a[1, 0]])


def _rod_tip(f, force, moment, extra, m0):
    """The rod's tip (position, rotation) under ``force`` and the conservative ``moment``,
    plus a world tip moment ``extra``; its base moment (world)."""
    rest = np.asarray(f.rest_curvature)
    stiff = (f.GJ, f.EI_y, f.EI_z)
    tip_moment = axis_moment(moment, expm(f.length * np.array(
        [[0, -rest[2], rest[1]], [rest[2], 0, -rest[0]], [-rest[1], rest[0], 0]])))
    scale = np.linalg.norm(moment) + np.linalg.norm(force) * f.length

    def run(m, num=2):
        return integrate_rod(f.length, stiff, m * scale, force, rest, num=num, rtol=1e-13,
                             atol=1e-15 * scale)

    def residual(m):
        _, _, rots, ms = run(m)
        return (ms[:, -1] - tip_moment(rots[-1]) - extra) / scale

    sol = root(residual, np.asarray(m0) / scale, method="hybr", options={"xtol": 1e-15})
    assert np.max(np.abs(residual(sol.x))) < 1e-12
    _, p, rots, _ = run(sol.x)
    return p[:, -1], rots[-1], sol.x * scale


def test_spatial_tangent_stiffness_6x6_is_the_finite_difference_of_the_rod_tip_pose():
    # a strip 3 : 1 in its section, rest curvature and twist, bent past 50 degrees and
    # twisted by an oblique force and moment
    f = SpatialFlexure.from_section("b", 0.2, E=2e9, width=0.006, thickness=0.002, nu=0.3,
                                    n=5, rest_curvature=(0.8, -1.0, 2.0))
    soft = f.EI_z
    force = np.array((-0.3, 1.2, 0.5)) * soft / f.length ** 2
    moment = np.array((0.4, -0.2, 0.3)) * soft / f.length
    chain = SpatialChain([f], points={"tip": SpatialPoint("b")})
    res = solve_equilibrium(chain, [SpatialForce("tip", tuple(force)),
                                    SpatialMoment("tip", tuple(moment))])
    assert res.converged and res.stable
    est = spatial_truncation(res, tolerance=1e-6)
    compliance = np.asarray(tangent_stiffness(res, at="tip").cartesian_compliance)
    rest = np.asarray(f.rest_curvature)
    m0 = np.array((f.GJ, f.EI_y, f.EI_z)) * (f.curvature_numeric(res.q["b"], [0.0])[:, 0]
                                             - rest)
    p0, r0, m0 = _rod_tip(f, force, moment, np.zeros(3), m0)
    assert np.linalg.norm(p0 - res.points["tip"].position) <= 2 * est.max_position + 1e-12
    assert rotation_angle(np.eye(3), r0) > 0.9  # the tip turned past 50 degrees
    hf, hm = 1e-4 * soft / f.length ** 2, 1e-4 * soft / f.length
    fd = np.zeros((6, 6))
    for j in range(6):
        pose = []
        for sign in (1.0, -1.0):
            df, dm = np.zeros(3), np.zeros(3)
            (df if j < 3 else dm)[j % 3] = sign * (hf if j < 3 else hm)
            p, r, _ = _rod_tip(f, force + df, moment, dm, m0)
            pose.append((p, r))
        h = 2 * (hf if j < 3 else hm)
        fd[:3, j] = (pose[0][0] - pose[1][0]) / h
        fd[3:, j] = _vee(np.real(logm(pose[0][1] @ pose[1][1].T))) / h
    # each block against its own size (x, y, z per force and moment, rotation the same)
    for rows in (slice(0, 3), slice(3, 6)):
        for cols in (slice(0, 3), slice(3, 6)):
            block, want = compliance[rows, cols], fd[rows, cols]
            assert np.max(np.abs(block - want)) <= 2e-6 * np.max(np.abs(want)), (rows, cols)
    assert np.allclose(compliance, compliance.T, rtol=0, atol=1e-12 * np.max(np.abs(compliance)))


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _chain_reference(flexures, dh, force, moment, weight, m0, num=2001):
    """Two rods joined by a rigid Denavit-Hartenberg link, shot together on the base moment:
    across the link the moment moves by the lever of the force beyond it, -(p_b - p_a) x n;
    each rod's internal force its tip force and the self weight beyond it. Returns each
    rod's ``(s, p, R, m)``."""
    (f1, f2), (d, th, a, al) = flexures, dh
    th, al = math.radians(th), math.radians(al)
    link_r, link_p = _rz(th) @ _rx(al), np.array([a * math.cos(th), a * math.sin(th), d])
    hat = [np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]]) * f.length
           for f, u in ((f, np.asarray(f.rest_curvature)) for f in flexures)]
    tip_moment = axis_moment(moment, expm(hat[0]) @ link_r @ expm(hat[1]))
    scale = np.linalg.norm(force) * (f1.length + f2.length) + np.linalg.norm(moment)
    beyond = force + weight * f2.length

    def run(m, num=2):
        one = integrate_rod(f1.length, (f1.GJ, f1.EI_y, f1.EI_z), m * scale, beyond,
                            f1.rest_curvature, num=num, distributed=weight)
        pa, ra = one[1][:, -1], one[2][-1]
        pb = pa + ra @ link_p
        two = integrate_rod(f2.length, (f2.GJ, f2.EI_y, f2.EI_z),
                            one[3][:, -1] - np.cross(pb - pa, beyond), force, f2.rest_curvature,
                            base_rotation=ra @ link_r, base_position=pb, num=num,
                            distributed=weight)
        return one, two

    def residual(m):
        _, two = run(m)
        return (two[3][:, -1] - tip_moment(two[2][-1])) / scale

    sol = root(residual, np.asarray(m0) / scale, method="hybr", options={"xtol": 1e-15})
    assert np.max(np.abs(residual(sol.x))) < 1e-11
    return run(sol.x, num)


@pytest.mark.slow   # (some 30 s: its n + 2 model, 45 coordinates, builds its exact Hessian)
def test_spatial_verified_answer_of_a_two_strip_dh_chain_is_within_its_tolerance():
    # two different strips (sections 4 : 1 and 1 : 3, rest curvature and twist) joined by
    # an oblique Denavit-Hartenberg link, a point along the first, loaded at the tip by an
    # oblique force and moment and by their self weight: every point's pose and every peak
    # of both strips against the rods shot together
    f1 = SpatialFlexure.from_section("b1", 0.1, E=2e9, width=0.004, thickness=0.001, nu=0.3,
                                     n=3, rest_curvature=(2.0, -3.0, 4.0), mass_per_length=1.0)
    f2 = SpatialFlexure.from_section("b2", 0.08, E=1e9, width=0.001, thickness=0.003, nu=0.4,
                                     n=3, rest_curvature=(-1.0, 5.0, 2.0), mass_per_length=1.0)
    dh = (0.01, 35.0, 0.03, -60.0)
    soft, total = f1.EI_z, 0.18
    force = np.array((0.2, -0.6, 0.4)) * soft / total ** 2
    moment = np.array((-0.1, 0.3, 0.2)) * soft / total
    weight = np.array((0.0, 0.0, -1.5)) * soft / total ** 3
    chain = SpatialChain([f1, SpatialLink("l", dh=dh), f2],
                         points={"tip": SpatialPoint("b2"), "knee": SpatialPoint("b1"),
                                 "along": SpatialPoint("b1", s=0.04)})
    res = solve_equilibrium(chain, [SpatialForce("tip", tuple(force)),
                                    SpatialMoment("tip", tuple(moment)),
                                    SpatialGravity(tuple(weight))])
    assert res.converged and res.stable
    m0 = np.array((f1.GJ, f1.EI_y, f1.EI_z)) * (
        f1.curvature_numeric(res.q["b1"], [0.0])[:, 0] - np.asarray(f1.rest_curvature))
    one, two = _chain_reference((f1, f2), dh, force, moment, weight, m0)
    k = int(np.argmin(np.abs(one[0] - 0.04)))
    assert abs(one[0][k] - 0.04) < 1e-15
    want = {"tip": (two[1][:, -1], two[2][-1]), "knee": (one[1][:, -1], one[2][-1]),
            "along": (one[1][:, k], one[2][k])}
    length = chain.characteristic_length()
    true = {"position": max(np.linalg.norm(res.points[n].position - p) for n, (p, _) in
                            want.items()) / length,
            "angle": max(rotation_angle(res.points[n].rotation, r) for n, (_, r) in
                         want.items())}
    peaks = []
    for f, rod in ((f1, one), (f2, two)):
        u = np.array([np.asarray(f.rest_curvature) + rod[2][i].T @ rod[3][:, i]
                      / np.array((f.GJ, f.EI_y, f.EI_z)) for i in range(len(rod[0]))]).T

        class Rod:
            pass
        r = Rod()
        r.u = u
        peaks += [abs(getattr(res.flexures[f.name], key) - v) / v
                  for key, v in _reference_peaks(f, r).items()]
    true["peaks"] = max(peaks)
    assert max(true.values()) > 1e-6    # (n = 3: a real truncation error to estimate)
    check_verdict(res, true, length)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 6])
def test_spatial_n_auto_answer_is_within_its_tolerance_for_random_twisted_strips(seed):
    # n: auto at 1e-4 from n = 3 (it ends at n = 7: the peaks, not the tip, decide) says
    # within_tolerance, and every reported number is, against the rod
    f, force, moment, weight = _case(seed)
    res, est = spatial_to_tolerance(_solve(f, force, moment, weight), tolerance=1e-4)
    assert res.converged and est.within_tolerance
    fine = res.chain.element("b")
    assert max(fine.n) > 3
    ref = _reference(fine, res, force, moment, weight)
    tip = res.points["tip"]
    assert np.linalg.norm(tip.position - ref.tip) / f.length <= 1e-4
    assert rotation_angle(tip.rotation, ref.tip_rotation) <= 1e-4
    peaks = res.flexures["b"]
    worst = max(abs(getattr(peaks, k) - v) / v for k, v in _reference_peaks(fine, ref).items())
    assert est.max_stress / ESTIMATE_FACTOR <= worst <= min(1e-4, ESTIMATE_FACTOR * est.max_stress)
