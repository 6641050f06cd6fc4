"""Mechanisms shared by the tests: the library's parallel stage and constrained columns
(sc_casadi.reference.studies) in the tests' units, and the finger's grasp of a round object."""

from finger import finger

from sc_casadi.model.constraints import Circle, Contact
from sc_casadi.model.mechanism import Mechanism
from sc_casadi.reference.studies import constrained_column, parallel_stage
from sc_casadi.reference.studies import parallel_stage_elastica as stage_elastica  # noqa: F401
from sc_casadi.validation.paper import GRASP_OBJECT

STAGE_LENGTH, STAGE_GAP, STAGE_EI = 1.0, 0.3, 1.0
# A round object in the path of the finger's pad (it meets it at ~35 % of the 10 N tendon),
# the one of plots/mechanisms.png and scenarios/finger-grasp.yaml.
OBJECT = Circle(*GRASP_OBJECT)


def stage(n=6, length=STAGE_LENGTH, gap=STAGE_GAP, EI=STAGE_EI):
    return parallel_stage(n=n, length=length, gap=gap, EI=EI)


def column(kind, n):
    return constrained_column(kind, n)


def grasp(**kw):
    """The two-link tendon finger closing its pad on a round object."""
    return Mechanism({"finger": finger(**kw)}, constraints={"grasp": Contact("pad", OBJECT)})
