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
from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca

__all__ = ["Pose", "PoseMap", "compose"]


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



class PoseMap(Mapping):
    """A read-only mapping of names to :class:`Pose` over the columns of a 3 x n array of
    ``(x, y, angle)``: a result's frames and points, each :class:`Pose` made when first
    read (a solve in a loop reads one or two of them).

    Parameters
    ----------
    index : mapping of str to int
        The column of each name, in order (shared by every map of one model).
    values : ndarray, shape (3, n)
        Rows x, y and angle (rad); the map keeps it, so it must not change afterwards.

    Examples
    --------
    >>> import numpy as np
    >>> poses = PoseMap({"base": 0, "tip": 1}, np.array([[0.0, 1.0], [0.0, 0.5], [0.0, 0.2]]))
    >>> poses["tip"], list(poses)
    (Pose(x=1.0, y=0.5, angle=0.2), ['base', 'tip'])
    >>> sorted(poses | {"hub": Pose()})
    ['base', 'hub', 'tip']
    """

    __slots__ = ("_index", "_values", "_made")

    def __init__(self, index, values):
        self._index, self._values, self._made = index, values, {}

    def __getitem__(self, name):
        pose = self._made.get(name)
        if pose is None:
            pose = self._made[name] = self.pose_of(self._values[:, self._index[name]])
        return pose

    @staticmethod
    def pose_of(column):
        """The pose of one column (a subclass reads other rows)."""
        return Pose(*column.tolist())

    def __iter__(self):
        return iter(self._index)

    def __len__(self):
        return len(self._index)

    def __repr__(self):
        return f"PoseMap({dict(self)!r})"

    # As a result's mappingproxy did: a plain dict copy, and a merge into a new dict.
    def copy(self):
        return dict(self)

    def __or__(self, other):
        return {**self, **other} if isinstance(other, Mapping) else NotImplemented

    def __ror__(self, other):
        return {**other, **self} if isinstance(other, Mapping) else NotImplemented


def compose(a, b):
    """SE(2) product of two ``(x, y, angle)`` poses (symbolic or numeric)."""
    c, s = ca.cos(a[2]), ca.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])

