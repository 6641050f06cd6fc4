"""The compiled batch path gives the answers of the reference IPOPT path."""

import math
import os
import shutil

import numpy as np
import pytest

from sc_casadi import BatchSolver, Force, Moment, solve_equilibrium, sweep_equilibrium
from sc_casadi.model.loads import load_values, with_values
from sc_casadi.reference.studies import cantilever
from sc_casadi.validation.paper import finger, finger_loads

# The compiler sc_casadi.solve.batch.compile_function looks for.
C_COMPILER = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
needs_c_compiler = pytest.mark.skipif(
    C_COMPILER is None, reason="no C compiler ($CC, cc or gcc): the batch kernel stays in "
                               "CasADi's virtual machine")


@pytest.fixture(scope="module", autouse=True)
def private_cache(tmp_path_factory):
    """Compile into a fresh cache: the test exercises code generation and the compiler."""
    mp = pytest.MonkeyPatch()
    mp.setenv("SC_CASADI_CACHE", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def beam_batch():
    return BatchSolver(cantilever(n=3), [Force("tip", (0.0, 1.0)), Moment("beam", 0.0)])


@needs_c_compiler
def test_batch_kernel_is_compiled_where_a_c_compiler_exists(beam_batch):
    assert beam_batch.backend == "compiled"


def test_compiled_sweep_matches_the_ipopt_sweep(beam_batch):
    factors = np.linspace(0.0, 6.0, 301)
    fast = beam_batch.sweep(factors)
    assert fast.converged.all() and fast.stable.all() and not fast.fallback.any()
    ref = sweep_equilibrium(cantilever(n=3), beam_batch.loads, factors[::50])
    for i, case in zip(range(0, 301, 50), ref.cases):
        assert np.allclose(fast.q[i], case.q_vector, atol=1e-9)
    tip = fast.points("tip")
    assert tip[-1, 1] == pytest.approx(ref.cases[-1].points["tip"].y, abs=1e-9)


def test_random_load_cases_match_ipopt_including_cases_that_fall_back(beam_batch):
    rng = np.random.default_rng(7)
    values = np.column_stack([rng.uniform(-3, 3, 40), rng.uniform(-3, 3, 40),
                              rng.uniform(-1, 1, 40)])
    # Pure axial compressions past the buckling load: Newton from the straight state sits on
    # the saddle, so these must be caught by the stability check and go to IPOPT.
    values[:3] = [[-1.5 * math.pi**2 / 4, 0.0, 0.0], [-4.0, 0.0, 0.0], [-3.0, 0.0, 0.0]]
    fast = beam_batch.solve(values)
    assert fast.fallback[:3].all()
    assert fast.converged.all() and fast.stable.all()
    for i in range(values.shape[0]):
        ref = solve_equilibrium(cantilever(n=3), with_values(beam_batch.loads, values[i]))
        assert fast.converged[i] == ref.converged and fast.stable[i] == ref.stable
        assert np.allclose(fast.q[i], ref.q_vector, atol=1e-8), (i, values[i])
        assert fast.relative_gradient_norm[i] < 1e-7


@needs_c_compiler
def test_virtual_machine_and_compiled_code_agree(beam_batch):
    # The model and load kinds of beam_batch (load values are kernel inputs), so compile=True
    # finds its library in the cache instead of compiling the same C code again.
    loads = [Force("tip", (0.3, 1.0)), Moment("beam", 0.0)]
    vm = BatchSolver(cantilever(n=3), loads, compile=False)
    cc = BatchSolver(cantilever(n=3), loads, compile=True)
    assert vm.backend == "vm" and cc.backend == "compiled"
    f = np.linspace(0, 3, 50)
    assert np.allclose(vm.sweep(f).q, cc.sweep(f).q, atol=1e-12)


@pytest.mark.slow  # compiles the finger's kernel (4 s); random cases are checked by default
def test_batch_finger_sweep_matches_ipopt():
    chain, loads = finger(), finger_loads(pad_force=True)
    # A sweep runs only the warm-start kernel (its defaults kept); the smallest cold-start
    # kernel, which a sweep never calls, halves the C the compiler is given.
    batch = BatchSolver(chain, loads, substeps=1, iterations=1)
    fast = batch.sweep(np.linspace(0, 1, 41))
    assert fast.converged.all() and fast.stable.all()
    ref = solve_equilibrium(chain, loads)
    assert np.allclose(fast.q[-1], ref.q_vector, atol=1e-8)
    assert load_values(loads).size == 3
