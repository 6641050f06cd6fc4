"""Verified means right on the rest of the spatial model, over random (seeded) mechanisms.

Every number a spatial mechanism's answer reports is held against an independent reference,
rods shot with scipy (``integrate_rod`` of :mod:`sc_casadi.reference.rod` on each flexure,
the boundary and joint conditions written out here and solved by ``root``), never the model:

* closures (ball, pin with a random axis, weld) between the tips of two cantilevers of
  random ``GJ : EI_y : EI_z`` and random base poses, or between a point along one (its
  flexure split there) and the other's tip: both rods shot together, the unknown closure
  force and moment among the unknowns (a pin's moment normal to its turned axis);
* a chain of a pin (random axis, torsional stiffness, rest angle), a Denavit-Hartenberg link,
  a pre-curved and pre-twisted flexure and a second Denavit-Hartenberg link, from a random
  base pose, its end point held by a plane or a sphere contact (the unknown normal force and
  the zero gap in the shooting) or by a spring to a ground point;
* a backbone of three flexures with disks, pulled by tendons through random 3-D routes (each
  route point at its own offset: helical and irregular, the anchor on the base) and a tip
  force: the rod shot disk to disk with each tendon pulling its route points toward their
  neighbours with its tension (the disk points fixed-point unknowns); the shipped continuum
  robot's estimate against the disk-routed tendon rod (``reference.rod.solve_tendon_rod``).

In each, the truncation estimate is within ``ESTIMATE_FACTOR`` of the true error of every
point's position and rotation; the reported reactions (closure force and moment, contact
force and normal force), the pin angle and the flexures' peaks are as accurate as the
estimate's verdict says (at every tolerance from 1e-3 to 1e-8 where it says within, every one
of them is within). Independently of any reference, the reactions obey what the joints are,
to round-off: a contact pushes along the surface normal at the reported point with no
moment, a ball carries no moment, a pin none about its axis; and the reactions turn with the
whole mechanism (its ground pose turned and shifted, its loads turned).
"""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares, root
from scipy.spatial.transform import Rotation

from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint, solve_equilibrium
from sc_casadi.analysis.defaults import ESTIMATE_FACTOR
from sc_casadi.analysis.spatial import rotation_angle, spatial_truncation
from sc_casadi.model.spatial import SpatialBase, SpatialLink, SpatialPin
from sc_casadi.model.spatial_constraints import (
    SpatialClosure,
    SpatialContact,
    SpatialPlane,
    SpatialSpring,
    Sphere,
    normals_of,
)
from sc_casadi.model.spatial_loads import SpatialTendon
from sc_casadi.model.spatial_mechanism import SpatialMechanism
from sc_casadi.reference.rod import RodTendon, integrate_rod, solve_tendon_rod
from sc_casadi.scenario import parse_scenario

TOLERANCES = (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8)


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _rpy(deg):
    """Rz(yaw) Ry(pitch) Rx(roll) of ``deg = (roll, pitch, yaw)`` (SpatialBase's)."""
    return Rotation.from_euler("ZYX", np.asarray(deg)[::-1], degrees=True).as_matrix()


def _end(rod, m0, force):
    """The rod's tip (position, rotation, moment) from its base moment ``m0`` (world)."""
    _, p, rots, m = integrate_rod(rod["length"], rod["stiff"], m0, force, rod["rest"],
                                  rod["R0"], rod["p0"], num=2, rtol=1e-13, atol=1e-16)
    return p[:, -1], rots[-1], m[:, -1]


def _shoot(residual, x0):
    sol = root(residual, x0, method="hybr", options={"xtol": 1e-15})
    x = sol.x
    if np.max(np.abs(residual(x))) > 1e-11:
        x = least_squares(residual, x, xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    assert np.max(np.abs(residual(x))) < 1e-11
    return x


def _base_moment(res, name, rod):
    """The model's base moment of flexure ``name`` (world): the shooting's start guess."""
    f = res.chain.element(name)
    u = f.curvature_numeric(res.q[name], [0.0])[:, 0] - np.asarray(rod["rest"])
    return rod["R0"] @ (np.asarray(rod["stiff"]) * u)


def _hold_reactions(res, solved, name, reference, scale):
    """The reported reaction ``name`` (force, moment) against ``reference`` (force, moment),
    relative to ``scale``: within ``ESTIMATE_FACTOR`` of its own change from the estimate's
    finer answer (n + 2), as the estimate holds the poses (a wrong wrench, the same in both
    answers, fails here though the verdict's bound is loose). Returns the relative errors."""
    got, fine = res.reactions[name], solved.refined.reactions[name]
    out = {}
    for k, ref in zip(("force", "moment"), reference):
        size = max(scale, float(np.linalg.norm(ref)))
        true = float(np.linalg.norm(np.subtract(got[k], ref))) / size
        change = float(np.linalg.norm(np.subtract(got[k], fine[k]))) / size
        assert true <= ESTIMATE_FACTOR * change + 1e-12, (k, true, change)
        out[k] = true
    return out


def _hold_claims(res, pose_errors, other_errors, reactions=()):
    """The estimate against the true errors: within ``ESTIMATE_FACTOR`` of each point's pose
    error (``pose_errors``: {point: (position, angle)}); where it says within a
    tolerance, every true error (poses, and ``other_errors``: pin angles, peaks; and the
    reactions ``(name, (force, moment), scale)`` held by :func:`_hold_reactions`) is
    within it."""
    solved = spatial_truncation(res)
    assert solved.converged
    other_errors = dict(other_errors)
    for name, reference, scale in reactions:
        other_errors.update({f"{name} {k}": v for k, v in
                             _hold_reactions(res, solved, name, reference, scale).items()})
    length = solved.length
    pose_errors = {k: (pos / length, ang) for k, (pos, ang) in pose_errors.items()}
    for name, (pos, ang) in pose_errors.items():
        est = solved.points[name]
        for true, e in ((pos, est.position / length), (ang, est.angle)):
            if true > 1e-13:   # (above round-off) neither optimistic nor pessimistic
                assert true / ESTIMATE_FACTOR <= e <= ESTIMATE_FACTOR * true, (name, true, e)
    worst = max([max(v) for v in pose_errors.values()] + list(other_errors.values()))
    # the verdict's bound (within a tolerance where it meets it): every number is within it,
    # the equivalent of the claim at every tolerance
    bound = ESTIMATE_FACTOR * max(solved.max_position / length, solved.max_angle,
                                  solved.max_stress)
    assert worst <= bound, (bound, pose_errors, other_errors)
    verdicts = []
    for tol in TOLERANCES:
        est = replace(solved, tolerance=tol)
        verdicts.append(est.within_tolerance)
        if est.within_tolerance:
            assert worst <= tol, (tol, pose_errors, other_errors)
    assert verdicts[0] and not verdicts[-1]   # the claim is held where it is made
    return verdicts


# ----------------------------------------------------------------------------------------
# closures between the tips of two cantilevers

def _closed_case(seed, kind, n=4):
    rng = np.random.default_rng(seed)
    sa = tuple(10 ** rng.uniform(-0.5, 0.5, size=3))
    sb = tuple(10 ** rng.uniform(-0.5, 0.5, size=3))
    deg = tuple(rng.uniform(-60, 60, size=3) + np.array([0.0, 0.0, 90.0]))
    rb = _rpy(deg)
    pb = np.array([1.0, 0.0, 0.0]) - rb[:, 0]   # b's tip meets a's at rest
    axis = _unit(rng)
    mech = SpatialMechanism(
        {"A": SpatialChain([SpatialFlexure("a", 1.0, *sa, n=n)],
                           points={"ta": SpatialPoint("a")}),
         "B": SpatialChain([SpatialFlexure("b", 1.0, *sb, n=n)],
                           points={"tb": SpatialPoint("b")}, base=SpatialBase(*pb, deg))},
        constraints={"j": SpatialClosure("ta", "tb", kind=kind, axis=tuple(axis))})
    force = _unit(rng) * rng.uniform(0.3, 2.0)
    rods = (dict(length=1.0, stiff=sa, rest=(0.0, 0.0, 0.0), R0=np.eye(3), p0=np.zeros(3)),
            dict(length=1.0, stiff=sb, rest=(0.0, 0.0, 0.0), R0=rb, p0=pb))
    return mech, force, rods, axis


def _closed_reference(kind, force, rods, axis, x0):
    """Both rods shot together: unknowns both base moments, the closure's force G and
    moment M on a's tip; a's tip loaded by F + G and M, b's by -G and -M."""
    ra, rb = rods
    e1, e2 = normals_of(axis)

    def residual(x):
        g, m = x[6:9], x[9:12]
        pa, rot_a, ma = _end(ra, x[0:3], force + g)
        pb, rot_b, mb = _end(rb, x[3:6], -g)
        if kind == "ball":
            joint = m
        elif kind == "pin":   # the axis held in a's body and b's; no moment about it
            na = rot_a @ axis
            joint = [(rot_b @ rb["R0"].T @ e1) @ na, (rot_b @ rb["R0"].T @ e2) @ na, m @ na]
        else:                 # weld: the rest relative rotation kept
            d = (rb["R0"].T @ ra["R0"]).T @ rot_b.T @ rot_a
            joint = 0.5 * np.array([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]])
        return np.r_[pa - pb, ma - m, mb + m, joint]

    x = _shoot(residual, x0)
    pa, rot_a, _ = _end(ra, x[0:3], force + x[6:9])
    pb, rot_b, _ = _end(rb, x[3:6], -x[6:9])
    return {"ta": (pa, rot_a), "tb": (pb, rot_b), "force": x[6:9], "moment": x[9:12]}


CLOSED = [("ball", 5), pytest.param("pin", 3, marks=pytest.mark.slow),
          pytest.param("weld", 5, marks=pytest.mark.slow)]


@pytest.mark.parametrize(("kind", "seed"), CLOSED)
def test_spatial_closure_reactions_and_poses_are_within_the_verdict_of_two_rods_shot_together(
        kind, seed):
    mech, force, rods, axis = _closed_case(seed, kind)
    res = solve_equilibrium(mech, [SpatialForce("ta", tuple(force))])
    assert res.converged
    rx = res.reactions["j"]
    g, m = np.array(rx["force"]), np.array(rx["moment"])
    x0 = np.r_[_base_moment(res, "a", rods[0]), _base_moment(res, "b", rods[1]), g, m]
    ref = _closed_reference(kind, force, rods, axis, x0)
    poses = {n: (float(np.linalg.norm(res.points[n].position - ref[n][0])),
                 rotation_angle(res.points[n].rotation, ref[n][1])) for n in ("ta", "tb")}
    scale = np.linalg.norm(force)   # the load (the closure's force and moment per length 1)
    _hold_claims(res, poses, {}, [("j", (ref["force"], ref["moment"]), scale)])
    # what the joint is, to round-off: a ball carries no moment, a pin none about its axis
    if kind == "ball":
        assert np.all(m == 0.0)
    if kind == "pin":
        assert abs(m @ (np.asarray(res.points["ta"].rotation) @ axis)) <= 1e-14 * np.linalg.norm(m)


# ----------------------------------------------------------------------------------------
# a pin, DH links, a pre-curved flexure; the end point on a contact or a spring

def _dh(d, theta_deg, a, alpha_deg):
    th, al = math.radians(theta_deg), math.radians(alpha_deg)
    ct, st, c, s = math.cos(th), math.sin(th), math.cos(al), math.sin(al)
    return (np.array([[ct, -st * c, st * s], [st, ct * c, -ct * s], [0.0, s, c]]),
            np.array([a * ct, a * st, d]))


def _chain_case(seed, held, n=4):
    rng = np.random.default_rng(seed)
    stiff = tuple(10 ** rng.uniform(-0.4, 0.4, size=3))
    rest = tuple(rng.normal(size=3) * 0.5)
    base = SpatialBase(*rng.uniform(-0.5, 0.5, size=3), tuple(rng.uniform(-90, 90, size=3)))
    axis, kpin, rest_deg = _unit(rng), 10 ** rng.uniform(-0.3, 0.7), rng.uniform(-40, 40)
    dh1 = (rng.uniform(-0.2, 0.2), rng.uniform(-60, 60), rng.uniform(0, 0.3), rng.uniform(-60, 60))
    dh2 = (rng.uniform(-0.2, 0.2), rng.uniform(-60, 60), rng.uniform(0, 0.3), rng.uniform(-60, 60))
    chain = SpatialChain([SpatialPin("p", axis=tuple(axis), stiffness=kpin,
                                     rest_angle_deg=rest_deg),
                          SpatialLink("l1", dh=dh1),
                          SpatialFlexure("f", 1.0, *stiff, n=n, rest_curvature=rest),
                          SpatialLink("l2", dh=dh2)], points={"P": SpatialPoint("l2")}, base=base)
    force = _unit(rng) * rng.uniform(0.3, 1.5) * min(stiff)
    spec = {"stiff": stiff, "rest": np.array(rest), "base": base, "axis": axis, "k": kpin,
            "rest_angle": math.radians(rest_deg), "dh1": _dh(*dh1), "dh2": _dh(*dh2)}
    p_rest = _chain_pose(spec, spec["rest_angle"], np.zeros(3), np.zeros(3))[0]
    ahead = force / np.linalg.norm(force)
    if held == "sphere":
        radius = rng.uniform(0.1, 0.5)
        spec["held"] = ("sphere", p_rest + ahead * (radius + 0.05), radius)
        con = {"c": SpatialContact("P", Sphere(tuple(spec["held"][1]), radius))}
        return SpatialMechanism({"C": chain}, constraints=con), force, spec
    if held == "plane":
        normal = -(ahead + 0.5 * _unit(rng))
        normal /= np.linalg.norm(normal)
        spec["held"] = ("plane", p_rest - 0.05 * normal, normal)
        con = {"c": SpatialContact("P", SpatialPlane(tuple(spec["held"][1]), tuple(normal)))}
        return SpatialMechanism({"C": chain}, constraints=con), force, spec
    anchor = p_rest + _unit(rng) * rng.uniform(0.2, 1.0)
    ks = 10 ** rng.uniform(-0.5, 0.5)
    spec["held"] = ("spring", anchor, ks, float(np.linalg.norm(anchor - p_rest)))
    return SpatialMechanism({"C": chain}, points={"G": SpatialPoint("base", at=tuple(anchor))},
                            springs={"s": SpatialSpring("P", "G", ks)}), force, spec


def _chain_rod(spec, theta):
    b = spec["base"]
    turned = _rpy(b.rpy_deg) @ Rotation.from_rotvec(spec["axis"] * theta).as_matrix()
    r1, t1 = spec["dh1"]
    pin = np.array([b.x, b.y, b.z])
    return dict(length=1.0, stiff=spec["stiff"], rest=spec["rest"], R0=turned @ r1,
                p0=pin + turned @ t1), pin, turned


def _chain_pose(spec, theta, m0, force):
    rod, _, _ = _chain_rod(spec, theta)
    tip, rot, m = _end(rod, m0, force)
    r2, t2 = spec["dh2"]
    return tip + rot @ t2, rot @ r2, tip, m


def _chain_reference(spec, force, x0):
    """Unknowns: the flexure's base moment, the pin angle, the contact's normal force, the
    end point (a fixed point: the contact's normal and the spring's force depend on it)."""
    held = spec["held"]

    def load(x):
        point, lam = x[5:8], x[4]
        if held[0] == "sphere":
            d = point - held[1]
            return force + lam * d / np.linalg.norm(d), np.linalg.norm(d) - held[2]
        if held[0] == "plane":
            return force + lam * held[2], held[2] @ (point - held[1])
        d = point - held[1]
        return force - held[2] * (np.linalg.norm(d) - held[3]) * d / np.linalg.norm(d), lam

    def residual(x):
        total, gap = load(x)
        point, _, tip, m = _chain_pose(spec, x[3], x[0:3], total)
        rod, pin, turned = _chain_rod(spec, x[3])
        about_pin = (turned @ spec["axis"]) @ (x[0:3] + np.cross(rod["p0"] - pin, total))
        return np.r_[m - np.cross(point - tip, total), about_pin - spec["k"] * (x[3] -
                     spec["rest_angle"]), gap, point - x[5:8]]

    x = _shoot(residual, x0)
    total, _ = load(x)
    point, rot, _, _ = _chain_pose(spec, x[3], x[0:3], total)
    return {"P": (point, rot), "angle": x[3], "normal": x[4], "contact": total - force}


# seeds whose contacts touch (the normal force over a tenth of the load); a spring
HELD = [("plane", 0), ("sphere", 2), pytest.param("spring", 4, marks=pytest.mark.slow)]


@pytest.mark.parametrize(("held", "seed"), HELD)
def test_spatial_pin_dh_chain_contact_force_and_pose_are_within_the_verdict_of_the_shot_rod(
        held, seed):
    mech, force, spec = _chain_case(seed, held)
    res = solve_equilibrium(mech, [SpatialForce("P", tuple(force))])
    assert res.converged
    rod, _, _ = _chain_rod(spec, float(res.q["p"][0]))
    rx = res.reactions.get("c")
    lam = rx["normal_force"] if rx else 0.0
    x0 = np.r_[_base_moment(res, "f", rod), res.q["p"][0], lam, res.points["P"].position]
    ref = _chain_reference(spec, force, x0)
    point = res.points["P"]
    poses = {"P": (float(np.linalg.norm(point.position - ref["P"][0])),
                   rotation_angle(point.rotation, ref["P"][1]))}
    scale = np.linalg.norm(force)
    others = {"pin angle": abs(float(res.q["p"][0]) - ref["angle"])}
    reactions = []
    if rx:
        assert rx["active"] and ref["normal"] > 0.1 * scale
        others["normal force"] = abs(lam - ref["normal"]) / scale
        reactions = [("c", (ref["contact"], np.zeros(3)), scale)]
        # frictionless, to round-off: along the surface normal at the reported point, no moment
        held_ = spec["held"]
        normal = (held_[2] if held_[0] == "plane" else
                  (point.position - held_[1]) / np.linalg.norm(point.position - held_[1]))
        assert np.abs(np.array(rx["force"]) - lam * normal).max() <= 1e-14 * scale
        assert np.all(np.array(rx["moment"]) == 0.0)
    _hold_claims(res, poses, others, reactions)


@pytest.mark.parametrize("held", ["plane", "sphere"])
def test_spatial_reactions_turn_with_the_whole_mechanism(held):
    # the ground pose turned and shifted, the loads turned: every position, rotation and
    # reaction turns with it (to round-off; the closures' references and the surface in the
    # ground frame turn with the ground, a load in world axes is given turned)
    mech, force, _ = _chain_case({"plane": 0, "sphere": 2}[held], held)
    deg, shift = (-40.0, 10.0, 70.0), np.array([0.1, 0.5, -0.3])
    turn = _rpy(deg)
    moved = SpatialMechanism(dict(mech.chains), constraints=dict(mech.constraints),
                             base=SpatialBase(*shift, deg))
    a = solve_equilibrium(mech, [SpatialForce("P", tuple(force))])
    b = solve_equilibrium(moved, [SpatialForce("P", tuple(turn @ force))])
    assert a.converged and b.converged
    pa, pb = a.points["P"], b.points["P"]
    assert np.abs(turn @ pa.position + shift - pb.position).max() < 1e-12
    assert np.abs(turn @ np.asarray(pa.rotation) - np.asarray(pb.rotation)).max() < 1e-12
    ra, rb = a.reactions["c"], b.reactions["c"]
    assert np.abs(turn @ ra["force"] - rb["force"]).max() < 1e-12 * np.linalg.norm(force)
    assert abs(ra["normal_force"] - rb["normal_force"]) < 1e-12 * np.linalg.norm(force)


# ----------------------------------------------------------------------------------------
# tendons through 3-D routes

def _tendon_case(seed, n=(3, 4, 4), disks=3):
    rng = np.random.default_rng(seed)
    segs = [dict(length=rng.uniform(0.2, 0.5), stiff=tuple(10 ** rng.uniform(-0.3, 0.3, size=3)),
                 rest=tuple(rng.normal(size=3) * 0.3)) for _ in range(disks)]
    points = {"tip": SpatialPoint(f"s{disks - 1}")}
    tendons, routes = [], []
    for t in range(rng.integers(1, 4)):
        names, offsets = [], []
        for k in range(disks + 1):
            off = np.r_[rng.uniform(-0.02, 0.02), rng.normal(size=2) * 0.06]
            points[f"t{t}_{k}"] = SpatialPoint("base" if k == 0 else f"s{k - 1}", at=tuple(off))
            names.append(f"t{t}_{k}")
            offsets.append(off)
        tension = rng.uniform(0.0, 3.0)
        tendons.append(SpatialTendon(tension, tuple(names)))
        routes.append((tension, offsets))
    chain = SpatialChain([SpatialFlexure(f"s{k}", g["length"], *g["stiff"], n=n,
                                         rest_curvature=g["rest"]) for k, g in enumerate(segs)],
                         points=points)
    return chain, tendons, _unit(rng) * rng.uniform(0.0, 1.0), segs, routes


def _tendon_sweep(segs, routes, force, m0, guess, num=2):
    """Base to tip: the disks' forces from the guessed route points ``guess[t][k]``; the
    frames at the disks, the moment left past the tip, the route points they give, and
    (``num`` > 2) each flexure's peak bending curvature and twist rate."""
    disks = len(segs)
    on_disk = [[] for _ in range(disks + 1)]
    for (tension, _), x in zip(routes, guess):
        for k in range(1, disks + 1):
            f = tension * (x[k - 1] - x[k]) / np.linalg.norm(x[k - 1] - x[k])
            if k < disks:
                f = f + tension * (x[k + 1] - x[k]) / np.linalg.norm(x[k + 1] - x[k])
            on_disk[k].append((x[k], f))
    rot, p, m = np.eye(3), np.zeros(3), np.asarray(m0, dtype=float)
    frames, peaks = [(rot, p)], []
    for k, g in enumerate(segs):
        beyond = force + sum((f for j in range(k + 1, disks + 1) for _, f in on_disk[j]),
                             np.zeros(3))
        _, pp, rr, mm = integrate_rod(g["length"], g["stiff"], m, beyond, g["rest"], rot, p,
                                      num=num, rtol=1e-13, atol=1e-16)
        u = np.array([rr[j].T @ mm[:, j] for j in range(len(rr))]).T / np.c_[g["stiff"]].T
        peaks.append((np.max(np.hypot(u[1], u[2])), np.max(np.abs(u[0]))))
        rot, p, m = rr[-1], pp[:, -1], mm[:, -1].copy()
        frames.append((rot, p))
        for x, f in on_disk[k + 1]:   # past disk k + 1 its loads' moment drops out
            m = m - np.cross(x - p, f)
    points = [[frames[k][1] + frames[k][0] @ off for k, off in enumerate(offs)]
              for _, offs in routes]
    return m, frames, np.array(points), peaks


@pytest.mark.slow   # 14 s of CPU: three flexures and their n + 2 built, the shooting
@pytest.mark.parametrize("seed", [3, 0])
def test_spatial_tendon_routes_in_3d_poses_and_peaks_are_within_the_verdict_of_the_shot_rod(seed):
    chain, tendons, force, segs, routes = _tendon_case(seed)
    res = solve_equilibrium(chain, tendons + [SpatialForce("tip", tuple(force))])
    assert res.converged
    rod0 = dict(R0=np.eye(3), stiff=segs[0]["stiff"], rest=segs[0]["rest"])
    guess = np.array([[res.points[n].position for n in t.route] for t in tendons])
    shape = guess.shape

    def residual(x):
        m, _, points, _ = _tendon_sweep(segs, routes, force, x[:3], x[3:].reshape(shape))
        return np.r_[m, np.ravel(points - x[3:].reshape(shape))]

    x = _shoot(residual, np.r_[_base_moment(res, "s0", rod0), guess.ravel()])
    _, frames, _, peaks = _tendon_sweep(segs, routes, force, x[:3], x[3:].reshape(shape),
                                        num=2001)
    poses = {}
    for k in range(len(segs)):   # every disk's frame, as a point on it
        got = res.frames[f"s{k}"]
        poses[f"t0_{k + 1}"] = (
            float(np.linalg.norm(res.points[f"t0_{k + 1}"].position - (
                frames[k + 1][1] + frames[k + 1][0] @ routes[0][1][k + 1]))),
            rotation_angle(got.rotation, frames[k + 1][0]))
    others = {}
    for k, (bend, twist) in enumerate(peaks):
        fl = res.flexures[f"s{k}"]
        others[f"s{k} curvature"] = abs(fl.max_curvature - bend) / bend
        others[f"s{k} twist"] = abs(fl.max_twist_rate - twist) / twist
    _hold_claims(res, poses, others)


@pytest.mark.slow   # 36 s: the shipped robot's eight flexures and their n + 2
def test_continuum_robot_truncation_estimate_is_its_true_error_against_the_tendon_rod():
    """The shipped robot (its file switches the estimate off for speed) asked for it: the
    tip estimate 6.578e-4 L against the true 6.578e-4 L of the disk-routed tendon rod
    (reference.rod.solve_tendon_rod), and not verified at 1e-3 (its bending peaks 4 % off)."""
    sc = parse_scenario((Path(__file__).resolve().parents[1] / "scenarios"
                         / "continuum-robot.yaml").read_text())
    res = solve_equilibrium(sc.chain, list(sc.loads))
    assert res.converged
    length, r = 0.2, 0.005
    rod = solve_tendon_rod(length, (2.214e-3, 2.945e-3, 2.945e-3),
                           (RodTendon(3.0, (r, 0.0)), RodTendon(1.5, (-0.0025, 0.004330127))),
                           disks=[length * k / 8 for k in range(1, 9)])
    assert rod.success
    true = float(np.linalg.norm(res.points["tip"].position - rod.tip)) / length
    est = spatial_truncation(res, tolerance=1e-3)
    assert est.converged and est.length == pytest.approx(length)
    tip = est.points["tip"].position / length
    assert true / ESTIMATE_FACTOR <= tip <= ESTIMATE_FACTOR * true, (true, tip)
    assert abs(tip / true - 1.0) < 1e-3   # measured 2.8e-5
    assert not est.within_tolerance


@pytest.mark.slow   # 15 to 25 s: a split flexure and its n + 2
@pytest.mark.parametrize("kind", ["ball", "weld"])
def test_spatial_closure_at_a_point_along_a_flexure_is_within_the_verdict_of_the_shot_rods(kind):
    # rod A's point at s = 0.71 (its flexure split there) closed to rod B's tip, a force at
    # A's tip: both rods shot, the closure's force and moment acting on A at s
    rng = np.random.default_rng(1)
    sa = tuple(10 ** rng.uniform(-0.5, 0.5, size=3))
    sb = tuple(10 ** rng.uniform(-0.5, 0.5, size=3))
    s = rng.uniform(0.3, 0.8)
    deg = tuple(rng.uniform(-60, 60, size=3) + np.array([0.0, 0.0, 90.0]))
    rb = _rpy(deg)
    pb = np.array([s, 0.0, 0.0]) - rb[:, 0]
    mech = SpatialMechanism(
        {"A": SpatialChain([SpatialFlexure("a", 1.0, *sa, n=4)],
                           points={"mid": SpatialPoint("a", s=s), "tip": SpatialPoint("a")}),
         "B": SpatialChain([SpatialFlexure("b", 1.0, *sb, n=4)],
                           points={"tb": SpatialPoint("b")}, base=SpatialBase(*pb, deg))},
        constraints={"j": SpatialClosure("mid", "tb", kind=kind)})
    force = _unit(rng) * rng.uniform(0.3, 2.0)
    res = solve_equilibrium(mech, [SpatialForce("tip", tuple(force))])
    assert res.converged
    rod_b = dict(length=1.0, stiff=sb, rest=(0.0, 0.0, 0.0), R0=rb, p0=pb)

    def rods(x):
        g, m = x[6:9], x[9:12]
        _, pa, rot_a, ma = integrate_rod(1.0, sa, x[0:3], force, (0.0, 0.0, 0.0), num=2,
                                         rtol=1e-13, atol=1e-16, along=[(s, g, m)])
        _, ps, rot_s, _ = integrate_rod(s, sa, x[0:3], force + g, (0.0, 0.0, 0.0), num=2,
                                        rtol=1e-13, atol=1e-16)
        return (pa[:, -1], rot_a[-1], ma[:, -1], ps[:, -1], rot_s[-1]) + _end(rod_b, x[3:6], -g)

    def residual(x):
        _, _, ma, ps, rot_s, pb_, rot_b, mb = rods(x)
        d = rb @ rot_b.T @ rot_s   # the weld keeps the rest relative rotation rb^T
        joint = x[9:12] if kind == "ball" else 0.5 * np.array(
            [d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]])
        return np.r_[ma, ps - pb_, mb + x[9:12], joint]

    rx = res.reactions["j"]
    rod_a = dict(R0=np.eye(3), stiff=sa, rest=(0.0, 0.0, 0.0))
    x = _shoot(residual, np.r_[_base_moment(res, "a", rod_a), _base_moment(res, "b", rod_b),
                               rx["force"], rx["moment"]])
    pa, rot_a, _, ps, rot_s, pb_, rot_b, _ = rods(x)
    poses = {n: (float(np.linalg.norm(res.points[n].position - p)),
                 rotation_angle(res.points[n].rotation, r))
             for n, p, r in (("tip", pa, rot_a), ("mid", ps, rot_s), ("tb", pb_, rot_b))}
    scale = np.linalg.norm(force)
    _hold_claims(res, poses, {}, [("j", (x[6:9], x[9:12]), scale)])
