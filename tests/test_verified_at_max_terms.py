"""No answer is verified whose truncation estimate compared ``n`` with itself.

A flexure's refined model has at most ``MAX_TERMS`` terms per field: at that many (or one
short), its estimate's ``n + 2`` is not ``n + 2``, and the difference of the two answers
says nothing of the truncation (a spatial strip's only its finer Magnus steps: 1e-16). The
estimate is then not taken, and says why (``unrefined``), single solve and batch alike.
The cap is lowered to the test's ``n`` here (``MAX_TERMS`` is 40, a model too large to
build in a test); the true errors are against the Kirchhoff rod and the exact elastica.
"""

import math

import numpy as np
import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Point,
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialPoint,
    solve_equilibrium,
)
from sc_casadi.analysis.accuracy import estimate_truncation
from sc_casadi.analysis.spatial import spatial_truncation
from sc_casadi.model import flexure as planar_model
from sc_casadi.model import spatial as spatial_model
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.rod import solve_rod
from sc_casadi.scenario.batchrun import batch_accuracy
from sc_casadi.solve.batch import BatchSolver


def test_spatial_answer_at_the_most_terms_is_not_verified_by_comparing_it_with_itself(
        monkeypatch):
    monkeypatch.setattr(spatial_model, "MAX_TERMS", 3)
    stiff = (0.8, 2.0, 1.0)
    force = np.array((0.2, 0.7, 0.5)) * 3.0
    chain = SpatialChain([SpatialFlexure("b", 1.0, *stiff, n=3)],
                         points={"tip": SpatialPoint("b")})
    res = solve_equilibrium(chain, [SpatialForce("tip", tuple(force))])
    assert res.converged
    ref = solve_rod(1.0, stiff, force=force, m0=np.array(stiff) * res.chain.element(
        "b").curvature_numeric(res.q["b"], [0.0])[:, 0], num=2001)
    peaks = {"max_curvature": np.max(np.hypot(ref.u[1], ref.u[2])),
             "max_twist_rate": np.max(np.abs(ref.u[0]))}
    true = max(abs(getattr(res.flexures["b"], k) - v) / v for k, v in peaks.items())
    assert true > 1e-3       # n = 3 is off by more than the tolerance
    est = spatial_truncation(res, tolerance=1e-3)
    assert not est.within_tolerance and not est.converged
    assert "flexure 'b' cannot gain 2 terms" in est.message, est.message


@pytest.mark.parametrize("batched", [False, True])
def test_planar_answer_at_the_most_terms_is_not_verified_by_comparing_it_with_itself(
        monkeypatch, batched):
    monkeypatch.setattr(planar_model, "MAX_TERMS", 3)
    chain = Chain([Flexure("b", 1.0, 1.0, n=3)], points={"tip": Point("b")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, 5.0))])
    ref = solve_elastica((0.0, 5.0))
    tip = res.frames["b"]
    assert math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y) > 1e-5   # n = 3 is that far off
    if batched:
        batch = BatchSolver(chain, [Force("tip", (0.0, 5.0))], compile=False).solve(
            np.array([[0.0, 5.0]]))
        est = batch_accuracy(batch, 1e-5)[0]
    else:
        est = estimate_truncation(res, tolerance=1e-5)
    assert not est.within_tolerance and not est.converged
    assert "flexure 'b' cannot gain 2 terms" in est.message, est.message
