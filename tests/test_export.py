"""The exported C gives Python's answers: the finger's equilibrium, poses and stiffness,
compiled with the system compiler and called through ctypes, and the docs' C program."""

import ctypes
import dataclasses
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sc_casadi.analysis.equilibrium import solve_equilibrium
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.cli import main
from sc_casadi.model.assembly import Chain
from sc_casadi.model.loads import with_values
from sc_casadi.scenario import load_scenario
from sc_casadi.solve.compile import find_compiler
from sc_casadi.solve.newton import LOOSE_STEP_TOL, STEP_TOL

ROOT = Path(__file__).resolve().parents[1]
FINGER = ROOT / "scenarios" / "two-link-finger.yaml"
COMPILER = find_compiler()
needs_c_compiler = pytest.mark.skipif(
    COMPILER is None, reason="no C compiler ($CC, cc, gcc or clang) to compile the export")


@pytest.fixture(scope="module")
def finger():
    return load_scenario(FINGER)


@pytest.fixture(scope="module")
def exported(tmp_path_factory, finger):
    """The finger exported by the command line into a fresh folder."""
    folder = tmp_path_factory.mktemp("export")
    assert main(["export", str(FINGER), "--c", str(folder)]) == 0
    return folder


@pytest.fixture(scope="module")
def built(exported):
    """The generated C compiled once, as an object, a shared library and the docs' program."""
    if COMPILER is None:
        pytest.skip("no C compiler")
    obj = exported / "two_link_finger.o"
    # -O0: the answers are the same at any level, and the 0.7 MB of generated C compiles in
    # a third of -O1's time (benchmarks/ time the exported kernel optimised).
    run = [*COMPILER, "-O0", "-std=c99", "-fPIC", "-c", str(exported / "two_link_finger.c"),
           "-o", str(obj)]
    subprocess.run(run, check=True)
    lib = exported / "libfinger.so"
    subprocess.run([*COMPILER, "-shared", str(obj), "-o", str(lib), "-lm"], check=True)
    doc = (ROOT / "docs" / "export.md").read_text()
    (exported / "main.c").write_text(re.search(r"```c\n(.*?)```", doc, re.S).group(1))
    program = exported / "finger"
    subprocess.run([*COMPILER, "-std=c99", "-Wall", "-Werror", "-I", str(exported),
                    str(exported / "main.c"), str(obj), "-lm", "-o", str(program)], check=True)
    return ctypes.CDLL(str(lib)), program


def pose(p):
    return (p.x, p.y, p.angle)


class C:
    """One exported function called through ctypes: numpy arrays in, numpy arrays out."""

    def __init__(self, lib, name):
        self.f = getattr(lib, name)
        self.f.restype = ctypes.c_int
        n = {k: ctypes.c_longlong() for k in ("arg", "res", "iw", "w")}
        getattr(lib, name + "_work")(*(ctypes.byref(v) for v in n.values()))
        self.n = {k: v.value for k, v in n.items()}
        size_out = getattr(lib, name + "_sparsity_out")
        size_out.restype = ctypes.POINTER(ctypes.c_longlong)
        n_out = getattr(lib, name + "_n_out")
        n_out.restype = ctypes.c_longlong
        self.shapes = []
        for i in range(n_out()):
            sp = size_out(i)
            self.shapes.append((sp[0], sp[1]))

    def __call__(self, *inputs):
        inputs = [np.ascontiguousarray(x, dtype=float) for x in inputs]
        outputs = [np.zeros(r * c) for r, c in self.shapes]
        dp = ctypes.POINTER(ctypes.c_double)
        arg = (dp * max(1, self.n["arg"]))(*(x.ctypes.data_as(dp) for x in inputs))
        res = (dp * max(1, self.n["res"]))(*(y.ctypes.data_as(dp) for y in outputs))
        iw = (ctypes.c_longlong * max(1, self.n["iw"]))()
        w = (ctypes.c_double * max(1, self.n["w"]))()
        assert self.f(arg, res, iw, w, 0) == 0
        return [y.reshape((r, c), order="F") for y, (r, c) in zip(outputs, self.shapes)]


def test_the_header_documents_the_functions_and_the_parameter_layout(exported, finger):
    header = (exported / "two_link_finger.h").read_text()
    assert "two_link_finger_equilibrium(q0[nq], p[np], loads[nl], loads0[nl], warm)" in header
    assert "p[12] distal.EI = 0.0010235416666666665" in header
    assert "loads[0] tendon 0 tension = 10.0" in header
    assert f"#define TWO_LINK_FINGER_NP {finger.chain.parameters().size}" in header
    assert "Points: pad, tip, t0" in header
    assert "at 'pad'" in header  # the scenario's stiffness analysis's point


@needs_c_compiler
def test_random_load_cases_in_c_match_solve_equilibrium(built, finger):
    lib, _ = built
    equilibrium = C(lib, "two_link_finger_equilibrium")
    poses = C(lib, "two_link_finger_poses")
    stiffness = C(lib, "two_link_finger_stiffness")
    chain, loads = finger.chain, finger.loads
    p = chain.parameters()
    rng = np.random.default_rng(12)
    for _ in range(12):
        # Within the scenario's loads (10 N tendon, 0.5 N at the pad), from rest; then the
        # controller's case: a nearby load, warm-started from that answer.
        values = np.array([rng.uniform(0.0, 10.0), rng.uniform(-0.5, 0.5),
                           rng.uniform(-0.5, 0.5)])
        cold, _, _, _, ok, _ = equilibrium(chain.rest(), p, values, np.zeros(3), [1.0])
        ref = solve_equilibrium(chain, with_values(loads, values))
        assert ok[0, 0] == 1.0 and np.max(np.abs(cold.ravel() - ref.q_vector)) <= 1e-9
        step = rng.normal(0.0, [0.5, 0.05, 0.05])
        values = values + step
        ref = solve_equilibrium(chain, with_values(loads, values))
        assert ref.converged and ref.stable
        q, grad, pivot, jump, ok, _ = equilibrium(cold, p, values, values - step, [1.0])
        assert ok[0, 0] == 1.0 and grad[0, 0] <= 1e-7 and pivot[0, 0] > 0
        assert jump[0, 0] <= 0.35
        assert np.max(np.abs(q.ravel() - ref.q_vector)) <= 1e-9
        tip, frames, points = poses(q, p)
        for i, name in enumerate(chain.point_names):
            assert np.allclose(points[:, i], pose(ref.points[name]), rtol=0, atol=1e-9)
        assert np.allclose(tip[:, 0], pose(ref.frames[chain.frame_names[-1]]), atol=1e-9)
        st = tangent_stiffness(ref, at="pad")
        c, k = stiffness(q, p, values)
        assert np.allclose(c, st.cartesian_compliance, rtol=1e-9,
                           atol=1e-9 * np.abs(st.cartesian_compliance).max())
        assert np.allclose(k, st.cartesian_stiffness, rtol=1e-9,
                           atol=1e-9 * np.abs(st.cartesian_stiffness).max())


@needs_c_compiler
def test_the_parameters_are_inputs_of_the_c(built, finger):
    lib, _ = built
    equilibrium = C(lib, "two_link_finger_equilibrium")
    stiffer = [dataclasses.replace(e, EI=1.7 * e.EI, length=0.9 * e.length)
               if e.name == "proximal" else e for e in finger.chain.elements]
    chain = Chain(stiffer, finger.chain.points, finger.chain.base)
    ref = solve_equilibrium(chain, finger.loads)
    q, _, _, _, ok, _ = equilibrium(chain.rest(), chain.parameters(), [10.0, 0.5, 0.0],
                                    np.zeros(3), [1.0])
    assert ok[0, 0] == 1.0 and np.max(np.abs(q.ravel() - ref.q_vector)) <= 1e-9


@needs_c_compiler
def test_the_docs_c_program_prints_pythons_answer(built, finger):
    _, program = built
    out = subprocess.run([str(program)], capture_output=True, text=True, check=True).stdout
    pad = [float(v) for v in re.search(r"pad (\S+) (\S+) (\S+)", out).groups()]
    k_yy = float(re.search(r"k_yy (\S+)", out).group(1))
    ref = solve_equilibrium(finger.chain, with_values(finger.loads, [9.0, 0.5, 0.0]))
    assert np.allclose(pad, pose(ref.points["pad"]), rtol=0, atol=1e-11)
    assert k_yy == pytest.approx(tangent_stiffness(ref, at="pad").cartesian_stiffness[1, 1],
                                 rel=1e-8)


def test_export_refuses_bad_input_with_exit_status_2(tmp_path, capsys):
    mech = ROOT / "scenarios" / "finger-grasp.yaml"  # contacts: IPOPT's, no C form
    assert main(["export", str(mech), "--c", str(tmp_path / "a")]) == 2
    assert "export takes closures but not contacts" in capsys.readouterr().err
    assert main(["export", str(FINGER), "--c", str(tmp_path / "b"), "--at", "nose"]) == 2
    assert "no such point or frame" in capsys.readouterr().err
    assert main(["export", str(FINGER), "--c", str(tmp_path / "c"), "--substeps", "0"]) == 2
    assert main(["export", str(FINGER)]) == 2  # --c is required
    (tmp_path / "file").write_text("")
    assert main(["export", str(FINGER), "--c", str(tmp_path / "file")]) == 2
    assert "cannot use --c" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "missing.yaml"), "--c", str(tmp_path)]) == 2


def test_the_export_step_tolerances_are_the_single_solves_the_docs_state():
    doc = (ROOT / "docs" / "export.md").read_text()
    assert (LOOSE_STEP_TOL, STEP_TOL) == (5e-2, 1e-8)
    assert "below 0.05 rad (the last one:\n  1e-8)" in doc
