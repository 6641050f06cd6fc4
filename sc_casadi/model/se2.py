r"""Planar rigid motions, SE(2), as ``(x, y, angle)`` triples.

Composing :math:`(x_1, y_1, a_1)` with :math:`(x_2, y_2, a_2)` gives

.. math::

    (x_1 + x_2\cos a_1 - y_2 \sin a_1,\; y_1 + x_2 \sin a_1 + y_2\cos a_1,\; a_1 + a_2),

the product of the homogeneous transforms. :func:`compose` works on CasADi symbols and on
numbers alike, so the same code builds the symbolic model and checks it.

Examples
--------
>>> import math
>>> from sc_casadi.model.se2 import Pose, compose
>>> x, y, a = compose((1.0, 0.0, math.pi / 2), (1.0, 0.0, 0.0))
>>> round(float(x), 12), round(float(y), 12), Pose.from_deg(0, 0, 90).angle == math.pi / 2
(1.0, 1.0, True)
"""

import math
from dataclasses import dataclass

import casadi as ca

__all__ = ["Pose", "compose"]


@dataclass(frozen=True)
class Pose:
    """A planar pose: position ``(x, y)`` and ``angle`` in radians (base frame)."""

    x: float = 0.0
    y: float = 0.0
    angle: float = 0.0

    @classmethod
    def from_deg(cls, x=0.0, y=0.0, angle_deg=0.0):
        return cls(float(x), float(y), math.radians(angle_deg))

    @property
    def angle_deg(self):
        return math.degrees(self.angle)

    def as_dict(self):
        return {"x": self.x, "y": self.y, "angle_deg": self.angle_deg}



def compose(a, b):
    """SE(2) product of two ``(x, y, angle)`` poses (symbolic or numeric)."""
    c, s = ca.cos(a[2]), ca.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])

