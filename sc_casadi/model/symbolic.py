r"""The one symbolic builder: frames, points, energy, masses and constraints of an assembly.

Every assembly (a :class:`~sc_casadi.model.assembly.Chain` or a
:class:`~sc_casadi.model.mechanism.Mechanism`) is a tree of serial chains; its model is built
once per *structure* by :class:`SymbolicModel` and cached. Along each serial chain the pose of
frame :math:`j` is the product of the element transforms before it,

.. math::

    T_j(q) = T_{mount}\, T_{base}\, T_1(q_1)\, T_2(q_2) \cdots T_j(q_j),

and the elastic energy is the sum of the elements' energies plus the springs'. Lengths,
stiffnesses, poses and point coordinates are entries of the parameter vector ``p``
(:meth:`~sc_casadi.model.assembly.Chain.parameters`), never constants of the graph, so
one compiled model serves every assembly of the same shape.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Point
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=1)], points={"tip": Point("beam")})
>>> model = chain.model()
>>> frames, points, energy = model.evaluate([1.0], chain.parameters())
>>> round(points["tip"].angle, 12), round(energy, 12)       # q0 = tip angle, EI q0^2 / 2L
(1.0, 0.5)
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .se2 import Pose, PoseMap, compose

__all__ = ["SymbolicModel", "build_serial", "build_points", "mass_moment", "Serial",
           "element_inputs", "point_offsets"]


@dataclass
class Serial:
    """What :func:`build_serial` adds up along one serial chain."""

    energy: object
    bodies: list  # (element, proximal pose, its q, its p): for gravity, on demand
    lengths: list  # the parameters that are element lengths
    iq: int
    ip: int


def point_offsets(assembly):
    """``{point name: index of its first entry in assembly.parameters()}`` (the layout of
    :meth:`~sc_casadi.model.assembly.Chain.parameters` and of a mechanism's)."""
    ip, out = 3, {}
    for frame, _, chain in assembly.subchains():
        ip += (3 if frame is not None else 0) + sum(e.n_parameters for e in chain.elements)
        for name, pt in chain.points.items():
            out[name], ip = ip, ip + pt.n_parameters
    for name, pt in assembly.points.items():
        if name not in out:
            out[name], ip = ip, ip + pt.n_parameters
    return out


def element_inputs(assembly):
    """``{element name: indices into p}`` of what each element's ``transform`` reads: its
    own parameters, then (a split flexure) the ``s`` of the points leading its splits, so
    that a split moves with its point and one compiled graph serves every arc length."""
    leaders, _ = assembly.splits
    offsets = point_offsets(assembly) if any(leaders.values()) else {}
    ip, out = 3, {}
    for frame, _, chain in assembly.subchains():
        ip += 3 if frame is not None else 0
        for e in chain.elements:
            out[e.name] = list(range(ip, ip + e.n_parameters)) + [
                offsets[o] + 2 for o in leaders.get(e.name, ())]
            ip += e.n_parameters
        ip += sum(pt.n_parameters for pt in chain.points.values())
    return out


def build_serial(elements, base, q, p, iq, ip, frames, inputs=None):
    r"""Add the world poses of the element frames of one serial chain to ``frames``.

    The chain starts at the frame named ``base`` (already in ``frames``); its elements read
    coordinates from ``q[iq:]`` and parameters from ``p[ip:]`` (a split flexure also its
    split arc lengths, at the indices ``inputs[name]`` of :func:`element_inputs`). Returns
    the elastic energy, the bodies (for :func:`mass_moment`), the length parameters and
    where ``q`` and ``p`` continue.
    """
    pose = frames[base]
    energy, bodies, lengths = 0, [], []
    for e in elements:
        pe, qe = p[ip:ip + e.n_parameters], q[iq:iq + e.nq]
        if getattr(e, "splits", ()):
            pe = ca.vertcat(pe, *[p[i] for i in inputs[e.name][e.n_parameters:]])
        if e.has_length:
            lengths.append(pe[0])
        ip, iq = ip + e.n_parameters, iq + e.nq
        bodies.append((e, pose, qe, pe))
        pose = compose(pose, e.transform(qe, pe))
        frames[e.name] = pose
        energy = energy + e.energy(qe, pe)
    return Serial(energy, bodies, lengths, iq, ip)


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


def build_points(points, p, ip, frames, out, bodies=None):
    """World poses of named points (their local ``at`` read from ``p[ip:]``) into ``out``.

    A point along a flexure (``s`` set) starts from the flexure's section frame at arc length
    ``s`` (also a parameter), which needs the flexure's proximal pose, coordinates and
    parameters: ``bodies`` maps element names to ``(element, proximal pose, q, p)``.
    """
    for name, pt in points.items():
        if pt.s is None:
            frame = frames[pt.frame]
        else:
            e, pose, qe, pe = bodies[pt.frame]
            at = getattr(pt, "fraction", None)  # a station at a fixed share of its element
            if at is not None:
                frame = compose(pose, e.pose_at_fraction(qe, pe, at))
            elif getattr(e, "splits", ()):  # inside the stretch that holds it
                frame = compose(pose, e.pose_at(qe, pe, p[ip + 2], e.stretch_of(pt.s)))
            else:
                frame = compose(pose, e.pose_at(qe, pe, p[ip + 2]))
        out[name] = compose(frame, (p[ip], p[ip + 1], 0.0))
        ip += pt.n_parameters
    return ip


def _stack(poses, names):
    if not names:
        return ca.SX(3, 0)
    return ca.horzcat(*[ca.vertcat(*poses[n]) for n in names])


def name_symbols(model, assembly):
    """Give a symbolic ``model`` (planar or spatial) the frame, point and joint names of
    ``assembly``, its ``nq`` and the symbols ``q`` and ``p`` of its coordinates and
    parameters; returns ``(q, p)``."""
    model.frame_names = assembly.frame_names
    model.point_names = assembly.point_names
    model.joint_names = assembly.joint_names
    model.nq = assembly.nq
    model.q = ca.SX.sym("q", assembly.nq)
    model.p = ca.SX.sym("p", assembly.parameters().size)
    return model.q, model.p


class ConstrainedModel:
    """The stacked constraints of a symbolic model, planar (:class:`SymbolicModel`) or
    spatial (:class:`~sc_casadi.model.spatial_mechanism.SpatialMechanismModel`): residuals,
    which are equalities and angles, and the wrenches (``wrench_rows`` rows each, from the
    model's ``wrench_on_point``) the multipliers exert on each constraint's first point."""

    wrench_rows = 3

    def _constraints(self, assembly, p, ip):
        self.constraints = tuple(assembly.constraints.items())
        size = sum(c.size for _, c in self.constraints)
        nu = ca.SX.sym("nu", size)
        residuals, wrenches, equality, angle = [], [], [], []
        for _, con in self.constraints:
            pc = p[ip:ip + con.n_parameters]
            ip += con.n_parameters
            pa, pb = self.points[con.points_used[0]], con.partner(self.frames, self.points)
            wrenches.append(self.wrench_on_point(
                con, pa, pb, pc, nu[len(residuals):len(residuals) + con.size]))
            residuals += con.residual(pa, pb, pc)
            equality += [con.equality] * con.size
            angle += con.is_angle()
        self.residual = ca.vertcat(*residuals) if residuals else ca.SX(0, 1)
        self.equality = np.array(equality, dtype=bool)
        self.angle = np.array(angle, dtype=bool)
        self.constraint_residual = ca.Function(
            "constraint_residual", [self.q, p], [self.residual], ["q", "p"], ["residual"])
        self.constraint_wrench = ca.Function(
            "constraint_wrench", [self.q, p, nu],
            [ca.horzcat(*wrenches) if wrenches else ca.SX(self.wrench_rows, 0)],
            ["q", "p", "nu"], ["wrench"])


class SymbolicModel(ConstrainedModel):
    r"""The symbolic model of one assembly structure.

    Attributes
    ----------
    q, p : casadi.SX
        Stacked generalized coordinates and geometry/stiffness parameters.
    frames, points : dict of str to tuple of SX
        World poses ``(x, y, angle)`` of every frame and point.
    energy : casadi.SX
        Total elastic energy (elements and springs).
    mass, first_moment : casadi.SX
        Total mass and its world first moment :math:`(\sum m x_c, \sum m y_c)`, the lever of
        :class:`~sc_casadi.model.loads.Gravity` (built on first use: only gravity needs
        them, and they would double the cost of building a long chain).
    constraints : tuple of (name, constraint)
    residual : casadi.SX
        All constraint residuals stacked (closures and contacts, in order; empty for none).
    equality, angle : ndarray of bool
        Per residual: an equality (closure) rather than a contact; an angle (rad) rather
        than a length.
    constraint_residual : casadi.Function
        ``(q, p) -> residual``: the stacked residuals (a contact's is its gap).
    constraint_wrench : casadi.Function
        ``(q, p, nu) -> wrench`` (3 x constraints): the force and moment each constraint
        applies on its first point for multipliers ``nu``.
    length : casadi.SX
        The characteristic length (sum of element lengths, 1 if none) as a function of ``p``.
    kinematics : casadi.Function
        ``kinematics(q, p) -> (frames 3 x n_frames, points 3 x n_points, energy)``.
    """

    # The rows of one pose in ``kinematics`` (x, y, angle) and the results' mapping of them
    # (the spatial model's are 12 rows and Pose3Map).
    pose_rows = 3
    pose_map = PoseMap

    def __init__(self, assembly):
        q, p = name_symbols(self, assembly)
        self.frames = {"base": (p[0], p[1], p[2])}
        energy, self._bodies, lengths = 0, [], []
        self._along = {}  # element name -> its body, for points along flexures
        ip, iq = 3, 0
        points = {}
        inputs = element_inputs(assembly) if any(assembly.splits[0].values()) else None
        for frame, mount, chain in assembly.subchains():
            start = "base"
            if frame is not None:
                self.frames[frame] = compose(self.frames[mount], (p[ip], p[ip + 1], p[ip + 2]))
                ip, start = ip + 3, frame
            serial = build_serial(chain.elements, start, q, p, iq, ip, self.frames, inputs)
            energy = energy + serial.energy
            self._bodies += serial.bodies
            self._along.update({b[0].name: b for b in serial.bodies})
            lengths += serial.lengths
            ip, iq = serial.ip, serial.iq
            ip = build_points({n: assembly.points[n] for n in chain.points}, p, ip,
                              self.frames, points, self._along)
        extra = {n: pt for n, pt in assembly.points.items() if n not in points}
        ip = build_points(extra, p, ip, self.frames, points, self._along)
        self.points = {n: points[n] for n in assembly.point_names}
        for s in assembly.springs.values():
            energy = energy + s.energy(self.points[s.a], self.points[s.b], p[ip:ip + 2])
            ip += 2
        self.energy = energy
        self._constraints(assembly, p, ip)
        total = ca.sum1(ca.vertcat(0, *lengths))
        self.length = ca.if_else(total > 0, total, 1.0)
        self.kinematics = ca.Function(
            "kinematics", [q, p],
            [_stack(self.frames, self.frame_names), _stack(self.points, self.point_names),
             self.energy], ["q", "p"], ["frames", "points", "energy"])
        self._weighed = None

    def wrench_on_point(self, con, pa, pb, pc, nu):
        """The wrench on point a, (d r / d P_a)^T nu, with a symbol standing in for P_a."""
        sa = ca.SX.sym("pa", 3)
        ra = ca.vertcat(*con.residual(ca.vertsplit(sa), pb, pc))
        w = ca.mtimes(ca.jacobian(ra, sa).T, nu)
        return ca.substitute(w, sa, ca.vertcat(*pa))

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

    def evaluate(self, qvec, pvec):
        """Numeric world poses: ``({frame: Pose}, {point: Pose}, energy)``."""
        fr, pt, en = self.kinematics(qvec, pvec)
        fr, pt = np.array(fr), np.array(pt)
        frames = {n: Pose(*map(float, fr[:, i])) for i, n in enumerate(self.frame_names)}
        points = {n: Pose(*map(float, pt[:, i])) for i, n in enumerate(self.point_names)}
        return frames, points, float(en)
