"""A heavy structure's compiled segmented sweep runs its segments ``LANES`` at a time in a
library with SIMD lanes (solve.lanes, solve.batch.SIMD_LANES): the lane library's outputs
are the scalar evaluation's bit for bit, the sweep's answers the sweep without lanes' bit
for bit; and it fails closed: C the rewrite does not know, another CasADi version, a CPU
without AVX2 or a first call that differs leave the scalar library running, the same
answers."""

import casadi as ca
import numpy as np
import pytest

from sc_casadi import BatchSolver, SpatialForce
from sc_casadi.cache import clear_caches
from sc_casadi.reference.studies import spatial_cantilever
from sc_casadi.solve import batch, lanes
from sc_casadi.solve.compile import cpu_supported, find_compiler

# The rewrite knows the C of one CasADi version; under another it refuses every function
# (fail closed: tested below by faking the version), so its own claims are that version's.
known_casadi = pytest.mark.skipif(
    ca.__version__ != lanes.CASADI_VERSION,
    reason=f"the lane rewrite is written for CasADi {lanes.CASADI_VERSION} (installed: "
           f"{ca.__version__}); with another it keeps the scalar library")
needs_lanes = pytest.mark.skipif(
    find_compiler() is None or not cpu_supported()
    or ca.__version__ != lanes.CASADI_VERSION,
    reason="a lane library needs a C compiler (gcc's vector extension), an x86-64-v3 "
           f"(AVX2) CPU and CasADi {lanes.CASADI_VERSION}")

LOADS = [SpatialForce("tip", (0.0, 1.0, 0.5))]
# enough cases that each of the SEGMENTS segments fills the compiled library's
# SEGMENT_CHUNK columns more than half (a shorter heavy sweep loops its one case instead)
CASES = 1600


def _segment_function():
    """The spatial cantilever's compiled sweep segment function (one segment's
    SEGMENT_CHUNK cases) and a solver of it."""
    chain = spatial_cantilever()
    solver = BatchSolver(chain, LOADS, compile=False)
    f = batch._function(chain, solver.loads, "secant_segments", 0, solver.warm_iterations,
                        True, batch.SEGMENT_CHUNK)
    return f, solver


def _segment_inputs(f, solver):
    """``f.map(LANES)``'s inputs: LANES segments of a sweep from none to the full load,
    each from rest (its first ratio 0, no secant history)."""
    n = lanes.LANES * batch.SEGMENT_CHUNK
    values = np.linspace(1.0 / n, 1.0, n)[:, None] * np.array([[0.0, 1.0, 0.5]])
    p, scale, _ = solver._case_numbers(None, n)
    q0 = solver._rest(p[:1], None, 1)[:, 0]
    start = solver._state("secant", np.concatenate([q0, np.zeros(solver.nx - q0.size)]))
    ratios = batch._ratios(values)
    ratios[:: batch.SEGMENT_CHUNK] = 0.0
    return [np.tile(start[:, None], (1, lanes.LANES)), p.T, values.T, values.T,
            ratios[None, :], np.asarray(scale)[None, :]]


@known_casadi
def test_the_spatial_sweep_segments_c_is_rewritten_its_branch_lane_by_lane():
    f, _ = _segment_function()
    cg = ca.CodeGenerator(f.name() + ".c", {"with_header": False, "casadi_real": "lane_t"})
    cg.add(f)
    code = cg.dump()
    assert code.count("switch (arg[0] ? casadi_to_int(*arg[0]) : 0)") == 1
    rewritten = lanes.lane_code(code, f.name())
    assert rewritten is not None
    assert "switch (arg[0] ? casadi_to_int" not in rewritten
    assert "every branch some lane takes runs on all lanes" in rewritten


@pytest.mark.slow  # a compile of some 30 s on a free core, more under load
@needs_lanes
def test_the_lane_library_gives_the_scalar_evaluations_outputs_bit_for_bit_on_a_spatial_sweep():
    f, solver = _segment_function()
    lane = lanes.lane_library(f)
    assert lane is not None
    args = _segment_inputs(f, solver)
    want = [np.asarray(r) for r in f.map(lanes.LANES)(*args)]
    got = [np.asarray(r) for r in lane(*args)]
    assert lanes.same_outputs(got, want)
    ok = want[1].ravel()
    assert ok.mean() > 0.9  # real Newton solves, not a trivially equal failure
    assert np.isfinite(want[0]).all()


def _sweep(lanes_on):
    """The sweep, and whether its lane kernel is trusted (None: it has none)."""
    solver = BatchSolver(spatial_cantilever(), LOADS, compile=True)
    if solver.backend != "compiled":
        pytest.skip("no working C compiler")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(batch, "SIMD_LANES", lanes_on)
        res = solver.sweep(np.linspace(0.0, 1.0, CASES))
        m = batch.HEAVY_SEGMENTS
        kernel, _ = solver._kernel(batch._SEGMENTED[solver._sweep_kind],
                                   -(-(CASES + m - 1) // m))
    return res, getattr(kernel, "trusted", None)


def _same_sweeps(a, b):
    assert np.array_equal(a.q, b.q)
    for name in ("converged", "stable", "fallback", "status", "steps"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.segments == b.segments


@pytest.mark.slow
@needs_lanes
def test_a_spatial_sweep_with_lanes_gives_the_sweep_without_lanes_answers_bit_for_bit():
    (scalar, none), (lane, trusted) = _sweep(False), _sweep(True)
    assert none is None and trusted is True  # the lanes built and passed their check
    assert len(lane.segments) == batch.HEAVY_SEGMENTS
    assert lane.converged.all()
    _same_sweeps(lane, scalar)
    again, trusted = _sweep(True)  # the trusted lanes alone
    assert trusted is True
    _same_sweeps(again, scalar)


@pytest.mark.slow
@needs_lanes
@pytest.mark.parametrize("refusal", ["unknown construct", "no avx2"])
def test_a_lane_library_that_cannot_be_trusted_leaves_the_scalar_sweep_with_its_answers(
        refusal, monkeypatch):
    clear_caches()
    scalar, _ = _sweep(False)
    if refusal == "no avx2":
        monkeypatch.setattr(lanes, "cpu_supported", lambda: False)
    else:
        original = lanes.lane_code

        def with_unknown(code, name):
            # a value comparison the rewrite does not know (an == of two values)
            i = code.index("static int casadi_f")
            j = code.index("  return 0;\n}", i)
            return original(code[:j] + "  if (w[0]==w[1]) return 0;\n" + code[j:], name)

        monkeypatch.setattr(lanes, "lane_code", with_unknown)
    clear_caches()
    got, trusted = _sweep(True)
    assert trusted is False  # no lane library: the scalar kernel ran
    _same_sweeps(got, scalar)
    clear_caches()


def _small_code(outputs, name="sc_small"):
    f = _small(outputs, name)
    cg = ca.CodeGenerator(name + ".c", {"with_header": False, "casadi_real": "lane_t"})
    cg.add(f)
    return cg.dump()


@known_casadi
def test_the_rewrite_takes_comparisons_selects_and_literals_it_knows():
    code = _small_code(lambda x, y: [ca.if_else(x < y, ca.sqrt(x), 2.5 * y),
                                     ca.logic_and(x <= y, ca.logic_not(y)) + ca.fmin(x, y)])
    rewritten = lanes.lane_code(code, "sc_small")
    assert rewritten is not None
    assert "LT(" in rewritten and "SEL(" in rewritten and "lsqrt(" in rewritten


@pytest.mark.parametrize("construct", ["equal", "constant array", "casadi version"])
def test_the_rewrite_refuses_what_it_does_not_know(construct, monkeypatch):
    if construct == "casadi version":
        monkeypatch.setattr(lanes, "CASADI_VERSION", "0.0.0")
        code = _small_code(lambda x, y: [x * y])
    elif construct == "equal":
        code = _small_code(lambda x, y: [ca.eq(x, y) * x])
    else:  # a constant array would fill the lanes one after the other
        xm = ca.MX.sym("x", 3)
        f = ca.Function("sc_small", [xm], [xm * ca.DM([1.5, 2.5, 3.5])])
        cg = ca.CodeGenerator("sc_small.c", {"with_header": False, "casadi_real": "lane_t"})
        cg.add(f)
        code = cg.dump()
    assert lanes.lane_code(code, "sc_small") is None


def _small(outputs, name):
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    return ca.Function(name, [x, y], outputs(x, y))


@needs_lanes
def test_the_lane_library_of_a_small_function_is_its_map_bit_for_bit():
    f = _small(lambda x, y: [ca.if_else(x < y, ca.sqrt(x), 2.5 * y),
                             ca.logic_and(x <= y, ca.logic_not(y)) + ca.fmin(x, y)
                             + ca.fabs(x) * ca.sin(y) - ca.cos(x)], "sc_test_lanes_small")
    lane = lanes.lane_library(f)
    assert lane is not None
    x = np.array([[0.5, 2.0, np.nan, 0.0]])
    y = np.array([[1.0, 1.0, 1.0, 0.0]])
    want = [np.asarray(r) for r in f.map(lanes.LANES)(x, y)]
    assert lanes.same_outputs([np.asarray(r) for r in lane(x, y)], want)


@needs_lanes
def test_c_the_compiler_refuses_with_lanes_leaves_no_lane_library():
    # exp has no lane function: the rewrite passes it on, gcc refuses a vector for a double
    f = _small(lambda x, y: [ca.exp(x) * y], "sc_test_lanes_exp")
    assert lanes.lane_library(f) is None


def test_a_lane_kernel_whose_first_call_differs_from_the_scalar_one_is_never_used():
    clear_caches()
    calls = []

    def scalar(*args):
        calls.append("scalar")
        return [np.array([1.0, np.nan]), np.array([2.0])]

    def lane(*args):
        calls.append("lane")
        return [np.array([1.0, np.nan]), np.array([np.nextafter(2.0, 3.0)])]

    kernel = batch._Trusted(lambda: lane, scalar, "differs")
    assert lanes.same_outputs(kernel(), scalar())  # the first call: the scalar outputs
    calls.clear()
    kernel()
    assert calls == ["scalar"] and kernel.trusted is False
    assert batch._Trusted(lambda: lane, scalar, "differs").trusted is False  # kept


def test_a_lane_kernel_that_does_not_build_leaves_the_scalar_one():
    clear_caches()
    kernel = batch._Trusted(lambda: None, lambda *a: [np.array([3.0])], "unbuilt")
    assert kernel()[0].tolist() == [3.0] and kernel()[0].tolist() == [3.0]
    assert kernel.trusted is False


def test_a_lane_kernel_whose_first_call_matches_runs_alone_from_then_on():
    clear_caches()
    calls = []

    def scalar(*args):
        calls.append("scalar")
        return [np.array([1.0, np.nan])]

    def lane(*args):
        calls.append("lane")
        return [np.array([1.0, np.nan])]

    kernel = batch._Trusted(lambda: lane, scalar, "matches")
    kernel()
    assert sorted(calls) == ["lane", "scalar"] and kernel.trusted is True
    calls.clear()
    kernel()
    assert calls == ["lane"]
