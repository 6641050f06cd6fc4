"""Spatial mechanisms (model/spatial_mechanism.py, model/spatial_constraints.py): branches,
springs, closures (ball, pin with an axis, weld) and point contacts in SE(3), solved by the
one constrained formulation and checked against linear beam theory's closed forms and the
planar model."""

import math

import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Closure,
    Contact,
    Flexure,
    Force,
    HalfPlane,
    Mechanism,
    Moment,
    Point,
    Pose,
    solve_equilibrium,
    tangent_stiffness,
)
from sc_casadi.errors import ModelError
from sc_casadi.model.spatial import (
    DEFAULT_STEPS,
    SpatialBase,
    SpatialChain,
    SpatialFlexure,
    SpatialPoint,
)
from sc_casadi.model.spatial_constraints import (
    SpatialClosure,
    SpatialContact,
    SpatialPlane,
    SpatialSpring,
    Sphere,
)
from sc_casadi.model.spatial_loads import SpatialForce, SpatialMoment
from sc_casadi.model.spatial_mechanism import SpatialMechanism

GJ, EIY, EIZ, H, L = 1.5, 400.0, 1.0, 0.3, 1.0


def stage(kind="weld", axis=(0.0, 0.0, 1.0), n=(1, 2, 2), steps=DEFAULT_STEPS):
    """The parallel guiding stage of scenarios/parallel-guiding-stage.yaml in 3-D: two blades
    0.3 apart in y, the stage fixed to the lower blade's tip and joined to the upper's by a
    closure of ``kind``; stage_mid halfway between the blades."""
    lower = SpatialChain([SpatialFlexure("lower", L, GJ, EIY, EIZ, n=n, steps=steps)],
                         points={"stage_lower": SpatialPoint("lower", (0.0, H, 0.0)),
                                 "stage_mid": SpatialPoint("lower", (0.0, H / 2, 0.0))})
    upper = SpatialChain([SpatialFlexure("upper", L, GJ, EIY, EIZ, n=n, steps=steps)],
                         points={"upper_tip": SpatialPoint("upper")}, base=SpatialBase(y=H))
    return SpatialMechanism({"lower_chain": lower, "upper_chain": upper},
                            constraints={"stage": SpatialClosure("stage_lower", "upper_tip",
                                                                 kind, axis)})


def planar_stage(kind, n):
    lower = Chain([Flexure("lower", length=L, EI=EIZ, n=n)],
                  points={"stage_lower": Point("lower", (0.0, H)),
                          "stage_mid": Point("lower", (0.0, H / 2))})
    upper = Chain([Flexure("upper", length=L, EI=EIZ, n=n)],
                  points={"upper_tip": Point("upper")}, base=Pose(0.0, H, 0.0))
    return Mechanism({"lower_chain": lower, "upper_chain": upper},
                     constraints={"stage": Closure("stage_lower", "upper_tip", kind)})


def stiffness_at_rest(mech):
    res = solve_equilibrium(mech, [SpatialForce("stage_mid", (0.0, 0.0, 0.0))],
                            load_factor=0.0)
    assert res.converged and res.stable, res.message
    st = tangent_stiffness(res, at="stage_mid")
    assert st.converged and st.cartesian_stiffness is not None
    return np.array(st.cartesian_stiffness), np.array(st.cartesian_compliance)


# Beam theory for the blades at rest, the stage's rotations held (the 6 x 6 stiffness's
# diagonal): a blade whose tip keeps its slope is guided, 12 EI_y / L^3; one whose tip turns
# freely out of plane (a ball, or a pin about y) a cantilever, 3 EI_y / L^3. A turn of the
# stage about x moves the blades' tips -+h/2 in z and twists the blades it holds (GJ / L).
GUIDED, FREE = 12 * EIY / L ** 3, 3 * EIY / L ** 3
CASES = {
    # kind, axis: (K_zz, K_rxrx)
    ("weld", (0.0, 0.0, 1.0)): (2 * GUIDED, 2 * GJ / L + 2 * GUIDED * (H / 2) ** 2),
    ("pin", (0.0, 0.0, 1.0)): (2 * GUIDED, 2 * GJ / L + 2 * GUIDED * (H / 2) ** 2),
    ("pin", (0.0, 1.0, 0.0)): (GUIDED + FREE, 2 * GJ / L + (GUIDED + FREE) * (H / 2) ** 2),
    ("ball", (0.0, 0.0, 1.0)): (GUIDED + FREE, GJ / L + (GUIDED + FREE) * (H / 2) ** 2),
}


@pytest.mark.parametrize(("kind", "axis"), list(CASES))
def test_stage_out_of_plane_stiffness_and_twist_match_beam_theory_for_each_closure(kind, axis):
    k, c = stiffness_at_rest(stage(kind, axis))
    kzz, krx = CASES[kind, axis]
    assert k[2, 2] == pytest.approx(kzz, rel=1e-9)
    assert k[3, 3] == pytest.approx(krx, rel=1e-9)
    # in plane: two guided blades (24 EI_z / L^3) where the closure holds the stage's turn
    # about z (weld, pin about y), else a guided and a pinned-tip blade (12 + 3)
    holds_rz = kind == "weld" or axis == (0.0, 1.0, 0.0)
    assert 1 / c[1, 1] == pytest.approx((24 if holds_rz else 15) * EIZ / L ** 3, rel=1e-9)


def test_stage_out_of_plane_compliance_is_two_cantilevers_when_the_stage_may_tilt():
    """A force along z at stage_mid with every other motion free: the stage tilts about y
    with the blades' common tip slope, so the two blades act as cantilevers in parallel,
    L^3 / (6 EI_y)."""
    _, c = stiffness_at_rest(stage())
    assert c[2, 2] == pytest.approx(L ** 3 / (6 * EIY), rel=1e-9)


@pytest.mark.parametrize(("spatial", "planar"), [
    (("weld", (0.0, 0.0, 1.0)), "weld"),
    pytest.param(("pin", (0.0, 0.0, 1.0)), "pin", marks=pytest.mark.slow),
    pytest.param(("ball", (0.0, 0.0, 1.0)), "pin", marks=pytest.mark.slow)])
def test_stage_in_plane_equilibrium_is_the_planar_models(spatial, planar):
    """Loaded in its plane (F = 6 EI/L^2, the stage's large deflection), the spatial stage
    with the closure's planar counterpart gives the planar mechanism's answer, to 1e-9 of
    the length with 24 Magnus steps (the integrator's error: 3.6e-9 L at the default 12
    steps for the welded stage's S-shaped blades, 5.8e-11 L at 24, falling as steps^-6)."""
    n = 5
    mech = stage(*spatial, n=(1, 2, n), steps=24)
    res = solve_equilibrium(mech, [SpatialForce("stage_mid", (0.0, 6.0, 0.0))])
    ref = solve_equilibrium(planar_stage(planar, n), [Force("stage_mid", (0.0, 6.0))])
    assert res.converged and ref.converged
    for name in ("stage_mid", "upper_tip"):
        p, r = res.points[name], ref.points[name]
        assert abs(p.z) < 1e-12
        assert math.hypot(p.x - r.x, p.y - r.y) < 1e-9 * L
        assert abs(p.angle - r.angle) < 1e-9
    assert np.allclose(res.q["lower"][-n:], ref.q["lower"], atol=1e-9)
    fs, fp = res.reactions["stage"]["force"], ref.reactions["stage"]["force"]
    assert fs[:2] == pytest.approx(fp, rel=1e-7, abs=1e-9) and abs(fs[2]) < 1e-9


def test_contact_with_a_plane_props_a_cantilever_as_beam_theory_says():
    """A propped cantilever in 3-D: the tip rests on the plane y <= 0 (a point contact) and a
    small moment about z lifts it; the plane pushes with 3 M / 2 L and the tip turns
    M L / (4 EI) (beam theory, to the rotation's square), the planar model's contact with a
    half-plane to 1e-9."""
    beam = SpatialChain([SpatialFlexure("beam", L, 1.0, 1.0, EIZ, n=4)],
                        points={"tip": SpatialPoint("beam")})
    plane = SpatialPlane((L, 0.0, 0.0), (0.0, -1.0, 0.0))
    mech = SpatialMechanism({"arm": beam}, constraints={"stop": SpatialContact("tip", plane)})
    m = 0.01
    res = solve_equilibrium(mech, [SpatialMoment("beam", (0.0, 0.0, m))])
    assert res.converged and res.stable, res.message
    entry = res.reactions["stop"]
    assert entry["active"] and entry["normal_force"] > 0
    assert entry["force"][1] == pytest.approx(-1.5 * m / L, rel=1e-4)
    assert res.frames["beam"].angle == pytest.approx(m * L / (4 * EIZ), rel=1e-4)
    flat = Mechanism({"arm": Chain([Flexure("beam", length=L, EI=EIZ, n=4)],
                                   points={"tip": Point("beam")})},
                     constraints={"stop": Contact("tip", HalfPlane((L, 0.0), (0.0, -1.0)))})
    ref = solve_equilibrium(flat, [Moment("beam", m)])
    assert ref.converged
    assert entry["force"][:2] == pytest.approx(ref.reactions["stop"]["force"], rel=1e-9)
    assert res.frames["beam"].angle == pytest.approx(ref.frames["beam"].angle, rel=1e-9)


def test_contact_with_a_sphere_stays_open_until_touched_and_never_pulls():
    beam = SpatialChain([SpatialFlexure("beam", L, 1.0, 1.0, 1.0, n=3)],
                        points={"tip": SpatialPoint("beam")})
    ball = Sphere((L, 0.0, 0.2 + 0.05), 0.2)  # 0.05 above the tip
    mech = SpatialMechanism({"arm": beam}, constraints={"ball": SpatialContact("tip", ball)})
    # along -z the tip moves away (the contact stays open); along +z with twice the force
    # that closes the gap it touches, on the sphere, and the sphere pushes
    away = solve_equilibrium(mech, [SpatialForce("tip", (0.0, 0.0, -1e-3))])
    assert away.converged and not away.reactions["ball"]["active"]
    assert away.points["tip"].z == pytest.approx(-1e-3 * L ** 3 / 3, rel=1e-5)
    res = solve_equilibrium(mech, [SpatialForce("tip", (0.0, 0.0, 2 * 3 * 0.05))])
    assert res.converged and res.reactions["ball"]["active"], res.message
    tip = res.points["tip"].position
    assert np.linalg.norm(tip - np.array(ball.center)) == pytest.approx(0.2, abs=1e-9)
    assert res.reactions["ball"]["normal_force"] > 0


def test_a_linear_spring_between_points_adds_its_stiffness():
    """A spring along z from the tip to a ground anchor: the tip's z compliance is that of
    the cantilever and the spring in parallel, 1 / (3 EI_y / L^3 + k)."""
    beam = SpatialChain([SpatialFlexure("beam", L, GJ, EIY, EIZ, n=3)],
                        points={"tip": SpatialPoint("beam")})
    k = 500.0
    mech = SpatialMechanism({"arm": beam},
                            points={"anchor": SpatialPoint("base", (L, 0.0, -0.5))},
                            springs={"s": SpatialSpring("tip", "anchor", k)})
    assert mech.springs["s"].rest_length == pytest.approx(0.5)
    res = solve_equilibrium(mech, [SpatialForce("tip", (0.0, 0.0, 0.0))], load_factor=0.0)
    c = tangent_stiffness(res, at="tip").cartesian_compliance
    assert c[2, 2] == pytest.approx(1 / (3 * EIY / L ** 3 + k), rel=1e-9)


@pytest.mark.slow
def test_a_branch_mounted_on_a_frame_moves_with_it():
    """A branch on a chain's tip frame equals the same elements in one serial chain."""
    f1 = SpatialFlexure("f1", L, GJ, EIY, EIZ, n=3)
    f2 = SpatialFlexure("f2", L, GJ, EIY, EIZ, n=3)
    serial = SpatialChain([f1, f2], points={"tip": SpatialPoint("f2")})
    mech = SpatialMechanism({"root": SpatialChain([f1]),
                             "twig": SpatialChain([f2], points={"tip": SpatialPoint("f2")})},
                            mounts={"twig": "f1"})
    loads = [SpatialForce("tip", (0.0, 0.3, -0.2)), SpatialMoment("f2", (0.1, 0.0, 0.0))]
    a, b = solve_equilibrium(serial, loads), solve_equilibrium(mech, loads)
    assert a.converged and b.converged
    assert np.allclose(a.points["tip"].position, b.points["tip"].position, atol=1e-12)
    assert np.allclose(a.points["tip"].rotation, b.points["tip"].rotation, atol=1e-12)


def test_bad_mechanisms_are_refused_with_the_fix():
    beam = SpatialChain([SpatialFlexure("beam", L, GJ, EIY, EIZ, n=2)],
                        points={"tip": SpatialPoint("beam")})
    with pytest.raises(ModelError, match="no point named 'nowhere'"):
        SpatialMechanism({"a": beam}, constraints={"c": SpatialClosure("tip", "nowhere")})
    with pytest.raises(ModelError, match="unknown kind 'hinge'; use one of ball, pin, weld"):
        SpatialClosure("a", "b", "hinge")
    with pytest.raises(ModelError, match="axis is zero"):
        SpatialClosure("a", "b", "pin", (0.0, 0.0, 0.0))
    with pytest.raises(ModelError, match="inside the surface in the unloaded mechanism"):
        SpatialMechanism({"a": beam}, constraints={
            "c": SpatialContact("tip", Sphere((L, 0.0, 0.0), 0.1))})
    with pytest.raises(ModelError, match="mounted on 'nowhere'"):
        SpatialMechanism({"a": beam}, mounts={"a": "nowhere"})


def test_a_spatial_mechanism_is_drawn_one_line_per_chain_ending_at_each_chains_tip():
    # the shipped cross-axis hinge (two chains, a weld at the stage): its drawn centre lines
    # break between the chains, and each ends at its chain's last frame, loaded and unloaded
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    from sc_casadi.plotting.spatial import centre_lines, spatial_figure
    from sc_casadi.scenario import parse_scenario

    text = (Path(__file__).resolve().parents[1] / "scenarios" / "cross-axis-hinge.yaml")
    sc = parse_scenario(text.read_text())
    mech = sc.chain
    eq = solve_equilibrium(mech, sc.loads)
    assert eq.converged
    for q in (mech.rest(), eq.q_vector):
        pts = centre_lines(mech, q)
        gaps = np.flatnonzero(np.isnan(pts[0]))
        assert len(gaps) == len(mech.chains) - 1
        frames, _, _ = mech.model().evaluate(np.asarray(q, float), mech.parameters())
        ends = [pts[:, k - 1] for k in gaps] + [pts[:, -1]]
        for end, sub in zip(ends, mech.chains.values()):
            assert np.allclose(end, frames[sub.elements[-1].name].position, atol=1e-12)
    fig = spatial_figure(mech, eq.q_vector, title="hinge")
    assert len(fig.axes) == 4
