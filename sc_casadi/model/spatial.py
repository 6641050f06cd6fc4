r"""Spatial flexures, links and pins in SE(3) chains: the smooth-curvature model in 3-D.

A spatial flexure is an inextensible, unshearable strip (Kirchhoff rod) of length :math:`L`
clamped in its proximal frame, its centreline along the local x axis, the section's axes
local y and z. Its pose obeys :math:`g' = g\,\hat\xi(s)` with the body twist
:math:`\xi = (u(s), e_1)`, :math:`u = (u_x, u_y, u_z)` the twist and the two bending
curvatures. Each field is a Legendre series with its own number of terms,

.. math::

    u_f(s) = u^0_f + \frac{1}{L}\sum_{k<n_f} q_{f,k}\, P_k(2 s / L - 1),\qquad
    f \in \{x, y, z\},

(:math:`u^0` the constant rest twist and curvature), the planar model's normalisation: the
in-plane strip (:math:`u_x = u_y = 0`) is the planar flexure with :math:`q` its z field's
coefficients. ``q`` is stacked twist, then y, then z. The elastic energy is in closed form
(Legendre orthogonality),

.. math::

    U = \frac12\int_0^L (u - u^0)^T C\, (u - u^0)\, ds
      = \sum_f \frac{C_f}{2L} \sum_k \frac{q_{f,k}^2}{2k + 1},\qquad
    C = \mathrm{diag}(GJ, EI_y, EI_z).

The pose has no closed form in 3-D: it is the product integral of the twist, computed by the
sixth-order Magnus integrator (Blanes, Casas & Ros) on ``steps`` equal sub-intervals, each
with the twists :math:`A_i = \hat\xi(s_a + c_i h)` at the three Gauss-Legendre points
:math:`c = 1/2 \mp \sqrt{15}/10, 1/2`:

.. math::

    \alpha_1 = h A_2,\ \alpha_2 = \tfrac{\sqrt{15}}{3} h (A_3 - A_1),\
    \alpha_3 = \tfrac{10}{3} h (A_3 - 2A_2 + A_1),\
    C_1 = [\alpha_1, \alpha_2],\ C_2 = -\tfrac{1}{60}[\alpha_1, 2\alpha_3 + C_1],

    \Omega = \alpha_1 + \tfrac{1}{12}\alpha_3
             + \tfrac{1}{240}[-20\alpha_1 - \alpha_3 + C_1,\ \alpha_2 + C_2],\qquad
    g(s_a + h) = g(s_a) \exp(\hat\Omega),

(written for :math:`g' = g\hat\xi`: the left-acting scheme of :math:`Y' = -\hat\xi Y` with
:math:`Y = g^{-1}`), with the closed-form exponential of :mod:`~sc_casadi.model.se3`. Every
step is exact CasADi SX in ``q`` and ``p``. The error per strip falls as ``steps^-6``
(``tests/test_spatial.py`` measures it): ``DEFAULT_STEPS`` puts it below 1e-10 of the length
up to a winding of a full turn, far below the basis's truncation error.

A rectangular section (:meth:`SpatialFlexure.from_section`): thickness ``t`` along local y
and width ``w`` along local z, :math:`EI_z = E w t^3/12` (the compliant bending, in the
local x-y plane, as in a planar model), :math:`EI_y = E t w^3/12`, and :math:`GJ` with the
Saint-Venant torsion constant of the rectangle, short side :math:`a`, long side :math:`b`,

.. math::

    J = \frac{a^3 b}{3}\Bigl[1 - \frac{192}{\pi^5}\frac{a}{b}
        \sum_{k\ \mathrm{odd}} \frac{\tanh(k\pi b / 2a)}{k^5}\Bigr]

(exact; :math:`a^3 b/3` for a thin strip, 0.1406 :math:`a^4` for a square).

Examples
--------
>>> from sc_casadi.model.spatial import SpatialChain, SpatialFlexure, SpatialPoint
>>> beam = SpatialFlexure("beam", length=1.0, GJ=1.0, EI_y=2.0, EI_z=1.0, n=(1, 1, 1))
>>> chain = SpatialChain([beam], points={"tip": SpatialPoint("beam")})
>>> frames, points, energy = chain.model().evaluate([0.0, 0.0, 1.0], chain.parameters())
>>> round(points["tip"].angle, 12), round(energy, 12)      # q_z = tip angle, EI q^2 / 2L
(1.0, 0.5)
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np
from numpy.polynomial import legendre as npleg

from ..cache import cached
from ..errors import ModelError
from .assembly import PointBase, SerialChain
from .checks import check_count, check_finite, check_name, check_nonnegative, check_positive
from .flexure import REFINE_BY, SPLIT_TOL, check_splits, first_peak
from .se3 import (
    POSE_ROWS,
    Pose3Map,
    bracket,
    compose3,
    dh_transform,
    exp_se3,
    pose_column,
    rotation_axis,
    rotation_rpy,
)
from .spatial_loads import SPATIAL_LOAD_TYPES
from .symbolic import name_symbols

__all__ = ["SpatialFlexure", "SpatialLink", "SpatialPin", "SpatialPoint", "SpatialChain",
           "SpatialModel", "SpatialBase", "DEFAULT_STEPS", "FIELDS", "torsion_constant",
           "torsion_stress_factor", "magnus_pose", "magnus_step", "magnus_twist", "twist_jacobian",
           "twist_jacobian_function", "SPATIAL_AXES", "MAGNUS_NODES", "steps_for",
           "STEPS_PER_TERM", "magnus_advance", "CALLED_STEPS_ABOVE", "FINER_STEPS"]

FIELDS = ("twist", "y", "z")
MAX_TERMS = 40
MAX_STEPS = 1000   # a flexure's Magnus steps, at most
# The truncation estimate's finer flexure integrates on this many times the steps (finer)
FINER_STEPS = 2
# Magnus steps per flexure (measured against an adaptive DOP853 integration of the same
# curvature, tests/test_spatial.py: the error falls as steps^-6; at 12 steps it is 1e-11 L
# for an in-plane strip whose tip turned 1 rad, 1e-10 L at 1.5 rad, 1.5e-9 L at 3 rad and
# 2e-8 L wound a full turn, with out-of-plane and twist terms 3e-8 L at 1.5 rad: far below
# the basis's truncation error, 1e-4 to 1e-6 L at n = 3 to 5). A flexure's default steps
# are steps_for(n): these 12 up to n = 5, more beyond (below), so a flexure given many terms
# gets the steps they need without asking.
DEFAULT_STEPS = 12
# Magnus steps per Legendre term beyond three (steps_for): the sixth-order steps resolve a
# term only while it is smooth over a step; with 12 steps whatever n, a unit strip under a
# tip force F L^2/EI = 1 got worse as terms were added past 6 (peak curvature off by 3.6e-6,
# 1.3e-5, 2.0e-4, 1.8e-3 at n = 6, 8, 10, 12 against reference/rod.py; the tip by 1.4e-10
# up to 6e-8 L), while 24, 48 and 48 steps gave 3.7e-7, 5.0e-8 and 4.6e-7 at n = 8, 10, 12.
# With this rule, a flexure's default and a refined one's (12, 18, 30, 42, 54 steps at n = 5,
# 6, 8, 10, 12), n: auto's steps
# give 3.9e-6, 2.2e-7, 1.1e-7, 2.2e-7 at n = 6 to 12, each estimate within a factor 2.
STEPS_PER_TERM = 6
# The Gauss-Legendre points of a Magnus step, as fractions of its length.
MAGNUS_NODES = (0.5 - math.sqrt(15) / 10, 0.5, 0.5 + math.sqrt(15) / 10)
# Above this many Magnus steps a flexure's pose is built from calls of one step Function
# (magnus_advance, SpatialFlexure.called_stations), not copies of the step: the copies'
# graph, and the exact Hessian through it, grow with the steps times the coordinates (a
# unit strip at n = 12 and 54 steps: 3.1 M SX instructions in its answer, 0.65 GB; at n = 16
# and 264 steps, where n: auto at 1e-8 ends, some 5 GB a structure), the calls' by a
# tenth of that (0.26 M instructions, 0.17 GB at n = 12 and 54 steps; 0.87 GB at n = 16 and
# 264), the same poses to rounding (the coordinates of an equilibrium to 3e-16). Up to it
# (every default steps up to n = 12, every shipped flexure) the copies stay: their graph
# is the faster one to evaluate and to compile. Compiled too, though the calls' library is
# the smaller (gcc -O1, n = 4 on 12 steps: 1.1 MB against 2.8 MB, 1.7 MB of C against
# 5.5 MB): the calls' path kernel took 7.7 to 10.1 ms from rest to F = EI/L^2 where the
# copies' took 0.76 to 1.8 ms, some 590 us an exact Hessian against 110 us (through call
# nodes the Hessian calls the step's forward-over-reverse derivative once per coordinate
# and step, 144 calls of some 2,500 lines of C, and its forward derivative 132 times: twice
# the copies' instructions, and the calls), and a verified solve 10.2 to 10.5 ms against
# 0.85 to 0.93 ms. Nor does the copies' larger code slow them in a solve: their compiled
# path kernel took the same time alone, inside a solve and right after a planar solve
# (10th percentiles 584, 584, 586 us).
CALLED_STEPS_ABOVE = 60


def steps_for(n):
    """The Magnus steps a spatial flexure of ``n`` terms per field (a tuple) is refined to
    at least: ``DEFAULT_STEPS``, or ``STEPS_PER_TERM`` per term beyond three of its largest
    field (the ``n + 2`` solve of a truncation estimate then has the finer pose, so the
    estimate also sees the coarse answer's pose-integration error).

    >>> steps_for((3, 3, 3)), steps_for((2, 4, 10))
    (12, 42)
    """
    return max(DEFAULT_STEPS, STEPS_PER_TERM * (max(n) - 3))


def torsion_constant(width, thickness, terms=25):
    r"""Saint-Venant torsion constant :math:`J` of a ``width`` x ``thickness`` rectangle
    (exact series, see the module docstring).

    >>> round(torsion_constant(1.0, 1.0), 6)
    0.140577
    """
    a, b = min(width, thickness), max(width, thickness)
    r = b / a
    total = sum(math.tanh(k * math.pi * r / 2) / k ** 5 for k in range(1, 2 * terms, 2))
    return a ** 3 * b / 3 * (1 - 192 / math.pi ** 5 / r * total)


def torsion_stress_factor(width, thickness, terms=25):
    r"""The largest torsional shear stress per unit rate of twist and shear modulus,
    :math:`\tau_{max} / (G u_x) = a\,[1 - \frac{8}{\pi^2}\sum_{k\ odd}
    \frac{1}{k^2\cosh(k\pi b / 2a)}]` (at the middle of a long side; ``a`` the short side).

    >>> round(torsion_stress_factor(1.0, 1.0), 4)     # square: 0.675 a
    0.6753
    """
    a, b = min(width, thickness), max(width, thickness)
    # (1 / cosh underflows to 0 for a long side beyond some 450 short sides: skip those)
    total = sum(1 / (k * k * math.cosh(k * math.pi * b / (2 * a)))
                for k in range(1, 2 * terms, 2) if k * math.pi * b / (2 * a) < 700)
    return a * (1 - 8 / math.pi ** 2 * total)


def _series(q, n, xi, length):
    """``(1/L) sum_k q_k P_k(xi)`` by the Legendre recurrence (SX)."""
    if n == 0:
        return 0.0
    total, p_prev, p_cur = q[0], 1.0, xi
    for k in range(1, n):
        total = total + q[k] * p_cur
        p_prev, p_cur = p_cur, ((2 * k + 1) * xi * p_cur - k * p_prev) / (k + 1)
    return total / length


def magnus_twist(u1, u2, u3, h):
    r"""The sixth-order Magnus twist :math:`\Omega = (\omega, v)` of one step of
    :math:`g' = g\hat\xi`, :math:`\xi = (u, e_1)`, over a sub-interval of length ``h``
    whose curvature at the three Gauss points :math:`c = 1/2 \mp \sqrt{15}/10, 1/2` is
    ``u1``, ``u2``, ``u3`` (3 x 1 SX each): the step is :math:`\exp(\hat\Omega)` (the
    module docstring's formula; :func:`magnus_step`).

    Examples
    --------
    >>> import casadi as ca
    >>> w, v = magnus_twist(*[ca.DM([0.0, 0.0, 1.0])] * 3, 1.0)  # constant: h u and h e_1
    >>> [float(x) + 0.0 for x in ca.vertcat(w, v).full().ravel()]
    [0.0, 0.0, 1.0, 1.0, 0.0, 0.0]
    """
    e1 = ca.DM([1.0, 0.0, 0.0])
    r15 = math.sqrt(15)
    # Y' = A Y with A = -xi: the twists enter negated, Omega_g = -Omega_Y.
    a1, a2, a3 = ((-u, -e1) for u in (u1, u2, u3))
    al1 = (h * a2[0], h * a2[1])
    al2 = (r15 / 3 * h * (a3[0] - a1[0]), r15 / 3 * h * (a3[1] - a1[1]))
    al3 = (10 / 3 * h * (a3[0] - 2 * a2[0] + a1[0]), 10 / 3 * h * (a3[1] - 2 * a2[1] + a1[1]))
    c1 = bracket(al1, al2)
    inner = bracket(al1, (2 * al3[0] + c1[0], 2 * al3[1] + c1[1]))
    c2 = (-inner[0] / 60, -inner[1] / 60)
    last = bracket((-20 * al1[0] - al3[0] + c1[0], -20 * al1[1] - al3[1] + c1[1]),
                   (al2[0] + c2[0], al2[1] + c2[1]))
    return tuple(-(al1[j] + al3[j] / 12 + last[j] / 240) for j in range(2))


def magnus_step(u1, u2, u3, h, coefficients=None):
    r"""One sixth-order Magnus step of :math:`g' = g\hat\xi`, :math:`\xi = (u, e_1)`, over a
    sub-interval of length ``h`` whose curvature at the three Gauss points
    :math:`c = 1/2 \mp \sqrt{15}/10, 1/2` is ``u1``, ``u2``, ``u3`` (3 x 1 SX each): the
    step's pose ``(R, p)`` (the module docstring's :math:`\exp(\hat\Omega)`, the twist
    :func:`magnus_twist`); ``coefficients`` as :func:`~sc_casadi.model.se3.exp_se3`'s.

    Examples
    --------
    >>> import casadi as ca
    >>> u = ca.SX.sym("u", 3)
    >>> tip = ca.Function("tip", [u], [magnus_step(u, u, u, 1.0)[1]])
    >>> # constant curvature: the step is exact, an arc of 1 rad (sin 1, 1 - cos 1, 0)
    >>> [round(float(x), 12) for x in tip([0.0, 0.0, 1.0]).full().ravel()]
    [0.841470984808, 0.459697694132, 0.0]
    """
    return exp_se3(*magnus_twist(u1, u2, u3, h), coefficients)


def magnus_pose(curvature, s0, s1, steps, step=magnus_step, nodes=MAGNUS_NODES):
    r"""The pose :math:`g(s_1)` relative to :math:`g(s_0)` of :math:`g' = g\hat\xi`,
    :math:`\xi(s) = (u(s), e_1)`, by ``steps`` sixth-order Magnus steps
    (:func:`magnus_step`); ``curvature(s)`` gives :math:`u(s)` (a 3 x 1 SX). Returns
    ``(R, p)`` and the list of step-end poses. ``step(u_1, ..., u_m, h)`` and ``nodes`` (its
    ``m`` points as fractions of a step) replace the scheme, for a comparison of schemes
    (``benchmarks/spatial.py``)."""
    h = (s1 - s0) / steps
    pose, stations = None, []
    for i in range(steps):
        sa = s0 + i * h
        step_pose = step(*(curvature(sa + c * h) for c in nodes), h)
        pose = step_pose if pose is None else compose3(pose, step_pose)
        stations.append(pose)
    return pose, stations


def magnus_advance():
    """``sc_magnus_advance: (R, x, u1, u2, u3, h) -> (R_next, x_next)``: the pose ``(R, x)``
    advanced by one Magnus step (:func:`magnus_step`) of length ``h`` whose curvature at the
    step's three Gauss points is ``u1, u2, u3`` (built once): what a flexure of many steps
    (:data:`CALLED_STEPS_ABOVE`) calls per step.

    >>> import casadi as ca
    >>> rot, pos = magnus_advance()(ca.DM.eye(3), ca.DM.zeros(3), *[[0.0, 0.0, 1.0]] * 3, 1.0)
    >>> [round(float(x), 12) for x in pos.full().ravel()]   # an arc of 1 rad
    [0.841470984808, 0.459697694132, 0.0]
    """
    def build():
        rot, pos, h = ca.SX.sym("R", 3, 3), ca.SX.sym("x", 3), ca.SX.sym("h")
        us = [ca.SX.sym(f"u{i + 1}", 3) for i in range(3)]
        out = compose3((rot, pos), magnus_step(*us, h))
        return ca.Function("sc_magnus_advance", [rot, pos, *us, h], list(out),
                           ["R", "x", "u1", "u2", "u3", "h"], ["R_next", "x_next"])

    return cached("model.magnus_advance", (), build)


@dataclass(frozen=True)
class SpatialElement:
    """What the elements of a spatial chain (:class:`SpatialFlexure`, :class:`SpatialLink`,
    :class:`SpatialPin`) share: a checked ``name`` and the words naming the element in its
    errors (``"link 'arm'"``), which each element's own ``_checks(where)`` is given."""

    name: str

    def __post_init__(self):
        where = f"{self.kind} {self.name!r}"
        check_name(self.name, f"{where}: name")
        self._checks(where)

    def rest_coordinates(self, p):
        """The element's coordinates at rest (:meth:`rest`) in terms of its parameters
        ``p`` (SX): what ``SpatialModel.rest_q`` stacks."""
        return ca.DM(self.rest())


@dataclass(frozen=True)
class SpatialFlexure(SpatialElement):
    """A spatial smooth-curvature flexure (see the module docstring).

    Parameters
    ----------
    name : str
    length, GJ, EI_y, EI_z : float
        Length and the section's torsional and two bending stiffnesses.
    n : int or tuple of three ints
        Legendre terms per field (twist, y, z); an int gives every field that many
        (0 switches a field off: a rigid twist or bending, an approximation whose error
        the truncation estimate measures, :meth:`with_terms`).
    rest_curvature : (k_twist, k_y, k_z)
        Constant rest twist and curvatures (1/length).
    steps : int, optional
        Magnus steps of the pose's product integral; by default those its ``n`` needs,
        :func:`steps_for` (``DEFAULT_STEPS`` up to five terms per field, more beyond), so
        the pose is as accurate as the basis at every ``n``. A number given is kept.
    E, G, width, thickness : float, optional
        The rectangular section the stiffnesses came from (for the stress).
    splits : tuple of float, default ()
        Interior arc lengths where the strip is split into *stretches*, each with its own
        series of ``n`` terms per field on :math:`[s_j, s_{j+1}]` (its length
        :math:`l_j` and :math:`2 (s - s_j)/l_j - 1` in the series in place of :math:`L` and
        :math:`2 s/L - 1`), the energy the stretches' sum and the pose their product. The
        chain sets them to the points along the strip (a point with ``s``), as a planar
        flexure's (:mod:`sc_casadi.model.flexure`), so a load there converges as a tip load
        does; ``q`` is the stretches' coefficients, base to tip, ``sum(n)`` each.
    """

    length: float
    GJ: float
    EI_y: float
    EI_z: float
    n: tuple = (3, 3, 3)
    rest_curvature: tuple = (0.0, 0.0, 0.0)
    steps: int | None = None
    E: float | None = None
    G: float | None = None
    width: float | None = None
    thickness: float | None = None
    allowable_stress: float | None = None
    splits: tuple = ()
    mass_per_length: float = 0.0

    kind = "flexure"
    model = "smooth_curvature"
    has_length = True
    n_parameters = 8

    def _checks(self, where):
        check_positive(self.length, f"{where}: length")
        for key in ("GJ", "EI_y", "EI_z"):
            check_positive(getattr(self, key), f"{where}: {key}")
        n = self.n
        if isinstance(n, Mapping):
            n = tuple(n.get(f, 0) for f in FIELDS)
        elif not isinstance(n, (tuple, list)):
            n = (n, n, n)
        if len(n) != 3:
            raise ModelError(f"{where}: n needs one count per field (twist, y, z), got {n!r}")
        n = tuple(check_count(k, f"{where}: n ({f})", 0, MAX_TERMS) for k, f in zip(n, FIELDS))
        if not any(n):
            raise ModelError(f"{where}: every field has n = 0; give at least one term")
        object.__setattr__(self, "n", n)
        rc = tuple(self.rest_curvature)
        if len(rc) != 3:
            raise ModelError(f"{where}: rest_curvature needs three values [k_twist, k_y, k_z]")
        object.__setattr__(self, "rest_curvature",
                           tuple(check_finite(v, f"{where}: rest_curvature") for v in rc))
        steps = steps_for(n) if self.steps is None else self.steps
        object.__setattr__(self, "steps", check_count(steps, f"{where}: steps", 1, MAX_STEPS))
        if self.allowable_stress is not None:
            check_positive(self.allowable_stress, f"{where}: allowable_stress")
        check_nonnegative(self.mass_per_length, f"{where}: mass_per_length")
        object.__setattr__(self, "splits", check_splits(self.splits, self.length, where))

    @classmethod
    def from_section(cls, name, length, E, width, thickness, G=None, nu=None, **kw):
        """Stiffnesses of a rectangular section: ``thickness`` along local y, ``width``
        along local z; ``G`` or ``nu`` (``G = E / (2 (1 + nu))``).

        >>> f = SpatialFlexure.from_section("s", 1.0, E=1e7, width=1.0, thickness=1.0, nu=0.0)
        >>> round(f.EI_z, 3), round(f.GJ, 1)
        (833333.333, 702885.1)
        """
        where = f"flexure {name!r}"
        E = check_positive(E, f"{where}: E")
        w = check_positive(width, f"{where}: width")
        t = check_positive(thickness, f"{where}: thickness")
        if (G is None) == (nu is None):
            raise ModelError(f"{where}: give the shear modulus G or Poisson's ratio nu (one)")
        if G is None:
            nu = check_finite(nu, f"{where}: nu")
            if not -1.0 < nu <= 0.5:
                raise ModelError(f"{where}: nu must be in (-1, 0.5], got {nu!r}")
            G = E / (2 * (1 + nu))
        G = check_positive(G, f"{where}: G")
        return cls(name, length, GJ=G * torsion_constant(w, t), EI_y=E * t * w ** 3 / 12,
                   EI_z=E * w * t ** 3 / 12, E=E, G=G, width=w, thickness=t, **kw)

    @property
    def nq(self):
        return sum(self.n) * self.stretches

    # -- stretches of a split strip (the planar flexure's split, model/flexure.py) ---------
    @property
    def stretches(self):
        """How many stretches the splits make (1 without splits)."""
        return len(self.splits) + 1

    @property
    def n_inputs(self):
        """Numbers :meth:`transform` reads: :meth:`parameters`, then the split arc lengths
        (the ``s`` of the points that split the strip, so a split moves with its point)."""
        return self.n_parameters + len(self.splits)

    def _plain(self):
        """One stretch: the same flexure unsplit (its methods run on a stretch's ``q`` and
        a ``p`` whose length is the stretch's)."""
        return replace(self, splits=()) if self.splits else self

    def _pieces(self, q, p):
        """``[(q_k, start_k, p_k)]`` of the stretches: ``p_k`` the stretch's parameters (its
        length first, kept above 1e-12 of the strip's). The splits are ``p[7:]``, or the
        points' ``s`` the model passes (:attr:`SpatialModel.inputs`)."""
        m, length = sum(self.n), p[0]
        given = p.shape[0] if hasattr(p, "shape") else len(p)
        if given < self.n_inputs:  # (the arc lengths are the points', never constants)
            raise ModelError(f"flexure {self.name!r} is split at {list(self.splits)}: its "
                             f"inputs are its {self.n_parameters} parameters and the split "
                             "arc lengths (SpatialModel.inputs)")
        cuts = [p[self.n_parameters + i] for i in range(len(self.splits))]
        bounds = [0.0] + cuts + [length]
        out = []
        for k in range(self.stretches):
            lk = ca.fmax(bounds[k + 1] - bounds[k], 1e-12 * length)
            out.append((q[k * m:(k + 1) * m], bounds[k],
                        ca.vertcat(lk, p[1:self.n_parameters])))
        return out

    def stretch_of(self, s):
        """The stretch that holds arc length ``s`` (a split point starts the stretch after
        it, as on a planar flexure: ``SPLIT_TOL`` of the length)."""
        tol = SPLIT_TOL * self.length
        return sum(1 for c in self.splits if c <= float(s) + tol)

    def stretch_bounds(self):
        """The arc lengths where the stretches start and end: ``[0, splits..., L]``."""
        return np.r_[0.0, np.asarray(self.splits, dtype=float), self.length]

    def with_terms(self, by):
        """The same flexure with ``by`` more terms in every field (at most ``MAX_TERMS``),
        and at least the Magnus steps the new ``n`` needs (:func:`steps_for`; more steps
        given are kept), as a planar flexure's quadrature nodes are raised with its ``n``.

        A field with no terms (held at its rest value) gets ``by`` too: holding it is an
        approximation of the strip, whose error the truncation estimate must see (a
        narrow strip with its twist held, twisted 0.21 rad by its loads, was said to be
        within 1e-3 with the twist's n + 2 still held: its estimate 5e-9 rad), and which
        ``n: auto`` and a design's refinement remove as they add terms.

        >>> SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, n=(0, 3, 4)).with_terms(2).n
        (2, 5, 6)
        """
        n = tuple(min(k + by, MAX_TERMS) for k in self.n)
        return replace(self, n=n, steps=max(self.steps, steps_for(n)))


    def finer(self):
        """The flexure a truncation estimate compares this one with
        (:func:`~sc_casadi.model.flexure.finer_model`): ``REFINE_BY`` more terms
        (:meth:`with_terms`) on ``FINER_STEPS`` times this flexure's Magnus steps (at
        least what the new ``n`` needs), so that the estimate, the difference of the two
        answers, holds this one's pose error too: it falls as steps^-6, so the finer pose
        keeps 1/64 of it (at ``steps_for(n + 2)``, only 12 steps more, it kept most of it:
        a strip bent hard at n = 12 on 54 steps was 6.3e-7 off while its estimate said
        1.9e-7)."""
        fine = self.with_terms(REFINE_BY)
        return replace(fine, steps=min(MAX_STEPS, max(fine.steps, FINER_STEPS * self.steps)))

    def padded(self, q, coarse):
        """Coordinates ``q`` of the flexure ``coarse`` (fewer terms) for this one, each
        field's new terms at zero."""
        q, out = np.asarray(q, dtype=float), []
        m = sum(coarse.n)
        for k in range(self.stretches):
            for f, part in enumerate(coarse._plain().split(q[k * m:(k + 1) * m])):
                out.append(np.r_[part, np.zeros(self.n[f] - len(part))])
        return np.concatenate(out)

    def structure(self):
        split = (("stretches", self.stretches),) if self.splits else ()
        return ("spatial_flexure", self.n, self.steps) + split

    @property
    def mass(self):
        return self.mass_per_length * self.length

    def parameters(self):
        """Length, GJ, EI_y, EI_z, the rest twist and curvatures, the mass per length."""
        return np.array([self.length, self.GJ, self.EI_y, self.EI_z, *self.rest_curvature,
                         self.mass_per_length])

    def rest(self):
        return np.zeros(self.nq)

    def elastic_scale(self):
        """The largest stiffness over the length: energy per rad^2 of a tip rotation."""
        return max(self.GJ, self.EI_y, self.EI_z) / self.length

    def extent(self):
        return self.length

    def split(self, q):
        """``q`` (twist, y, z stacked) as the three fields' coefficient lists (of one
        stretch: a split strip's ``q`` is its stretches', base to tip)."""
        out, i = [], 0
        for k in self.n:
            out.append(q[i:i + k])
            i += k
        return out

    def curvature(self, q, p, s):
        """:math:`u(s)` (3 x 1 SX) at arc length ``s``."""
        length = p[0]
        xi = 2.0 * s / length - 1.0
        parts = self.split(q)
        return ca.vertcat(*[p[4 + f] + _series(parts[f], self.n[f], xi, length)
                            for f in range(3)])

    def curvature_numeric(self, q, s):
        """:math:`u(s)` at arc lengths ``s`` (array), numpy: rows twist, y, z (on a split
        strip each ``s`` from the stretch that holds it)."""
        s = np.asarray(s, dtype=float)
        if self.splits:
            q, m, plain = np.asarray(q, dtype=float), sum(self.n), self._plain()
            bounds, out = self.stretch_bounds(), np.zeros((3, s.size))
            which = np.array([self.stretch_of(v) for v in s.ravel()], dtype=int)
            for k in range(self.stretches):
                sel = which == k
                if sel.any():
                    piece = replace(plain, length=float(bounds[k + 1] - bounds[k]))
                    out[:, sel] = piece.curvature_numeric(q[k * m:(k + 1) * m],
                                                          s.ravel()[sel] - bounds[k])
            return out
        xi = 2.0 * s / self.length - 1.0
        out = []
        for f, coef in enumerate(self.split(np.asarray(q, dtype=float))):
            base = self.rest_curvature[f] + np.zeros_like(xi)
            out.append(base + (npleg.legval(xi, coef) / self.length if len(coef) else 0.0))
        return np.array(out)

    @property
    def called_steps(self):
        """Whether its pose is built from calls of one step Function
        (:meth:`called_stations`): above ``CALLED_STEPS_ABOVE`` steps."""
        return self.steps > CALLED_STEPS_ABOVE

    def called_stations(self, q, p, s=None):
        """The poses at the ends of ``steps`` equal Magnus steps over ``[0, s]`` (default
        the whole strip) of one stretch, each step a call of :func:`magnus_advance` (the
        same operations as :func:`magnus_pose`'s copies, so the same poses to rounding).
        Over the whole strip the Gauss points have constant Legendre arguments: the series
        is then taken with numeric basis values, on a unit strip without rest curvature,
        and divided by the length, as :meth:`curvature` divides it."""
        whole = s is None
        s = p[0] if whole else s
        unit = ca.vertcat(1.0, p[1:4], ca.DM.zeros(3), p[7:])
        h, pose, out = s / self.steps, (ca.DM.eye(3), ca.DM.zeros(3)), []
        for i in range(self.steps):
            if whole:
                us = [p[4:7] + self.curvature(q, unit, (i + c) / self.steps) / p[0]
                      for c in MAGNUS_NODES]
            else:
                us = [self.curvature(q, p, (i + c) * h) for c in MAGNUS_NODES]
            # a call node (never inlined): the graph holds the call, not the step
            pose = tuple(magnus_advance().call([pose[0], pose[1], *us, h], False, True))
            out.append(pose)
        return out

    def transform(self, q, p):
        """The tip pose ``(R, p)`` in the proximal frame (the Magnus product integral; on a
        split strip the product of the stretches')."""
        if self.splits or self.called_steps:
            return self.stations(q, p)[-1]
        return magnus_pose(lambda s: self.curvature(q, p, s), 0.0, p[0], self.steps)[0]

    def stations(self, q, p):
        """The poses at the ends of the Magnus steps (the last is the tip; ``steps`` per
        stretch of a split strip; calls of one step above ``CALLED_STEPS_ABOVE`` steps,
        :meth:`called_stations`)."""
        if self.called_steps and not self.splits:
            return self.called_stations(q, p)
        if self.splits:
            plain, pose, out = self._plain(), None, []
            for qk, _, pk in self._pieces(q, p):
                steps = plain.stations(qk, pk)
                out += steps if pose is None else [compose3(pose, st) for st in steps]
                pose = out[-1]
            return out
        return magnus_pose(lambda s: self.curvature(q, p, s), 0.0, p[0], self.steps)[1]

    def pose_at(self, q, p, s, stretch=None):
        """The section's pose at arc length ``s`` (SX, may be a parameter): the product
        integral over ``[0, s]`` in ``steps`` steps. On a split strip the same inside the
        stretch ``stretch`` (default :meth:`stretch_of` of a numeric ``s``) from the pose
        where it starts: at a split point itself that pose."""
        if self.splits:
            symbolic = isinstance(s, (ca.SX, ca.MX)) and not s.is_constant()
            if stretch is None and symbolic:
                return self._pose_anywhere(q, p, s)
            k = self.stretch_of(float(s)) if stretch is None else stretch
            plain, pose = self._plain(), None
            pieces = self._pieces(q, p)
            for qk, _, pk in pieces[:k]:
                tip = plain.transform(qk, pk)
                pose = tip if pose is None else compose3(pose, tip)
            qk, start, pk = pieces[k]
            inner = plain.pose_at(qk, pk, s - start)
            return inner if pose is None else compose3(pose, inner)
        if self.called_steps:
            return self.called_stations(q, p, s)[-1]
        return magnus_pose(lambda t: self.curvature(q, p, t), 0.0, s, self.steps)[0]

    def twists(self, q, p, s=None, stretch=None):
        r"""The Magnus twists :math:`\Omega_k` (:func:`magnus_twist`, ``(omega, v)`` SX) whose
        exponentials, in order, multiply to the pose over :math:`[0, s]` (default the whole
        strip): :meth:`stations`' steps, or :meth:`pose_at`'s at ``s`` (in ``stretch`` of a
        split strip). None where the pose is not such a product in the graph: steps called
        as Functions (:meth:`called_steps`), a symbolic ``s`` on a split strip without its
        stretch. What the chain rule through the steps differentiates
        (:mod:`~sc_casadi.model.spatial_derivatives`)."""
        if self.called_steps:
            return None
        if self.splits:
            if stretch is None and s is not None:
                if isinstance(s, (ca.SX, ca.MX)) and not s.is_constant():
                    return None
                stretch = self.stretch_of(float(s))
            plain, pieces, out = self._plain(), self._pieces(q, p), []
            last = self.stretches - 1 if stretch is None else stretch
            for qk, _, pk in pieces[:last]:
                out += plain.twists(qk, pk)
            qk, start, pk = pieces[last]
            return out + plain.twists(qk, pk, None if s is None else s - start)
        s = p[0] if s is None else s
        h = s / self.steps
        return [magnus_twist(*(self.curvature(q, p, (i + c) * h) for c in MAGNUS_NODES), h)
                for i in range(self.steps)]

    def _pose_anywhere(self, q, p, s):
        """:meth:`pose_at` of a symbolic ``s`` on a split strip: each stretch's pose at
        ``s`` (clamped into it), the one that holds ``s`` selected."""
        pieces = self._pieces(q, p)
        out = None
        for k in reversed(range(self.stretches)):
            start, lk = pieces[k][1], pieces[k][2][0]
            pose = self.pose_at(q, p, start + ca.fmin(ca.fmax(s - start, 0.0), lk), k)
            if out is None:
                out = pose
            else:
                ahead = s >= start + lk
                out = tuple(ca.if_else(ahead, a, b) for a, b in zip(out, pose))
        return out

    def energy(self, q, p):
        if self.splits:
            plain = self._plain()
            return sum(plain.energy(qk, pk) for qk, _, pk in self._pieces(q, p))
        length, total = p[0], 0
        for f, part in enumerate(self.split(q)):
            for k in range(self.n[f]):
                total = total + p[1 + f] * part[k] ** 2 / (2 * k + 1)
        return total / (2 * length)

    def first_moment(self, q, p):
        r"""Mass :math:`\rho L` and first moment :math:`\rho\int_0^L r(s)\,ds` in the
        proximal frame (self weight): on every Magnus step :math:`[s_a, s_a + h]` the
        three-point Gauss rule, the position at each node :math:`s_a + c_j h` one Magnus
        step of :math:`c_j h` from the step's start (sixth order, as the pose); per stretch
        of a split strip, each placed at the pose where it starts."""
        rho = p[7]
        if self.splits:
            plain, pose, total = self._plain(), None, ca.DM.zeros(3)
            for qk, _, pk in self._pieces(q, p):
                mk, sk = plain.first_moment(qk, pk)
                total = total + (sk if pose is None else mk * pose[1] + ca.mtimes(pose[0], sk))
                tip = plain.transform(qk, pk)
                pose = tip if pose is None else compose3(pose, tip)
            return rho * p[0], total
        length = p[0]
        h = length / self.steps
        nodes, weights = npleg.leggauss(3)
        starts = [None] + self.stations(q, p)[:-1]
        total = ca.DM.zeros(3)
        for i, start in enumerate(starts):
            sa = i * h
            for c, w in zip((nodes + 1) / 2, weights / 2):
                rel = magnus_pose(lambda t: self.curvature(q, p, t), sa, sa + c * h, 1)[0]
                node = rel if start is None else compose3(start, rel)
                total = total + w * h * node[1]
        return rho * length, rho * total

    def stress(self, q, num=401):
        r"""The stress along the strip of a rectangular section (numpy; None without one).

        Normal stress from both bendings at the worst corner,
        :math:`\sigma = E(|u_y - u^0_y| w/2 + |u_z - u^0_z| t/2)`, torsional shear
        :math:`\tau = G |u_x - u^0_x|\, k(w, t)` (:func:`torsion_stress_factor`), and the
        equivalent (von Mises) stress :math:`\sqrt{\sigma^2 + 3\tau^2}`: a conservative
        bound (the largest shear sits mid-side, the largest normal stress at a corner).
        Returns ``{"s", "sigma", "tau", "equivalent"}`` at ``num`` stations, and the two
        bendings' parts of ``sigma``: ``sigma_y`` :math:`= E|u_y - u^0_y| w/2` and
        ``sigma_z`` :math:`= E|u_z - u^0_z| t/2`.
        """
        s = np.linspace(0.0, self.length, num)
        u = self.curvature_numeric(q, s) - np.array(self.rest_curvature)[:, None]
        out = self._section_stress(u)
        return None if out is None else {"s": s, **out}

    def _section_stress(self, u):
        """``{"sigma", "tau", "equivalent", "sigma_y", "sigma_z"}`` of the curvatures
        ``u - u0`` (3 x k); None without a section (see :meth:`stress`)."""
        if self.E is None or self.width is None or self.thickness is None or self.G is None:
            return None
        sigma = self.E * (np.abs(u[1]) * self.width / 2 + np.abs(u[2]) * self.thickness / 2)
        sigma_y = self.E * np.abs(u[1]) * self.width / 2
        sigma_z = self.E * np.abs(u[2]) * self.thickness / 2
        tau = self.G * np.abs(u[0]) * torsion_stress_factor(self.width, self.thickness)
        return {"sigma": sigma, "tau": tau, "equivalent": np.sqrt(sigma ** 2 + 3 * tau ** 2),
                "sigma_y": sigma_y, "sigma_z": sigma_z}

    def peak_stations(self, q):
        r"""``(s, u - u0)``: the arc lengths, and the curvatures there, where every peak
        :meth:`stress_summary` reports may sit: per stretch its two ends (both sides of a
        split, where the curvature jumps) and the real roots in it of the derivatives of
        the polynomials :math:`u_y^2 + u_z^2`, :math:`u_x^2` and, with a section,
        :math:`\sigma_\pm^2` and :math:`\sigma_\pm^2 + 3\tau^2`,
        :math:`\sigma_\pm = E(u_y w/2 \pm u_z t/2)` (:math:`|a| + |b| = \max |a \pm b|`),
        so that the largest over them is the exact peak (in the stretch's
        :math:`\xi = 2(s - s_j)/l_j - 1`)."""
        q, m, plain = np.asarray(q, dtype=float).ravel(), sum(self.n), self._plain()
        bounds = self.stretch_bounds()
        section = self._section_stress(np.zeros((3, 1))) is not None
        out_s, out_u = [], []
        for k in range(self.stretches):
            lk = bounds[k + 1] - bounds[k]
            parts = [np.asarray(c, dtype=float) / lk for c in plain.split(q[k * m:(k + 1) * m])]
            size = max(1, max(len(c) for c in parts))
            x, y, z = (np.r_[c, np.zeros(size - len(c))] for c in parts)
            polys = [npleg.legadd(npleg.legmul(y, y), npleg.legmul(z, z)), npleg.legmul(x, x)]
            if section:
                shear = (self.G * torsion_stress_factor(self.width, self.thickness)) ** 2
                for sign in (1.0, -1.0):
                    sig = self.E * (y * self.width / 2 + sign * z * self.thickness / 2)
                    polys += [npleg.legmul(sig, sig),
                              npleg.legadd(npleg.legmul(sig, sig), 3 * shear * npleg.legmul(x, x))]
            xi = [np.array([-1.0, 1.0])]
            for poly in polys:
                d = npleg.legtrim(npleg.legder(poly), tol=0)
                if len(d) > 1:
                    r = npleg.legroots(d)
                    r = r.real[(np.abs(r.imag) <= 1e-9) & (np.abs(r.real) <= 1.0)]
                    xi.append(r)
            xi = np.unique(np.concatenate(xi))
            out_s.append(bounds[k] + (xi + 1.0) * lk / 2)
            out_u.append(np.array([npleg.legval(xi, c) for c in (x, y, z)]))
        return np.concatenate(out_s), np.concatenate(out_u, axis=1)

    def stress_summary(self, q, num=401):
        """The ``flexures`` entry of an equilibrium (:class:`SpatialFlexureStress`): its
        peaks exact, over ``num`` stations and :meth:`peak_stations`."""
        s = np.linspace(0.0, self.length, num)
        u = self.curvature_numeric(q, s) - np.array(self.rest_curvature)[:, None]
        sp, up = self.peak_stations(q)
        s, u = np.r_[s, sp], np.c_[u, up]
        bend, at_bend = first_peak(np.hypot(u[1], u[2]), s)
        out = self._section_stress(u)
        if out is None:
            return SpatialFlexureStress(self.name, bend, at_bend,
                                        float(np.max(np.abs(u[0]))), None, None, None, None,
                                        False)
        peak, at_peak = first_peak(out["equivalent"], s)
        allow = self.allowable_stress
        safety = None if allow is None or peak <= 0 else allow / peak
        return SpatialFlexureStress(self.name, bend, at_bend,
                                    float(np.max(np.abs(u[0]))), float(np.max(out["sigma"])),
                                    float(np.max(out["tau"])), peak, safety,
                                    bool(allow is not None and peak > allow * (1 + 1e-9)),
                                    at_s_stress=at_peak)


@dataclass(frozen=True)
class SpatialFlexureStress:
    r"""A spatial flexure's peaks: bending curvature :math:`\sqrt{u_y^2 + u_z^2}` (1/length)
    and its arc length, twist rate, the largest normal (both bendings at a corner) and
    shear (torsion) stresses, and the equivalent stress
    :math:`\sqrt{\sigma^2 + 3\tau^2}` (a conservative von Mises bound) with its safety
    factor against ``allowable_stress``."""

    name: str
    max_curvature: float
    at_s: float
    max_twist_rate: float
    max_normal_stress: float | None
    max_shear_stress: float | None
    max_stress: float | None
    safety_factor: float | None
    over_allowable: bool
    at_s_stress: float | None = None

    def as_dict(self):
        out = {"max_curvature": self.max_curvature, "at_s": self.at_s,
               "max_twist_rate": self.max_twist_rate,
               "max_normal_stress": self.max_normal_stress,
               "max_shear_stress": self.max_shear_stress, "max_stress": self.max_stress,
               "stress_at_s": self.at_s_stress, "safety_factor": self.safety_factor,
               "over_allowable": self.over_allowable}
        if self.max_stress is None:
            out["note"] = ("no section: give E, G (or nu), width and thickness for the "
                           "stress")
        return out


@dataclass(frozen=True)
class SpatialLink(SpatialElement):
    """A rigid link: ``length`` along local x, or standard Denavit-Hartenberg parameters
    ``dh = (d, theta_deg, a, alpha_deg)``: :math:`Rot_z(\\theta) Trans_z(d) Trans_x(a)
    Rot_x(\\alpha)`. A ``mass`` at ``com`` (proximal-frame coordinates, default the
    middle of the offset) for gravity."""

    length: float | None = None
    dh: tuple | None = None
    mass: float = 0.0
    com: tuple | None = None

    kind = "link"
    nq = 0
    n_parameters = 8
    has_length = True

    def _checks(self, where):
        if (self.length is None) == (self.dh is None):
            raise ModelError(f"{where}: give either length or dh (d, theta_deg, a, alpha_deg)")
        if self.length is not None:
            check_positive(self.length, f"{where}: length")
        else:
            if len(self.dh) != 4:
                raise ModelError(f"{where}: dh needs four numbers (d, theta_deg, a, alpha_deg)")
            object.__setattr__(self, "dh", tuple(check_finite(v, f"{where}: dh") for v in self.dh))
        check_nonnegative(self.mass, f"{where}: mass")
        if self.com is not None:
            if len(self.com) != 3:
                raise ModelError(f"{where}: com needs three coordinates [x, y, z]")
            object.__setattr__(self, "com", tuple(check_finite(v, f"{where}: com")
                                                  for v in self.com))

    def _dh(self):
        if self.dh is None:
            return (0.0, 0.0, float(self.length), 0.0)
        d, th, a, al = self.dh
        return (d, math.radians(th), a, math.radians(al))

    def structure(self):
        return ("spatial_link",)

    def parameters(self):
        d, th, a, al = self._dh()
        com = self.com
        if com is None:  # the middle of the offset from the proximal origin
            com = (0.5 * a * math.cos(th), 0.5 * a * math.sin(th), 0.5 * d)
        return np.array([d, th, a, al, self.mass, *com])

    def rest(self):
        return np.zeros(0)

    def elastic_scale(self):
        return 0.0

    def extent(self):
        d, _, a, _ = self._dh()
        return abs(a) + abs(d)

    def transform(self, q, p):
        return dh_transform(p[0], p[1], p[2], p[3])

    def twists(self, q, p, s=None, stretch=None):
        """No twists: the link's transform does not move with ``q``."""
        return []

    def energy(self, q, p):
        return 0.0

    def first_moment(self, q, p):
        """Mass and its first moment in the proximal frame."""
        return p[4], p[4] * ca.vertcat(p[5], p[6], p[7])


@dataclass(frozen=True)
class SpatialPin(SpatialElement):
    """A revolute joint about ``axis`` (its frame, normalised), optional torsional
    ``stiffness`` about ``rest_angle_deg``; one coordinate, the angle (rad)."""

    axis: tuple = (0.0, 0.0, 1.0)
    stiffness: float = 0.0
    rest_angle_deg: float = 0.0

    kind = "pin"
    nq = 1
    n_parameters = 5
    has_length = False

    def _checks(self, where):
        if len(self.axis) != 3:
            raise ModelError(f"{where}: axis needs three components [ax, ay, az]")
        axis = np.array([check_finite(v, f"{where}: axis") for v in self.axis])
        norm = float(np.linalg.norm(axis))
        if norm == 0.0:
            raise ModelError(f"{where}: axis is zero; give a direction such as [0, 0, 1]")
        object.__setattr__(self, "axis", tuple(float(v) for v in axis / norm))
        check_nonnegative(self.stiffness, f"{where}: stiffness")
        check_finite(self.rest_angle_deg, f"{where}: rest_angle_deg")

    def structure(self):
        return ("spatial_pin",)

    def parameters(self):
        return np.array([*self.axis, self.stiffness, math.radians(self.rest_angle_deg)])

    def rest(self):
        return np.array([math.radians(self.rest_angle_deg)])

    def rest_coordinates(self, p):
        """The rest angle, the parameter ``p[4]`` (rad): a design may vary it."""
        return p[4]

    def elastic_scale(self):
        return self.stiffness

    def extent(self):
        return 0.0

    def transform(self, q, p):
        return rotation_axis([p[0], p[1], p[2]], q[0]), ca.DM.zeros(3)

    def twists(self, q, p, s=None, stretch=None):
        """``[(axis angle, 0)]``: the transform is its exponential (Rodrigues)."""
        return [(ca.vertcat(*[p[i] * q[0] for i in range(3)]), ca.DM.zeros(3))]

    def energy(self, q, p):
        return 0.5 * p[3] * (q[0] - p[4]) ** 2

    def first_moment(self, q, p):
        return 0.0, ca.DM.zeros(3)


@dataclass(frozen=True)
class SpatialPoint(PointBase):
    """A point at ``at = (x, y, z)`` of frame ``frame``; with ``s`` the frame names a
    flexure and the point sits in its section at arc length ``s`` (splitting it there, as
    a planar :class:`~sc_casadi.model.assembly.Point` does)."""

    frame: str
    at: tuple = (0.0, 0.0, 0.0)
    s: float | None = None

    dims = 3
    needs = "three coordinates [x, y, z]"


@dataclass(frozen=True)
class SpatialBase:
    """The base frame's pose: position and roll, pitch, yaw (degrees, about the fixed world
    axes x, then y, then z: ``R = Rz(yaw) Ry(pitch) Rx(roll)``)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    rpy_deg: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for k in ("x", "y", "z"):
            check_finite(getattr(self, k), f"base.{k}")
        if len(self.rpy_deg) != 3:
            raise ModelError("base.rpy_deg needs three angles [roll, pitch, yaw]")
        object.__setattr__(self, "rpy_deg", tuple(check_finite(v, "base.rpy_deg")
                                                  for v in self.rpy_deg))

    def parameters(self):
        return np.array([self.x, self.y, self.z, *(math.radians(a) for a in self.rpy_deg)])


SPATIAL_ELEMENT_TYPES = (SpatialFlexure, SpatialLink, SpatialPin)


@dataclass(frozen=True)
class SpatialChain(SerialChain):
    """A serial chain of spatial flexures, links and pins from a base pose.

    The same interface as :class:`~sc_casadi.model.assembly.Chain` (names, stacked
    coordinates, ``parameters()``, ``structure()``, ``model()``), so every solver of the
    project takes it; its frames and points are SE(3) poses
    (:class:`~sc_casadi.model.se3.Pose3`).
    """

    elements: tuple
    points: Mapping = field(default_factory=dict)
    base: SpatialBase = SpatialBase()

    space = "spatial"
    load_types = SPATIAL_LOAD_TYPES
    element_types = SPATIAL_ELEMENT_TYPES
    element_words = "SpatialFlexure, SpatialLink or SpatialPin"
    point_type = SpatialPoint
    structure_head = ("spatial",)

    def check_base(self):
        if not isinstance(self.base, SpatialBase):
            raise ModelError("base must be a SpatialBase")

    def base_parameters(self):
        """Base pose (x, y, z, roll, pitch, yaw in rad)."""
        return self.base.parameters()

    def model(self):
        """The compiled symbolic model of this structure (cached)."""
        return cached("model.spatial", self.structure(), lambda: SpatialModel(self))


def _product(upstream, twists, before, after, start=None):
    """``upstream`` (a frame's :attr:`SpatialModel.products`) extended by an element's
    factors: ``(Omega, pose before, pose after)`` for each twist of ``twists``, the world
    poses ``before`` and ``after`` each exponential; where those are None, composed from
    ``start`` (a point inside a flexure: poses only the chain rule reads). None where
    ``upstream`` or ``twists`` is (no product of exponentials in the graph)."""
    if upstream is None or twists is None:
        return None
    if before is None:
        before, after, pose = [], [], start
        for w, v in twists:
            before.append(pose)
            pose = compose3(pose, exp_se3(w, v))
            after.append(pose)
    return upstream + tuple((ca.vertcat(w, v), b, a)
                            for (w, v), b, a in zip(twists, before, after))


def _stack(poses, names):
    if not names:
        return ca.SX(POSE_ROWS, 0)
    return ca.horzcat(*[pose_column(poses[n]) for n in names])


class SpatialModel:
    r"""The symbolic model of one spatial chain structure: world poses ``(R, p)`` of every
    frame and point, the elastic energy, and the rotation at every station from the base
    to each frame (for :class:`~sc_casadi.model.spatial_loads.SpatialMoment`'s winding).

    ``kinematics(q, p) -> (frames 12 x n, points 12 x n, energy)``, each column a pose's
    x, y, z and its rotation row-major; ``pose_rows = 12``, ``pose_map`` builds the
    results' mappings (:class:`~sc_casadi.model.se3.Pose3Map`).
    """

    pose_rows = POSE_ROWS
    pose_map = Pose3Map

    def __init__(self, chain):
        q, p, base = self._begin(chain)
        energy, lengths, bodies, along = 0, [], [], {}
        pose, rots = base, [base[0]]
        ip, iq = 6, 0
        # what each element reads of p: its parameters (and a split flexure's arc lengths)
        self.inputs = {}
        leaders, stretch_of = chain.splits
        # the s entry of every point in p (a split flexure reads its leaders')
        at_s, jp = {}, 6 + sum(e.n_parameters for e in chain.elements)
        for name, pt in chain.points.items():
            at_s[name], jp = jp + 3, jp + pt.n_parameters
        for e, prox in zip(chain.elements, chain.proximal_frames()):
            pe, qe = p[ip:ip + e.n_parameters], q[iq:iq + e.nq]
            if getattr(e, "splits", ()):
                pe = ca.vertcat(pe, *[p[at_s[o]] for o in leaders[e.name]])
            self.inputs[e.name] = pe
            ip, iq = ip + e.n_parameters, iq + e.nq
            bodies.append((e, pose, pe, qe))
            along[e.name] = (e, prox, qe, pe)
            before = pose
            if isinstance(e, SpatialFlexure):
                lengths.append(pe[0])
                world = [compose3(pose, st) for st in e.stations(qe, pe)]
                rots = rots + [w[0] for w in world]
                pose = world[-1]
            else:
                if isinstance(e, SpatialLink):
                    lengths.append(ca.fabs(pe[0]) + ca.fabs(pe[2]))
                pose = compose3(pose, e.transform(qe, pe))
                rots = rots + [pose[0]]
                world = [pose]
            self.products[e.name] = _product(self.products[prox], e.twists(qe, pe),
                                             [before] + world[:-1], world)
            self.frames[e.name] = pose
            self.stations[e.name] = rots
            energy = energy + e.energy(qe, pe)
        self.points = {}
        for name, pt in chain.points.items():
            self.place_point(name, pt, p[ip:ip + pt.n_parameters], along, stretch_of.get(name))
            ip += pt.n_parameters
        self._finish(energy, bodies, lengths)

    def place_point(self, name, pt, pp, along, stretch=None):
        """Enter point ``name`` (``pt``, its numbers ``pp``: ``at``, then ``s``) into
        ``points`` and ``stations``: at ``at`` of its frame, or of the section at arc length
        ``s`` of the flexure ``along[pt.frame] = (element, proximal frame, q, p)`` (in its
        ``stretch`` of a split flexure)."""
        if pt.s is None:
            frame = self.frames[pt.frame]
            self.stations[name] = self.stations[pt.frame]
            self.products[name] = self.products.get(pt.frame)
        else:
            e, prox, qe, pe = along[pt.frame]
            frame = compose3(self.frames[prox], e.pose_at(qe, pe, pp[3], stretch))
            self.stations[name] = self.stations[prox] + [frame[0]]
            self.products[name] = _product(self.products.get(prox),
                                           e.twists(qe, pe, pp[3], stretch), None, None,
                                           self.frames[prox])
        at = ca.vertcat(pp[0], pp[1], pp[2])
        self.points[name] = (frame[0], frame[1] + ca.mtimes(frame[0], at))

    def _begin(self, assembly):
        """The names, the symbols ``q`` and ``p`` of ``assembly`` and its base frame, the
        pose ``(R, p)`` its first six parameters place (x, y, z, roll, pitch, yaw)."""
        q, p = name_symbols(self, assembly)
        base = (rotation_rpy(p[3], p[4], p[5]), ca.vertcat(p[0], p[1], p[2]))
        self.frames = {"base": base}
        self.stations = {"base": [base[0]]}
        self.products = {"base": ()}
        return q, p, base

    def _finish(self, energy, bodies, lengths):
        """The energy, the bodies (for mass and first moment), the characteristic length
        (the sum of ``lengths``, 1 without any) and the ``kinematics`` function."""
        self.energy = energy
        self._bodies = bodies
        total = ca.sum1(ca.vertcat(0, *lengths))
        self.length = ca.if_else(total > 0, total, 1.0)
        self.kinematics = ca.Function(
            "kinematics", [self.q, self.p],
            [_stack(self.frames, self.frame_names), _stack(self.points, self.point_names),
             self.energy], ["q", "p"], ["frames", "points", "energy"])
        # The rest state, one definition for every user: each element's rest coordinates
        # (a pin at its rest angle, a flexure at its rest curvature, q = 0 of its series),
        # as SX in p; at the assembly's own p it is ``assembly.rest()``, where the solve
        # starts and the potentials are zero. The bodies hold (element, pose, p, ...).
        rest = [b[0].rest_coordinates(b[2]) for b in bodies if b[0].nq]
        self.rest_q = ca.vertcat(*rest) if rest else ca.SX(0, 1)
        self._rest = {}

    def rest_rotation(self, name):
        """The world rotation of frame or point ``name`` in the unloaded assembly (SX in
        p): its rotation at ``rest_q``, every pin at its rest angle."""
        if name not in self._rest:
            pose = self.frames.get(name) or self.points[name]
            self._rest[name] = ca.substitute(pose[0], self.q, self.rest_q)
        return self._rest[name]

    @property
    def mass(self):
        return sum((e.first_moment(qe, pe)[0] for e, _, pe, qe in self._bodies), 0)

    @property
    def first_moment(self):
        """:math:`\\sum_b m_b c_b` in world coordinates (links' masses, flexures' self
        weight)."""
        total = ca.DM.zeros(3)
        for e, pose, pe, qe in self._bodies:
            m, sm = e.first_moment(qe, pe)
            total = total + m * pose[1] + ca.mtimes(pose[0], sm)
        return total

    def evaluate(self, qvec, pvec):
        """Numeric world poses: ``({frame: Pose3}, {point: Pose3}, energy)``."""
        fr, pt, en = self.kinematics(qvec, pvec)
        frames = Pose3Map({n: i for i, n in enumerate(self.frame_names)}, np.array(fr))
        points = Pose3Map({n: i for i, n in enumerate(self.point_names)},
                          np.array(pt).reshape(POSE_ROWS, -1))
        return dict(frames), dict(points), float(en)


SPATIAL_AXES = ("x", "y", "z", "rx", "ry", "rz")


def twist_jacobian(model, name):
    r"""The 6 x nq Jacobian of frame or point ``name`` (SX): rows :math:`\partial p/\partial
    q` and the world angular velocity per coordinate, :math:`\omega_i = \mathrm{vee}(
    \partial R/\partial q_i\, R^T)`: the order x, y, z, rx, ry, rz of the 6 x 6 stiffness."""
    rot, pos = model.points[name] if name in model.points else model.frames[name]
    q = model.q
    dr = ca.jacobian(ca.vec(rot), q)  # column-major entries of R
    rows = []
    for i in range(model.nq):
        d = ca.mtimes(ca.reshape(dr[:, i], 3, 3), rot.T)
        rows.append(ca.vertcat(d[2, 1], d[0, 2], d[1, 0]))
    omega = ca.horzcat(*rows) if rows else ca.SX(3, 0)
    return ca.vertcat(ca.jacobian(pos, q), omega)


def twist_jacobian_function(chain, name):
    """``(q, p) -> J`` (6 x nq) of ``name`` (:func:`twist_jacobian`), cached per
    structure."""
    def build():
        model = chain.model()
        return ca.Function("twist_jacobian", [model.q, model.p], [twist_jacobian(model, name)],
                           ["q", "p"], ["J"])

    return cached("spatial.twist_jacobian", (chain.structure(), name), build)
