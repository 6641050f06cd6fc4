"""The exported C of a spatial model gives the single solve's answers: equilibrium (the same
guarded step and the one verdict), SE(3) poses and the 6 x 6 stiffness, compiled with the
system compiler and called through ctypes, at the flexures' default Magnus steps (the C
is made of small Functions: the Magnus step looped over the steps, its derivatives, one
Hessian column in a loop); a model too large to export is refused with its measured size."""

import ctypes
import re
import resource
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from test_export import COMPILER, C, needs_c_compiler

from sc_casadi import solve_equilibrium
from sc_casadi.analysis.stiffness import RANK_TOL as STIFFNESS_RANK_TOL
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.cache import clear_caches
from sc_casadi.cli import main
from sc_casadi.errors import ModelError
from sc_casadi.model import spatial as spatial_model
from sc_casadi.model.loads import load_values, with_values
from sc_casadi.model.parameters import with_parameters
from sc_casadi.model.spatial import (
    DEFAULT_STEPS,
    SpatialChain,
    SpatialFlexure,
    SpatialLink,
    SpatialPin,
    SpatialPoint,
    steps_for,
)
from sc_casadi.model.spatial_loads import SpatialForce, SpatialGravity, SpatialMoment
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.batchrun import batch_reason
from sc_casadi.solve import export
from sc_casadi.solve.export import (
    MAX_EXPORT_C_FUNCTION,
    MAX_EXPORT_INSTRUCTIONS,
    c_size,
    export_c,
    export_size,
)
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.verify import EIGEN_TOL, GRADIENT_TOL

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def rod(n=2, steps=DEFAULT_STEPS):
    """A cantilever with three fields of n terms: GJ, EI_y, EI_z all different."""
    return SpatialChain([SpatialFlexure("beam", 1.0, 0.7, 1.3, 1.0, n=n, steps=steps)],
                        points={"tip": SpatialPoint("beam")})


# a tip force bending it in both planes, a moment twisting it
LOADS = [SpatialForce("tip", (0.0, 0.6, 0.9)), SpatialMoment("beam", (0.4, 0.0, 0.0))]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    if COMPILER is None:
        pytest.skip("no C compiler")
    folder = tmp_path_factory.mktemp("spatial_export")
    chain = rod()
    out = export_c(chain, LOADS, folder, "rod")
    return chain, out, compiled(folder, "rod")


def compiled(folder, name, level="-O0"):
    """``folder/<name>.c`` compiled to a shared library and loaded (-O0 in the default
    suite: the same answers at every level, in a fraction of -O2's time)."""
    lib = folder / f"lib{name}.so"
    subprocess.run([*COMPILER, level, "-std=c99", "-fPIC", "-shared", str(folder / f"{name}.c"),
                    "-o", str(lib), "-lm"], check=True)
    return ctypes.CDLL(str(lib))


@needs_c_compiler
def test_the_exported_spatial_c_gives_the_single_solves_answers_to_1e_minus_10(built):
    """Random load cases from rest: the C's equilibrium, its verdict, every SE(3) pose and
    the 6 x 6 stiffness at the tip are the single solve's (solve_equilibrium,
    tangent_stiffness) to 1e-10."""
    chain, out, lib = built
    equilibrium, poses = C(lib, "rod_equilibrium"), C(lib, "rod_poses")
    stiffness = C(lib, "rod_stiffness")
    p = chain.parameters()
    rng = np.random.default_rng(5)
    for scale in rng.uniform(0.2, 1.0, 4):
        values = scale * load_values(LOADS) * rng.uniform(0.5, 1.5, 6)
        loads = with_values(LOADS, values)
        q, rel, pivot, jump, ok, _ = equilibrium(chain.rest(), p, values,
                                                 np.zeros_like(values), [1.0])
        ref = solve_equilibrium(chain, loads)
        assert ref.converged and ref.stable and ok.ravel()[0] == 1.0
        q = q.ravel()
        assert np.max(np.abs(q - ref.q_vector)) < 1e-10
        tip, frames, points = (a.ravel() for a in poses(q, p))
        mine = ref.points["tip"]
        assert np.max(np.abs(points[:3] - mine.position)) < 1e-10
        assert np.max(np.abs(points[3:].reshape(3, 3) - mine.rotation)) < 1e-10
        beam = ref.frames["beam"]
        assert np.max(np.abs(tip[:3] - beam.position)) < 1e-10
        assert np.max(np.abs(tip[3:].reshape(3, 3) - beam.rotation)) < 1e-10
        # the 6 x 6 compliance (its inverse, the stiffness, is all but singular: the strip
        # is inextensible, so the tip hardly moves along it, entries to 1.7e9)
        c6 = stiffness(q, p, values)[0].reshape(6, 6, order="F")
        c_ref = tangent_stiffness(ref, at="beam").cartesian_compliance
        assert c_ref.shape == (6, 6)
        assert np.max(np.abs(c6 - c_ref)) < 1e-10 * np.max(np.abs(c_ref))


@needs_c_compiler
def test_the_spatial_c_stiffness_is_the_pseudo_inverse_where_the_compliance_is_singular(built):
    """The straight strip at rest (n = 2: the linear-beam curvature is in the basis): its
    tip cannot move along its axis (inextensible), so the 6 x 6 compliance has rank 5 and
    the stiffness is the pseudo-inverse over its range, by the rule of tangent_stiffness
    (the same RANK_TOL). The C's is the closed form of a cantilever: zero along x, GJ / L
    in twist, and in each bending plane [[12, -+6 L], [-+6 L, 4 L^2]] EI / L^3 (where the
    plain inverse the C took before had entries of order 1e16), and tangent_stiffness's
    to 1e-12. Bent by its loads to where its compliance's rank is again 5 by that rule
    (0.3 of them), the C's stiffness is tangent_stiffness's pseudo-inverse to 1e-10."""
    chain, _, lib = built
    stiffness = C(lib, "rod_stiffness")
    p, zero = chain.parameters(), np.zeros(6)
    assert export.RANK_TOL == STIFFNESS_RANK_TOL  # one rank rule
    _, k6 = stiffness(chain.rest(), p, zero)
    k6 = k6.reshape(6, 6, order="F")
    length, gj, ei_y, ei_z = 1.0, 0.7, 1.3, 1.0
    exact = np.zeros((6, 6))
    exact[3, 3] = gj / length
    for (u, r, sign), ei in (((1, 5, -1.0), ei_z), ((2, 4, 1.0), ei_y)):  # y-rz, z-ry
        exact[np.ix_([u, r], [u, r])] = ei / length ** 3 * np.array(
            [[12.0, sign * 6 * length], [sign * 6 * length, 4 * length ** 2]])
    assert np.max(np.abs(k6 - exact)) < 1e-12 * np.max(np.abs(exact))
    rest = tangent_stiffness(solve_equilibrium(chain, with_values(LOADS, zero)), at="tip")
    assert "rank 5 of 6" in rest.message
    assert np.max(np.abs(k6 - rest.cartesian_stiffness)) < 1e-12 * np.max(np.abs(exact))
    values = 0.3 * load_values(LOADS)
    q = C(lib, "rod_equilibrium")(chain.rest(), p, values, zero, [1.0])[0].ravel()
    bent = tangent_stiffness(solve_equilibrium(chain, with_values(LOADS, values)), at="tip")
    assert "rank 5 of 6" in bent.message
    k6 = stiffness(q, p, values)[1].reshape(6, 6, order="F")
    top = np.max(np.abs(bent.cartesian_stiffness))
    assert np.max(np.abs(k6 - bent.cartesian_stiffness)) < 1e-10 * top


def l_frame():
    """Two strips at right angles (n = 2 each), a turn of 90 degrees about z between them:
    the tip's compliance has full rank (the first strip's bending moves it along the
    second's axis)."""
    return SpatialChain([SpatialFlexure("a", 1.0, 0.7, 1.3, 1.0, n=2),
                         SpatialLink("turn", dh=(0.0, 90.0, 0.0, 0.0)),
                         SpatialFlexure("b", 0.8, 0.9, 1.1, 0.6, n=2)],
                        points={"tip": SpatialPoint("b")})


@needs_c_compiler
def test_the_spatial_c_stiffness_is_the_inverse_where_the_compliance_is_regular(tmp_path):
    """The L-frame at rest: its in-plane stiffness (x, y, rz) is the inverse of the frame's
    compliance by virtual work (moments M_b = M_z - (L_b - s) F_x along the second strip,
    M_a = M_z + (L_a - t) F_y - L_b F_x along the first, exact in the basis of linear
    curvature), and the whole 6 x 6 is tangent_stiffness's plain inverse (full rank), to
    1e-12; under a tip force, tangent_stiffness's again."""
    chain, loads = l_frame(), [SpatialForce("tip", (0.2, -0.3, 0.25))]
    export_c(chain, loads, tmp_path, "frame", at="tip")
    lib = compiled(tmp_path, "frame")
    equilibrium, stiffness = C(lib, "frame_equilibrium"), C(lib, "frame_stiffness")
    p, zero = chain.parameters(), np.zeros(3)
    la, lb, ei_a, ei_b = 1.0, 0.8, 1.0, 0.6
    compliance = (np.array([[lb ** 3 / 3, 0.0, -lb ** 2 / 2], [0.0, 0.0, 0.0],
                            [-lb ** 2 / 2, 0.0, lb]]) / ei_b
                  + np.array([[lb ** 2 * la, -lb * la ** 2 / 2, -lb * la],
                              [-lb * la ** 2 / 2, la ** 3 / 3, la ** 2 / 2],
                              [-lb * la, la ** 2 / 2, la]]) / ei_a)
    exact = np.linalg.inv(compliance)
    k6 = stiffness(chain.rest(), p, zero)[1].reshape(6, 6, order="F")
    plane = [0, 1, 5]
    assert np.max(np.abs(k6[np.ix_(plane, plane)] - exact)) < 1e-12 * np.max(np.abs(exact))
    for factor in (0.0, 1.0):
        values = factor * load_values(loads)
        q = equilibrium(chain.rest(), p, values, zero, [1.0])[0].ravel()
        ref = tangent_stiffness(solve_equilibrium(chain, with_values(loads, values)), at="tip")
        assert ref.message == ""  # regular: C^-1
        k6 = stiffness(q, p, values)[1].reshape(6, 6, order="F")
        top = np.max(np.abs(ref.cartesian_stiffness))
        assert np.max(np.abs(k6 - ref.cartesian_stiffness)) < 1e-12 * top


@needs_c_compiler
def test_the_spatial_c_takes_the_models_numbers_as_inputs(built):
    """Another length and stiffness through p (and so another yardstick of the verdict):
    the single solve of the chain with those numbers, to 1e-10."""
    chain, out, lib = built
    equilibrium = C(lib, "rod_equilibrium")
    p = chain.parameters().copy()
    names = list(out.parameter_names)
    p[names.index("beam.length")] = 0.5
    p[names.index("beam.EI_z")] = 3.0
    p[names.index("beam.GJ")] = 0.2
    other = with_parameters(chain, p)
    values = 0.5 * load_values(LOADS)
    q, rel, pivot, jump, ok, _ = equilibrium(other.rest(), p, values, np.zeros_like(values),
                                             [1.0])
    ref = solve_equilibrium(other, with_values(LOADS, values))
    assert ok.ravel()[0] == 1.0 and ref.converged
    assert np.max(np.abs(q.ravel() - ref.q_vector)) < 1e-10
    check = ref.verification
    assert rel.ravel()[0] == pytest.approx(check.relative, rel=1e-6, abs=1e-15)


def four_strips():
    """Four strips at n = 4 in a row (48 coordinates, 48 Magnus steps), a force and a moment
    at the tip."""
    return (SpatialChain([SpatialFlexure(f"f{i}", 1.0, 0.7, 1.3, 1.0, n=4) for i in range(4)],
                         points={"tip": SpatialPoint("f3")}),
            [SpatialForce("tip", (0.0, 0.6, 0.9)), SpatialMoment("f3", (0.4, 0.0, 0.0))])


@pytest.mark.slow
def test_a_spatial_model_too_large_is_refused_with_its_measured_c_size(tmp_path):
    """Four strips at n = 4 (48 coordinates): the Magnus steps and the factorisations are
    small Functions, but the elimination step of the 48 x 48 factorisation (0.67 MB) is a C
    function above the limit, 2.7 MB in all; the refusal names the size measured on the
    generated C and the fix, and writes nothing."""
    chain, loads = four_strips()
    size = export_size(chain, loads)
    assert size["largest_function"] > MAX_EXPORT_C_FUNCTION
    with pytest.raises(ModelError, match="is ([0-9,]+) characters, its largest function "
                                         r"([0-9,]+) \(measured\)") as err:
        export_c(chain, loads, tmp_path / "c", "strips")
    # (the functions' names, in the code, have the export's prefix: the same to 1 %)
    found = re.search(r"is ([0-9,]+) characters, its largest function ([0-9,]+)",
                      str(err.value)).groups()
    for given, measured in zip(found, (size["characters"], size["largest_function"])):
        assert int(given.replace(",", "")) == pytest.approx(measured, rel=1e-2)
    assert "a lower n" in str(err.value)
    assert not (tmp_path / "c").exists()


def test_the_default_magnus_steps_fit_the_export_by_structure_not_by_the_old_limit():
    """A strip at n = 4 and the default 12 Magnus steps: its Newton step written out as one
    SX expression is some 210,000 instructions, five times the old MAX_EXPORT_INSTRUCTIONS;
    the structured C holds the Magnus step once and is within the measured limits."""
    size = export_size(rod(4), LOADS, check=True)
    assert size["largest_function"] <= MAX_EXPORT_C_FUNCTION
    assert size["instructions"] < MAX_EXPORT_INSTRUCTIONS < 210_000
    assert size["functions"] > 10  # the pieces, each once


def test_the_structured_c_hardly_grows_with_the_magnus_steps():
    """A strip at n = 4 under a tip force at 12 and at 48 Magnus steps: the steps are one
    looped Function, so four times the steps give at most a fifth more C (measured 1.13x)
    and the same largest function (one step's derivative) to 1 %; written out step by step
    it was 2.6x, its largest function growing with the steps (0.12 to 0.43 MB)."""
    force = [SpatialForce("tip", (0.0, 0.6, 0.9))]
    few, many = (export_size(rod(4, steps), force) for steps in (12, 48))
    assert many["characters"] < 1.2 * few["characters"]
    assert many["largest_function"] == pytest.approx(few["largest_function"], rel=1e-2)


def _helix_pose(u, s):
    """The closed-form pose at arc length ``s`` of a strip of constant curvature ``u``
    (g' = g xi, xi = (u, e_1): g(s) = expm(s xi^)), as the export's 12 rows: x, y, z and
    the rotation row-major."""
    twist = np.zeros((4, 4))
    twist[:3, :3] = [[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]]
    twist[0, 3] = 1.0
    g = scipy.linalg.expm(s * twist)
    return np.r_[g[:3, 3], g[:3, :3].ravel()]


def test_the_exported_magnus_walk_is_the_models_called_step_exact_on_a_helix(monkeypatch):
    """The export's looped Magnus step is the model's one step Function (magnus_advance):
    a strip of 13 steps whose model calls that step per step (CALLED_STEPS_ABOVE lowered to
    12) has the exported poses (poses_function: the looped walk) at the model's to 1e-14
    where the curvature varies; at a constant curvature (a helix: bending about y and z and
    a twist), where a Magnus step is exact, both are the closed form expm(L xi^) to
    1e-13."""
    monkeypatch.setattr(spatial_model, "CALLED_STEPS_ABOVE", 12)
    clear_caches()
    length = 1.3
    chain = SpatialChain([SpatialFlexure("beam", length, 0.7, 1.3, 1.0, n=3, steps=13)],
                         points={"tip": SpatialPoint("beam")})
    assert chain.element("beam").called_steps
    p = chain.parameters()
    poses = export.poses_function(chain)
    model = chain.model().kinematics
    u = np.array([0.4, -0.9, 1.7])   # twist, curvature about y, about z (1/length units)
    helix = np.zeros(chain.nq)
    helix[[0, 3, 6]] = u * length    # the constant Legendre term of each field, q_0 = u L
    bent = np.random.default_rng(3).uniform(-1.5, 1.5, chain.nq)
    tips = {}
    for name, q in (("helix", helix), ("bent", bent)):
        _, frames, points = (np.array(v) for v in poses(q, p))
        model_frames, model_points, _ = (np.array(v) for v in model(q, p))
        assert np.abs(frames - model_frames).max() < 1e-14
        assert np.abs(points - model_points).max() < 1e-14
        tips[name] = points[:, 0], model_points[:, 0]
    clear_caches()
    for tip in tips["helix"]:
        assert np.abs(tip - _helix_pose(u, length)).max() < 1e-13


def test_the_exported_moment_unwinds_its_angle_past_a_full_circle():
    """A strip rolled up by an end moment to 1.2 turns (M = 2.4 pi EI_z / L; n = 1, 12
    Magnus steps of 36 degrees; GJ = EI_y = 10 EI_z, where the rolled-up strip is stable):
    the export's moment takes its unwound angle by a loop over the stations. Its
    equilibrium (the exported Functions, in CasADi's VM; 32 increments, so that no frame
    turns more than the kernel's 0.35 rad in one) is the single solve's to 1e-10 and the
    closed form's circular arc: curvature M / EI_z, the tip turned by M L / EI_z about z at
    (sin(ML/EI_z), 1 - cos(ML/EI_z)) EI_z / M."""
    chain = SpatialChain([SpatialFlexure("beam", 1.0, 10.0, 10.0, 1.0, n=1)],
                         points={"tip": SpatialPoint("beam")})
    angle = 2.4 * np.pi  # M L / EI_z, EI_z = L = 1
    loads = [SpatialMoment("beam", (0.0, 0.0, angle))]
    q = check_exported_roll_up(chain, loads, angle)
    assert q[2] == pytest.approx(angle, rel=1e-12)  # the z bending: a constant curvature
    assert np.max(np.abs(np.delete(q, 2))) < 1e-12


def check_exported_roll_up(chain, loads, angle):
    """The exported equilibrium of a unit strip rolled up by an end moment ``M L / EI_z =
    angle`` (CasADi's VM, 32 increments, from rest) against the single solve (q to 1e-10)
    and the circular arc's tip (position and rotation to 1e-10); returns the exported q."""
    equilibrium = export.equilibrium_function(chain, loads, "roll", substeps=32)
    p, values = chain.parameters(), load_values(loads)
    q, _, pivot, _, ok, _ = (np.array(v).ravel() for v in equilibrium(
        chain.rest(), p, values, 0 * values, 1.0))
    single = solve_equilibrium(chain, loads)
    assert ok[0] == 1.0 and pivot[0] > EIGEN_TOL and single.converged and single.stable
    assert np.max(np.abs(q - single.q_vector)) < 1e-10
    tip = np.array(export.poses_function(chain)(q, p)[0]).ravel()
    c, s = np.cos(angle), np.sin(angle)
    assert np.max(np.abs(tip[:3] - [s / angle, (1 - c) / angle, 0.0])) < 1e-10
    assert np.max(np.abs(tip[3:].reshape(3, 3) - [[c, -s, 0], [s, c, 0], [0, 0, 1]])) < 1e-10
    return q


@pytest.mark.slow
def test_a_point_along_a_spatial_flexure_is_exported_by_the_looped_steps():
    """A point at s = 0.4 L along a strip at n = 3 (12 Magnus steps over [0, s]: the looped
    walk with s an input, a number of p) carrying a force, the tip another: the exported
    equilibrium and poses (CasADi's VM) are the single solve's to 1e-10, and with s moved
    through p (to 0.7 L) the single solve's of that chain."""
    chain = SpatialChain([SpatialFlexure("beam", 1.0, 0.7, 1.3, 1.0, n=3)],
                         points={"mid": SpatialPoint("beam", s=0.4),
                                 "tip": SpatialPoint("beam")})
    loads = [SpatialForce("mid", (0.0, 0.8, -0.5)), SpatialForce("tip", (0.1, 0.3, 0.4))]
    equilibrium = export.equilibrium_function(chain, loads, "along")
    poses = export.poses_function(chain)
    values = load_values(loads)
    names = list(export.parameter_names(chain))
    for s in (0.4, 0.7):
        p = chain.parameters().copy()
        p[names.index("mid.s")] = s
        other = with_parameters(chain, p)
        q, _, _, _, ok, _ = (np.array(v).ravel() for v in equilibrium(
            other.rest(), p, values, 0 * values, 1.0))
        single = solve_equilibrium(other, loads)
        assert ok[0] == 1.0 and single.converged and single.stable
        assert np.max(np.abs(q - single.q_vector)) < 1e-10
        mid = np.array(poses(q, p)[2])[:, chain.point_names.index("mid")]
        assert np.max(np.abs(mid[:3] - single.points["mid"].position)) < 1e-10
        assert np.max(np.abs(mid[3:].reshape(3, 3) - single.points["mid"].rotation)) < 1e-10


def test_c_size_measures_each_function():
    code = "static int f(int a) {\n  return a;\n}\n\nint g(void) {\n  return 1;\n}\n"
    size = c_size(code)
    assert size["functions"] == 2 and size["characters"] == len(code)
    assert size["largest_function"] == len("static int f(int a) {\n  return a;\n}\n")


def test_the_spatial_export_header_documents_se3_poses_and_the_6x6(tmp_path):
    chain = rod(1)
    export_c(chain, LOADS, tmp_path, "rod")
    head = (tmp_path / "rod.h").read_text()
    assert "rod_poses(q[nq], p[np]) -> tip[12], frames[12 x 2], points[12 x 1]" in head
    assert "compliance[6x6], stiffness[6x6]" in head and "x, y, z, rx, ry, rz" in head
    assert "p[7] beam.GJ = 0.7" in head and "p[9] beam.EI_z = 1.0" in head
    assert "loads[3] moment on beam: mx = 0.4" in head


def _locked_stage():
    """The shipped spatial stage at n = 1: two strips of three coordinates each, welded by
    six rows: no motion is left (the single solve reports the closure degenerate)."""
    text = (SCENARIOS / "spatial-parallel-stage.yaml").read_text()
    return parse_scenario(text.replace("n: {twist: 2, y: 4, z: 10}", "n: 1"))


def test_a_locked_closed_model_is_refused_by_the_export_and_the_batch_path_with_the_cause(
        tmp_path):
    """It crashed inside the compiled verdict's reflections (an internal error); the export
    now refuses it naming the rows and coordinates, the batch path leaves it to the single
    solve, which reports the locked loop."""
    stage = _locked_stage()
    assert stage.chain.constraint_size == stage.chain.nq == 6
    with pytest.raises(ModelError, match=r"closures' 6 rows are as many as the 6 "
                                         r"coordinates"):
        export_c(stage.chain, stage.loads, tmp_path / "c", "stage")
    assert not (tmp_path / "c").exists()
    assert "locked loop" in batch_reason(stage.chain, stage.loads, method="batch")


def pin_strip():
    """A free mechanism direction no load reaches: a free pin (no spring) carrying an
    unloaded link at the tip of a strip loaded at its own tip (the spatial twin of
    test_one_core's unreached pin): the pin's stiffness and load measure are zero, so the
    scaled Hessian has an exact zero eigenvalue. EI_z = 1, L = 1: an axial push buckles the
    straight strip at pi^2 / 4."""
    return SpatialChain([SpatialFlexure("strip", 1.0, 0.7, 1.3, 1.0, n=2),
                         SpatialPin("free", axis=(0.0, 0.0, 1.0)),
                         SpatialLink("tail", length=0.3)],
                        points={"tip": SpatialPoint("strip")})


@pytest.fixture(scope="module")
def unreached(tmp_path_factory):
    if COMPILER is None:
        pytest.skip("no C compiler")
    folder = tmp_path_factory.mktemp("spatial_neutral")
    chain, loads = pin_strip(), [SpatialForce("tip", (0.2, 0.5, 0.3))]
    export_c(chain, loads, folder, "pin_strip")
    return chain, loads, C(compiled(folder, "pin_strip"), "pin_strip_equilibrium")


@needs_c_compiler
def test_the_spatial_c_gives_the_single_solves_verdict_on_a_neutral_and_an_unstable_state(
        unreached):
    """One rule (verify.stability) in C and in Python. Neutral: the force at the strip's
    tip bends it in both planes and leaves the free pin and its link unloaded; the single
    solve converges stable and neutral, the C says ok = 1 with its margin within EIGEN_TOL
    of zero, at the same answer to 1e-10.
    Unstable: the straight strip pushed at 1.2 times its critical load, whose gradient is
    zero at rest; the single solve's verification calls it unstable, and the C refuses it
    (ok = 0, the margin NaN: the one rule's unstable band)."""
    chain, loads, equilibrium = unreached
    p, values = chain.parameters(), load_values(loads)
    q, rel, pivot, _, ok, _ = equilibrium(chain.rest(), p, values, np.zeros(3), [1.0])
    single = solve_equilibrium(chain, loads)
    assert single.converged and single.stable
    assert any("neutrally stable" in e for e in single.events), single.events
    assert ok.ravel()[0] == 1.0 and rel.ravel()[0] <= GRADIENT_TOL
    assert abs(pivot.ravel()[0]) <= EIGEN_TOL
    assert np.max(np.abs(q.ravel() - single.q_vector)) < 1e-10
    push = np.array([-1.2 * np.pi ** 2 / 4, 0.0, 0.0])
    q, rel, pivot, _, ok, _ = equilibrium(chain.rest(), p, push, push, [0.0])
    check = problem_for(chain, loads, hessian=True).verify(
        chain.rest(), p, push, chain.stiffness_scale())
    assert not check.stable and check.relative <= GRADIENT_TOL
    assert ok.ravel()[0] == 0.0 and np.isnan(pivot.ravel()[0])
    assert rel.ravel()[0] <= GRADIENT_TOL  # in equilibrium, but not stable


def test_the_loop_algebra_gives_the_single_solves_verdicts_on_neutral_and_unstable_states(
        monkeypatch):
    """Above LOOP_ALGEBRA_ABOVE coordinates the step's and the verdict's factorisations are
    loops and the solves substitutions: forced here on the small chain (evaluated in
    CasADi's VM, the same graph the C is generated from), the neutral state is accepted
    with its margin within EIGEN_TOL of zero at the single solve's answer, the unstable one
    refused with a NaN margin, and the stiffness evaluates (no solver stops the call)."""
    monkeypatch.setattr(export, "LOOP_ALGEBRA_ABOVE", 0)
    chain, loads = pin_strip(), [SpatialForce("tip", (0.2, 0.5, 0.3))]
    equilibrium = export.equilibrium_function(chain, loads, "loop_equilibrium")
    assert "sc_cholesky_step" in [f.name() for f in _called_functions(equilibrium)]
    p, values = chain.parameters(), load_values(loads)
    q, rel, pivot, _, ok, _ = (np.array(v).ravel() for v in equilibrium(
        chain.rest(), p, values, 0 * values, 1.0))
    single = solve_equilibrium(chain, loads)
    assert ok[0] == 1.0 and rel[0] <= GRADIENT_TOL and abs(pivot[0]) <= EIGEN_TOL
    assert np.max(np.abs(q - single.q_vector)) < 1e-10
    stiffness = export.stiffness_function(chain, loads, "tip", "loop_stiffness")
    stiffness(q, p, values)  # K is singular here: not finite outputs, but no failure
    push = np.array([-1.2 * np.pi ** 2 / 4, 0.0, 0.0])
    _, rel, pivot, _, ok, _ = (np.array(v).ravel() for v in equilibrium(
        chain.rest(), p, push, push, 0.0))
    assert ok[0] == 0.0 and np.isnan(pivot[0]) and rel[0] <= GRADIENT_TOL


def _called_functions(f):
    """Every Function ``f`` calls, recursively."""
    seen, todo = {}, [f]
    while todo:
        g = todo.pop()
        for name in g.get_function():
            if name not in seen:
                seen[name] = g.get_function(name)
                todo.append(seen[name])
    return list(seen.values())


def shipped(scenario):
    model = parse_scenario((SCENARIOS / f"{scenario}.yaml").read_text())
    return model.chain, model.loads


# (chain, loads) and the stiffness's point
LARGE = {"blade-flexure-buckling": (lambda: shipped("blade-flexure-buckling"), "tip"),
         "continuum-robot": (lambda: shipped("continuum-robot"), "tip"),
         "strip-n4": (lambda: (rod(4), LOADS), "tip")}


@needs_c_compiler
@pytest.mark.slow
@pytest.mark.parametrize("scenario", list(LARGE))
def test_a_spatial_chain_exports_at_its_default_n_and_steps_and_gives_its_answers(
        scenario, tmp_path):
    """The shipped blade flexure (n = 6 per field, 12 Magnus steps), the shipped continuum
    robot (eight strips, 40 coordinates, three tendons; its factorisations written as
    loops) and a strip at n = 4 (12 Magnus steps) exported as they are, compiled at -O2
    (CPU time reported), called from rest at loads up to their scenario's: the single
    solve's q, poses, 6 x 6 compliance and verdict to 1e-10 (the stiffness, its inverse,
    is all but singular for an inextensible strip: the C's is the plain inverse,
    tangent_stiffness reports the pseudo-inverse over the compliance's range)."""
    stem = scenario.replace("-", "_")
    make, at = LARGE[scenario]
    chain, loads = make()
    out = export_c(chain, loads, tmp_path, stem, at=at)
    start = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    lib = compiled(tmp_path, stem, "-O2")
    spent = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - start  # the compiler's
    size = c_size((tmp_path / f"{stem}.c").read_text())
    print(f"{scenario}: {size['characters']:,} characters of C, largest function "
          f"{size['largest_function']:,}; gcc -O2 in {spent:.1f} s CPU")
    equilibrium, poses = C(lib, f"{stem}_equilibrium"), C(lib, f"{stem}_poses")
    stiffness = C(lib, f"{stem}_stiffness")
    p = chain.parameters()
    for factor in (0.25, 1.0):
        values = factor * load_values(loads)
        mine = with_values(loads, values)
        times = []
        for _ in range(3):
            start = time.perf_counter()
            q, rel, pivot, _, ok, its = equilibrium(chain.rest(), p, values,
                                                    np.zeros_like(values), [1.0])
            times.append(time.perf_counter() - start)
        print(f"  load factor {factor}: C call {1e3 * min(times):.2f} ms "
              f"({int(its.ravel()[0])} Newton steps)")
        ref = solve_equilibrium(chain, mine)
        assert ref.converged and ref.stable and ok.ravel()[0] == 1.0
        assert rel.ravel()[0] <= GRADIENT_TOL and pivot.ravel()[0] > EIGEN_TOL
        q = q.ravel()
        assert np.max(np.abs(q - ref.q_vector)) < 1e-10
        _, frames, points = poses(q, p)
        for name, column in zip(out.point_names, points.T):
            pose = ref.points[name]
            length = chain.characteristic_length()
            assert np.max(np.abs(column[:3] - pose.position)) < 1e-10 * length
            assert np.max(np.abs(column[3:].reshape(3, 3) - pose.rotation)) < 1e-10
        # the single solve's compiled verdict (one SX expression) at its answer: the same
        # relative gradient's band and the same definiteness margin
        verdict = problem_for(chain, mine, hessian=True).answer_verdict
        rel_ref, pivot_ref = (float(v) for v in verdict(ref.q_vector, p, values,
                                                        chain.stiffness_scale()))
        assert rel_ref <= GRADIENT_TOL
        assert pivot.ravel()[0] == pytest.approx(pivot_ref, rel=1e-8)
        compliance, _ = stiffness(q, p, values)
        c_ref = tangent_stiffness(ref, at=at).cartesian_compliance
        assert c_ref.shape == (6, 6)
        assert np.max(np.abs(compliance - c_ref)) < 1e-10 * np.max(np.abs(c_ref))


FOUR_STRIPS = """name: four-strips
model:
  space: spatial
  chain:
""" + "".join(f"    - flexure: {{name: f{i}, length: 1.0, GJ: 0.7, EI_y: 1.3, EI_z: 1.0, n: 4}}\n"
              for i in range(4)) + """  points:
    tip: {frame: f3}
loads:
  - force: {at: tip, value: [0.0, 0.6, 0.9]}
  - moment: {frame: f3, value: [0.4, 0.0, 0.0]}
analyses:
  - equilibrium: {}
"""


@pytest.mark.slow
def test_the_command_line_refuses_a_spatial_model_too_large_with_its_measured_c_size(
        tmp_path, capsys):
    """Four strips at n = 4 from a file: the command exits 2 naming the size measured on
    the generated C and the fix, and writes no C."""
    path, out = tmp_path / "four-strips.yaml", tmp_path / "c"
    path.write_text(FOUR_STRIPS)
    assert main(["export", str(path), "--c", str(out)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"the generated C of these 48 coordinates is [0-9,]+ characters, its "
                     r"largest function [0-9,]+ \(measured\)", err), err
    assert "a lower n" in err and "solve_equilibrium" in err
    assert not any(out.glob("*.c"))


def stage(n="n: {twist: 2, y: 4, z: 10}"):
    """The shipped spatial parallel stage (two blades welded to a rigid stage, six closure
    rows), its blades' terms ``n`` (the shipped 2 + 4 + 10 by default: 32 coordinates)."""
    text = (SCENARIOS / "spatial-parallel-stage.yaml").read_text()
    model = parse_scenario(text.replace("n: {twist: 2, y: 4, z: 10}", n))
    return model.chain, model.loads


def check_closed_export(chain, loads, functions, at, factors):
    """The exported equilibrium, poses and stiffness ``functions`` of a spatial mechanism
    with closures (compiled, or in CasADi's VM) against the single solve, from rest at
    ``factors`` of its loads: q, the multipliers (the reactions' entries), every pose, the
    verdict (ok, the KKT residual's band, the constrained verdict's definiteness margin) and
    the 6 x 6 compliance on the motions the closures allow, to 1e-10."""
    equilibrium, poses, stiffness = functions
    p, length = chain.parameters(), chain.characteristic_length()
    for factor in factors:
        values = factor * load_values(loads)
        mine = with_values(loads, values)
        q, rel, pivot, jump, ok, _, nu = equilibrium(chain.rest(), p, values,
                                                     np.zeros_like(values), [1.0])
        ref = solve_equilibrium(chain, mine)
        assert ref.converged and ref.stable and ok.ravel()[0] == 1.0
        q, nu = q.ravel(), nu.ravel()
        assert np.max(np.abs(q - ref.q_vector)) < 1e-10
        forces = np.concatenate([r["multipliers"] for r in ref.reactions.values()])
        assert forces.shape == nu.shape
        assert np.max(np.abs(nu - forces)) < 1e-10 * max(1.0, np.max(np.abs(forces)))
        _, frames, points = poses(q, p)
        for names, columns, ref_poses in ((chain.point_names, points.T, ref.points),
                                          (chain.frame_names, frames.T, ref.frames)):
            for pname, column in zip(names, columns):
                pose = ref_poses[pname]
                assert np.max(np.abs(column[:3] - pose.position)) < 1e-10 * length
                assert np.max(np.abs(column[3:].reshape(3, 3) - pose.rotation)) < 1e-10
        problem = problem_for(chain, mine, hessian=True)
        rel_ref, pivot_ref = (float(v) for v in problem.answer_verdict(
            ref.q_vector, p, values, chain.stiffness_scale()))
        assert rel.ravel()[0] <= GRADIENT_TOL and rel_ref <= GRADIENT_TOL
        assert pivot.ravel()[0] > EIGEN_TOL and pivot_ref > EIGEN_TOL
        # The margin is the smallest Cholesky pivot (plus EIGEN_TOL) of A - EIGEN_TOL I,
        # A = Z^T D^-1/2 H D^-1/2 Z on an orthonormal null-space basis Z of the closures:
        # a pivot of a positive definite matrix lies between its extreme eigenvalues, which
        # do not depend on Z (the single solve's verification computes them, by SVD and
        # eigh, at the C's q). Its value does depend on Z, which the Householder reflectors'
        # sign rule picks: at the cross-axis hinge's symmetric state an entry the rule reads
        # is round-off (1e-19), the C and the single solve take the other sign, and their
        # margins differ by 5e-8 (before the steps were looped too): so not equality.
        mu = problem.verify(q, p, values, chain.stiffness_scale()).scaled
        assert mu[0] - 1e-12 <= pivot.ravel()[0] <= mu[-1] + 1e-12
        compliance, _ = stiffness(q, p, values, nu)
        c_ref = tangent_stiffness(ref, at=at).cartesian_compliance
        assert c_ref.shape == (6, 6)
        assert np.max(np.abs(compliance - c_ref)) < 1e-10 * np.max(np.abs(c_ref))


SMALL_STAGE = "n: {twist: 1, y: 2, z: 3}, steps: 3"


@needs_c_compiler
def test_the_exported_c_of_a_welded_spatial_stage_gives_the_single_solves_answers(tmp_path):
    """The spatial parallel stage with fewer terms and Magnus steps (two blades of 1 + 2 + 3
    terms, 12 coordinates, three Magnus steps a blade, a weld of six rows: 0.54 MB of C),
    exported (the KKT step on the closures' residual, Jacobian and Lagrangian Hessian by
    columns, and the reduced Hessian's verdict), compiled (-O0) and called from rest: the
    single solve's q, multipliers, poses, verdict and compliance to 1e-10 at half and the
    whole of the shipped force, and its stiffness (check_closed_stiffness). Unstable: the
    straight stage pushed along its blades at 25
    (the single solve's reduced Hessian has its smallest scaled eigenvalue 1 - F / 20), in
    equilibrium at rest: the single solve's verification calls it unstable, the C refuses
    it (ok = 0, the margin NaN: the one rule's unstable band)."""
    chain, loads = stage(SMALL_STAGE)
    assert chain.nq == 12 and chain.constraint_size == 6
    export_c(chain, loads, tmp_path, "stage", at="stage_mid")
    functions = compiled_functions(compiled(tmp_path, "stage"), "stage")
    check_closed_export(chain, loads, functions, "stage_mid", (0.5, 1.0))
    check_closed_stiffness(chain, loads, functions)
    push, p = np.array([-25.0, 0.0, 0.0]), chain.parameters()
    q, rel, pivot, _, ok, _, _ = functions[0](chain.rest(), p, push, push, [0.0])
    check = problem_for(chain, loads, hessian=True).verify(chain.rest(), p, push,
                                                           chain.stiffness_scale())
    assert not check.stable and check.relative <= GRADIENT_TOL
    assert np.max(np.abs(q.ravel() - chain.rest())) < 1e-12
    assert ok.ravel()[0] == 0.0 and np.isnan(pivot.ravel()[0])
    assert rel.ravel()[0] <= GRADIENT_TOL  # in equilibrium, but not stable


def check_closed_stiffness(chain, loads, functions):
    """The stage's 6 x 6 stiffness from the C: the compliance on the motions the weld
    allows has rank 4 (at rest the parallel blades hold the stage's x and its turn about
    z), so the stiffness is the pseudo-inverse, zero in those rows. At rest against the shipped
    scenario's closed forms (linear beam theory, exact in the basis: 24 EI_z / L^3 in y,
    24 EI_y / L^3 in z, 2 GJ / L + 6 EI_y h^2 / L^3 in twist, h = 0.3) to 1e-9 and
    tangent_stiffness's to 1e-12; loaded, tangent_stiffness's pseudo-inverse to 1e-12."""
    equilibrium, _, stiffness = functions
    p = chain.parameters()
    for factor in (0.0, 1.0):
        values = factor * load_values(loads)
        q, *_, nu = equilibrium(chain.rest(), p, values, np.zeros_like(values), [1.0])
        k6 = stiffness(q.ravel(), p, values, nu.ravel())[1].reshape(6, 6, order="F")
        ref = tangent_stiffness(solve_equilibrium(chain, with_values(loads, values)),
                                at="stage_mid")
        assert "rank 4 of 6" in ref.message
        top = np.max(np.abs(ref.cartesian_stiffness))
        assert np.max(np.abs(k6 - ref.cartesian_stiffness)) < 1e-12 * top
        if factor == 0.0:  # rigid along x and about z (loaded, along the moved directions)
            assert np.max(np.abs(k6[[0, 5]])) < 1e-12 * top
            for i, exact in ((1, 24.0), (2, 24 * 400.0), (3, 2 * 1.5 + 6 * 400 * 0.3 ** 2)):
                assert k6[i, i] == pytest.approx(exact, rel=1e-9)


def compiled_functions(lib, name):
    return [C(lib, f"{name}_{kind}") for kind in ("equilibrium", "poses", "stiffness")]


# (chain, loads) and the stiffness's point
CLOSED = {"spatial-parallel-stage": (stage, "stage_mid"),
          "cross-axis-hinge": (lambda: shipped("cross-axis-hinge"), "centre")}


@needs_c_compiler
@pytest.mark.slow
@pytest.mark.parametrize("scenario", list(CLOSED))
def test_the_exported_c_of_a_closed_spatial_mechanism_gives_the_single_solves_answers(
        scenario, tmp_path):
    """The spatial parallel stage as shipped (32 coordinates, its blades at n_z = 10 on the
    42 Magnus steps steps_for gives them: 0.92 MB of C, its largest function 0.18 MB) and
    the shipped cross-axis hinge (28 coordinates, a weld, a moment; 30 steps: 1.08 MB, 0.11
    MB), exported at their shipped n and steps (refused before the steps were looped: 4.8
    and 4.0 MB), compiled (-O0) and called from rest: the single solve's q, multipliers,
    poses, verdict and compliance to 1e-10 at half and the whole of their load."""
    make, at = CLOSED[scenario]
    chain, loads = make()
    blades = [e for sub in chain.chains.values() for e in sub.elements]
    assert blades and all(e.steps == steps_for(e.n) > 12 for e in blades)  # as shipped
    export_c(chain, loads, tmp_path, "closed", at=at)
    functions = compiled_functions(compiled(tmp_path, "closed"), "closed")
    check_closed_export(chain, loads, functions, at, (0.5, 1.0))


def test_the_command_line_exports_a_welded_spatial_stage(tmp_path):
    """It was refused ("closures not yet"): ``sc-casadi export`` of the spatial stage (with
    fewer terms and Magnus steps, the default suite's size) now writes its C (the
    structured export, within the measured size limits) and exits 0."""
    path, out = tmp_path / "stage.yaml", tmp_path / "c"
    path.write_text((SCENARIOS / "spatial-parallel-stage.yaml").read_text().replace(
        "n: {twist: 2, y: 4, z: 10}", SMALL_STAGE))
    assert main(["export", str(path), "--c", str(out)]) == 0
    code = next(out.glob("*.c")).read_text()
    size = c_size(code)
    assert size["largest_function"] <= MAX_EXPORT_C_FUNCTION
    assert "sc_closure_hessian_column" in code and "multipliers[6]" in code


def _rolled_strip(steps):
    """A strip at n = 2 (GJ = EI_y = 10 EI_z, where the rolled-up strip is stable) on
    ``steps`` Magnus steps, rolled past a full turn by an end moment M = 2.4 pi EI_z / L."""
    chain = SpatialChain([SpatialFlexure("beam", 1.0, 10.0, 10.0, 1.0, n=2, steps=steps)],
                         points={"tip": SpatialPoint("beam")})
    return chain, [SpatialMoment("beam", (0.0, 0.0, 2.4 * np.pi))]


def test_the_exported_moments_share_of_the_c_does_not_grow_with_the_magnus_steps():
    """The rolled strip's moment takes its unwound angle inside the Magnus loop, with the
    tip pose (_magnus_turn): from 30 to 120 steps the largest generated function grows by
    under 1 % (station by station it grew from 0.17 to 0.73 MB, past
    MAX_EXPORT_C_FUNCTION near 100 steps)."""
    few, many = (export_size(*_rolled_strip(steps)) for steps in (30, 120))
    assert many["largest_function"] < 1.01 * few["largest_function"]


@pytest.mark.slow
def test_the_exported_moment_on_120_magnus_steps_unwinds_past_a_full_turn():
    """The rolled strip on 120 Magnus steps: its exported equilibrium (CasADi's VM; the
    angle accumulated inside the Magnus loop) is the single solve's to 1e-10 and the closed
    form's circular arc, the tip turned by M L / EI_z = 2.4 pi about z at
    (sin(ML/EI_z), 1 - cos(ML/EI_z)) EI_z / M."""
    check_exported_roll_up(*_rolled_strip(120), 2.4 * np.pi)


@pytest.mark.slow
def test_the_exported_moment_and_self_weight_on_two_strips_and_a_link_give_the_single_solve():
    """Two strips (12 and 8 Magnus steps, the first with a self weight) joined by a
    Denavit-Hartenberg link: the moment's angle over each strip is its Magnus loop's (its
    stand-in station between the strip's frame and tip), the self weight still takes every
    station's pose. Moments on the last strip, on a point along it (its run ends there:
    the point's own pose) and on the link: the exported equilibrium (CasADi's VM) is the
    single solve's to 1e-10."""
    chain = SpatialChain(
        [SpatialFlexure("a", 1.0, 10.0, 10.0, 1.0, n=2, steps=12, mass_per_length=0.5),
         SpatialLink("l", dh=(0.2, 0.3, 0.1, 0.4)),
         SpatialFlexure("b", 0.8, 3.0, 2.0, 1.5, n=2, steps=8)],
        points={"tip": SpatialPoint("b"), "mid": SpatialPoint("b", s=0.3)})
    cases = ([SpatialMoment("b", (0.3, 0.5, 1.5)), SpatialGravity((0.0, -0.3, -0.2))],
             [SpatialMoment("mid", (1.0, 0.2, 2.0)), SpatialForce("tip", (0.0, 0.2, 0.3))],
             [SpatialMoment("l", (0.0, 1.0, 3.0))])
    for loads in cases:
        equilibrium = export.equilibrium_function(chain, loads, "two", substeps=32)
        p, values = chain.parameters(), load_values(loads)
        q, _, _, _, ok, _ = (np.array(v).ravel() for v in equilibrium(
            chain.rest(), p, values, 0 * values, 1.0))
        single = solve_equilibrium(chain, loads)
        assert ok[0] == 1.0 and single.converged and single.stable
        assert np.max(np.abs(q - single.q_vector)) < 1e-10
