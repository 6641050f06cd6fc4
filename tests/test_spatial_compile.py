"""Kernels too large to compile at once (a spatial flexure's exact Hessian through its Magnus
steps) are compiled with the compiler run apart: the solves go on in CasADi's virtual
machine and switch to the library once it is built, which the disk cache keeps for the next
kernel of the same function."""

import casadi as ca
import numpy as np
import pytest

import sc_casadi.solve.newton as newton
from sc_casadi.solve.compile import compile_later, find_compiler, library_path

needs_c_compiler = pytest.mark.skipif(find_compiler() is None,
                                      reason="no C compiler ($CC, cc, gcc or clang)")


def exponential_kernel():
    """A small SX function of nonlinear values (round-off differs between VM and C)."""
    x = ca.SX.sym("x", 3)
    return ca.Function("sc_test_large_kernel", [x], [ca.exp(x) * ca.sin(x[0] * x[1]) + x[2]])


@needs_c_compiler
def test_a_kernel_above_the_size_limit_switches_to_its_library_once_built_apart(
        empty_cache, monkeypatch):
    monkeypatch.setattr(newton, "COMPILE_MAX_INSTRUCTIONS", 1)  # every kernel is "large"
    f = exponential_kernel()
    kernel = newton.Kernel(f, compile_after=2)
    x = np.array([0.3, -1.2, 2.0])
    vm = np.array(f(x)).ravel()
    for _ in range(2):  # the second call starts the compile, and runs in the VM
        assert np.array_equal(kernel(x)[0], vm)
    assert kernel.wait(timeout=120) and kernel.compiled
    got = kernel(x)[0]
    assert np.allclose(got, vm, rtol=1e-14, atol=0.0)
    lib = library_path(f, newton.LARGE_KERNEL_FLAGS)
    assert lib.exists()


@needs_c_compiler
def test_a_library_the_disk_cache_holds_is_loaded_without_building_it_again(empty_cache):
    f = exponential_kernel()
    first = compile_later(f, newton.LARGE_KERNEL_FLAGS)
    assert first.wait(timeout=120) and first.load() is not None
    lib = library_path(f, newton.LARGE_KERNEL_FLAGS)
    stamp = lib.stat().st_mtime_ns
    again = compile_later(f, newton.LARGE_KERNEL_FLAGS)
    assert again.ready  # found in the cache: no thread, nothing built
    assert float(again.load()(np.array([0.3, -1.2, 2.0]))[2]) == pytest.approx(
        float(f(np.array([0.3, -1.2, 2.0]))[2]), rel=1e-14)
    assert lib.stat().st_mtime_ns == stamp


@needs_c_compiler
def test_a_library_edited_after_its_build_is_not_loaded(empty_cache):
    f = exponential_kernel()
    pending = compile_later(f, newton.LARGE_KERNEL_FLAGS)
    assert pending.wait(timeout=120)
    lib = library_path(f, newton.LARGE_KERNEL_FLAGS)
    lib.write_bytes(lib.read_bytes() + b"\0")  # its SHA-256 no longer matches its record
    assert pending.load() is None


def test_without_a_compiler_the_kernel_stays_in_the_virtual_machine(empty_cache,
                                                                    monkeypatch):
    import sc_casadi.solve.compile as compile_module

    monkeypatch.setattr(newton, "COMPILE_MAX_INSTRUCTIONS", 1)
    monkeypatch.setattr(compile_module, "find_compiler", lambda: None)
    f = exponential_kernel()
    kernel = newton.Kernel(f, compile_after=1)
    x = np.array([0.3, -1.2, 2.0])
    assert np.array_equal(kernel(x)[0], np.array(f(x)).ravel())
    assert not kernel.wait(timeout=5) and not kernel.compiled
    assert np.array_equal(kernel(x)[0], np.array(f(x)).ravel())


def test_a_compiler_run_apart_is_stopped_when_the_interpreter_exits(tmp_path):
    # A stand-in compiler that never finishes: the process that started it exits at once,
    # and must not leave it running (its library would never be recorded).
    import os
    import subprocess
    import sys
    import time

    pidfile = tmp_path / "compiler.pid"
    fake = tmp_path / "slowcc"
    fake.write_text("#!/bin/sh\n"
                    "if [ \"$1\" = \"--version\" ]; then echo 'slow cc 1'; exit 0; fi\n"
                    f"echo $$ > '{pidfile}'\n"
                    "exec sleep 120\n")
    fake.chmod(0o755)
    script = ("import time, casadi as ca\n"
              "from sc_casadi.solve.compile import compile_later\n"
              "x = ca.SX.sym('x')\n"
              "pending = compile_later(ca.Function('sc_test_slow', [x], [x * x]))\n"
              f"while not __import__('os').path.exists({str(pidfile)!r}): time.sleep(0.05)\n"
              "time.sleep(0.2)\n"
              "assert not pending.ready\n")
    env = {**os.environ, "CC": str(fake), "SC_CASADI_CACHE": str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    pid = int(pidfile.read_text())
    for _ in range(100):
        if not os.path.exists(f"/proc/{pid}") or "zombie" in _state(pid):
            break
        time.sleep(0.05)
    assert not os.path.exists(f"/proc/{pid}") or "zombie" in _state(pid)


def _state(pid):
    try:
        with open(f"/proc/{pid}/status") as handle:
            return next((line for line in handle if line.startswith("State:")), "").lower()
    except OSError:
        return "gone zombie"


def test_a_spatial_newton_kernel_is_compiled_apart_and_a_planar_one_at_once(monkeypatch):
    # The spatial n = 4 kernel (an exact Hessian through twelve Magnus steps) is above
    # COMPILE_MAX_INSTRUCTIONS: it goes to the compiler run apart, with LARGE_KERNEL_FLAGS;
    # the planar SC-4's is compiled at once, as before. (The compilers are stood in for.)
    from sc_casadi import Force, SpatialForce
    from sc_casadi.reference.studies import cantilever, spatial_cantilever
    from sc_casadi.solve.formulation import problem_for

    apart, at_once = [], []

    class Never:
        ready = False

        def wait(self, timeout=None):
            return False

    monkeypatch.setattr(newton, "compile_later",
                        lambda f, flags=None: apart.append((f.name(), flags)) or Never())
    monkeypatch.setattr(newton, "compile_function",
                        lambda f, flags=None: at_once.append(f.name()))
    spatial = spatial_cantilever()
    cases = ((spatial, [SpatialForce("tip", (0.0, 1.0, 0.0))]),
             (cantilever(n=4), [Force("tip", (0.0, 1.0))]))
    # kernels built as the solver builds them (its size rule), compiled on their first call
    monkeypatch.setattr(newton.Kernel.__init__, "__defaults__", (1, None))
    for chain, loads in cases:
        problem = problem_for(chain, loads)
        solver = newton.NewtonSolver(problem.increment, chain.nq, *problem.motion_functions())
        lv = np.asarray(loads[0].values(), dtype=float)
        q, _, ok, _, _ = solver.path(chain.rest(), chain.parameters(), lv * 0.0, lv)
        assert ok and not solver.kernel.compiled
    assert apart == [("sc_newton_path_8x10", newton.LARGE_KERNEL_FLAGS)]
    assert at_once == ["sc_newton_path_8x10"]


def test_a_spatial_sweep_from_the_secant_predictor_gives_the_same_answers_in_fewer_steps():
    # The spatial default: each case starts from the secant through the two answers before
    # it. Every case still ends on a Newton step below STEP_TOL and passes the same verdict,
    # so the answers are the plain sweep's to rounding, with about a step a case fewer.
    from sc_casadi import BatchSolver, SpatialForce
    from sc_casadi.reference.studies import spatial_cantilever

    chain, loads = spatial_cantilever(n=2), [SpatialForce("tip", (0.0, 1.0, 0.5))]
    factors = np.linspace(0.0, 1.0, 21)
    secant = BatchSolver(chain, loads, compile=False)
    plain = BatchSolver(chain, loads, compile=False, predictor=False)
    assert secant.predictor and not plain.predictor
    a, b = secant.sweep(factors), plain.sweep(factors)
    assert a.converged.all() and a.stable.all() and not a.fallback.any()
    assert np.abs(a.q - b.q).max() < 1e-12
    # no case takes more steps, and the sweep fewer (the first two cases have no secant)
    assert (a.steps <= b.steps).all() and a.steps.sum() <= b.steps.sum() - 5
    assert a.steps.min() >= 1 and a.relative_gradient_norm.max() < 1e-10


def test_a_secant_sweep_that_turns_back_jumps_and_repeats_a_factor_gives_the_plain_answers():
    # A reversal (ratio -1), a jump (ratio above PREDICTOR_MAX_RATIO: the plain start) and
    # a repeated factor (a zero step: no ratio after it) along one sweep.
    from sc_casadi import BatchSolver, SpatialForce
    from sc_casadi.reference.studies import spatial_cantilever

    chain, loads = spatial_cantilever(n=2), [SpatialForce("tip", (0.3, 1.0, -0.4))]
    factors = np.r_[np.linspace(0.0, 0.8, 5), 0.6, 0.4, 0.4, 1.2, 1.25, 1.3]
    a = BatchSolver(chain, loads, compile=False).sweep(factors)
    b = BatchSolver(chain, loads, compile=False, predictor=False).sweep(factors)
    assert a.converged.all() and a.stable.all() and not a.fallback.any()
    assert np.abs(a.q - b.q).max() < 1e-12


def test_a_planar_sweep_keeps_its_start_unless_the_predictor_is_asked_for():
    from sc_casadi import BatchSolver, Force
    from sc_casadi.reference.studies import cantilever

    loads, factors = [Force("tip", (0.0, 1.0))], np.linspace(0.0, 3.0, 16)
    default = BatchSolver(cantilever(n=3), loads, compile=False)
    asked = BatchSolver(cantilever(n=3), loads, compile=False, predictor=True)
    assert not default.predictor and asked.predictor
    a, b = asked.sweep(factors), default.sweep(factors)
    assert a.converged.all() and np.abs(a.q - b.q).max() < 1e-12
    assert a.steps.sum() < b.steps.sum()


def _small_spatial(steps=2, n=1):
    from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint

    chain = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=n, steps=steps)],
                         points={"tip": SpatialPoint("beam")})
    return chain, [SpatialForce("tip", (0.0, 0.8, 0.3))]


def test_a_large_compiled_sweep_kernel_holds_the_hessian_of_its_step_and_verdict_once(
        monkeypatch):
    # Above COMPILE_MAX_INSTRUCTIONS (here: every kernel) the increment and the verdict are
    # calls of one merged function holding the exact Hessian once: at most the step's
    # instructions and the verdict's own beside its Hessian; the same values bit for bit.
    import sc_casadi.solve.batch as batch
    from sc_casadi.solve.formulation import problem_for

    chain, loads = _small_spatial(n=4)  # n = 4: a chord pays, so the verdict has a factor
    problem = problem_for(chain, loads, hessian=True)
    assert problem.verdict_factor is not None
    hessian = problem.hessian.n_instructions()
    monkeypatch.setattr(batch, "COMPILE_MAX_INSTRUCTIONS", 1)
    p, lv = chain.parameters(), np.array([0.0, 0.8, 0.3])
    for carry, ver in ((False, problem.answer_verdict), (True, problem.verdict_factor)):
        inc = problem.increment
        step, verdict = batch._shared(problem, carry)
        merged = newton.code_instructions(step, verdict)
        assert merged <= inc.n_instructions() + ver.n_instructions() - hessian
        for x in np.random.default_rng(3).uniform(-0.6, 0.6, (4, chain.nq)):
            for got, want in zip(step(x, p, lv), inc(x, p, lv)):
                assert np.array_equal(np.array(got), np.array(want))
            for got, want in zip(verdict(x, p, lv, 2.0), ver(x, p, lv, 2.0)):
                assert np.array_equal(np.array(got), np.array(want))


@needs_c_compiler
def test_a_compiled_sweep_of_a_shared_step_and_verdict_gives_the_virtual_machines_answers(
        empty_cache, monkeypatch):
    import sc_casadi.solve.batch as batch
    from sc_casadi import BatchSolver

    monkeypatch.setattr(batch, "COMPILE_MAX_INSTRUCTIONS", 1)
    chain, loads = _small_spatial(steps=3)
    factors = np.linspace(0.0, 1.0, 9)
    compiled = BatchSolver(chain, loads, compile=True)
    fast, vm = compiled.sweep(factors), BatchSolver(chain, loads, compile=False).sweep(factors)
    assert compiled.backend == "compiled" and fast.converged.all() and fast.stable.all()
    assert np.abs(fast.q - vm.q).max() < 1e-12


def test_a_kernel_compiled_apart_gets_o2_up_to_its_size_bound_and_o1_above(monkeypatch):
    # -O2 runs the spatial n = 4 path kernel 6 to 10 % faster than -O1 for 2.5 times the
    # compile (solve.newton's LARGE_KERNEL_FLAGS); a kernel above
    # LARGE_KERNEL_MAX_INSTRUCTIONS keeps -O1, where gcc's -O2 would take too long.
    apart = []

    class Never:
        ready = False

        def wait(self, timeout=None):
            return False

    monkeypatch.setattr(newton, "COMPILE_MAX_INSTRUCTIONS", 1)  # every kernel goes apart
    monkeypatch.setattr(newton, "compile_later",
                        lambda f, flags=None: apart.append(flags) or Never())
    f = exponential_kernel()
    size = newton.code_instructions(f)
    x = np.array([0.3, -1.2, 2.0])
    for bound in (size, size - 1):
        monkeypatch.setattr(newton, "LARGE_KERNEL_MAX_INSTRUCTIONS", bound)
        newton.Kernel(f, compile_after=1)(x)
    assert apart == [newton.LARGE_KERNEL_FLAGS, newton.LARGER_KERNEL_FLAGS]
    assert newton.LARGE_KERNEL_FLAGS == ("-O2",) and newton.LARGER_KERNEL_FLAGS == ("-O1",)
