"""``n: auto`` refines to the tolerance its answers are judged by: the tighter of
``accuracy.tolerance`` and the ``n: auto`` flexures' own, so an answer is never refined to a
looser tolerance than the one it is then held to (a scenario's ``accuracy.tolerance: 1e-6``
over an ``n: auto`` flexure of the default 1e-3 was reported at 1e-3, the peak stress 6.7e-5
off by its estimate, and its sweep held to 1e-6 what was refined to 1e-3). The true errors
are against the exact elastica (:mod:`sc_casadi.reference.elastica`)."""

import math

import numpy as np
import pytest

from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.scenario import parse_scenario, run_scenario

FORCE = 5.0  # F L^2 / EI: the tip turned some 1.2 rad

SCENARIO = """name: auto-tolerance
model:
  chain:
    - flexure: {{name: beam, length: 1.0, EI: 1.0, n: auto{flexure}}}
  points:
    tip: {{frame: beam}}
loads:
  - force: {{at: tip, value: [0.0, {force}]}}
{accuracy}analyses:
  - equilibrium: {{}}
  - sweep: {{load_factor: {{from: 0.5, to: 1.0, num: 3}}, point: tip}}
"""


def run(flexure="", accuracy=""):
    text = SCENARIO.format(flexure=flexure, force=FORCE, accuracy=accuracy)
    return run_scenario(parse_scenario(text)).results["analyses"]


def true_errors(entry, factor=1.0):
    """The tip position (over L) and relative peak-curvature errors of an entry against the
    exact elastica."""
    ref = solve_elastica(force=(0.0, factor * FORCE))
    tip = entry["points"]["tip"]
    peak = float(np.max(np.abs(ref.sample(20001)["kappa"])))
    return (math.hypot(tip["x"] - ref.tip_x, tip["y"] - ref.tip_y),
            abs(entry["flexures"]["beam"]["max_curvature"] - peak) / peak)


@pytest.mark.parametrize("flexure, accuracy", [
    ("", "accuracy: {tolerance: 1.0e-6}\n"),                 # the scenario's is the tighter
    (", tolerance: 1.0e-6", "")], ids=["accuracy-tighter", "flexure-tighter"])
def test_n_auto_refines_to_the_tighter_tolerance_every_answer_is_then_judged_by(
        flexure, accuracy):
    eq, sweep = run(flexure, accuracy)
    acc = eq["accuracy"]
    assert acc["tolerance"] == 1e-6 and acc["within_tolerance"], acc
    pos, stress = true_errors(eq)
    assert pos <= 1e-6 and stress <= 1e-6, (pos, stress)   # measured 1.1e-11 and 2.9e-7 (n = 11)
    for case in sweep["cases"]:     # every sweep case held to the same 1e-6, and within it
        assert case["accuracy"]["tolerance"] == 1e-6
        assert case["accuracy"]["within_tolerance"], case["accuracy"]


def test_n_auto_with_the_default_tolerances_is_judged_by_them():
    eq, _ = run()
    assert eq["accuracy"]["tolerance"] == 1e-3 and eq["accuracy"]["within_tolerance"]
    pos, stress = true_errors(eq)
    assert pos <= 1e-3 and stress <= 1e-3
