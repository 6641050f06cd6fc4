r"""Serial chains of flexures, links and pins in SE(2), with named frames and points.

Each element maps its proximal frame to the frame at its far end (named after the element);
the pose of frame :math:`j` is the product of the transforms before it,

.. math::

    T_j(q) = T_{base}\, T_1(q_1)\, T_2(q_2) \cdots T_j(q_j),

kept as ``(x, y, angle)`` triples: composing :math:`(x_1, y_1, a_1)` with
:math:`(x_2, y_2, a_2)` gives :math:`(x_1 + x_2\cos a_1 - y_2 \sin a_1,\;
y_1 + x_2 \sin a_1 + y_2\cos a_1,\; a_1 + a_2)`. A :class:`Point` sits at fixed local
coordinates of one frame. The symbolic graph is built once per chain *structure*
(element kinds and sizes, names, point frames): lengths, stiffnesses, the base pose and
point coordinates are CasADi parameters, so changing a number rebuilds nothing.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Link, Point
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0), Link("pad", length=0.1)],
...               points={"tip": Point("pad", (0.0, 0.0))})
>>> chain.frame_names, chain.joint_names, chain.nq
(('base', 'beam', 'pad'), ('beam',), 3)
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import casadi as ca
import numpy as np

from .errors import ModelError
from .flexure import Flexure
from .links import Link, Pin
from .validation import check_finite, check_name, check_pair

__all__ = ["Pose", "Point", "Chain", "ChainModel", "Assembly"]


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


@dataclass(frozen=True)
class Point:
    """A point at local coordinates ``at = (x, y)`` of the frame named ``frame``."""

    frame: str
    at: tuple = (0.0, 0.0)

    def __post_init__(self):
        where = f"point on frame {self.frame!r}"
        object.__setattr__(self, "at", check_pair(
            self.at, f"{where}: at", f"{where}: 'at' needs two coordinates [x, y]"))


ELEMENT_TYPES = (Flexure, Link, Pin)


class Assembly:
    """Names and stacked coordinates shared by :class:`Chain` and
    :class:`~sc_casadi.mechanism.Mechanism` (both have ``elements`` and ``points``).

    ``serial`` says whether it is one serial chain (the sparse formulation and the batch
    kernel take only those); a chain has no ``springs`` and no ``constraints``.
    """

    serial = True
    springs = MappingProxyType({})
    constraints = MappingProxyType({})

    @property
    def point_names(self):
        return tuple(self.points)

    @property
    def joints(self):
        """The elements that carry generalized coordinates."""
        return tuple(e for e in self.elements if e.nq > 0)

    @property
    def joint_names(self):
        return tuple(e.name for e in self.joints)

    @property
    def nq(self):
        return sum(e.nq for e in self.elements)

    def element(self, name):
        for e in self.elements:
            if e.name == name:
                return e
        names = ", ".join(self.frame_names[1:])
        raise ModelError(f"no element named {name!r}; elements are {names}")

    def slices(self):
        """``{joint name: slice}`` into the stacked coordinate vector."""
        out, start = {}, 0
        for e in self.joints:
            out[e.name] = slice(start, start + e.nq)
            start += e.nq
        return out

    def rest(self):
        """Stacked coordinates of the unloaded mechanism."""
        parts = [e.rest() for e in self.joints]
        return np.concatenate(parts) if parts else np.zeros(0)

    def split(self, qvec):
        """Stacked vector to ``{joint name: array}``."""
        qvec = np.asarray(qvec, dtype=float).ravel()
        return {name: qvec[s].copy() for name, s in self.slices().items()}

    def stack(self, per_joint, default=None):
        """``{joint name: coordinates}`` to a vector; missing joints from ``default`` or rest."""
        q = self.rest() if default is None else np.array(default, dtype=float)
        slices = self.slices()
        for name, values in per_joint.items():
            if name not in slices:
                raise ModelError(
                    f"initial guess for {name!r}: no such joint; joints are "
                    f"{', '.join(slices) or '(none)'}"
                )
            values = np.atleast_1d(np.asarray(values, dtype=float))
            s = slices[name]
            if values.size != s.stop - s.start:
                raise ModelError(
                    f"initial guess for {name!r} has {values.size} values; the joint has "
                    f"{s.stop - s.start} coordinates"
                )
            if not np.all(np.isfinite(values)):
                raise ModelError(f"initial guess for {name!r} must be finite")
            q[s] = values
        return q

    def stiffness_scale(self):
        """A characteristic stiffness (energy per rad^2) used to scale the solver's objective."""
        scale = 0.0
        for e in self.elements:
            if isinstance(e, Flexure):
                scale += e.EI / e.length
            elif isinstance(e, Pin):
                scale += e.stiffness
        return scale if scale > 0 else self._spare_stiffness()

    def _spare_stiffness(self):
        """The scale of a structure without elastic elements."""
        return 1.0

    def characteristic_length(self):
        """Sum of the element lengths (pins count zero); 1 if the chain has none."""
        total = sum(getattr(e, "length", 0.0) for e in self.elements)
        return total if total > 0 else 1.0

    def model(self):
        """The compiled symbolic model of this structure (cached: one graph per shape)."""
        key = self.structure()
        if key not in _MODELS:
            _MODELS[key] = self._model_class()(self)
        return _MODELS[key]


@dataclass(frozen=True)
class Chain(Assembly):
    """A serial chain from a base pose: the immutable description of a mechanism.

    Parameters
    ----------
    elements : sequence of Flexure, Link, Pin
        Base to tip. Each element's ``name`` names the frame at its far end.
    points : mapping of str to Point, optional
        Named points, each fixed in one frame (``"base"`` or an element name).
    base : Pose, optional
        Pose of the base frame in the world; default origin, along +x.
    """

    elements: tuple
    points: Mapping = field(default_factory=dict)
    base: Pose = Pose()

    def __post_init__(self):
        elements = tuple(self.elements)
        if not elements:
            raise ModelError("the chain has no elements; add at least one flexure, link or pin")
        seen = {"base"}
        for i, e in enumerate(elements):
            if not isinstance(e, ELEMENT_TYPES):
                raise ModelError(
                    f"chain element {i} is a {type(e).__name__}; use Flexure, Link or Pin"
                )
            check_name(e.name, f"chain element {i}: name")
            if e.name in seen:
                raise ModelError(
                    f"chain element {i}: the name {e.name!r} is used twice; frame names are unique"
                )
            seen.add(e.name)
        points = dict(self.points)
        for pname, pt in points.items():
            check_name(pname, "point name")
            if not isinstance(pt, Point):
                raise ModelError(f"point {pname!r} must be a Point(frame, at)")
            if pt.frame not in seen:
                raise ModelError(
                    f"point {pname!r} is on frame {pt.frame!r}, which does not exist; "
                    f"frames are {', '.join(sorted(seen))}"
                )
        if not isinstance(self.base, Pose):
            raise ModelError("base must be a Pose")
        for key in ("x", "y", "angle"):
            check_finite(getattr(self.base, key), f"base.{key}")
        object.__setattr__(self, "elements", elements)
        object.__setattr__(self, "points", MappingProxyType(points))

    @property
    def frame_names(self):
        return ("base",) + tuple(e.name for e in self.elements)

    def proximal_frames(self):
        """The frame each element starts from, in element order."""
        return self.frame_names[:-1]

    # -- parameters and structure ---------------------------------------------------------
    def structure(self):
        """Hashable key of everything that shapes the symbolic graph."""
        return (
            tuple((e.name, e.structure()) for e in self.elements),
            tuple((name, pt.frame) for name, pt in self.points.items()),
        )

    def parameters(self):
        """Numeric geometry/stiffness parameter vector: base pose, elements, points."""
        parts = [np.array([self.base.x, self.base.y, self.base.angle])]
        parts += [e.parameters() for e in self.elements]
        parts += [np.asarray(pt.at, dtype=float) for pt in self.points.values()]
        return np.concatenate(parts)

    def _model_class(self):
        return ChainModel


def compose(a, b):
    """SE(2) product of two ``(x, y, angle)`` poses (symbolic or numeric)."""
    c, s = ca.cos(a[2]), ca.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


@dataclass
class Serial:
    """What :func:`build_serial` adds up along one serial chain."""

    energy: object
    bodies: list  # (element, proximal pose, its q, its p): for gravity, on demand
    iq: int
    ip: int


def build_serial(chain, base, q, p, iq, ip, frames):
    r"""Add the world poses of ``chain``'s element frames to ``frames`` (a dict).

    The chain starts at the frame named ``base`` (already in ``frames``); its elements read
    coordinates from ``q[iq:]`` and parameters from ``p[ip:]``. Returns the elastic energy,
    the bodies (for :func:`mass_moment`), and where ``q`` and ``p`` continue.
    """
    pose = frames[base]
    energy, bodies = 0, []
    for e in chain.elements:
        pe, qe = p[ip:ip + e.n_parameters], q[iq:iq + e.nq]
        ip, iq = ip + e.n_parameters, iq + e.nq
        bodies.append((e, pose, qe, pe))
        pose = compose(pose, e.transform(qe, pe))
        frames[e.name] = pose
        energy = energy + e.energy(qe, pe)
    return Serial(energy, bodies, iq, ip)


def mass_moment(bodies):
    r"""Total mass and its world first moment :math:`\sum m_i c_i` (gravity's lever) of
    ``(element, proximal pose, q, p)`` bodies."""
    mass = mx = my = 0
    for e, pose, qe, pe in bodies:
        m, sx, sy = e.first_moment(qe, pe)
        c, s = ca.cos(pose[2]), ca.sin(pose[2])
        mass = mass + m
        mx = mx + m * pose[0] + c * sx - s * sy
        my = my + m * pose[1] + s * sx + c * sy
    return mass, (mx, my)


class Weighed:
    """``mass`` and ``first_moment`` of a model's ``_bodies``, built on first use: only a
    gravity load needs them, and they would double the cost of building a long chain."""

    _weighed = None

    @property
    def mass(self):
        return self._mass_moment()[0]

    @property
    def first_moment(self):
        return self._mass_moment()[1]

    def _mass_moment(self):
        if self._weighed is None:
            self._weighed = mass_moment(self._bodies)
        return self._weighed


class ChainModel(Weighed):
    r"""The symbolic model of one chain structure.

    Attributes
    ----------
    q, p : casadi.SX
        Stacked generalized coordinates and geometry/stiffness parameters.
    frames, points : dict of str to tuple of SX
        World poses ``(x, y, angle)`` of every frame and point.
    energy : casadi.SX
        Total elastic energy.
    mass, first_moment : casadi.SX
        Total mass and its world first moment :math:`(\sum m x_c, \sum m y_c)`, the lever of
        :class:`~sc_casadi.loads.Gravity` (built on first use).
    kinematics : casadi.Function
        ``kinematics(q, p) -> (frames 3 x n_frames, points 3 x n_points, energy)``.
    """

    def __init__(self, chain):
        self.frame_names = chain.frame_names
        self.point_names = chain.point_names
        self.joint_names = chain.joint_names
        self.nq = chain.nq
        self.q = ca.SX.sym("q", chain.nq)
        self.p = ca.SX.sym("p", chain.parameters().size)
        p = self.p
        self.frames = {"base": (p[0], p[1], p[2])}
        serial = build_serial(chain, "base", self.q, p, 0, 3, self.frames)
        self.energy, self._bodies = serial.energy, serial.bodies
        self.points = {}
        build_points(chain.points, p, serial.ip, self.frames, self.points)
        self.kinematics = kinematics_function(self)

    def evaluate(self, qvec, pvec):
        """Numeric world poses: ``({frame: Pose}, {point: Pose}, energy)``."""
        fr, pt, en = self.kinematics(qvec, pvec)
        fr, pt = np.array(fr), np.array(pt)
        frames = {n: Pose(*map(float, fr[:, i])) for i, n in enumerate(self.frame_names)}
        points = {n: Pose(*map(float, pt[:, i])) for i, n in enumerate(self.point_names)}
        return frames, points, float(en)


def build_points(points, p, ip, frames, out):
    """World poses of named points (their local ``at`` read from ``p[ip:]``) into ``out``."""
    for name, pt in points.items():
        out[name] = compose(frames[pt.frame], (p[ip], p[ip + 1], 0.0))
        ip += 2
    return ip


def kinematics_function(model):
    """The named Function ``kinematics(q, p) -> (frames, points, energy)`` of a model."""

    def stack(poses, names):
        if not names:
            return ca.SX(3, 0)
        return ca.horzcat(*[ca.vertcat(*poses[n]) for n in names])

    return ca.Function(
        "kinematics",
        [model.q, model.p],
        [stack(model.frames, model.frame_names), stack(model.points, model.point_names),
         model.energy],
        ["q", "p"],
        ["frames", "points", "energy"],
    )


# Symbolic models by chain structure: one graph serves every chain of the same shape.
_MODELS = {}
