"""A soft pin (a spring of 1e-6 N m/rad) in a long chain follows the load path: one load
step may swing it far (the path is steep where the load passes the pin's stiffness), but it
reaches the angle nearest its last one, not one a solver's step spun whole turns past (a
chain of 40 elements hanging from such a pin came back wound 14 turns, exit 0)."""

import math

import numpy as np
import pytest

from sc_casadi import Force, solve_equilibrium
from sc_casadi.model.assembly import Chain, Point
from sc_casadi.model.flexure import Flexure
from sc_casadi.model.links import Link, Pin

PAIRS, SEG = 20, 0.01  # 20 flexure + link pairs of 10 mm each: 0.4 m, the sparse formulation


def hanging(at):
    """A pin of 1e-6 N m/rad before pair ``at`` of the chain, straight along +x at rest."""
    elements = []
    for i in range(PAIRS):
        if i == at:
            elements.append(Pin("p", stiffness=1e-6))
        elements += [Flexure(f"f{i}", SEG, 1e-3), Link(f"l{i}", SEG)]
    return Chain(elements, points={"tip": Point(f"l{PAIRS - 1}", (0.0, 0.0))})


@pytest.mark.parametrize("force, pin_angle", [((0.0, -1.0), -math.pi / 2),
                                              ((-1.0, 0.01), math.pi)])
def test_a_soft_pin_at_the_base_turns_the_chain_onto_the_force_without_extra_turns(
        force, pin_angle):
    # The stable answer: the chain straight along the force (it is in tension), the pin
    # within a few 1e-3 rad of the force's direction (the first torque turns it toward it:
    # clockwise for a downward force, counter-clockwise for a force with +y), no turn more.
    res = solve_equilibrium(hanging(0), [Force("tip", force)])
    assert res.converged and res.stable
    assert abs(res.q["p"][0] - pin_angle) < 0.02
    direction = np.array(force) / np.hypot(*force)
    tip = np.array([res.points["tip"].x, res.points["tip"].y])
    assert np.allclose(tip, 2 * PAIRS * SEG * direction, atol=1e-4)
    assert abs(res.frames[f"l{PAIRS - 1}"].angle - math.atan2(*direction[::-1])) < 0.02


def test_a_soft_pin_mid_chain_keeps_the_turn_count_of_its_load_path():
    res = solve_equilibrium(hanging(PAIRS // 2), [Force("tip", (0.0, 1.0))])
    assert res.converged and res.stable
    assert -math.pi < res.q["p"][0] <= math.pi
    assert abs(res.frames[f"l{PAIRS - 1}"].angle - math.pi / 2) < 0.02
