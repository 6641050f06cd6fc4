"""Trees, closed loops, contact, gravity and springs, each against an independent reference:
linear beam theory, Euler's constrained columns, the exact elastica, rigid-body kinematics,
finite differences of the potential and the same mechanism solved alone."""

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
    Pin,
    Point,
    Pose,
    buckling_loads,
    solve_equilibrium,
    tangent_stiffness,
)
from sc_casadi.model.constraints import Circle, Closure, Contact, HalfPlane
from sc_casadi.model.loads import Gravity, load_values
from sc_casadi.model.mechanism import Mechanism, Spring
from sc_casadi.reference.studies import constrained_column as column
from sc_casadi.reference.studies import parallel_stage
from sc_casadi.reference.studies import parallel_stage_elastica as stage_elastica
from sc_casadi.solve.constrained import ConstrainedProblem
from sc_casadi.validation.paper import finger, finger_loads

# The parallel stage of sc_casadi.reference.studies, in its default (unit) dimensions.
STAGE_LENGTH, STAGE_GAP, STAGE_EI = 1.0, 0.3, 1.0


def stage(n=6, length=STAGE_LENGTH, gap=STAGE_GAP, EI=STAGE_EI):
    """The library's parallel stage, unit-sized unless told otherwise."""
    return parallel_stage(n=n, length=length, gap=gap, EI=EI)


# Clamped-pinned: the first root of tan(x) = x, (4.4934...)^2 = 2.0457 pi^2 (EI/L^2).
CLAMPED_PINNED = 4.493409457909064**2
CLAMPED_GUIDED = math.pi**2


# -- closed loops ------------------------------------------------------------------------------
def test_parallel_guiding_stage_small_deflection_stiffness_is_24_EI_over_L3():
    mech = stage()
    force = 1e-6 * STAGE_EI / STAGE_LENGTH**2
    res = solve_equilibrium(mech, [Force("stage_mid", (0.0, force))])
    assert res.converged and res.stable
    k = 24 * STAGE_EI / STAGE_LENGTH**3
    assert (res.points["stage_mid"].y - STAGE_GAP / 2) * k / force == pytest.approx(1, rel=1e-9)
    st = tangent_stiffness(res, at="stage_mid")
    assert st.cartesian_stiffness[1, 1] == pytest.approx(k, rel=1e-9)
    # The stage translates: it does not rotate to first order.
    assert abs(res.frames["lower"].angle) < 1e-12


@pytest.mark.parametrize("force", [2.0, 6.0])
def test_parallel_guiding_stage_parasitic_motion_matches_the_exact_elastica(force):
    # Large deflection: the flexures carry opposite axial forces whose couple balances their
    # tip moments, so they bend differently; the reference solves both exact elasticas
    # coupled through the rigid stage.
    res = solve_equilibrium(stage(n=10), [Force("stage_mid", (0.0, force))])
    assert res.converged and res.stable
    ref = stage_elastica(force)
    mid = res.points["stage_mid"]
    assert mid.y == pytest.approx(ref.y, abs=1e-7)
    parasitic = mid.x - STAGE_LENGTH
    assert parasitic == pytest.approx(ref.x - STAGE_LENGTH, rel=1e-5)
    assert parasitic < -0.004 * STAGE_LENGTH  # large deflection: a real effect
    assert res.frames["lower"].angle == pytest.approx(ref.rotation, abs=1e-7)
    # The lower flexure's tip carries the load (applied on its stage point) and the weld's
    # reaction: together its elastica tip wrench (N, V, M1). N is several times F here.
    weld = res.reactions["stage"]
    assert weld["force"][0] == pytest.approx(ref.axial, rel=1e-7)
    assert weld["force"][1] + force == pytest.approx(ref.shear, rel=1e-7)
    assert abs(ref.axial) > force / 2


def test_four_bar_of_pins_closes_its_loop_and_transmits_along_the_coupler():
    # Rigid four-bar: crank a (spring pin + link) from the ground origin, coupler b, rocker c
    # from a ground pivot d away, a moment on the rocker. Kinematics: the coupler keeps its
    # length; statics: the coupler is a two-force member, and the crank spring balances the
    # coupler force's moment about the crank pivot (virtual work).
    a, b, c, d, k = 0.3, 1.0, 0.8, 1.0, 2.0
    left = Chain([Pin("crank", stiffness=k, rest_angle_deg=60.0), Link("crank_link", a),
                  Pin("knee", stiffness=0.0), Link("coupler", b)],
                 points={"joint": Point("coupler"), "crank_end": Point("crank_link")})
    right = Chain([Pin("rocker", stiffness=0.0), Link("rocker_link", c)],
                  points={"rocker_end": Point("rocker_link")}, base=Pose(d, 0.0, 0.0))
    mech = Mechanism({"left": left, "right": right},
                     constraints={"loop": Closure("joint", "rocker_end", kind="pin")})
    init = {"crank": math.radians(60), "knee": -0.9, "rocker": 1.6}
    res = solve_equilibrium(mech, [Moment("rocker_link", 0.05)], initial=init)
    assert res.converged and res.stable, res.message
    crank = np.array([res.points["crank_end"].x, res.points["crank_end"].y])
    phi = res.q["rocker"][0]
    rocker_end = np.array([d + c * math.cos(phi), c * math.sin(phi)])
    assert np.linalg.norm(rocker_end - crank) == pytest.approx(b, abs=1e-10)
    force = np.array(res.reactions["loop"]["force"])  # on the coupler's end
    along = rocker_end - crank
    assert abs(along[0] * force[1] - along[1] * force[0]) < 1e-9 * np.linalg.norm(force) * b
    # The coupler pushes the crank with the same force (a two-force member).
    torque = crank[0] * force[1] - crank[1] * force[0]
    spring = k * (res.q["crank"][0] - math.radians(60))
    assert spring == pytest.approx(torque, rel=1e-8)
    # And the rocker: the moment balances the coupler's pull on it.
    arm = rocker_end - np.array([d, 0.0])
    assert arm[0] * -force[1] - arm[1] * -force[0] + 0.05 == pytest.approx(0, abs=1e-10)


# -- buckling with constraints ----------------------------------------------------------------
@pytest.mark.parametrize("kind, exact", [("slider", CLAMPED_PINNED), ("angle", CLAMPED_GUIDED)])
def test_constrained_column_buckling_converges_to_euler(kind, exact):
    errors = []
    for n in (3, 4, 6, 8):
        res = buckling_loads(column(kind, n), [Force("tip", (-1.0, 0.0))])
        assert res.converged, res.message
        errors.append(res.critical_load_factor / exact - 1)
    assert all(e >= -1e-12 for e in errors)  # a Ritz model is stiffer than the beam
    assert errors[-1] < 1e-6
    assert errors[2] < errors[0] / 100  # converges fast in n
    # The paper's constants, 2.0457 pi^2 and pi^2:
    ratio = res.critical_load_factor / math.pi**2
    assert ratio == pytest.approx(2.0457 if kind == "slider" else 1.0, abs=1e-4)


def test_clamped_pinned_column_is_stable_below_and_buckles_above_its_critical_load():
    mech = column("slider", 6)
    below = solve_equilibrium(mech, [Force("tip", (-0.95 * CLAMPED_PINNED, 0.0))])
    assert below.converged and below.stable
    assert abs(below.q["beam"][0]) < 1e-8  # straight
    above = solve_equilibrium(mech, [Force("tip", (-1.1 * CLAMPED_PINNED, 0.0))])
    assert above.converged and above.stable
    assert abs(above.q["beam"][0]) > 0.05  # buckled: the straight state became a saddle
    assert abs(above.points["tip"].y) < 1e-10  # and the tip stayed on its roller


# -- contact -------------------------------------------------------------------------------
def _fd_gradient(f, q, h=1e-7):
    return np.array([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(q.size)])


def test_finger_closing_on_a_round_object_balances_tendon_by_the_contact_force(
        grasp, grasp_object, finger_length):
    mech, obj = grasp, grasp_object
    loads = finger_loads(pad_force=False)
    res = solve_equilibrium(mech, loads)
    assert res.converged and res.stable, res.message
    contact = res.reactions["grasp"]
    pad = res.points["pad"]
    centre = np.array(obj.center)
    # No penetration, and the pad is on the object.
    dist = np.hypot(pad.x - centre[0], pad.y - centre[1])
    assert dist - obj.radius >= -1e-10 * finger_length
    assert dist - obj.radius <= 1e-9 * finger_length
    assert contact["active"] and contact["normal_force"] > 0.01  # N, against a 10 N tendon
    # The force is the multiplier times the outward normal at the pad.
    normal = (np.array([pad.x, pad.y]) - centre) / dist
    assert np.allclose(contact["force"], contact["normal_force"] * normal, atol=1e-12)
    # IPOPT's multiplier equals the one recomputed from the KKT conditions.
    problem = ConstrainedProblem.of(mech, loads)
    p, lv, scale = mech.parameters(), load_values(loads), mech.stiffness_scale()
    nu = problem._state(res.q_vector, p, lv, scale)[4]
    assert nu[0] == pytest.approx(contact["normal_force"], rel=1e-6)
    # Virtual work, by finite differences of the potential and of the gap (no derivatives
    # of the model): grad V = nu grad gap, i.e. the tendon and the flexures balance the
    # contact force in every virtual motion.
    model = mech.model()

    def potential(q):
        return float(problem.potential(q, p, lv)[0])

    def gap(q):
        pt = model.evaluate(q, p)[1]["pad"]
        return math.hypot(pt.x - centre[0], pt.y - centre[1]) - obj.radius

    q = res.q_vector
    g_v, g_gap = _fd_gradient(potential, q), _fd_gradient(gap, q)
    assert np.allclose(g_v, contact["normal_force"] * g_gap, rtol=1e-5,
                       atol=1e-6 * np.max(np.abs(g_v)))


def test_contact_that_is_not_reached_carries_nothing():
    mech = Mechanism({"finger": finger()}, constraints={
        "far": Contact("pad", Circle((1.0, 1.0), 0.01))})
    res = solve_equilibrium(mech, finger_loads(pad_force=False))
    free = solve_equilibrium(finger(), finger_loads(pad_force=False))
    assert res.converged and not res.reactions["far"]["active"]
    assert abs(res.reactions["far"]["normal_force"]) < 1e-9
    assert res.points["pad"].x == pytest.approx(free.points["pad"].x, abs=1e-10)


def test_cantilever_on_a_floor_stops_at_it_and_pushes_with_the_excess_load():
    # A tip force pushes the tip down onto a floor 0.1 below it: linear beam theory puts the
    # contact force at F - 3 EI delta / L^3.
    beam = Chain([Flexure("beam", 1.0, 1.0, n=4)], points={"tip": Point("beam")})
    floor = HalfPlane((0.0, -1e-3), (0.0, 1.0))
    mech = Mechanism({"cantilever": beam}, constraints={"floor": Contact("tip", floor)})
    res = solve_equilibrium(mech, [Force("tip", (0.0, -0.01))])
    assert res.converged and res.stable
    assert res.points["tip"].y == pytest.approx(-1e-3, abs=1e-9)
    assert res.reactions["floor"]["normal_force"] == pytest.approx(0.01 - 3e-3, rel=2e-3)


# -- trees ------------------------------------------------------------------------------------
def test_palm_with_two_fingers_gives_each_finger_its_own_answer():
    palm = Chain([Link("palm", length=0.04)], base=Pose.from_deg(0.0, 0.0, 0.0))
    other = Chain([Flexure("o_prox", 0.012, 1e-3), Link("o_link", 0.05)],
                  points={"o_tip": Point("o_link")}, base=Pose.from_deg(0.0, 0.0, 90.0))
    hand = Mechanism({"palm_chain": palm, "index": finger(), "thumb": other},
                     mounts={"index": "palm_chain", "thumb": "palm"})
    loads = finger_loads(pad_force=True) + [Force("o_tip", (0.3, -0.1))]
    res = solve_equilibrium(hand, loads)
    alone = solve_equilibrium(finger(), finger_loads(pad_force=True))
    assert res.converged and res.stable
    for joint in alone.q:
        assert np.allclose(res.q[joint], alone.q[joint], atol=1e-10)
    assert res.points["pad"].x == pytest.approx(alone.points["pad"].x, abs=1e-12)
    # The thumb is mounted at the palm's far end, 0.04 along x.
    thumb = solve_equilibrium(Chain(other.elements, points=other.points,
                                    base=Pose.from_deg(0.04, 0.0, 90.0)),
                              [Force("o_tip", (0.3, -0.1))])
    assert res.points["o_tip"].x == pytest.approx(thumb.points["o_tip"].x, abs=1e-12)


def test_mount_cycles_and_unknown_names_are_refused_with_the_fix():
    a = Chain([Link("la", 1.0)])
    b = Chain([Link("lb", 1.0)])
    with pytest.raises(ModelError, match="cycle"):
        Mechanism({"a": a, "b": b}, mounts={"a": "lb", "b": "la"})
    with pytest.raises(ModelError, match="not a frame"):
        Mechanism({"a": a}, mounts={"a": "nowhere"})
    with pytest.raises(ModelError, match="no point named 'ghost'"):
        Mechanism({"a": a}, constraints={"c": Closure("ghost", "x")})
    with pytest.raises(ModelError, match="unique across the mechanism"):
        Mechanism({"a": a, "b": Chain([Link("la", 1.0)])})
    with pytest.raises(ModelError, match="unknown kind"):
        Closure("p", "q", kind="glue")
    with pytest.raises(ModelError, match="sparse formulation takes a serial Chain"):
        solve_equilibrium(Mechanism({"a": Chain([Pin("j", 1.0), Link("la", 1.0)])}),
                          formulation="sparse")


# -- gravity and springs ----------------------------------------------------------------------
def test_flexure_self_weight_deflects_the_tip_by_w_L4_over_8_EI():
    beam = Chain([Flexure("beam", 2.0, 3.0, n=4, mass_per_length=0.5)],
                 points={"tip": Point("beam")})
    g = 1e-4
    res = solve_equilibrium(beam, [Gravity((0.0, -g))])
    w = 0.5 * g
    assert res.points["tip"].y == pytest.approx(-w * 2.0**4 / (8 * 3.0), rel=1e-6)


@pytest.mark.parametrize("model", ["discrete", "prbm"])
def test_self_weight_of_the_other_flexure_models_lies_at_their_middle_when_straight(model):
    beam = Chain([Flexure("beam", 2.0, 3.0, model=model, segments=8, mass_per_length=0.5)])
    m = beam.model()
    mass, (sx, sy) = m.mass, m.first_moment
    f = ca.Function("f", [m.q, m.p], [mass, sx, sy])
    out = [float(v) for v in f(beam.rest(), beam.parameters())]
    assert out == pytest.approx([1.0, 1.0, 0.0])  # mass 1 at x = L/2


def test_link_mass_on_a_spring_pin_balances_k_theta_with_m_g_c_cos_theta():
    chain = Chain([Pin("hinge", stiffness=2.0), Link("arm", 1.0, mass=1.5, com=(0.4, 0.1))])
    res = solve_equilibrium(chain, [Gravity((0.0, -1.0))])
    th = res.q["hinge"][0]
    # Torque of the weight about the hinge: -m g (0.4 cos th - 0.1 sin th).
    assert 2.0 * th == pytest.approx(-1.5 * (0.4 * math.cos(th) - 0.1 * math.sin(th)),
                                     rel=1e-10)


def test_spring_at_the_tip_adds_its_stiffness_to_the_beams_3_EI_over_L3():
    beam = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
    mech = Mechanism({"cantilever": beam}, points={"anchor": Point("base", (1.0, -1.0))},
                     springs={"s": Spring("tip", "anchor", 5.0)})
    assert mech.springs["s"].rest_length == pytest.approx(1.0)  # relaxed at rest
    res = solve_equilibrium(mech, [Force("tip", (0.0, 1e-6))])
    assert res.points["tip"].y == pytest.approx(1e-6 / (3.0 + 5.0), rel=1e-6)


def test_a_cached_constrained_problem_measures_each_mechanism_by_its_own_length():
    # Problems are cached by structure: a stage 1000 times larger (mm instead of m) reuses
    # the unit stage's compiled problem, but its tolerances scale with its own length.
    unit, big = stage(), stage(length=1000.0, gap=300.0, EI=1e6)
    assert ConstrainedProblem.of(unit, []) is ConstrainedProblem.of(big, [])
    problem = ConstrainedProblem.of(big, [])
    assert float(problem.length(big.parameters())) == pytest.approx(big.characteristic_length())
    assert big.characteristic_length() == pytest.approx(2000.0)  # the two flexures
    small = solve_equilibrium(unit, [Force("stage_mid", (0.0, 1e-6))])
    large = solve_equilibrium(big, [Force("stage_mid", (0.0, 1e-6))])
    assert small.converged and large.converged
    assert (large.points["stage_mid"].y - 150.0) / 1000.0 == pytest.approx(
        small.points["stage_mid"].y - STAGE_GAP / 2, rel=1e-8)


def test_a_descriptions_derived_numbers_are_its_own_and_changing_a_copy_changes_nothing():
    # Parameters, rest and slices are computed once per (immutable) chain and handed out as
    # copies: a caller that edits its vector (a design study's p[i] = ...) edits only that.
    chain = Chain([Flexure("beam", 1.0, 2.0, n=3)], points={"tip": Point("beam")})
    p, rest, slices = chain.parameters(), chain.rest(), chain.slices()
    p[:] = -1.0
    rest[:] = 7.0
    slices["beam"] = slice(0, 0)
    assert np.array_equal(chain.parameters(), Chain(chain.elements, chain.points).parameters())
    assert np.array_equal(chain.rest(), np.zeros(3)) and chain.slices()["beam"] == slice(0, 3)
    res = solve_equilibrium(chain, [Force("tip", (0.0, 1e-6))])
    assert res.points["tip"].y == pytest.approx(1e-6 / 3.0 / 2.0, rel=1e-5)
