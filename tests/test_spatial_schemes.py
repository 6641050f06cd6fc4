"""The alternative schemes benchmarks/spatial.py measures against the default pose integrator
(leads for a smaller exact Hessian) are correct schemes, so its instruction counts compare
like with like: the branch-free exponential equals the closed form up to its stated angle
bound, and the two fourth-order schemes on two Gauss points converge at fourth order against
an independent DOP853 integration of the same curvature."""

import importlib.util
import math
import os
import sys
from pathlib import Path

import casadi as ca
import numpy as np

from sc_casadi.model.spatial import SpatialFlexure, magnus_pose, magnus_step
from sc_casadi.reference.rod import rod_kinematics

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


def _load_benchmark():
    env, path = dict(os.environ), list(sys.path)
    sys.path.insert(0, str(BENCH))  # its sibling modules (common, _pin_threads, ...)
    try:
        spec = importlib.util.spec_from_file_location("spatial_benchmark", BENCH / "spatial.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    finally:  # _pin_threads sets BLAS variables for the benchmark's process only
        os.environ.clear()
        os.environ.update(env)
        sys.path[:] = path


bench = _load_benchmark()


def test_branch_free_exponential_polynomials_equal_the_closed_form_up_to_their_angle_bound():
    ten, fifteen = bench._horner_coefficients(10), bench._horner_coefficients(15)
    assert bench._horner_deviation(ten, math.pi / 2) < 1e-15
    assert bench._horner_deviation(fifteen, math.pi) < 2e-15
    # the bound is real: ten terms are not enough at a half turn
    assert bench._horner_deviation(ten, math.pi) > 1e-11
    # at rest the polynomials are the series' limits 1, 1/2, 1/6, with no branch to select
    assert np.allclose(ten(0.0), (1.0, 0.5, 1.0 / 6.0), rtol=0, atol=1e-16)


def test_magnus_step_with_the_polynomial_exponential_is_the_closed_form_step():
    u = [ca.SX.sym(f"u{i}", 3) for i in range(3)]
    h = ca.SX.sym("h")
    closed = ca.Function("c", [*u, h], list(magnus_step(*u, h)))
    poly = ca.Function("p", [*u, h], list(magnus_step(
        *u, h, coefficients=bench._horner_coefficients(15))))
    rng = np.random.default_rng(5)
    for _ in range(5):
        args = [rng.normal(scale=0.4, size=3) for _ in range(3)] + [0.7]
        for a, b in zip(closed(*args), poly(*args)):
            assert np.abs(np.array(a) - np.array(b)).max() < 1e-14


def test_fourth_order_comparison_schemes_converge_as_steps_to_the_fourth_against_dop853():
    nodes, magnus4, cf4 = bench._gauss2_steps()
    f = SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=3)
    rng = np.random.default_rng(3)
    qv = rng.normal(size=9)
    qv *= 1.5 / np.linalg.norm(qv[[0, 3, 6]])
    p_ref, r_ref = rod_kinematics(1.0, lambda s: f.curvature_numeric(qv, [s])[:, 0])
    q, p = ca.SX.sym("q", 9), ca.SX.sym("p", f.n_parameters)
    for step in (magnus4, cf4):
        errors = []
        for steps in (8, 16, 32):
            rot, pos = magnus_pose(lambda s: f.curvature(q, p, s), 0.0, p[0], steps, step,
                                   nodes)[0]
            tip = ca.Function("tip", [q, p], [pos, rot])
            got_p, got_r = (np.array(v) for v in tip(qv, f.parameters()))
            errors.append(max(np.abs(got_p.ravel() - p_ref).max(),
                              np.abs(got_r - r_ref).max()))
        rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert np.all(rates > 3.7) and np.all(rates < 4.5), (errors, rates)
