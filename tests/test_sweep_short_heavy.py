"""A short compiled sweep of a heavy structure (a spatial flexure's exact Hessian, above
HEAVY_STEP_INSTRUCTIONS) loops its one case's library instead of padding every call to
CHUNK cases: the same answers bit for bit, its calls covering the power of two of its cases
(a sweep of 50 cases costs 50 cases, not 2,048). Long sweeps keep the whole library."""

import numpy as np
import pytest

from sc_casadi import (
    BatchSolver,
    Force,
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialPoint,
)
from sc_casadi.reference.studies import cantilever, spatial_cantilever
from sc_casadi.solve import batch
from sc_casadi.solve.compile import find_compiler
from sc_casadi.solve.newton import HEAVY_STEP_INSTRUCTIONS

needs_c_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")


def test_a_spatial_n4_sweep_is_heavy_and_a_planar_one_is_not():
    heavy = BatchSolver(spatial_cantilever(), [SpatialForce("tip", (0.0, 1.0, 0.5))],
                        compile=False)
    light = BatchSolver(cantilever(n=3), [Force("tip", (0.0, 1.0))], compile=False)
    assert heavy.problem.increment.n_instructions() > HEAVY_STEP_INSTRUCTIONS
    assert heavy.looped and not light.looped


def _small():
    # compiles at once (n = 2 on two Magnus steps); made heavy by hand below
    chain = SpatialChain([SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=2, steps=2)],
                         points={"tip": SpatialPoint("beam")})
    return chain, [SpatialForce("tip", (0.0, 0.8, 0.3))]


@needs_c_compiler
@pytest.mark.parametrize("cases", [5, 50, 300])
def test_a_short_heavy_sweep_loops_its_case_and_gives_the_whole_librarys_answers(cases):
    chain, loads = _small()
    factors = np.linspace(0.0, 1.0, cases)
    looped = BatchSolver(chain, loads, compile=True)
    looped.looped = True  # as a heavy structure's
    whole = BatchSolver(chain, loads, compile=True)
    assert not whole.looped
    a, b = looped.sweep(factors), whole.sweep(factors)
    assert looped.backend == whole.backend == "compiled"
    assert a.converged.all() and a.stable.all() and not a.fallback.any()
    assert np.array_equal(a.q, b.q) and np.array_equal(a.steps, b.steps)
    assert a.segments == b.segments
    # its calls cover the power of two of its cases (of a segment's, in segments), not CHUNK
    kind = looped._sweep_kind
    if a.segments:
        cols = -(-(cases + batch.SEGMENTS - 1) // batch.SEGMENTS)
        _, chunk = looped._kernel(batch._SEGMENTED[kind], cols)
        assert chunk < batch.SEGMENT_CHUNK
    else:
        _, chunk = looped._kernel(kind, cases)
        assert chunk == 1 << (cases - 1).bit_length() < batch.CHUNK
    assert looped._kernel(kind, cases)[1] <= max(32, 1 << (cases - 1).bit_length())


@needs_c_compiler
def test_a_long_heavy_sweep_keeps_the_whole_library():
    chain, loads = _small()
    solver = BatchSolver(chain, loads, compile=True)
    solver.looped = True
    # 2,048 cases in segments of 513: the whole library's calls pad them by 1 %
    _, chunk = solver._kernel(batch._SEGMENTED[solver._sweep_kind], 513)
    assert chunk == batch.SEGMENT_CHUNK
