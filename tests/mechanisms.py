"""Mechanisms shared by the tests: a parallel-guiding stage, constrained columns, a grasp."""

import math

import numpy as np
from finger import finger
from scipy.optimize import fsolve

from sc_casadi import Chain, Flexure, Point, Pose
from sc_casadi.constraints import Circle, Closure, Contact
from sc_casadi.elastica import solve_elastica
from sc_casadi.mechanism import Mechanism

STAGE_LENGTH, STAGE_GAP, STAGE_EI = 1.0, 0.3, 1.0
# A round object in the path of the finger's pad (it meets it at ~35 % of the 10 N tendon).
OBJECT = Circle((-0.0391, 0.0718), 0.015)


def stage(n=6, length=STAGE_LENGTH, gap=STAGE_GAP, EI=STAGE_EI):
    """Two parallel flexures, clamped ``gap`` apart, their tips welded to a rigid stage."""
    lower = Chain([Flexure("lower", length, EI, n=n)],
                  points={"stage_lower": Point("lower", (0.0, gap)),
                          "stage_mid": Point("lower", (0.0, gap / 2))})
    upper = Chain([Flexure("upper", length, EI, n=n)], points={"upper_tip": Point("upper")},
                  base=Pose(0.0, gap, 0.0))
    return Mechanism({"lower_chain": lower, "upper_chain": upper},
                     constraints={"stage": Closure("stage_lower", "upper_tip", kind="weld")})


def column(kind, n):
    """A flexure clamped at the base, its tip on the ground's x axis (``slider``: pinned on a
    roller) or held at zero angle (``angle``: guided)."""
    beam = Chain([Flexure("beam", 1.0, 1.0, n=n)], points={"tip": Point("beam")})
    return Mechanism({"column": beam}, points={"axis": Point("base", (1.0, 0.0))},
                     constraints={"end": Closure("tip", "axis", kind=kind)})


def grasp(**kw):
    """The two-link tendon finger closing its pad on a round object."""
    return Mechanism({"finger": finger(**kw)}, constraints={"grasp": Contact("pad", OBJECT)})


def stage_elastica(force, length=STAGE_LENGTH, gap=STAGE_GAP):
    """The stage by the exact elastica: each flexure a cantilever under the tip wrench the
    stage applies, ``(N, V, M1)`` on the lower and ``(-N, F - V, M2)`` on the upper one, with
    the stage rotation ``phi``; five unknowns for the two tip angles (= phi), the upper tip
    where the rigid stage puts it (two), and the stage's moment balance."""
    def tips(u):
        n, v, m1, m2, phi = u
        # The tip angles are near phi: Newton from there (no load continuation).
        lo = solve_elastica((n, v), m1, length=length, tip_angle_guess=phi)
        up = solve_elastica((-n, force - v), m2, length=length, tip_angle_guess=phi)
        return lo, up

    def residual(u):
        n, v, m1, m2, phi = u
        lo, up = tips(u)
        c, s = math.cos(phi), math.sin(phi)
        arm = np.array([-s * gap, c * gap])  # lower tip to upper tip, on the stage
        # Stage: minus the beams' tip wrenches, plus the load at its middle, balance.
        moment = (-m1 - m2 + (arm[0] * -(force - v) - arm[1] * n)
                  + 0.5 * arm[0] * force)
        return [lo.tip_angle - phi, up.tip_angle - phi,
                up.tip_x - (lo.tip_x + arm[0]), gap + up.tip_y - (lo.tip_y + arm[1]), moment]

    u0 = [0.0, force / 2, -force * length / 4, -force * length / 4, 0.0]
    u = fsolve(residual, u0, xtol=1e-13)
    assert max(abs(r) for r in residual(u)) < 1e-10
    lo, _ = tips(u)
    c, s = math.cos(u[4]), math.sin(u[4])
    return lo.tip_x - s * gap / 2, lo.tip_y + c * gap / 2, u
