r"""Spatial rigid motions, SE(3): rotations, the exponential map, poses and their maps.

A pose is a rotation :math:`R \in SO(3)` (its columns the local axes in world coordinates)
and a position :math:`p`; composing :math:`(R_1, p_1)` with :math:`(R_2, p_2)` gives
:math:`(R_1 R_2,\; p_1 + R_1 p_2)`. A twist :math:`\xi = (\omega, v)` maps to a pose by the
closed-form exponential

.. math::

    \exp(\hat\xi) = \bigl(I + A\,\hat\omega + B\,\hat\omega^2,\;
                         (I + B\,\hat\omega + C\,\hat\omega^2)\, v\bigr),\qquad
    A = \frac{\sin\theta}{\theta},\; B = \frac{1 - \cos\theta}{\theta^2},\;
    C = \frac{\theta - \sin\theta}{\theta^3},

:math:`\theta = |\omega|` (Rodrigues' formula and its left Jacobian). Near
:math:`\theta = 0` the coefficients are their Taylor series in :math:`\theta^2` (to the
:math:`\theta^8` term, below :math:`\theta^2 = 10^{-2}`, so both forms agree to about
:math:`10^{-16}`), and the closed form is evaluated at a safe dummy angle there: CasADi's
derivatives of every order stay finite at rest. The functions work on CasADi SX and on
numbers alike.

Examples
--------
>>> import math
>>> import numpy as np
>>> from sc_casadi.model.se3 import exp_se3, rotation_z
>>> R, p = exp_se3([0.0, 0.0, math.pi / 2], [1.0, 0.0, 0.0])   # a quarter arc of unit length
>>> bool(np.allclose(np.array(R), rotation_z(math.pi / 2)))
True
>>> np.round(np.array(p).ravel() * math.pi / 2, 12)
array([1., 1., 0.])
"""

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .se2 import PoseMap

__all__ = ["hat", "exp_coefficients", "exp_so3", "exp_se3", "compose3", "bracket",
           "rotation_x", "rotation_y", "rotation_z", "rotation_axis", "rotation_rpy",
           "dh_transform", "quaternion", "Pose3", "Pose3Map", "SERIES_BELOW", "POSE_ROWS",
           "pose_column"]

# Below this theta^2 the exponential's coefficients are their Taylor series.
SERIES_BELOW = 1e-2


def hat(w):
    """The skew matrix of a 3-vector (``hat(w) @ v = w x v``), SX or numbers."""
    return ca.vertcat(ca.horzcat(0, -w[2], w[1]),
                      ca.horzcat(w[2], 0, -w[0]),
                      ca.horzcat(-w[1], w[0], 0))


def exp_coefficients(t2):
    """``(A, B, C)`` of the exponential as functions of :math:`\\theta^2` (SX or float),
    by their series below ``SERIES_BELOW`` and closed forms above."""
    series = t2 < SERIES_BELOW
    a_s = 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42 * (1 - t2 / 72)))
    b_s = 0.5 * (1 - t2 / 12 * (1 - t2 / 30 * (1 - t2 / 56 * (1 - t2 / 90))))
    c_s = (1 - t2 / 20 * (1 - t2 / 42 * (1 - t2 / 72 * (1 - t2 / 110)))) / 6
    if not isinstance(t2, (ca.SX, ca.MX, ca.DM)):
        if series:
            return a_s, b_s, c_s
        t = math.sqrt(t2)
        return math.sin(t) / t, (1 - math.cos(t)) / t2, (t - math.sin(t)) / (t2 * t)
    safe = ca.if_else(series, 1.0, t2)  # the closed form never sees theta = 0
    t = ca.sqrt(safe)
    s, c = ca.sin(t), ca.cos(t)
    return (ca.if_else(series, a_s, s / t), ca.if_else(series, b_s, (1 - c) / safe),
            ca.if_else(series, c_s, (t - s) / (safe * t)))


def _sym(x):
    return x if isinstance(x, (ca.SX, ca.MX)) else ca.DM(x)


def exp_so3(w):
    r"""Rodrigues' formula: the rotation :math:`\exp(\hat w)` (3 x 3)."""
    w = _sym(ca.vertcat(*[w[i] for i in range(3)]) if not isinstance(w, (ca.SX, ca.MX))
             else w)
    a, b, _ = exp_coefficients(ca.dot(w, w))
    W = hat(w)
    return ca.DM.eye(3) + a * W + b * ca.mtimes(W, W)


def exp_se3(w, v, coefficients=None):
    r"""The pose :math:`\exp(\hat\xi)` of the twist :math:`\xi = (\omega, v)`:
    ``(R, p)``, ``R`` 3 x 3 and ``p`` 3 x 1 (SX for SX input, DM for numbers).
    ``coefficients(theta^2) -> (A, B, C)``: default :func:`exp_coefficients` (another form
    of the same three functions, for a comparison: ``benchmarks/spatial.py``)."""
    if not isinstance(w, (ca.SX, ca.MX)):
        w = ca.DM([float(x) for x in w])
    if not isinstance(v, (ca.SX, ca.MX)):
        v = ca.DM([float(x) for x in v])
    a, b, c = (coefficients or exp_coefficients)(ca.dot(w, w))
    W = hat(w)
    W2 = ca.mtimes(W, W)
    rot = ca.DM.eye(3) + a * W + b * W2
    p = v + b * ca.mtimes(W, v) + c * ca.mtimes(W2, v)
    return rot, p


def compose3(a, b):
    """The product of two poses ``(R, p)``: ``(R_a R_b, p_a + R_a p_b)``."""
    return ca.mtimes(a[0], b[0]), a[1] + ca.mtimes(a[0], b[1])


def bracket(xa, xb):
    r"""The se(3) bracket of twists ``(omega, v)``:
    :math:`[\xi_a, \xi_b] = (\omega_a\times\omega_b,\; \omega_a\times v_b - \omega_b\times v_a)`
    (the commutator of the 4 x 4 matrices)."""
    wa, va = xa
    wb, vb = xb
    return ca.cross(wa, wb), ca.cross(wa, vb) - ca.cross(wb, va)


def rotation_x(a):
    """Rotation about x by ``a`` (rad), numpy."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(a):
    """Rotation about y by ``a`` (rad), numpy."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(a):
    """Rotation about z by ``a`` (rad), numpy."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_axis(axis, angle):
    """Rotation about the unit vector ``axis`` by ``angle`` (SX or numbers: Rodrigues)."""
    return exp_so3([axis[i] * angle for i in range(3)]) if isinstance(angle, (ca.SX, ca.MX)) \
        else np.array(exp_so3([float(axis[i]) * angle for i in range(3)]))


def rotation_rpy(roll, pitch, yaw):
    r"""``Rz(yaw) Ry(pitch) Rx(roll)`` (rad): roll about x, then pitch about y, then yaw
    about z, all about the fixed world axes. SX or numbers."""
    if any(isinstance(a, (ca.SX, ca.MX)) for a in (roll, pitch, yaw)):
        cr, sr, cp, sp, cy, sy = (ca.cos(roll), ca.sin(roll), ca.cos(pitch), ca.sin(pitch),
                                  ca.cos(yaw), ca.sin(yaw))
        rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cr, -sr), ca.horzcat(0, sr, cr))
        ry = ca.vertcat(ca.horzcat(cp, 0, sp), ca.horzcat(0, 1, 0), ca.horzcat(-sp, 0, cp))
        rz = ca.vertcat(ca.horzcat(cy, -sy, 0), ca.horzcat(sy, cy, 0), ca.horzcat(0, 0, 1))
        return ca.mtimes(rz, ca.mtimes(ry, rx))
    return rotation_z(yaw) @ rotation_y(pitch) @ rotation_x(roll)


def dh_transform(d, theta, a, alpha):
    r"""Standard Denavit-Hartenberg: :math:`Rot_z(\theta)\, Trans_z(d)\, Trans_x(a)\,
    Rot_x(\alpha)` as ``(R, p)`` (SX)."""
    ct, st, ca_, sa = ca.cos(theta), ca.sin(theta), ca.cos(alpha), ca.sin(alpha)
    rot = ca.vertcat(ca.horzcat(ct, -st * ca_, st * sa),
                     ca.horzcat(st, ct * ca_, -ct * sa),
                     ca.horzcat(0, sa, ca_))
    return rot, ca.vertcat(a * ct, a * st, d)


# |w| at or below this is a half turn to round-off (quaternion): its sign is not the answer's.
QUATERNION_TIE = 1e-12


def quaternion(rot):
    """The unit quaternion ``[w, x, y, z]`` (``w >= 0``; at a half turn, the first axis
    component that is not zero positive) of a rotation matrix (numpy),
    by Shepperd's method (the largest of the four candidates, so no cancellation).

    ``q`` and ``-q`` are one rotation; the sign is the one with ``w > 0``. At a half turn
    (``|w|`` within ``QUATERNION_TIE``, its sign round-off) it is the one whose first axis
    component beyond the tie is positive, ``w`` kept as computed (it may be ``-1e-17``), so
    a half turn's quaternion does not depend on the last digits of the matrix.

    >>> half = np.diag([1.0, -1.0, -1.0])      # a half turn about x
    >>> [float(v) for v in quaternion(half)]
    [0.0, 1.0, 0.0, 0.0]
    >>> noisy = half + np.array([[0, 0, 0], [0, 0, 1e-17], [0, -1e-17, 0]])
    >>> [round(float(v), 12) for v in quaternion(noisy)]   # w -5e-18 by the matrix: same q
    [-0.0, 1.0, 0.0, 0.0]
    """
    m = np.asarray(rot, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    cands = [1 + tr, 1 + 2 * m[0, 0] - tr, 1 + 2 * m[1, 1] - tr, 1 + 2 * m[2, 2] - tr]
    k = int(np.argmax(cands))
    r = math.sqrt(max(cands[k], 0.0))
    s = 0.5 / r
    if k == 0:
        q = [0.5 * r, (m[2, 1] - m[1, 2]) * s, (m[0, 2] - m[2, 0]) * s, (m[1, 0] - m[0, 1]) * s]
    elif k == 1:
        q = [(m[2, 1] - m[1, 2]) * s, 0.5 * r, (m[0, 1] + m[1, 0]) * s, (m[0, 2] + m[2, 0]) * s]
    elif k == 2:
        q = [(m[0, 2] - m[2, 0]) * s, (m[0, 1] + m[1, 0]) * s, 0.5 * r, (m[1, 2] + m[2, 1]) * s]
    else:
        q = [(m[1, 0] - m[0, 1]) * s, (m[0, 2] + m[2, 0]) * s, (m[1, 2] + m[2, 1]) * s, 0.5 * r]
    q = np.array(q)
    q /= np.linalg.norm(q)
    lead = next((v for v in q if abs(v) > QUATERNION_TIE), q[0])
    return q if lead >= 0 else -q


@dataclass(frozen=True)
class Pose3:
    """A spatial pose: ``position`` (3,) and ``rotation`` (3 x 3, its columns the local axes
    in world coordinates), numpy arrays."""

    position: np.ndarray
    rotation: np.ndarray

    @property
    def x(self):
        return float(self.position[0])

    @property
    def y(self):
        return float(self.position[1])

    @property
    def z(self):
        return float(self.position[2])

    @property
    def quaternion(self):
        """``[w, x, y, z]`` with ``w >= 0`` (at a half turn, :func:`quaternion`)."""
        return quaternion(self.rotation)

    @property
    def angle(self):
        """The in-plane angle of the local x axis, ``atan2(R[1, 0], R[0, 0])`` (rad): the
        planar model's angle for a pose that turns about z only."""
        return math.atan2(self.rotation[1, 0], self.rotation[0, 0])

    @property
    def angle_deg(self):
        return math.degrees(self.angle)

    def as_dict(self):
        """``{x, y, z, rotation (row-major 3 x 3), quaternion [w, x, y, z]}``."""
        return {"x": self.x, "y": self.y, "z": self.z,
                "rotation": [[float(v) for v in row] for row in self.rotation],
                "quaternion": [float(v) for v in self.quaternion]}


# The rows of one pose in a stacked 12 x n array: x, y, z, then R row-major.
POSE_ROWS = 12


def pose_column(pose):
    """The 12 stacked numbers of a symbolic pose ``(R, p)``: ``p``, then ``R`` row-major."""
    rot, p = pose
    return ca.vertcat(p, ca.reshape(rot.T, 9, 1))


class Pose3Map(PoseMap):
    """A read-only mapping of names to :class:`Pose3` over the columns of a 12 x n array
    (rows x, y, z, then the rotation row-major), each pose made when first read.

    Examples
    --------
    >>> import numpy as np
    >>> values = np.vstack([np.array([[1.0], [2.0], [3.0]]), np.eye(3).reshape(9, 1)])
    >>> Pose3Map({"tip": 0}, values)["tip"].as_dict()["quaternion"]
    [1.0, 0.0, 0.0, 0.0]
    """

    __slots__ = ()

    @staticmethod
    def pose_of(col):
        return Pose3(np.array(col[:3]), np.array(col[3:]).reshape(3, 3))

    def __repr__(self):
        return f"Pose3Map({ {k: self[k].position.tolist() for k in self} !r})"
