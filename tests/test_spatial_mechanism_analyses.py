"""Analyses on spatial MECHANISMS (chains joined by closures): buckling and the count of
unstable directions, the 6 x 6 stiffness under load and sweeps, each against a reference
independent of the analysis (closed forms of column buckling, finite differences of verified
solves, the exact elastica of the planar stage)."""

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from sc_casadi import solve_equilibrium, tangent_stiffness
from sc_casadi.analysis.buckling import buckling_loads
from sc_casadi.cli import main
from sc_casadi.model.loads import load_values
from sc_casadi.model.spatial import SpatialBase, SpatialChain, SpatialFlexure, SpatialPoint
from sc_casadi.model.spatial_constraints import SpatialClosure
from sc_casadi.model.spatial_loads import SpatialForce
from sc_casadi.model.spatial_mechanism import SpatialMechanism
from sc_casadi.reference.studies import parallel_stage_elastica
from sc_casadi.solve.formulation import problem_for

GJ, EIY, EIZ, H, L = 1.5, 400.0, 1.0, 0.3, 1.0
ARM = 0.1  # the probe points' offsets from the stage's middle (the moment couples' arms)
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def stage(n=(1, 2, 6), kind="weld"):
    """scenarios/spatial-parallel-stage.yaml's stage (two blades 0.3 apart, their tips joined
    by a closure of ``kind``), with three probe points on the stage ``ARM`` from its middle
    along the stage's own x, y and z."""
    mid = (0.0, H / 2, 0.0)
    pts = {"stage_lower": SpatialPoint("lower", (0.0, H, 0.0)),
           "stage_mid": SpatialPoint("lower", mid)}
    for k, axis in enumerate("xyz"):
        off = list(mid)
        off[k] += ARM
        pts["a" + axis] = SpatialPoint("lower", tuple(off))
    lower = SpatialChain([SpatialFlexure("lower", L, GJ, EIY, EIZ, n=n)], points=pts)
    upper = SpatialChain([SpatialFlexure("upper", L, GJ, EIY, EIZ, n=n)],
                         points={"upper_tip": SpatialPoint("upper")}, base=SpatialBase(y=H))
    return SpatialMechanism({"lower_chain": lower, "upper_chain": upper},
                            constraints={"stage": SpatialClosure("stage_lower", "upper_tip",
                                                                 kind)})


# ---------------------------------------------------------------------------------------
# buckling of the welded stage under an axial push
# ---------------------------------------------------------------------------------------
# Each blade is a column clamped at its base whose tip the rigid (welded) stage keeps at its
# slope: the stage sways at P = 2 pi^2 EI_z / L^2 (two clamped-guided columns); with the stage
# held, either blade buckles on its own as a clamped-clamped column at 4 pi^2 EI_z / L^2 each
# (the push shared, P = 8 pi^2: a double root, one per blade), then in the clamped-clamped
# antisymmetric mode at 4 x 4.4934^2 EI_z / L^2 each (tan(x/2) = x/2). Out of the plane the
# blades are 400 times stiffer.
SWAY = 2 * math.pi ** 2 * EIZ / L ** 2
CLAMPED = 8 * math.pi ** 2 * EIZ / L ** 2
ANTISYMMETRIC = 2 * 4 * 4.493409457909064 ** 2 * EIZ / L ** 2


def push(p=1.0):
    return [SpatialForce("stage_mid", (-p, 0.0, 0.0))]


def test_welded_spatial_stage_buckles_by_swaying_at_two_clamped_guided_columns_load():
    res = buckling_loads(stage(), push(), count=4)
    assert res.converged, res.message
    lf = res.load_factors
    assert lf[0] == pytest.approx(SWAY, rel=1e-7)
    # the clamped-clamped modes converge more slowly in n (n = 6: 6e-4 above)
    assert lf[1] == pytest.approx(CLAMPED, rel=1e-3) and lf[2] == pytest.approx(lf[1], rel=1e-9)
    assert lf[3] == pytest.approx(ANTISYMMETRIC, rel=5e-3)
    assert lf[0] < lf[1] * (1 - 1e-3) and "multiplicity 2" in res.message
    # the sway mode: both blades bend alike in the plane (z-bending terms only, the last n of
    # each blade's twist/y/z coordinates), nothing out of it
    mode = res.modes[0]
    for blade in ("lower", "upper"):
        v = np.asarray(mode[blade])
        assert np.max(np.abs(v[:3])) < 1e-9   # twist and y-bending
        assert np.max(np.abs(v[3:])) == pytest.approx(1.0)
    assert np.allclose(mode["lower"], mode["upper"], atol=1e-9)


def test_sway_buckling_load_converges_in_n_to_the_closed_form():
    """The sway mode's curvature, cos(pi s / L), is odd about the middle: each two more
    terms cut the error by a factor over 100."""
    errs = [abs(buckling_loads(stage((1, 2, n)), push(), count=1).critical_load_factor / SWAY
                - 1) for n in (3, 5, 7)]
    assert errs[0] > 100 * errs[1] > 1e4 * errs[2] and errs[2] < 1e-8


@pytest.mark.parametrize(("factor", "count"), [(0.5, 0), (1.5, 1), (3.99, 1), (4.1, 3),
                                               (5.0, 3)])
def test_straight_stage_has_one_unstable_direction_per_critical_load_passed(factor, count):
    """The verdict on the straight (unbuckled) stage under P = factor x 2 pi^2 EI/L^2: one
    unstable direction past the sway load, three past the double clamped-clamped load
    (4 x sway: 3.99 is below it), none below."""
    mech = stage((1, 2, 8))
    loads = push(SWAY)
    problem = problem_for(mech, loads)
    check = problem.verify(np.zeros(mech.nq), mech.parameters(), load_values(loads) * factor,
                           mech.stiffness_scale())
    assert check.relative < 1e-12   # the straight stage is an equilibrium at every load
    w = np.asarray(check.spectrum())
    assert int(np.sum(w < 0)) == count
    assert check.stable == (count == 0)


# ---------------------------------------------------------------------------------------
# the 6 x 6 stiffness of a loaded stage against finite differences of verified solves
# ---------------------------------------------------------------------------------------
LOAD = np.array([1.0, 6.0, 20.0])  # large in the plane, and out of it


def probed(base, force, moment):
    """The loads: LOAD plus ``force`` at the stage's middle, and the pure world ``moment``
    as forces f_i = moment x a_i / (2 ARM^2) at the three probe points (arms a_i, the
    stage's axes at ``base``: sum a_i x f_i = moment), their sum taken off at the middle."""
    fs = {}
    for k in ("ax", "ay", "az"):
        arm = (base.points[k].position - base.points["stage_mid"].position
               if base is not None else np.zeros(3))
        fs[k] = np.cross(moment, arm) / (2 * ARM ** 2)
    net = sum(fs.values())
    return ([SpatialForce("stage_mid", tuple(LOAD + force - net))]
            + [SpatialForce(k, tuple(v)) for k, v in fs.items()])


def twist(res, base, name="stage_mid"):
    """Position and the small rotation vector (world axes) of ``name`` from ``base``."""
    p = res.points[name]
    r = p.rotation @ base.points[name].rotation.T
    return np.concatenate([p.position, 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0],
                                                       r[1, 0] - r[0, 1]])])


@pytest.mark.parametrize("kind", ["weld", pytest.param("ball", marks=pytest.mark.slow)])
def test_loaded_stage_6x6_compliance_equals_finite_differences_of_verified_solves(kind):
    """The stage deflected far in its plane and out of it (LOAD): C = J Z (Z^T H Z)^-1 Z^T J^T
    at the stage's middle against central differences (h = 1e-4) of equilibria solved with a
    small extra force or world moment there, column by column."""
    mech = stage((1, 3, 6), kind)
    zero = np.zeros(3)
    base = solve_equilibrium(mech, probed(None, zero, zero))
    assert base.converged and base.stable, base.message
    assert base.points["stage_mid"].position[2] > 1e-3   # out of the plane
    st = tangent_stiffness(base, at="stage_mid")
    c = np.asarray(st.cartesian_compliance)
    h = 1e-4
    fd = np.zeros((6, 6))
    for j in range(6):
        side = []
        for sign in (1.0, -1.0):
            e = np.zeros(6)
            e[j] = sign * h
            r = solve_equilibrium(mech, probed(base, e[:3], e[3:]), initial=dict(base.q))
            assert r.converged and r.stable, r.message
            side.append(twist(r, base))
        fd[:, j] = (side[0] - side[1]) / (2 * h)
    assert np.max(np.abs(fd - c)) < 1e-7 * np.max(np.abs(c))
    assert np.allclose(np.asarray(st.cartesian_stiffness) @ c, np.eye(6), atol=1e-9)


# ---------------------------------------------------------------------------------------
# a sweep of the shipped spatial stage against the exact elastica
# ---------------------------------------------------------------------------------------
def run_file(tmp_path, text):
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    with contextlib.redirect_stdout(io.StringIO()):
        code = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-plots"])
    out = tmp_path / "out" / "results.json"
    return code, json.loads(out.read_text()) if out.exists() else None


@pytest.mark.slow  # 20 s under load: the shipped n = 10 blades' Hessians
def test_spatial_stage_sweep_follows_the_exact_elastica_at_every_step(tmp_path):
    """scenarios/spatial-parallel-stage.yaml swept over its in-plane force (F = 6 lambda):
    each case's stage middle within 1.3e-8 L of the elastica of the two blades coupled
    through the stage (the 12-step Magnus integrator's error on S-shaped blades), nothing
    out of the plane, and the curve's z zero."""
    text = (SCENARIOS / "spatial-parallel-stage.yaml").read_text()
    head = text[:text.index("analyses:")]
    code, data = run_file(tmp_path, head + "analyses:\n  - sweep: {load_factor: "
                                           "{from: 0.25, to: 1.0, num: 4}}\n")
    assert code == 0, data
    sweep = data["analyses"][0]
    assert sweep["converged"] and len(sweep["cases"]) == 4
    for lam, case in zip((0.25, 0.5, 0.75, 1.0), sweep["cases"]):
        assert case["converged"] and case["stable"]
        mid = case["points"]["stage_mid"]
        ref = parallel_stage_elastica(6.0 * lam)
        assert math.hypot(mid["x"] - ref.x, mid["y"] - ref.y) < 1.3e-8 * L
        assert abs(mid["z"]) < 1e-12
    assert max(abs(z) for z in sweep["curve"]["z"]) < 1e-12
