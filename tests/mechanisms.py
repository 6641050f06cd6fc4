"""Mechanisms shared by the tests: a parallel-guiding stage, constrained columns, a grasp."""

from finger import finger

from sc_casadi import Chain, Flexure, Point, Pose
from sc_casadi.constraints import Circle, Closure, Contact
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
