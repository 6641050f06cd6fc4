"""Issue 26: one compiled, stateless pair per formulation (the increment and the answer)
that every path is built from. The single solve, the batch path, IPOPT and the exported C
solve the same problems to the same answer with the same verdict; the verdict of a state
is one (one yardstick, one definiteness test); a cached problem keeps nothing of a call."""

import ctypes
import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from sc_casadi import (
    BatchSolver,
    Chain,
    Closure,
    Contact,
    Flexure,
    Force,
    HalfPlane,
    Link,
    Mechanism,
    Moment,
    Pin,
    Point,
    solve_equilibrium,
    tangent_stiffness,
)
from sc_casadi.errors import ModelError
from sc_casadi.model.loads import load_values, with_values
from sc_casadi.model.parameters import with_parameters
from sc_casadi.reference.studies import cantilever, constrained_column, parallel_stage
from sc_casadi.scenario.loading import load_scenario
from sc_casadi.solve.compile import find_compiler
from sc_casadi.solve.export import export_c, parameter_names
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.verify import EIGEN_TOL, GRADIENT_TOL, accepted, stability, verdict
from sc_casadi.validation.paper import finger, finger_loads

AGREE = 1e-10
ROOT = Path(__file__).resolve().parent.parent
COMPILER = find_compiler()
needs_c_compiler = pytest.mark.skipif(
    COMPILER is None, reason="no C compiler ($CC, cc, gcc or clang) to compile the export")


def sc3(EI=1.0, length=1.0):
    """SC-3 under a tip force and moment of fixed nondimensional size (F L^2 / EI = 2)."""
    chain = cantilever(n=3, length=length, EI=EI)
    return chain, [Force("tip", (0.5 * EI / length ** 2, 2.0 * EI / length ** 2)),
                   Moment("beam", 0.3 * EI / length)]


def free_pin():
    """A flexure, a free pin (no spring) and a link pulled at its end, off its axis."""
    chain = Chain([Flexure("f", length=1.0, EI=1.0), Pin("p"), Link("l", length=1.0)],
                  points={"tip": Point("l")})
    return chain, [Force("tip", (1.0, 0.3))]


def the_finger():
    return finger(), [*finger_loads(False), Force("pad", (0.2, -0.3))]


def palm():
    """The shipped palm with two fingers: a tree of chains under tip forces and gravity."""
    tree = load_scenario(ROOT / "scenarios" / "palm-two-fingers.yaml")
    return tree.chain, tree.loads


CHAINS = {"sc3": sc3, "finger": the_finger, "free pin": free_pin, "palm tree": palm}
# EI from 1e-6 to 1e6 and lengths from 1e-3 to 1e3: one structure, one compiled kernel.
SCALES = [(1e-6, 1e-3), (1e-6, 1e3), (1.0, 1.0), (1e6, 1e-3), (1e6, 1e3)]


class CFunction:
    """One exported C function of a shared library, called through ctypes."""

    def __init__(self, lib, name, function):
        self.f = getattr(lib, name)
        self.shapes = [function.size_out(i) for i in range(function.n_out())]
        self.n_in = function.n_in()

    def __call__(self, *inputs):
        inputs = [np.ascontiguousarray(x, dtype=float).ravel() for x in inputs]
        outputs = [np.zeros(r * c) for r, c in self.shapes]
        dp = ctypes.POINTER(ctypes.c_double)
        arg = (dp * 64)(*(x.ctypes.data_as(dp) for x in inputs))
        res = (dp * 64)(*(y.ctypes.data_as(dp) for y in outputs))
        iw = (ctypes.c_longlong * 4096)()
        w = (ctypes.c_double * 1_000_000)()
        assert self.f(arg, res, iw, w, 0) == 0
        return outputs


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """Each structure's equilibrium kernel, exported and compiled once (-O0: the same
    answers at any level)."""
    return exported_equilibria(CHAINS, tmp_path_factory)


def exported_equilibria(problems, tmp_path_factory):
    """Each of ``problems``' equilibrium kernels (``{name: make}``), exported and compiled
    (-O0: the same answers at any level), as ctypes calls."""
    if COMPILER is None:
        pytest.skip("no C compiler")
    out = {}
    for key, make in problems.items():
        chain, loads = make()
        folder = tmp_path_factory.mktemp(key.replace(" ", "_"))
        name = key.replace(" ", "_")
        export = export_c(chain, loads, folder, name)
        lib = folder / f"lib{name}.so"
        subprocess.run([*COMPILER, "-O0", "-std=c99", "-fPIC", "-shared",
                        str(folder / f"{name}.c"), "-o", str(lib), "-lm"], check=True)
        out[key] = CFunction(ctypes.CDLL(str(lib)), f"{name}_equilibrium",
                             export.functions[0])
    return out


def four_answers(chain, loads, c_equilibrium, compile="auto"):
    """``(single, batch, ipopt, c)``: each path's ``(verified and stable, q)`` (the batch
    path compiled where ``compile``, else in CasADi's VM: the same mapped function)."""
    single = solve_equilibrium(chain, loads)
    ipopt = solve_equilibrium(chain, loads, method="ipopt")
    values = load_values(loads)
    batch = BatchSolver(chain, loads, compile=compile).solve(values[None, :])
    q, _, _, _, ok, _ = c_equilibrium(chain.rest(), chain.parameters(), values,
                                      np.zeros_like(values), [1.0])
    return ((single.converged and single.stable, single.q_vector),
            (bool(batch.converged[0] and batch.stable[0] and not batch.fallback[0]),
             batch.q[0]),
            (ipopt.converged and ipopt.stable, ipopt.q_vector),
            (ok[0] == 1.0, q))


@needs_c_compiler
@pytest.mark.parametrize("key", list(CHAINS))
def test_single_batch_ipopt_and_exported_c_give_one_verdict_and_one_answer(key, exported):
    chain, loads = CHAINS[key]()
    # The tree's batch kernel in the VM: compiling it would cost the suite some 20 s.
    answers = four_answers(chain, loads, exported[key], False if key == "palm tree" else "auto")
    reference = answers[0][1]
    for ok, q in answers:
        assert ok
        assert np.max(np.abs(q - reference)) <= AGREE * max(1.0, np.max(np.abs(reference)))


def scaled(chain, loads, EI, length):
    """``chain`` and ``loads`` with every length times ``length`` and every bending
    stiffness times ``EI`` (pin springs times ``EI / length``), forces times ``EI /
    length^2`` and moments times ``EI / length``: the same nondimensional problem, so the
    same coordinates (curvature coefficients and angles) answer it. Through the parameter
    vector (export's names), the numbers every compiled path takes as inputs."""
    factor = {"length": length, "x": length, "y": length, "at_x": length, "at_y": length,
              "com_x": length, "com_y": length, "EI": EI, "angle": 1.0, "angle_rad": 1.0,
              "rest_angle_rad": 1.0, "mass": 1.0, "mass_per_length": 1.0}
    pins = {e.name for e in chain.joints if e.kind == "pin"}
    p = chain.parameters().copy()
    for i, name in enumerate(parameter_names(chain)):
        owner, field = name.rsplit(".", 1)
        if field == "stiffness":
            assert owner in pins, name  # a spring's would be EI / length^3
            p[i] *= EI / length
        else:
            p[i] *= factor[field]
    per_load = {"force": EI / length ** 2, "tendon": EI / length ** 2, "moment": EI / length}
    values = np.concatenate([per_load[load.kind] * load.values() for load in loads])
    return with_parameters(chain, p), with_values(loads, values)


def stage():
    return parallel_stage(n=6), [Force("stage_mid", (0.5, -1.0))]


# The claim's problems: SC-3, the finger (tendon and pad force), a welded stage (the KKT
# formulation) and a free pin, each at the extremes of EI and length.
CLAIMED = {"sc3": sc3, "finger": the_finger, "welded stage": stage, "free pin": free_pin}


@needs_c_compiler
@pytest.mark.parametrize("EI, length", SCALES)
@pytest.mark.parametrize("key", list(CLAIMED))
def test_four_paths_one_verdict_one_answer_for_ei_1e_minus_6_to_1e6_lengths_1e_minus_3_to_1e3(
        key, EI, length, exported, exported_closed):
    # One structure, one compiled kernel and one exported C function: the scale is in the
    # numbers (parameters and load values), which every path takes as inputs.
    chain, loads = scaled(*CLAIMED[key](), EI, length)
    unit = solve_equilibrium(*CLAIMED[key]())
    equilibrium = exported_closed[key][0] if key in CLOSED else exported[key]
    single = solve_equilibrium(chain, loads)
    ipopt = solve_equilibrium(chain, loads, method="ipopt")
    values = load_values(loads)
    batch = BatchSolver(chain, loads).solve(values[None, :])
    c = equilibrium(chain.rest(), chain.parameters(), values, np.zeros_like(values), [1.0])
    assert single.solver.method == "newton" and ipopt.solver.method == "ipopt"
    answers = {"single": (single.converged and single.stable, single.q_vector),
               "batch": (bool(batch.converged[0] and batch.stable[0]
                              and not batch.fallback[0]), batch.q[0]),
               "ipopt": (ipopt.converged and ipopt.stable, ipopt.q_vector),
               "c": (c[4][0] == 1.0, c[0])}
    reference = unit.q_vector
    for path, (ok, q) in answers.items():
        assert ok, path  # verified and stable by every path
        error = np.max(np.abs(q - reference)) / max(1.0, np.max(np.abs(reference)))
        assert error <= AGREE, (path, error)


def pinned_loop():
    """A flexure, a free pin and a link whose end is pinned to the ground off the line of
    the straight strip: the loop is open at rest and is closed (assembled) before loading."""
    chain = Chain([Flexure("f", length=1.0, EI=1.0, n=3), Pin("p"), Link("l", length=0.5)],
                  points={"tip": Point("l"), "mid": Point("f")})
    mech = Mechanism({"c": chain}, points={"anchor": Point("base", (1.0, 0.5))},
                     constraints={"hold": Closure("tip", "anchor", kind="pin")})
    return mech, [Force("mid", (0.3, 0.3)), Moment("f", 0.2)]


# Mechanisms with closures: the KKT formulation's one increment and answer. (The stage at
# its shipped n = 6: its step and checks call the Lagrangian's terms, generated once, some
# 29k instructions within the export's MAX_EXPORT_INSTRUCTIONS, where two copies were 43k.)
CLOSED = {"welded stage": stage,
          "pinned loop": pinned_loop}
# Where each closed mechanism's exported stiffness is taken.
AT = {"welded stage": "stage_mid", "pinned loop": "mid"}


@pytest.fixture(scope="module")
def exported_closed(tmp_path_factory):
    """Each closed mechanism's equilibrium and stiffness, exported and compiled once
    (-O0)."""
    if COMPILER is None:
        pytest.skip("no C compiler")
    out = {}
    for key, make in CLOSED.items():
        chain, loads = make()
        folder = tmp_path_factory.mktemp(key.replace(" ", "_"))
        name = key.replace(" ", "_")
        export = export_c(chain, loads, folder, name, at=AT[key])
        lib = folder / f"lib{name}.so"
        subprocess.run([*COMPILER, "-O0", "-std=c99", "-fPIC", "-shared",
                        str(folder / f"{name}.c"), "-o", str(lib), "-lm"], check=True)
        dll = ctypes.CDLL(str(lib))
        out[key] = (CFunction(dll, f"{name}_equilibrium", export.functions[0]),
                    CFunction(dll, f"{name}_stiffness", export.functions[2]))
    return out


@needs_c_compiler
@pytest.mark.parametrize("key", list(CLOSED))
def test_single_batch_ipopt_and_exported_c_agree_on_mechanisms_with_closures(
        key, exported_closed):
    # The KKT step and the closures' compiled verdict: one answer, one verdict, one set of
    # constraint forces by every path (the batch path in CasADi's VM: the same mapped
    # function its compiled form is generated from).
    chain, loads = CLOSED[key]()
    problem = problem_for(chain, loads, hessian=True)
    p, values = chain.parameters(), load_values(loads)
    start = problem.assemble(chain.rest(), p)  # the loop closed, as a solve from rest does
    single = solve_equilibrium(chain, loads)
    ipopt = solve_equilibrium(chain, loads, method="ipopt")
    assert single.solver.method == "newton" and ipopt.solver.method == "ipopt"
    batch = BatchSolver(chain, loads, compile=False)
    cold = batch.solve(values[None, :])
    sweep = batch.sweep([0.5, 1.0])
    equilibrium, stiffness = exported_closed[key]
    q, rel, pivot, _, ok, _, nu = equilibrium(start, p, values, np.zeros_like(values), [1.0])
    reference = single.q_vector
    for good, answer in ((single.converged and single.stable, single.q_vector),
                         (ipopt.converged and ipopt.stable, ipopt.q_vector),
                         (cold.converged[0] and cold.stable[0] and not cold.fallback[0],
                          cold.q[0]),
                         (sweep.converged[1] and not sweep.fallback.any(), sweep.q[1]),
                         (ok[0] == 1.0, q)):
        assert good
        assert np.max(np.abs(answer - reference)) <= AGREE
    # The C's multipliers are the single solve's constraint forces.
    forces = np.concatenate([r["multipliers"] for r in single.reactions.values()])
    assert np.max(np.abs(nu - forces)) <= AGREE * max(1.0, np.max(np.abs(forces)))
    # Its verdict numbers are the single solve's checks of the C's answer.
    check = problem.verify(q, p, values, chain.stiffness_scale(), eigenvalues=False)
    assert rel[0] == pytest.approx(check.relative, rel=1e-6, abs=1e-15)
    assert pivot[0] > EIGEN_TOL and check.margin > EIGEN_TOL
    # The C's Cartesian compliance (from the KKT matrix) is tangent_stiffness's (Z^T H Z).
    c, _ = stiffness(q, p, values, nu)
    ref = tangent_stiffness(single, at=AT[key]).cartesian_compliance
    assert np.max(np.abs(c.reshape(3, 3).T - ref)) <= 1e-9 * np.max(np.abs(ref))


def test_the_batch_path_solves_a_compliant_four_bar_as_the_single_solve():
    # Four living hinges welded into a loop (the shipped four-bar): cases from rest and a
    # sweep through the KKT step's map, against single solves.
    four_bar = load_scenario(ROOT / "scenarios" / "compliant-four-bar.yaml")
    chain, loads = four_bar.chain, four_bar.loads
    factors = np.array([0.0, 2.5, 5.0, 10.0])
    batch = BatchSolver(chain, loads, compile=False)
    cold = batch.solve(factors[:, None] * load_values(loads)[None, :])
    sweep = batch.sweep(factors)
    assert not cold.fallback.any() and not sweep.fallback.any()
    for i, factor in enumerate(factors):
        single = solve_equilibrium(chain, loads, load_factor=factor)
        assert single.converged and single.stable and cold.converged[i] and cold.stable[i]
        assert np.max(np.abs(cold.q[i] - single.q_vector)) <= AGREE
        assert np.max(np.abs(sweep.q[i] - single.q_vector)) <= AGREE


def test_contacts_alone_are_refused_by_the_batch_path_and_the_export_saying_why():
    # A contact is an inequality: which contacts touch is IPOPT's to decide, so there is no
    # compiled Newton step to map or to generate.
    chain = Chain([Flexure("f", length=1.0, EI=1.0)], points={"tip": Point("f")})
    mech = Mechanism({"c": chain},
                     constraints={"floor": Contact("tip", HalfPlane((0.0, -0.1), (0.0, 1.0)))})
    loads = [Force("tip", (0.0, -1.0))]
    with pytest.raises(ModelError, match="inequality"):
        BatchSolver(mech, loads)
    with pytest.raises(ModelError, match="inequality"):
        export_c(mech, loads, "/nonexistent", "floor")


def compare_perturbed_verdicts(chain, loads, sizes, same_relative):
    """On states ``size`` off the single solve's answer (three random ones per size) the
    compiled verdict (``answer_verdict`` through :func:`accepted`) is ``verify.verdict``'s,
    its relative gradient ``same_relative(compiled, verify's)``; both verdicts are seen."""
    res = solve_equilibrium(chain, loads)
    problem = problem_for(chain, loads, hessian=True)
    p, lv, scale = chain.parameters(), load_values(loads), chain.stiffness_scale()
    rng = np.random.default_rng(26)
    seen = set()
    for size in sizes:
        for _ in range(3):
            q = res.q_vector + size * rng.standard_normal(chain.nq)
            check = problem.verify(q, p, lv, scale, eigenvalues=False)
            single = verdict(check, None, q)
            rel, pivot = (float(x) for x in problem.answer_verdict(q, p, lv, scale))
            compiled = bool(accepted(1.0, rel, pivot))
            # One rule: a neutral state too gets the single solve's verdict.
            assert compiled == (single.converged and single.stable), (size, rel, pivot)
            assert same_relative(rel, check.relative), (rel, check.relative)
            seen.add(compiled)
    assert seen == {True, False}


@pytest.mark.parametrize("key", list(CLOSED))
def test_the_closures_compiled_verdict_is_the_single_solves_on_perturbed_states(key):
    # On states near and off the equilibrium the closures' compiled verdict (what the batch
    # path and the C decide: KKT residual, violation, reduced-Hessian Cholesky) is
    # verify.verdict's, and its KKT residual is verify's to rounding (normal equations in
    # the compiled form, numpy's least squares in verify).
    compare_perturbed_verdicts(*CLOSED[key](), (0.0, 1e-12, 1e-10, 1e-9, 1e-7, 1e-5, 1e-3, 0.3),
                               lambda a, b: a == pytest.approx(b, rel=1e-6, abs=1e-15))


@pytest.mark.parametrize("kind", ["slider", "angle"])
def test_the_closures_compiled_verdict_finds_the_straight_column_unstable_past_buckling(kind):
    # A clamped column whose tip rides a roller (clamped-pinned, P_cr = 20.19 EI/L^2) or is
    # held at zero angle (clamped-guided, P_cr = pi^2 EI/L^2), straight under an axial
    # force: an equilibrium at any load, stable below the critical load and a saddle above.
    # The compiled reduced-Hessian Cholesky decides as verify's projected eigenvalues,
    # on both sides and close to the critical load.
    chain = constrained_column(kind, n=6)
    critical = {"slider": 20.19, "angle": np.pi ** 2}[kind]
    p, scale, q = chain.parameters(), chain.stiffness_scale(), chain.rest()
    for fraction in (0.5, 0.97, 1.03, 2.0):
        loads = [Force("tip", (-fraction * critical, 0.0))]
        problem = problem_for(chain, loads, hessian=True)
        lv = load_values(loads)
        check = problem.verify(q, p, lv, scale, eigenvalues=False)
        single = verdict(check, None, q)
        rel, pivot = (float(x) for x in problem.answer_verdict(q, p, lv, scale))
        assert single.converged and single.stable == (fraction < 1.0)
        assert bool(accepted(1.0, rel, pivot)) == single.stable


@pytest.mark.parametrize("key", list(CHAINS))
def test_the_compiled_verdict_is_the_single_solves_on_perturbed_states(key):
    # One yardstick and one definiteness test: on states near and off the equilibrium the
    # compiled verdict (what the batch path and the C decide) is verify.verdict's, and its
    # relative gradient the same number.
    compare_perturbed_verdicts(*CHAINS[key](), (0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 0.3, 3.0),
                               lambda a, b: a == b)


def test_a_cached_problem_keeps_nothing_of_a_call():
    # The one cache hands a problem to every caller: after solves by several callers its
    # attributes are the objects they were after the first (compiled functions built on
    # first use aside), so no call's answer, checks or multipliers can reach another.
    stage = parallel_stage(n=6)
    for chain, case in ((cantilever(n=3), [Force("tip", (0.0, 1.0))]),
                        (stage, [Force("stage_mid", (0.5, -1.0))])):
        first = solve_equilibrium(chain, case)
        solve_equilibrium(chain, case, method="ipopt")
        stiffness = tangent_stiffness(first).cartesian_stiffness
        problem = problem_for(chain, case)

        def attributes(problem):
            return {k: (v, repr(v) if isinstance(v, (dict, list, tuple, np.ndarray)) else None)
                    for k, v in vars(problem).items()}

        before = attributes(problem)
        for factor in (0.3, 0.7, 1.1):
            other = [dataclasses.replace(load, value=tuple(factor * np.asarray(load.value)))
                     for load in case]
            tangent_stiffness(solve_equilibrium(chain, other))
            solve_equilibrium(chain, other, method="ipopt")
        after = attributes(problem)
        assert after.keys() == before.keys()
        for k, (v, text) in before.items():
            assert after[k][0] is v and after[k][1] == text, k
        # ...and the first answer's stiffness and reactions are still its own.
        assert np.array_equal(tangent_stiffness(first).cartesian_stiffness, stiffness)
        assert solve_equilibrium(chain, case).reactions == first.reactions


@pytest.mark.parametrize("compile", [False, "auto"])
def test_a_batch_longer_than_one_chunk_gives_the_single_solves_answers(compile):
    # 5000 cases: three mapped calls of 2048 (and a sweep chaining each onto the last).
    chain, loads = sc3()
    batch = BatchSolver(chain, loads, compile=compile)
    factors = np.linspace(0.0, 1.0, 5000)
    sweep = batch.sweep(factors)
    cold = batch.solve(factors[:, None] * load_values(loads)[None, :])
    assert sweep.converged.all() and cold.converged.all() and not cold.fallback.any()
    for i in (0, 2047, 2048, 4095, 4999):
        ref = solve_equilibrium(chain, loads, load_factor=factors[i]).q_vector
        assert np.max(np.abs(sweep.q[i] - ref)) <= AGREE
        assert np.max(np.abs(cold.q[i] - ref)) <= AGREE


@needs_c_compiler
def test_the_exported_c_measures_the_gradient_against_the_single_solves_yardstick(tmp_path):
    # A free pin beside a stiff flexure under a small load: the pin's yardstick is the load
    # it carries (1e-3), not the chain's stiffness scale (1e3). One Newton step from a
    # perturbed start leaves a gradient the C must report as the single solve's
    # verification measures it at the C's own answer (the export once took the stiffness
    # scale there: a million times smaller, and "ok").
    chain = Chain([Flexure("f", length=1.0, EI=1e3), Pin("p"), Link("l", length=1.0)],
                  points={"tip": Point("l")})
    loads = [Force("tip", (1e-3, 3e-4))]
    export = export_c(chain, loads, tmp_path, "pin", substeps=1, iterations=1)
    lib = tmp_path / "libpin.so"
    subprocess.run([*COMPILER, "-O0", "-std=c99", "-fPIC", "-shared", str(tmp_path / "pin.c"),
                    "-o", str(lib), "-lm"], check=True)
    equilibrium = CFunction(ctypes.CDLL(str(lib)), "pin_equilibrium", export.functions[0])
    res = solve_equilibrium(chain, loads)
    p, lv, scale = chain.parameters(), load_values(loads), chain.stiffness_scale()
    problem = problem_for(chain, loads, hessian=True)
    start = res.q_vector.copy()
    start[chain.slices()["p"]] += 0.3  # the pin off balance by 0.3 rad, the rest balanced
    q, rel, _, _, ok, _ = equilibrium(start, p, lv, lv, [0.0])
    # At the flexure's stiffness (1e3) the pin's gradient left would be some 1e-8: "ok".
    check = problem.verify(q, p, lv, scale, eigenvalues=False)
    assert check.relative > 1e-7 and ok[0] == 0.0  # one step is not enough: both say so
    assert rel[0] == pytest.approx(check.relative, rel=1e-6)


def unreached_pin():
    """A free mechanism direction no load reaches: a free pin (no spring) carrying an
    unloaded link at the tip of a flexure pulled at its own tip. The pin's stiffness and
    load measure are zero, so ``D^-1/2 K D^-1/2`` has an exact zero eigenvalue."""
    chain = Chain([Flexure("f", length=1.0, EI=1.0), Pin("free"), Link("tail", length=0.3)],
                  points={"t": Point("f")})
    return chain, [Force("t", (0.2, 0.5))]


def critical_column():
    """A straight cantilever column (n = 3) under the axial tip force at the model's own
    first critical load: the straight state is an equilibrium whose scaled Hessian is
    singular to rounding, the bifurcation point itself. The load is the smallest root of
    ``det(K_el + P K_load) = 0`` at rest (scipy's generalized eigenvalues), and must be
    Euler's ``pi^2 EI / (4 L^2)`` to the model's truncation (independent check)."""
    chain = cantilever(n=3)
    unit = [Force("tip", (-1.0, 0.0))]
    problem = problem_for(chain, unit, hessian=True)
    _, k_el, k_load = (np.array(m, dtype=float) for m in
                       problem.stiffness(chain.rest(), chain.parameters(), load_values(unit)))
    roots = scipy.linalg.eigh(k_el, -k_load, eigvals_only=True)
    critical = float(np.min(roots[roots > 0]))
    assert critical == pytest.approx(np.pi ** 2 / 4, rel=1e-3)
    return chain, [Force("tip", (-critical, 0.0))]


NEUTRAL = {"unreached pin": unreached_pin, "critical column": critical_column}


@pytest.fixture(scope="module")
def exported_neutral(tmp_path_factory):
    """Each neutral problem's equilibrium, exported and compiled once (-O0)."""
    return exported_equilibria(NEUTRAL, tmp_path_factory)


NEUTRAL_EVENT = "neutrally stable"


@needs_c_compiler
@pytest.mark.parametrize("EI, length", SCALES)
@pytest.mark.parametrize("key", list(NEUTRAL))
def test_a_neutral_point_gets_one_verdict_stable_and_neutral_from_single_batch_ipopt_and_c(
        key, EI, length, exported_neutral):
    # The one rule (verify.stability): stable above -EIGEN_TOL, neutral within EIGEN_TOL of
    # zero. A free direction no load reaches and a point exactly at a bifurcation are
    # stable and neutral by every path, none handing the case to another, at EI from 1e-6
    # to 1e6 and lengths from 1e-3 to 1e3 (one compiled kernel: the scale is in the
    # numbers): the single solve by Newton (its shifted step factors a singular K) with
    # the "neutrally stable" event, IPOPT likewise, the batch path on its compiled kernel
    # (no fallback) flagged neutral, and the exported C's ok = 1 with its margin within
    # EIGEN_TOL of zero.
    chain, loads = scaled(*NEUTRAL[key](), EI, length)
    values = load_values(loads)
    single = solve_equilibrium(chain, loads)
    ipopt = solve_equilibrium(chain, loads, method="ipopt")
    batch = BatchSolver(chain, loads, compile=False).solve(values[None, :])
    q, rel, pivot, _, ok, _ = exported_neutral[key](chain.rest(), chain.parameters(), values,
                                                    np.zeros_like(values), [1.0])
    assert single.solver.method == "newton" and ipopt.solver.method == "ipopt"
    for result in (single, ipopt):
        assert (result.converged, result.stable, result.status) == (True, True, "ok")
        assert any(NEUTRAL_EVENT in e for e in result.events), result.events
    assert batch.status.tolist() == ["ok"] and not batch.fallback[0]
    assert bool(batch.neutral[0]) and abs(batch.min_pivot[0]) <= EIGEN_TOL
    assert ok[0] == 1.0 and rel[0] <= GRADIENT_TOL and abs(pivot[0]) <= EIGEN_TOL
    # The single solve's own margin is in the same band, and the answers agree.
    check = problem_for(chain, loads, hessian=True).verify(
        single.q_vector, chain.parameters(), values, chain.stiffness_scale())
    assert check.neutral and abs(check.margin) <= EIGEN_TOL
    reference = solve_equilibrium(*NEUTRAL[key]()).q_vector  # the unit-scale answer
    for answer in (single.q_vector, ipopt.q_vector, batch.q[0], q):
        assert np.max(np.abs(answer - reference)) <= AGREE * max(1.0, np.max(np.abs(reference)))


def test_the_one_rule_separates_the_column_just_below_at_and_just_above_its_critical_load():
    # The bands around the bifurcation of critical_column: at 1 - 1e-6 of the critical load
    # the straight column is stable and not neutral, at it neutral, at 1 + 1e-6 unstable,
    # by the single solve's checks and the compiled verdict (batch, C) alike.
    chain, loads = critical_column()
    critical = -loads[0].values()[0]
    p, scale, q = chain.parameters(), chain.stiffness_scale(), chain.rest()
    seen = []
    for fraction in (1 - 1e-6, 1.0, 1 + 1e-6):
        at = [Force("tip", (-fraction * critical, 0.0))]
        problem = problem_for(chain, at, hessian=True)
        lv = load_values(at)
        check = problem.verify(q, p, lv, scale, eigenvalues=False)
        rel, pivot = (float(x) for x in problem.answer_verdict(q, p, lv, scale))
        assert stability(pivot) == (check.stable, check.neutral)
        assert bool(accepted(1.0, rel, pivot)) == verdict(check, None, q).stable
        seen.append((check.stable, check.neutral))
    assert seen == [(True, False), (True, True), (False, False)]
