r"""Rigid links and pin joints, the other elements of a chain.

A :class:`Link` is a fixed transform: a rigid body of ``length`` along its local x axis,
with an optional fixed turn ``angle_deg`` at its end,
:math:`T = [[\cos a, -\sin a, \ell], [\sin a, \cos a, 0], [0, 0, 1]]`.

A :class:`Pin` is a revolute joint with one coordinate, its angle :math:`q` (rad), the
rotation :math:`T(q) = \mathrm{Rot}(q)`, and an optional torsional spring
:math:`U = \tfrac12 k (q - q_{rest})^2`.

Examples
--------
>>> from sc_casadi import Link, Pin
>>> Link("arm", length=0.05, angle_deg=90).nq, Pin("knuckle", stiffness=0.1).nq
(0, 1)
"""

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_finite, check_nonnegative, check_pair, check_positive

__all__ = ["Link", "Pin"]


@dataclass(frozen=True)
class Link:
    """A rigid link of ``length`` along its local x axis, turning by ``angle_deg`` at its end.

    ``mass`` sits at ``com`` (local coordinates of the link's proximal frame, default the
    middle ``(length / 2, 0)``); it matters only under :class:`~sc_casadi.model.loads.Gravity`.
    """

    name: str
    length: float
    angle_deg: float = 0.0
    mass: float = 0.0
    com: tuple | None = None

    def __post_init__(self):
        check_positive(self.length, f"link {self.name!r}: length")
        check_finite(self.angle_deg, f"link {self.name!r}: angle_deg")
        check_nonnegative(self.mass, f"link {self.name!r}: mass")
        if self.com is not None:
            where = f"link {self.name!r}: com"
            object.__setattr__(self, "com", check_pair(
                self.com, where, f"{where} needs two coordinates [x, y]"))

    kind = "link"
    nq = 0
    n_parameters = 5
    has_length = True

    def elastic_scale(self):
        return 0.0

    def extent(self):
        return self.length

    def structure(self):
        return ("link",)

    def parameters(self):
        com = self.com if self.com is not None else (self.length / 2, 0.0)
        return np.array([self.length, math.radians(self.angle_deg), self.mass, *com])

    def rest(self):
        return np.zeros(0)

    def transform(self, q, p):
        return p[0], 0.0, p[1]

    def energy(self, q, p):
        return 0.0

    def first_moment(self, q, p):
        """``(mass, m x_c, m y_c)`` in the proximal frame (gravity's lever)."""
        return p[2], p[2] * p[3], p[2] * p[4]

    def shape(self, q, num=2):
        return np.array([0.0, self.length]), np.zeros(2)


@dataclass(frozen=True)
class Pin:
    """A revolute joint; a spring of ``stiffness`` (torque/rad) rests at ``rest_angle_deg``."""

    name: str
    stiffness: float = 0.0
    rest_angle_deg: float = 0.0

    def __post_init__(self):
        check_nonnegative(self.stiffness, f"pin {self.name!r}: stiffness")
        check_finite(self.rest_angle_deg, f"pin {self.name!r}: rest_angle_deg")

    kind = "pin"
    nq = 1
    n_parameters = 2
    has_length = False

    def elastic_scale(self):
        return self.stiffness

    def extent(self):
        return 0.0

    def structure(self):
        return ("pin",)

    def parameters(self):
        return np.array([self.stiffness, math.radians(self.rest_angle_deg)])

    def rest(self):
        return np.array([math.radians(self.rest_angle_deg)])

    def transform(self, q, p):
        return 0.0, 0.0, q[0]

    def energy(self, q, p):
        return 0.5 * p[0] * (q[0] - p[1]) ** 2

    def first_moment(self, q, p):
        return 0.0, 0.0, 0.0

    def shape(self, q, num=2):
        return np.zeros(1), np.zeros(1)
