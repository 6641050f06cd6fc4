"""The two-link tendon finger of the paper's section III.C, in the geometry of interface.md
(built by sc_casadi.validation.paper, which draws it in plots/)."""

from sc_casadi.validation import paper

PAD_FORCE = paper.FINGER_PAD_FORCE
TENSION = paper.FINGER_TENSION
finger = paper.finger


def finger_loads(pad_force=True):
    return paper.finger_loads(pad_force)


FINGER_LENGTH = 0.012 + 0.045 + 0.010 + 0.030
