"""A sweep's case costs one exact Hessian, not two: where the formulation takes chord steps
(a spatial flexure's exact Hessian through its Magnus steps, ``problem.chord``), each case
of a batch sweep hands the factor of its verdict's Hessian (``problem.verdict_factor``:
the definiteness test's factor of :math:`D^{-1/2} K D^{-1/2} - \\epsilon I` turned into one
of :math:`K - \\epsilon D`) to the next case, which starts with chord steps on it
(``newton_path(carried=True)``) and takes Newton's step only where a chord is refused by the
path's rules. Its claims: the factor is a factor of the stiffness; the Hessians counted;
the answers those without the reuse to round-off, each passing the same verdict; a poor
factor (a large load jump) handing over to Newton; a failed case handing nothing on; and
the planar sweep's kernel untouched."""

import casadi as ca
import numpy as np
import pytest

import sc_casadi
import sc_casadi.solve.batch as batch
from sc_casadi import BatchSolver, Force, SpatialForce, solve_equilibrium
from sc_casadi.reference.studies import cantilever, spatial_cantilever
from sc_casadi.solve.compile import find_compiler
from sc_casadi.solve.counting import CountedFunction, counting_kernels
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.newton import with_common_subexpressions
from sc_casadi.solve.verify import EIGEN_TOL, GRADIENT_TOL

needs_c_compiler = pytest.mark.skipif(find_compiler() is None,
                                      reason="no C compiler ($CC, cc, gcc or clang)")
FORCE = (0.0, 1.0, 0.5)  # benchmarks/spatial.py's sweep: to F = (0, 1, 0.5) EI/L^2


@pytest.fixture(scope="module")
def spatial():
    chain = spatial_cantilever()
    loads = [SpatialForce("tip", FORCE)]
    return chain, loads, problem_for(chain, loads, hessian=True)


def _sweeps(chain, loads, factors, predictor, reuse, monkeypatch):
    """A VM sweep with the factor reuse on or off (kernels built afresh for it)."""
    monkeypatch.setattr(batch, "REUSE_FACTOR", reuse)
    return BatchSolver(chain, loads, compile=False, predictor=predictor).sweep(factors)


def _counted_sweep(chain, loads, factors, predictor, reuse, monkeypatch):
    """``(result, calls by function name)``: a VM sweep whose increment, verdict and chord
    are each counted (:func:`~sc_casadi.solve.counting.counting_kernels`) in its mapaccum."""
    with counting_kernels(batch) as tally:
        result = _sweeps(chain, loads, factors, predictor, reuse, monkeypatch)
    names = ("sc_newton_step", "sc_verdict", "sc_verdict_factor", "sc_chord_step")
    return result, {name: tally.calls(name) for name in names}


def _hessians(calls):
    """Exact Hessians: Newton steps and verdicts (each evaluates one)."""
    return calls["sc_newton_step"] + calls["sc_verdict"] + calls["sc_verdict_factor"]


def test_the_verdicts_factor_is_a_cholesky_factor_of_the_stiffness_less_eigen_tol_d(spatial):
    chain, loads, problem = spatial
    p, scale = chain.parameters(), chain.stiffness_scale()
    rng = np.random.default_rng(7)
    for _ in range(3):
        lv = np.array(FORCE) * rng.uniform(0.2, 1.5)
        q = solve_equilibrium(chain, [SpatialForce("tip", tuple(lv))]).q_vector
        rel, pivot, r = problem.verdict_factor(q, p, lv, scale)
        r = np.array(r)
        assert np.array_equal(np.triu(r), r) and np.all(np.diag(r) > 0)
        k = np.array(problem.hessian(q, p, lv))
        d = np.array(problem.weights(q, p, lv, scale)[1]).ravel()
        assert np.abs(r.T @ r - (k - EIGEN_TOL * np.diag(d))).max() < 1e-12 * np.abs(k).max()
        # the verdict's numbers themselves are answer_verdict's, bit for bit
        want = problem.answer_verdict(q, p, lv, scale)
        assert float(rel) == float(want[0]) and float(pivot) == float(want[1])
    assert problem_for(cantilever(n=4), [Force("tip", (0.0, 1.0))]).verdict_factor is None


@pytest.mark.parametrize("predictor", [True, False], ids=["secant", "last-answer"])
def test_a_spatial_sweep_takes_at_most_one_exact_hessian_a_case_after_its_first(
        spatial, predictor, monkeypatch):
    chain, loads, _ = spatial
    cases = 64  # a power of two: the mapped call has no padding columns
    factors = np.linspace(0.0, 1.0, cases)
    old, before = _counted_sweep(chain, loads, factors, predictor, False, monkeypatch)
    new, after = _counted_sweep(chain, loads, factors, predictor, True, monkeypatch)
    assert old.converged.all() and new.converged.all() and not new.fallback.any()
    # before: a Newton step and the verdict's Hessian in every case
    assert _hessians(before) >= 2 * cases
    # after: each case's verdict, and Newton's step in the first case alone (the first
    # case's Newton step and verdict, then one Hessian a case)
    assert after["sc_verdict_factor"] == cases
    assert _hessians(after) <= cases + 1
    assert np.abs(new.q - old.q).max() < 1e-13


@pytest.mark.parametrize("predictor", [True, False], ids=["secant", "last-answer"])
def test_its_answers_equal_a_sweep_without_the_reuse_to_round_off_each_verified(
        spatial, predictor, monkeypatch):
    chain, loads, problem = spatial
    factors = np.linspace(0.0, 1.0, 50)
    off = _sweeps(chain, loads, factors, predictor, False, monkeypatch)
    on = _sweeps(chain, loads, factors, predictor, True, monkeypatch)
    assert np.abs(on.q - off.q).max() < 1e-13
    assert on.converged.all() and on.stable.all() and not on.fallback.any()
    assert (on.relative_gradient_norm <= GRADIENT_TOL).all()
    p, scale = chain.parameters(), chain.stiffness_scale()
    for q, lv, rel, pivot in zip(on.q, on.values, on.relative_gradient_norm, on.min_pivot):
        want = [float(x) for x in problem.answer_verdict(q, p, lv, scale)]
        assert rel == pytest.approx(want[0], rel=1e-6, abs=1e-15)
        assert pivot == pytest.approx(want[1], rel=1e-12)


def test_a_sweep_across_a_large_load_jump_falls_back_to_newton_and_reaches_the_single_solve(
        spatial, monkeypatch):
    # From 0.04 to 0.6 of the load the coordinates move by up to 0.27: the first chord on
    # the factor at 0.04 is 0.28, and the chords on that factor do not settle, so Newton's
    # steps follow there (4 of them at CHORD_START = 0.3, 5 at 0.05, where the first chord
    # is refused); the cases after it take chords on the jump's own verdict again.
    chain, loads, _ = spatial
    factors = np.array([0.0, 0.02, 0.04, 0.6, 0.62, 0.64])
    smooth, calls_smooth = _counted_sweep(chain, loads, np.array([0.0, 0.02, 0.04, 0.06, 0.08,
                                                                  0.10]), False, True,
                                          monkeypatch)
    jump, calls = _counted_sweep(chain, loads, factors, False, True, monkeypatch)
    assert calls_smooth["sc_newton_step"] == 1  # the first case's alone
    assert calls["sc_newton_step"] >= 3  # and the jump's: Newton steps after a refused chord
    assert jump.converged.all() and jump.stable.all() and not jump.fallback.any()
    for lam, q in zip(factors, jump.q):
        single = solve_equilibrium(chain, [SpatialForce("tip", tuple(lam * np.array(FORCE)))])
        assert np.abs(q - single.q_vector).max() < 1e-12


def test_a_case_that_fails_hands_no_factor_on_and_the_next_takes_newtons_step_first(
        spatial, monkeypatch):
    chain, loads, problem = spatial
    nx, p, scale = problem.nq, chain.parameters(), chain.stiffness_scale()
    order = []  # the functions' calls, in order

    class Logged(CountedFunction):
        def eval(self, args):
            order.append(self.f.name())
            return super().eval(args)

    def counting(f):
        f = with_common_subexpressions(f)
        counter = Logged(f)
        ins = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        kept.append(counter)
        return ca.Function(f.name(), ins, counter.call(ins), f.name_in(), f.name_out())

    kept = []
    monkeypatch.setattr(batch, "with_common_subexpressions", counting)
    case = batch._predicted(batch._kernel(problem, 1, 8, carry=True), nx, secant=False,
                            carry=True)
    width = case.nnz_in(0)
    lv1 = 0.3 * np.array(FORCE)
    start = np.concatenate([chain.rest(), np.zeros(width - nx)])
    good = np.array(case(start, p, lv1, lv1, 0.0, scale)[0]).ravel()
    assert good[nx] == 1.0  # passed: its factor handed on, the verdict's own
    want = np.array(problem.verdict_factor(good[:nx], p, lv1, scale)[2].nz).ravel()
    assert np.abs(good[nx + 1:] - want).max() < 1e-12 * np.abs(want).max()
    # A jump from 0.3 to 6 of the load in one increment turns the frames more than
    # MAX_STEP_MOTION: the kernel fails the case, which hands no factor on.
    lv6 = 6.0 * np.array(FORCE)
    state, ok = (np.array(x).ravel() for x in case(good, p, lv6, lv6, 0.0, scale)[:2])
    assert ok[0] == 0.0
    assert state[nx] == 0.0 and not state[nx + 1:].any()
    # The next case from it starts with Newton's step: no chord before it.
    lv = 0.32 * np.array(FORCE)
    x_start = state.copy()
    x_start[:nx] = good[:nx]
    order.clear()
    x, ok = case(x_start, p, lv, lv, 0.0, scale)[:2]
    assert float(ok) == 1.0 and order[0] == "sc_newton_step"
    # the same start with the factor carried: chords alone, then its verdict
    carried = x_start.copy()
    carried[nx:] = good[nx:]
    order.clear()
    y, ok = case(carried, p, lv, lv, 0.0, scale)[:2]
    assert float(ok) == 1.0 and "sc_newton_step" not in order
    assert order[0] == "sc_chord_step" and order[-1] == "sc_verdict_factor"
    assert np.abs(np.array(x - y)[:nx]).max() < 1e-13


@pytest.mark.parametrize("predictor", [None, True], ids=["default", "secant"])
def test_a_planar_sweeps_kernel_is_unchanged_by_the_factor_reuse(predictor, monkeypatch):
    chain, loads = cantilever(n=4), [Force("tip", (0.0, 1.0))]
    factors = np.linspace(0.0, 3.0, 40)
    off = _sweeps(chain, loads, factors, predictor, False, monkeypatch)
    on = _sweeps(chain, loads, factors, predictor, True, monkeypatch)
    assert np.array_equal(on.q, off.q) and np.array_equal(on.steps, off.steps)
    assert np.array_equal(on.relative_gradient_norm, off.relative_gradient_norm)
    kind = "secant" if predictor else "warm"
    monkeypatch.setattr(batch, "REUSE_FACTOR", True)
    f, _ = batch._base(chain, loads, kind, 0, 8, False, 64)
    nx = 2 * chain.nq if predictor else chain.nq  # the state: the answers alone
    assert f.nnz_in(0) == nx


@needs_c_compiler
@pytest.mark.parametrize("shared", [pytest.param(False, marks=pytest.mark.slow), True],
                         ids=["apart", "shared"])
def test_a_compiled_carrying_sweep_gives_the_virtual_machines_answers(shared, empty_cache,
                                                                      monkeypatch):
    # A chain small enough to compile at once whose Newton step still costs CHORD_MIN_RATIO
    # chords (n = 4, two Magnus steps: at n = 2 the Hessian by the chain rule through the
    # steps is too light beside a chord); ``shared``: its step and verdict with the factor as
    # calls of one merged function, as the n = 4 cantilever's compiled sweep is.
    from sc_casadi import SpatialChain, SpatialFlexure, SpatialPoint

    if shared:
        monkeypatch.setattr(batch, "COMPILE_MAX_INSTRUCTIONS", 1)
    sc_casadi.clear_caches()  # kernels of this sharing (the process cache's key has none)
    chain = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=4, steps=2)],
                         points={"tip": SpatialPoint("beam")})
    loads = [SpatialForce("tip", (0.0, 0.8, 0.3))]
    assert problem_for(chain, loads, hessian=True).chord is not None
    factors = np.linspace(0.0, 1.0, 17)
    compiled = BatchSolver(chain, loads, compile=True)
    fast = compiled.sweep(factors)
    vm = BatchSolver(chain, loads, compile=False).sweep(factors)
    off = _sweeps(chain, loads, factors, None, False, monkeypatch)
    assert compiled.backend == "compiled" and fast.converged.all() and fast.stable.all()
    assert np.abs(fast.q - vm.q).max() < 1e-12
    assert np.abs(fast.q - off.q).max() < 1e-12
