"""The exported C of a spatial model gives the single solve's answers: equilibrium (the same
compiled increment and verdict), SE(3) poses and the 6 x 6 stiffness, compiled with the
system compiler and called through ctypes; a model too large to export is refused with its
measured size."""

import ctypes
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from test_export import COMPILER, C, needs_c_compiler

from sc_casadi import solve_equilibrium
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.errors import ModelError
from sc_casadi.model.loads import load_values, with_values
from sc_casadi.model.parameters import with_parameters
from sc_casadi.model.spatial import SpatialChain, SpatialFlexure, SpatialPoint
from sc_casadi.model.spatial_loads import SpatialForce, SpatialMoment
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.batchrun import batch_reason
from sc_casadi.solve.export import MAX_EXPORT_INSTRUCTIONS, export_c, export_size

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def rod(n=2, steps=1):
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
    lib = folder / "librod.so"
    subprocess.run([*COMPILER, "-O0", "-std=c99", "-fPIC", "-shared", str(folder / "rod.c"),
                    "-o", str(lib), "-lm"], check=True)
    return chain, out, ctypes.CDLL(str(lib))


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


@pytest.mark.parametrize("n, steps", [(1, 12), (2, 12), (2, 2)])
def test_a_spatial_model_too_large_is_refused_with_its_measured_size(tmp_path, n, steps):
    """At the default 12 Magnus steps even n = 1 is above the export's limit; the refusal
    names the size measured on the model and the fix (fewer steps), and writes nothing."""
    chain = rod(n, steps)
    size = export_size(chain, LOADS)["instructions"]
    assert size > MAX_EXPORT_INSTRUCTIONS
    with pytest.raises(ModelError, match=re.escape(f"is {size:,} instructions")) as err:
        export_c(chain, LOADS, tmp_path / "c", "rod")
    assert "fewer Magnus steps" in str(err.value)
    assert not (tmp_path / "c").exists()


def test_the_spatial_export_header_documents_se3_poses_and_the_6x6(tmp_path):
    chain = rod(1, 1)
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
