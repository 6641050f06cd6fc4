"""The truncation estimate's words for its stress error say what the number is relative to:
a bent flexure's peak, or, where the loads leave the flexure nearly straight, the stress
they would cause in it (analysis/accuracy.py: the divisor is floored at LOAD_FLOOR times
load_curvatures). Before, the warning said "of the peak stress" and the summary line
"(relative)" in both cases, though a nearly straight flexure's number is not relative to
its peak (which is round-off-sized) at all."""

import math
import re

import pytest

from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
from sc_casadi.analysis.accuracy import LOAD_FLOOR, estimate_truncation
from sc_casadi.scenario.analyses.equilibrium import accuracy_lines
from sc_casadi.scenario.text import number

RELATIVE = ("in the peak stress, relative to the peak or, where the flexure is nearly "
            "straight, to the stress the loads would cause in it")
SUMMARY = "(relative to the peak, or to the loads' stress in a nearly straight flexure)"


def _estimate(force, tolerance):
    chain = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
    result = solve_equilibrium(chain, [Force("tip", force)])
    est = estimate_truncation(result, tolerance=tolerance)
    assert est.converged and not est.within_tolerance
    coarse = result.flexures["beam"].max_curvature
    fine = est.refined.flexures["beam"].max_curvature
    return est, coarse, fine


def _said(warning):
    """The stress number the warning gives, and its words after it."""
    m = re.search(r"deg and ([0-9.e+-]+) (in the peak stress.*?) \(most from", warning)
    assert m, warning
    return float(m[1]), m[2]


def test_the_warning_gives_a_bent_flexures_stress_error_relative_to_its_peak():
    """A cantilever, F L^2/EI = 5 at n = 3: the number is |kappa_3 - kappa_5| / kappa_5,
    the peak's own relative change (1.2 %)."""
    est, coarse, fine = _estimate((0.0, 5.0), 1e-3)
    number, words = _said(est.warning)
    assert words == RELATIVE
    assert fine > LOAD_FLOOR * 5.0                    # bent: the floor does not apply
    assert number == pytest.approx(abs(coarse - fine) / fine, rel=0.05)
    assert number == pytest.approx(0.012, rel=0.05)


def test_the_warning_gives_a_nearly_straight_flexures_stress_error_relative_to_the_loads():
    """A column at P L^2/EI = 1 (below its buckling load, pi^2/4) pushed sideways by
    1e-9: its peak curvature (about 1.6e-9 / L) is below LOAD_FLOOR of the curvature the
    loads would cause, |F| L / EI = 1, so the number is the peak's change over that
    (1e-6 / L), not over the peak itself, which would make it 600 times larger."""
    force = (-1.0, 1e-9)
    est, coarse, fine = _estimate(force, 1e-6)
    number, words = _said(est.warning)
    assert words == RELATIVE
    yardstick = math.hypot(*force) * 1.0 / 1.0        # |F| L / EI
    assert fine < LOAD_FLOOR * yardstick               # nearly straight: the floor applies
    assert number == pytest.approx(abs(coarse - fine) / (LOAD_FLOOR * yardstick), rel=0.05)
    assert abs(coarse - fine) / fine > 100 * number    # against its own peak: far larger


@pytest.mark.parametrize("force, tolerance", [((0.0, 5.0), 1e-3), ((-1.0, 1e-9), 1e-6)])
def test_the_summary_line_says_what_the_stress_error_is_relative_to(force, tolerance):
    est, _, _ = _estimate(force, tolerance)
    (line,) = accuracy_lines(est.as_dict(), "m")
    assert f"peak stress within {number(est.max_stress, 2)} {SUMMARY};" in line, line
