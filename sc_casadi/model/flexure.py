r"""Flexure joints: the smooth curvature model and the models users compare it with.

A flexure is a planar Euler-Bernoulli strip of length :math:`L` and bending stiffness
:math:`EI`, clamped in its proximal frame and straight along that frame's x axis when
unloaded. As a joint it has generalized coordinates ``q`` and gives

* the pose of its tip frame in its proximal frame, :math:`(x_{tip}, y_{tip}, \theta_{tip})`,
  i.e. the planar DH transform
  :math:`T(q) = [[\cos\theta, -\sin\theta, x], [\sin\theta, \cos\theta, y], [0, 0, 1]]`;
* its elastic energy :math:`U(q)`.

Models (``model=``):

``"smooth_curvature"`` (default)
    Odhner & Dollar: curvature is an ``n``-term Legendre series (:mod:`sc_casadi.model.basis`),
    :math:`\theta_{tip} = q_0`, :math:`U = \frac{EI}{2L}\sum_k q_k^2/(2k+1)`, and
    :math:`x_{tip} = \int_0^L \cos\varphi\,ds`, :math:`y_{tip} = \int_0^L \sin\varphi\,ds`
    by Gauss-Legendre quadrature (exact symbolic functions, no angle limit).
``"discrete"``
    ``segments = N`` rigid segments of length :math:`h = L/N` with torsional springs
    :math:`EI/h` at the segment midpoints (half a segment at each end), so it converges to the
    elastica as :math:`1/N^2`. ``q`` are the ``N`` spring angles.
``"prbm"``
    Howell's pseudo-rigid-body 1R model: a pin at :math:`(1-\gamma)L` with spring constant
    :math:`\gamma K_\Theta EI/L`, :math:`\gamma = 0.85`, :math:`K_\Theta = 2.65`, tip angle
    :math:`c_\theta \Theta` with :math:`c_\theta = 1.24` (the constants for tip-force loading).

Strips split where loads act along them
---------------------------------------
A point along a smooth-curvature flexure (:class:`~sc_casadi.model.assembly.Point` with
``s``: a force, a moment, a tendon guide, a spring end, a closure or contact point) splits
the strip there: the assembly sets ``splits`` to those arc lengths
(:func:`~sc_casadi.model.assembly.split_layout`) and each *stretch*
:math:`[s_j, s_{j+1}]` of length :math:`l_j` carries its own ``n``-term series,

.. math::

    \kappa(s) = \frac{1}{l_j}\sum_{k=0}^{n-1} q^{(j)}_k P_k(\xi_j), \qquad
    \xi_j = 2\frac{s - s_j}{l_j} - 1, \qquad
    U = \sum_j \frac{EI}{2 l_j}\sum_k \frac{(q^{(j)}_k)^2}{2k+1},

the tip pose the product of the stretches' (each by its Gauss rule), so a point load, whose
curvature kinks or jumps at the point, is smooth on every stretch and the answer converges
spectrally in ``n`` as for loads at the tip. The curvature may jump at a split: where a point
moment acts, or a force at a point off the centre line (a tendon guide's ``at``), the jump
is the section's concentrated moment over ``EI``; where a force acts on the centre line the
exact curvature is continuous, and so is the model's to its truncation error (the continuity
is the natural condition of the energy's minimum; tests/test_loads_along_flexures.py). The
split arc lengths are the points' ``s`` entries of the parameter vector, so one compiled
graph serves every arc length.

``q`` of a split flexure is the stretches' coefficients, base to tip: ``n`` per stretch,
``n * stretches`` in all (:attr:`Flexure.nq`); :math:`q^{(j)}_0` is the turn of stretch
``j`` and the tip angle their sum. An initial guess may also give the ``n`` coefficients of
the whole strip's series (an unsplit flexure's ``q``), converted by
:meth:`Flexure.stretch_coordinates`.

Examples
--------
>>> from sc_casadi import Flexure
>>> f = Flexure("beam", length=1.0, EI=1.0, n=3)
>>> f.nq
3
>>> Flexure.from_section("strip", length=0.01, E=2e9, width=0.01, thickness=0.001).EI
0.0016666666666666668
>>> from sc_casadi import Chain, Point
>>> chain = Chain([f], points={"mid": Point("beam", s=0.4)})
>>> chain.element("beam").splits, chain.element("beam").nq      # two stretches of n = 3
((0.4,), 6)
"""

import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np
from numpy.polynomial import legendre as npleg

from ..errors import ModelError
from .basis import (
    angle_basis,
    default_quadrature_nodes,
    energy_weights,
    gauss_legendre,
    legendre_values,
    quadrature_basis,
)
from .checks import check_count, check_finite, check_nonnegative, check_positive
from .se2 import compose

__all__ = ["Flexure", "flexure_model", "is_smooth_curvature", "is_refinable", "with_more_terms",
           "finer_model", "refined_step", "check_splits",
           "first_peak", "PEAK_TIE", "FLEXURE_MODELS", "REFINE_BY", "PRBM_GAMMA", "PRBM_K_THETA",
           "PRBM_C_THETA"]

FLEXURE_MODELS = ("smooth_curvature", "discrete", "prbm")
# A peak on a plateau (a stretch of constant curvature: its candidates equal to round-off,
# a tendon's strip between guides) is reported at its first point: values within PEAK_TIE
# of the largest, relative, are the peak, so round-off (a solve's last digits) does not
# pick the point.
PEAK_TIE = 1e-9


def first_peak(values, s):
    """``(peak, at)``: the largest of each row of ``values`` and the least ``s`` where the
    row is within ``PEAK_TIE`` of it, relative (the first point of a plateau).

    ``values`` (cases, m) or (m,) nonnegative, ``s`` of the same shape (or broadcast to it);
    a 1-D ``values`` gives two floats.

    Examples
    --------
    >>> first_peak([1.0, 2.0, 2.0 * (1 - 1e-14), 0.5], [0.0, 0.7, 0.3, 0.9])
    (2.0, 0.3)
    """
    one = np.ndim(values) == 1
    v = np.atleast_2d(np.asarray(values, dtype=float))
    at = np.broadcast_to(np.asarray(s, dtype=float).reshape((1, -1) if one else np.shape(s)),
                         v.shape)
    top = v.max(axis=1)
    near = v >= (top * (1.0 - PEAK_TIE))[:, None]
    where = np.where(near, at, np.inf).min(axis=1)
    return (float(top[0]), float(where[0])) if one else (top, where)
# The terms a refined model adds (one odd, one even): the truncation estimate compares n with
# n + REFINE_BY, n: auto and the designs refine by it (with_more_terms; re-exported by
# sc_casadi.analysis.defaults, which the scenario format states).
REFINE_BY = 2
PRBM_GAMMA = 0.85


def flexure_model(element):
    """The model of ``element`` where it is a flexure (``"smooth_curvature"``, ``"discrete"``
    or ``"prbm"``), planar or spatial; ``""`` for links and pins: the one test the
    predicates below and the truncation estimate's rules are written with.

    >>> flexure_model(Flexure("f", 1.0, 1.0, model="prbm"))
    'prbm'
    """
    if getattr(element, "kind", "") != "flexure":
        return ""
    return getattr(element, "model", "")


def is_smooth_curvature(element):
    """Whether ``element`` is a smooth-curvature flexure (the model with a truncation in
    ``n``), planar or spatial; links, pins and the discrete and PRBM models are not."""
    return flexure_model(element) == "smooth_curvature"


def is_refinable(element):
    """Whether ``element`` is a flexure whose model has a refinement the truncation
    estimate compares it with (:func:`finer_model`): a smooth-curvature flexure (``n +
    REFINE_BY`` terms), planar or spatial, or a discrete one (twice its segments). Links
    and pins are exact; the PRBM has no refinement, so its error is not estimated."""
    return flexure_model(element) in ("smooth_curvature", "discrete")


def with_more_terms(assembly, by=REFINE_BY, names=None):
    """``assembly`` with ``by`` more terms in the smooth-curvature flexures ``names``
    (default: every one), planar or spatial: the one refined model of the truncation
    estimates, ``n: auto``, the designs' refinement and the contact solve.

    Each flexure is refined by its ``with_terms`` (:meth:`Flexure.with_terms`: at most
    ``MAX_TERMS``; explicit ``quadrature_nodes`` kept only while they are enough for the new
    ``n``, else raised to its default; a spatial flexure's every field). Links, pins and the
    discrete and PRBM models stay as they are.

    >>> from sc_casadi import Chain, Flexure
    >>> chain = Chain([Flexure("a", 1.0, 1.0, n=3), Flexure("b", 1.0, 1.0, n=3)])
    >>> [e.n for e in with_more_terms(chain).elements]
    [5, 5]
    >>> [e.n for e in with_more_terms(chain, 4, names={"b"}).elements]
    [3, 7]
    """
    if not by:
        return assembly
    return assembly.with_elements(
        lambda e: e.with_terms(by)
        if is_smooth_curvature(e) and (names is None or e.name in names) else e)


def refined_step(assembly, names):
    """``assembly`` with each flexure ``names`` refined by its own refinement, the step of
    the designs' refinement: a smooth-curvature flexure ``REFINE_BY`` more terms
    (:func:`with_more_terms`, its integration as its new ``n`` needs), a discrete one twice
    its segments (at most ``MAX_SEGMENTS``). The PRBM has no refinement: it stays, as links
    and pins do.

    >>> from sc_casadi import Chain, Flexure
    >>> chain = Chain([Flexure("a", 1.0, 1.0, n=3), Flexure("b", 1.0, 1.0, n=3),
    ...                Flexure("d", 1.0, 1.0, model="discrete", segments=8)])
    >>> fine = refined_step(chain, {"b", "d"})
    >>> [fine.element(n).n for n in "ab"], fine.element("d").segments
    ([3, 5], 16)
    """
    return with_more_terms(assembly, REFINE_BY, names).with_elements(
        lambda e: e.finer() if flexure_model(e) == "discrete" and e.name in names else e)


def finer_model(assembly, names=None):
    """The model a truncation estimate solves against: each refinable flexure ``names``
    (:func:`is_refinable`; default: every one) replaced by its ``finer()``. A
    smooth-curvature flexure: ``n + REFINE_BY`` terms integrated at least as finely as that
    ``n`` needs and as the coarse one was (a planar flexure's :meth:`Flexure.finer`, its
    tip integrals at machine precision; a spatial one's twice its Magnus steps, whose pose
    error is not negligible). A discrete flexure: twice its segments (its error falls as
    :math:`1/N^2`, its peak stress's as :math:`1/N`). The estimate is the difference of
    the two answers, so it holds the coarse answer's integration error as well as its
    truncation. ``n: auto`` and the designs move on by :func:`with_more_terms` (a finer
    model as the next answer would double the steps at every round).

    >>> from sc_casadi import Chain, Flexure
    >>> fine = finer_model(Chain([Flexure("a", 1.0, 1.0, n=3),
    ...                           Flexure("b", 1.0, 1.0, model="discrete", segments=16)]))
    >>> fine.element("a").n, fine.element("b").segments
    (5, 32)
    """
    return assembly.with_elements(
        lambda e: e.finer()
        if is_refinable(e) and (names is None or e.name in names) else e)


PRBM_K_THETA = 2.65
PRBM_C_THETA = 1.24
MAX_TERMS = 40
# A point closer than this fraction of its flexure's length to an end, or to another point,
# sits there: it splits the strip nowhere new (sc_casadi.model.assembly.split_layout).
SPLIT_TOL = 1e-9
# Beyond this the discrete model is slow (its Hessian is dense) and needless: its error falls
# as 1/N^2, to ~1e-6 L at 512 segments under a large tip load.
MAX_SEGMENTS = 512


def _angle(q, n, xi):
    r"""Symbolic :math:`\varphi = \sum_k q_k A_k(\xi)`, :math:`A_0 = (\xi + 1)/2`,
    :math:`A_k = (P_{k+1} - P_{k-1}) / (2(2k+1))`, with the Legendre three-term recurrence
    (elementwise in ``xi``)."""
    legendre = [1.0 + 0.0 * xi, xi]
    for k in range(1, n):
        legendre.append(((2 * k + 1) * xi * legendre[k] - k * legendre[k - 1]) / (k + 1))
    phi = q[0] * (xi + 1.0) / 2.0
    for k in range(1, n):
        phi = phi + q[k] * (legendre[k + 1] - legendre[k - 1]) / (2 * (2 * k + 1))
    return phi


def check_splits(values, length, where):
    """The arc lengths ``values`` a flexure of ``length`` is split at, as floats: finite and
    strictly increasing inside ``(0, length)`` (a ModelError naming ``where`` if not)."""
    splits = tuple(check_finite(v, f"{where}: splits") for v in values)
    if any(not 0.0 < v < length for v in splits) or any(
            b <= a for a, b in zip(splits, splits[1:])):
        raise ModelError(f"{where}: splits {list(splits)} must increase strictly inside "
                         f"(0, {length!r})")
    return splits


@dataclass(frozen=True)
class Flexure:
    """A flexure joint (immutable description).

    Parameters
    ----------
    name : str
        Names the flexure's tip frame and its generalized coordinates.
    length : float
        Length ``L`` (any consistent unit, e.g. m).
    EI : float
        Bending stiffness (force x length^2, e.g. N m^2).
    n : int, default 3
        Number of smooth-curvature parameters (``model="smooth_curvature"``).
    model : {"smooth_curvature", "discrete", "prbm"}
        Joint model, see the module docstring.
    segments : int, default 16
        Number of rigid segments of the ``"discrete"`` model.
    quadrature_nodes : int, optional
        Gauss nodes of the smooth-curvature tip integrals; default
        :func:`sc_casadi.model.basis.default_quadrature_nodes`.
    mass_per_length : float, default 0
        Mass per unit length, for self weight under :class:`~sc_casadi.model.loads.Gravity`.
    E : float, optional
        Young's modulus, for stress (:mod:`sc_casadi.model.stress`); set by
        :meth:`from_section`.
    c : float, optional
        Outer-fibre distance from the neutral axis (``thickness / 2`` of a rectangular
        section), for strain and stress; set by :meth:`from_section`.
    allowable_stress : float, optional
        The stress the material may carry: results report the safety factor against it and
        flag a flexure above it.
    splits : tuple of float, default ()
        Interior arc lengths where the strip is split into *stretches*, each with its own
        ``n``-term series (see the module docstring). Set by the
        assembly from the points along the flexure (:class:`~sc_casadi.model.assembly.Point`
        with ``s``); a chain replaces whatever a flexure brings.
    """

    name: str
    length: float
    EI: float
    n: int = 3
    model: str = "smooth_curvature"
    segments: int = 16
    quadrature_nodes: int | None = None
    mass_per_length: float = 0.0
    E: float | None = None
    c: float | None = None
    allowable_stress: float | None = None
    splits: tuple = ()

    def __post_init__(self):
        where = f"flexure {self.name!r}"
        check_positive(self.length, f"{where}: length")
        for key in ("E", "c", "allowable_stress"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, check_positive(getattr(self, key),
                                                             f"{where}: {key}"))
        check_nonnegative(self.mass_per_length, f"{where}: mass_per_length")
        check_positive(self.EI, f"{where}: EI")
        if self.model not in FLEXURE_MODELS:
            raise ModelError(
                f"{where}: unknown model {self.model!r}; use one of {', '.join(FLEXURE_MODELS)}"
            )
        check_count(self.n, f"{where}: n", 1, MAX_TERMS)
        check_count(self.segments, f"{where}: segments", 1, MAX_SEGMENTS)
        if self.quadrature_nodes is not None:
            check_count(self.quadrature_nodes, f"{where}: quadrature_nodes", 2, 2000)
        if tuple(self.splits) and self.model != "smooth_curvature":
            raise ModelError(f"{where}: only a smooth-curvature flexure is split at points "
                             f"along it (the {self.model} model has its own pieces)")
        object.__setattr__(self, "splits", check_splits(self.splits, self.length, where))

    @classmethod
    def from_section(cls, name, length, E, width, thickness, **kwargs):
        """A flexure of rectangular section: ``EI = E * width * thickness**3 / 12``."""
        where = f"flexure {name!r}"
        for key, value in (("E", E), ("width", width), ("thickness", thickness)):
            check_positive(value, f"{where}: {key}")
        return cls(name, length, E * width * thickness**3 / 12.0, E=E, c=thickness / 2,
                   **kwargs)

    # -- the joint interface shared by every chain element ------------------------------
    @property
    def kind(self):
        return "flexure"

    @property
    def nq(self):
        """Number of generalized coordinates (``n`` per stretch for the smooth model)."""
        return {"smooth_curvature": self.n * self.stretches, "discrete": self.segments,
                "prbm": 1}[self.model]

    @property
    def stretches(self):
        """How many stretches the splits make (1 for a strip without splits)."""
        return len(self.splits) + 1

    @property
    def n_inputs(self):
        """How many numbers :meth:`transform` reads from ``p``: :meth:`parameters`, then the
        split arc lengths (entries of the parameter vector that the assembly passes: the
        ``s`` of the points that split the strip)."""
        return self.n_parameters + len(self.splits)

    @property
    def nodes(self):
        return self.quadrature_nodes or default_quadrature_nodes(self.n)

    def with_terms(self, by=REFINE_BY):
        """The same flexure with ``by`` more terms per stretch (at most ``MAX_TERMS``).

        The tip integrals of the refined series need the nodes its own ``n`` needs:
        explicit ``quadrature_nodes`` are kept while they are at least
        :func:`~sc_casadi.model.basis.default_quadrature_nodes` of the new ``n`` (the rule that
        holds the integrals at machine precision), and fewer are raised to it (the field
        set to ``None``), so the refined model is never integrated less accurately than its
        default and an estimate against it measures the coarse model's quadrature error
        too. ``by = 0`` returns the flexure unchanged.

        >>> f = Flexure("beam", 1.0, 1.0, n=3, quadrature_nodes=100)
        >>> f.with_terms(2).n, f.with_terms(2).quadrature_nodes    # 100 >= 24 + 4 * 5
        (5, 100)
        >>> Flexure("beam", 1.0, 1.0, n=3, quadrature_nodes=8).with_terms(2).nodes
        44
        """
        if not by:
            return self
        n = min(self.n + by, MAX_TERMS)
        nodes = self.quadrature_nodes
        if nodes is not None and nodes < default_quadrature_nodes(n):
            nodes = None
        return replace(self, n=n, quadrature_nodes=nodes)


    def finer(self):
        """The flexure a truncation estimate compares this one with
        (:func:`finer_model`): smooth curvature, :meth:`with_terms` of ``REFINE_BY``, whose
        tip integrals are at machine precision; discrete, twice the segments (at most
        ``MAX_SEGMENTS``: a flexure at more than half of it is compared with fewer than
        twice, and its estimate is not taken, :func:`~sc_casadi.analysis.accuracy.unrefined`);
        the PRBM, itself (it has no refinement)."""
        if self.model == "discrete":
            return replace(self, segments=min(2 * self.segments, MAX_SEGMENTS))
        if self.model == "prbm":
            return self
        return self.with_terms(REFINE_BY)

    def padded(self, q, coarse):
        """Coordinates ``q`` (``(nq,)`` or ``(cases, nq)``) of the flexure ``coarse`` for
        this one, a refinement of it: a smooth-curvature one's new terms at zero; a discrete one's
        springs each the coarse spring angle of the segment cell it lies in, scaled by the
        ratio of the segment lengths (the same equivalent curvature: with twice the
        segments, each coarse angle halved onto its two springs, the shape kept)."""
        rows = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.zeros((rows.shape[0], self.nq))
        if self.model == "discrete" and coarse.segments != self.segments:
            at = (np.arange(self.segments) + 0.5) / self.segments  # springs, over L
            cell = np.minimum((at * coarse.segments).astype(int), coarse.segments - 1)
            out[:] = rows[:, cell] * (coarse.segments / self.segments)
        else:
            size = min(rows.shape[1], self.nq)
            out[:, :size] = rows[:, :size]
        return out if np.ndim(q) > 1 else out[0]

    def structure(self):
        """Hashable key of what shapes the symbolic graph (not the numbers)."""
        detail = {"smooth_curvature": self.nodes, "discrete": self.segments, "prbm": 0}
        split = (("stretches", self.stretches),) if self.splits else ()
        return ("flexure", self.model, self.nq, detail[self.model]) + split

    def parameters(self):
        """Numeric parameters, in the order :meth:`transform` reads them:
        ``[L, EI, mass per length]``."""
        return np.array([self.length, self.EI, self.mass_per_length], dtype=float)

    n_parameters = 3
    has_length = True

    def elastic_scale(self):
        """``EI / L``: the energy per rad^2 of the tip angle."""
        return self.EI / self.length

    def extent(self):
        return self.length

    def rest(self):
        """Generalized coordinates of the unloaded flexure (straight)."""
        return np.zeros(self.nq)

    def transform(self, q, p):
        """Tip pose ``(x, y, theta)`` in the proximal frame, as CasADi expressions.

        ``p`` holds :meth:`parameters` and, for a split strip, its split arc lengths
        (:attr:`n_inputs` numbers)."""
        length = p[0]
        if self.model == "smooth_curvature":
            if self.splits:
                pose = (0.0, 0.0, 0.0)
                for qk, _, lk in self._pieces(q, p):
                    pose = compose(pose, self._stretch_tip(qk, lk))
                return pose
            return self._stretch_tip(q, length)
        if self.model == "discrete":
            h = length / self.segments
            theta = ca.cumsum(q)
            arm = ca.DM(np.r_[np.ones(self.segments - 1), 0.5])
            x = h / 2 + h * ca.dot(arm, ca.cos(theta))
            y = h * ca.dot(arm, ca.sin(theta))
            return x, y, theta[-1]
        arm = PRBM_GAMMA * length
        return (length - arm + arm * ca.cos(q[0]), arm * ca.sin(q[0]), PRBM_C_THETA * q[0])

    # -- stretches of a split strip --------------------------------------------------------
    def _pieces(self, q, p):
        """``[(q_k, start_k, length_k)]`` of the stretches (symbolic): the splits are
        ``p[3:]``, each stretch's length kept above 1e-12 of the strip's (a split moved onto
        another or an end leaves a vanishing stretch, not a division by zero)."""
        n, length = self.n, p[0]
        bounds = [0.0] + [p[self.n_parameters + i] for i in range(len(self.splits))] + [length]
        return [(q[k * n:(k + 1) * n], bounds[k],
                 ca.fmax(bounds[k + 1] - bounds[k], 1e-12 * length))
                for k in range(self.stretches)]

    def _stretch_tip(self, q, length):
        """The tip pose of one ``n``-term stretch of ``length`` in its own base frame."""
        nodes, weights = gauss_legendre(self.nodes)
        phi = ca.mtimes(quadrature_basis(self.n, self.nodes), q)
        w = ca.DM(weights).T
        return (length / 2 * ca.mtimes(w, ca.cos(phi)),
                length / 2 * ca.mtimes(w, ca.sin(phi)), q[0])

    def _stretch_pose_at(self, q, length, s):
        """The pose at arc length ``s`` of one stretch of ``length`` (its base frame)."""
        nodes, weights = gauss_legendre(self.nodes)
        t = s * (1.0 + ca.DM(nodes)) / 2.0
        phi = _angle(q, self.n, 2.0 * t / length - 1.0)
        w = ca.DM(weights).T
        return (s / 2 * ca.mtimes(w, ca.cos(phi)), s / 2 * ca.mtimes(w, ca.sin(phi)),
                _angle(q, self.n, 2.0 * s / length - 1.0))

    def stretch_of(self, s):
        """The stretch that holds arc length ``s``: how many splits lie at or before it (to
        ``SPLIT_TOL`` of the length: a split point starts the stretch after it); 0 without
        splits."""
        tol = SPLIT_TOL * self.length
        return sum(1 for c in self.splits if c <= float(s) + tol)

    def pose_at(self, q, p, s, stretch=None):
        r"""Pose ``(x, y, angle)`` of the section at arc length ``s`` in the proximal frame.

        ``s`` may be symbolic (a parameter). Smooth curvature: the exact angle
        :math:`\varphi(s) = \sum_k q_k A_k(\xi(s))` (the Legendre recurrence, stable for every
        ``n``) and the position :math:`\int_0^s (\cos\varphi, \sin\varphi)\,dt` by the tip's
        Gauss rule mapped onto :math:`[0, s]`; at ``s = L`` it is :meth:`transform`. On a
        split strip the same inside the stretch ``stretch`` (default :meth:`stretch_of`),
        from the pose where that stretch starts: at a split point itself that pose, exactly.
        The discrete and PRBM models: along their rigid pieces, the angle of the piece that
        holds ``s`` (the tip frame's at ``s = L``).
        """
        length = p[0]
        if self.model == "smooth_curvature":
            if not self.splits:
                return self._stretch_pose_at(q, length, s)
            k = self.stretch_of(float(s)) if stretch is None else stretch
            pieces = self._pieces(q, p)
            pose = (0.0, 0.0, 0.0)
            for qk, _, lk in pieces[:k]:
                pose = compose(pose, self._stretch_tip(qk, lk))
            qk, start, lk = pieces[k]
            return compose(pose, self._stretch_pose_at(qk, lk, s - start))
        if self.model == "discrete":
            h = length / self.segments
            theta = ca.vertcat(0.0, ca.cumsum(q))
            starts = [0.0] + [h / 2 + i * h for i in range(self.segments)]
            sizes = [h / 2] + [h] * (self.segments - 1) + [h / 2]
        else:
            arm = PRBM_GAMMA * length
            theta = ca.vertcat(0.0, q[0])
            starts, sizes = [0.0, length - arm], [length - arm, arm]
        x = y = angle = 0.0
        for i, (a, size) in enumerate(zip(starts, sizes)):
            run = ca.fmin(ca.fmax(s - a, 0.0), size)  # how much of this piece lies before s
            x, y = x + run * ca.cos(theta[i]), y + run * ca.sin(theta[i])
            angle = ca.if_else(s > a, theta[i], angle) if i else theta[0]
        if self.model == "prbm":  # the tip frame turns by c_theta Theta, not Theta
            angle = ca.if_else(s >= length, PRBM_C_THETA * q[0], angle)
        return x, y, angle

    def energy(self, q, p):
        """Elastic energy ``U(q)`` as a CasADi expression (the stretches' sum)."""
        length, ei = p[0], p[1]
        if self.model == "smooth_curvature":
            weights = ca.DM(energy_weights(self.n))
            if self.splits:
                return sum(ei / (2 * lk) * ca.dot(weights, qk**2)
                           for qk, _, lk in self._pieces(q, p))
            return ei / (2 * length) * ca.dot(weights, q**2)
        if self.model == "discrete":
            return ei * self.segments / (2 * length) * ca.sumsqr(q)
        return PRBM_GAMMA * PRBM_K_THETA * ei / (2 * length) * q[0] ** 2

    def _stretch_moment(self, q, length, rho):
        nodes, weights = gauss_legendre(self.nodes)
        phi = ca.mtimes(quadrature_basis(self.n, self.nodes), q)
        w = ca.DM(weights * (1.0 - nodes)).T
        lever = rho * length**2 / 4
        return (rho * length, lever * ca.mtimes(w, ca.cos(phi)),
                lever * ca.mtimes(w, ca.sin(phi)))

    def first_moment(self, q, p):
        r"""``(mass, S_x, S_y)``: mass and first moment of mass in the proximal frame.

        Self weight needs :math:`\rho\int_0^L r(s)\,ds`; swapping the order of the double
        integral :math:`r(s) = \int_0^s e(\varphi(t))\,dt` gives the single integral
        :math:`\rho\int_0^L (L - t)\, e(\varphi(t))\,dt`, on the tip's Gauss rule (per
        stretch of a split strip, each placed at the pose where it starts).
        """
        length, rho = p[0], p[2]
        if self.model == "smooth_curvature":
            if not self.splits:
                return self._stretch_moment(q, length, rho)
            sx = sy = 0.0
            pose = (0.0, 0.0, 0.0)
            for qk, _, lk in self._pieces(q, p):
                m, ax, ay = self._stretch_moment(qk, lk, rho)
                c, s = ca.cos(pose[2]), ca.sin(pose[2])
                sx = sx + m * pose[0] + c * ax - s * ay
                sy = sy + m * pose[1] + s * ax + c * ay
                pose = compose(pose, self._stretch_tip(qk, lk))
            return rho * length, sx, sy
        if self.model == "discrete":
            h = length / self.segments
            pieces = [(h / 2, 0.0)] + [(h, a) for a in ca.vertsplit(ca.cumsum(q))[:-1]]
            pieces.append((h / 2, ca.sum1(q)))
        else:
            arm = PRBM_GAMMA * length
            pieces = [(length - arm, 0.0), (arm, q[0])]
        # Rigid pieces: each one's mass at its middle.
        sx = sy = x = y = 0.0
        for size, angle in pieces:
            c, s = ca.cos(angle), ca.sin(angle)
            sx, sy = sx + rho * size * (x + size / 2 * c), sy + rho * size * (y + size / 2 * s)
            x, y = x + size * c, y + size * s
        return rho * length, sx, sy

    # -- numeric stretches -------------------------------------------------------------------
    def stretch_bounds(self):
        """The arc lengths where the stretches start and end: ``[0, splits..., L]``."""
        return np.r_[0.0, np.asarray(self.splits, dtype=float), self.length]

    def stretch_coordinates(self, whole):
        r"""The coordinates of this (split) strip whose curvature is the whole-strip series
        :math:`\kappa(s) = \frac1L\sum_j w_j P_j(2s/L - 1)` of ``whole`` (the user's terms:
        ``n`` coefficients, as an unsplit flexure's ``q``): each stretch's Legendre
        projection of it, exact when ``whole`` has at most ``n`` terms (a polynomial of
        degree ``n - 1`` on a stretch is one of its own degree). Without splits: ``whole``
        padded with zeros (or cut) to ``n`` terms."""
        whole = np.asarray(whole, dtype=float).ravel()
        n = self.n
        if not self.splits:
            return np.r_[whole, np.zeros(max(n - whole.size, 0))][:n]
        xg, wg = gauss_legendre(n + whole.size + 2)
        vander = legendre_values(n, xg)
        out = []
        bounds = self.stretch_bounds()
        for a, b in zip(bounds[:-1], bounds[1:]):
            s = a + (xg + 1.0) * (b - a) / 2.0
            kappa = npleg.legval(2.0 * s / self.length - 1.0, whole) / self.length
            out.append((b - a) * (2.0 * np.arange(n) + 1.0) / 2.0 * (vander.T @ (wg * kappa)))
        return np.concatenate(out)

    def _numeric_pieces(self, q):
        q = np.asarray(q, dtype=float).ravel()
        b = self.stretch_bounds()
        return [(q[k * self.n:(k + 1) * self.n], b[k], b[k + 1] - b[k])
                for k in range(self.stretches)]

    # -- curvature: what strain and stress follow from ------------------------------------
    def curvature(self, q, s):
        r"""Curvature :math:`\kappa(s)` (1/length) at arc lengths ``s`` for numeric ``q``.

        Smooth curvature: exact, :math:`\kappa = \frac1L \sum_k q_k P_k(2s/L - 1)` (on a
        split strip each stretch's own series; at a split point the stretch after it). The
        discrete and PRBM models have no continuous curvature; they report the equivalent
        one, the bending moment over ``EI`` at their springs (:attr:`curvature_note`),
        piecewise constant: for the discrete model :math:`q_i / h` over segment ``i``'s
        spring cell, for the PRBM :math:`\gamma K_\Theta \Theta / L` along the whole strip.
        """
        q = np.asarray(q, dtype=float).ravel()
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        if self.model == "smooth_curvature":
            if self.splits:
                out = np.empty(s.shape)
                k = np.searchsorted(np.asarray(self.splits), s, side="right")
                for j, (qk, a, lk) in enumerate(self._numeric_pieces(q)):
                    here = k == j
                    out[here] = npleg.legval(2.0 * (s[here] - a) / lk - 1.0, qk) / lk
                return out
            return npleg.legval(2.0 * s / self.length - 1.0, q) / self.length
        if self.model == "discrete":
            h = self.length / self.segments
            cell = np.clip(np.floor(s / h).astype(int), 0, self.segments - 1)
            return q[cell] / h
        return np.full(s.shape, PRBM_GAMMA * PRBM_K_THETA * q[0] / self.length)

    def peak_curvature(self, q):
        r"""``(|kappa|_max, s)``: the largest curvature magnitude and its arc length.

        Smooth curvature: exact, over the ends and the real roots of
        :math:`d\kappa/ds` in ``[0, L]`` (a polynomial of degree ``n - 2``), per stretch of
        a split strip (both sides of a split, where the curvature may jump); the equivalent
        models: over their springs. Where several tie (a plateau), the first
        (:func:`first_peak`).
        """
        q = np.asarray(q, dtype=float).ravel()
        if self.model == "smooth_curvature":
            kappa, at = [], []
            for qk, a, lk in self._numeric_pieces(q):
                xi = np.sort(np.concatenate([[-1.0, 1.0], _stationary_xi(qk)]))
                kappa.append(np.abs(npleg.legval(xi, qk)) / lk)
                at.append(a + (xi + 1.0) * lk / 2.0)
            return first_peak(np.concatenate(kappa), np.concatenate(at))
        if self.model == "discrete":
            h = self.length / self.segments
            return first_peak(np.abs(q) / h, (np.arange(q.size) + 0.5) * h)
        return (float(abs(PRBM_GAMMA * PRBM_K_THETA * q[0]) / self.length),
                float((1.0 - PRBM_GAMMA) * self.length))

    def curvature_stationary_xi(self, q):
        r"""The real roots of :math:`d\kappa/d\xi` in :math:`[-1, 1]` (:math:`\xi = 2s/L - 1`)
        of the smooth curvature model at ``q``: where :math:`|\kappa|` may peak between
        the ends (a polynomial of degree ``n - 2``; none when it is linear or zero)."""
        return _stationary_xi(np.asarray(q, dtype=float).ravel()[:self.n])

    def angle(self, q, s):
        r"""The tangent angle :math:`\varphi(s)` (rad, proximal frame) of the smooth
        curvature model at arc lengths ``s`` for numeric ``q``: the angle at the start of the
        stretch holding ``s`` plus its own series' integral."""
        q = np.asarray(q, dtype=float).ravel()
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        out = np.empty(s.shape)
        k = np.searchsorted(np.asarray(self.splits), s, side="right")
        turned = 0.0
        for j, (qk, a, lk) in enumerate(self._numeric_pieces(q)):
            here = k == j
            out[here] = turned + angle_basis(self.n, 2.0 * (s[here] - a) / lk - 1.0) @ qk
            turned += qk[0]
        return out

    @property
    def curvature_note(self):
        """Empty for the smooth curvature model (its curvature is the model's own); else how
        the reported curvature is an equivalent."""
        if self.model == "discrete":
            return ("the discrete model's equivalent curvature: each spring's moment over EI "
                    "(its angle over the segment length), constant over the spring's segment")
        if self.model == "prbm":
            return ("the PRBM's equivalent curvature: its pivot spring's moment over EI, "
                    "gamma K_theta Theta / L, taken as uniform (an estimate; its tip-force "
                    "calibration does not resolve the curvature along the strip)")
        return ""

    def shape(self, q, num=101):
        """Sampled centre line in the proximal frame: arrays ``x, y`` (numeric ``q``)."""
        q = np.asarray(q, dtype=float).ravel()
        length = self.length
        if self.model == "discrete":
            h = length / self.segments
            theta = np.r_[0.0, np.cumsum(q)]
            steps = np.r_[h / 2, np.full(self.segments - 1, h), h / 2]
            return (np.r_[0.0, np.cumsum(steps * np.cos(theta))],
                    np.r_[0.0, np.cumsum(steps * np.sin(theta))])
        if self.model == "prbm":
            arm = PRBM_GAMMA * length
            return (np.array([0.0, length - arm, length - arm + arm * np.cos(q[0])]),
                    np.array([0.0, 0.0, arm * np.sin(q[0])]))
        if not self.splits:
            return _centre_line(q, self.n, length, np.linspace(-1.0, 1.0, num))
        # A split strip: each stretch's samples (the grid's points inside it) from the pose
        # where it starts.
        s = np.linspace(0.0, length, num)
        k = np.searchsorted(np.asarray(self.splits), s, side="right")
        xs, ys = np.empty(num), np.empty(num)
        x0 = y0 = a0 = 0.0
        for j, (qk, a, lk) in enumerate(self._numeric_pieces(q)):
            here = k == j
            edges = np.r_[-1.0, 2.0 * (s[here] - a) / lk - 1.0, 1.0]
            cx, cy = _centre_line(qk, self.n, lk, edges)
            c, sn = math.cos(a0), math.sin(a0)
            xs[here] = x0 + c * cx[1:-1] - sn * cy[1:-1]
            ys[here] = y0 + sn * cx[1:-1] + c * cy[1:-1]
            x0, y0, a0 = x0 + c * cx[-1] - sn * cy[-1], y0 + sn * cx[-1] + c * cy[-1], a0 + qk[0]
        return xs, ys


def _centre_line(q, n, length, edges):
    """``(x, y)`` of an ``n``-term series of ``length`` at the ``edges`` in ``xi`` (the first
    -1, increasing), from its base: a Gauss rule on each interval between edges."""
    gx, gw = gauss_legendre(8)
    half = np.diff(edges) / 2
    xi = (edges[:-1] + edges[1:])[:, None] / 2 + half[:, None] * gx[None, :]
    phi = angle_basis(n, xi.ravel()) @ q
    ds = (length / 2) * (half[:, None] * gw[None, :]).ravel()
    dx = (ds * np.cos(phi)).reshape(xi.shape).sum(axis=1)
    dy = (ds * np.sin(phi)).reshape(xi.shape).sum(axis=1)
    return np.r_[0.0, np.cumsum(dx)], np.r_[0.0, np.cumsum(dy)]


def _stationary_xi(q):
    """The real roots in ``[-1, 1]`` of the derivative of the Legendre series ``q``."""
    if q.size <= 2 or not np.any(q[2:] != 0.0):
        return np.zeros(0)
    roots = np.atleast_1d(npleg.legroots(npleg.legder(q)))
    return np.array([float(r.real) for r in roots
                     if abs(r.imag) < 1e-12 and -1.0 <= r.real <= 1.0])
