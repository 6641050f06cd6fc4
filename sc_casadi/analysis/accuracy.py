r"""How wrong is n here? Truncation estimates of the smooth curvature model, and n chosen to
meet a tolerance.

The smooth curvature model is exact for curvatures in the span of its ``n`` Legendre terms and
converges spectrally as terms are added (each pair of terms divides the error by a large
factor): for loads at the tips, and for loads along a strip too, which splits the strip at
the load points (:mod:`sc_casadi.model.flexure`) so that every stretch's curvature is
smooth. The estimate solves the same equilibrium once more with every smooth-curvature
flexure refined from ``n`` to ``n + 2`` terms (per stretch), started from the ``n``-term
answer padded with zeros at full load (so it stays on the same branch), and takes the
difference as the error of the ``n``-term answer, for every number an equilibrium reports:

.. math::

    e_{pos} \approx |p_{n}(s) - p_{n+2}(s)|, \qquad e_{ang} \approx |\theta_n - \theta_{n+2}|,
    \qquad e_{\sigma} \approx \frac{\big|\,|\kappa|_{max,n} - |\kappa|_{max,n+2}\big|}
    {|\kappa|_{max,n+2}},

the last the relative error of each flexure's peak curvature, and so of its peak strain
:math:`c|\kappa|_{max}` and stress :math:`E c|\kappa|_{max}` (``max_stress``), and the change
of the peak's arc length over the flexure's length (``at_s``).

The peak a stress error is relative to is floored, so that a flexure the loads leave
(nearly) straight, whose peak is round-off, reports the error of its stress against the
stress the loads would cause in it, not against that round-off:

.. math::

    e_{\sigma} = \frac{\big|\,|\kappa|_{max,n} - |\kappa|_{max,n+2}\big|}
    {\max\big(|\kappa|_{max,n+2},\ \mathrm{PEAK\_FLOOR}\,\max_j |\kappa|_{max,j} L_j / L,
    \ \mathrm{LOAD\_FLOOR}\,\kappa_{load}\big)}, \qquad
    \kappa_{load} = \frac{|\lambda|}{EI}\Big(L \sum_{F,\,T} |F| + \sum_M |M|
    + L\,|g| \sum m\Big),

:math:`\kappa_{load}` (:func:`load_curvatures`) the flexure's yardstick: the curvature the
loads' forces and tendon tensions, acting across its length :math:`L`, their moments and
the mechanism's weight would cause in it (:math:`\lambda` the load factor; the softest
bending stiffness of a spatial flexure). A column far below buckling, or a strip carried
through a pin along its axis, bends by round-off: its estimate is round-off against
:math:`\kappa_{load}`, within any tolerance, where against its own peak it was of order
one. A flexure whose peak is above a millionth of its yardstick (every bent one) is held
to its own peak as before, bit for bit. ``within_tolerance`` holds when the positions (as a fraction
of the length), the angles (rad), the stresses and the reactions (relative) are all within
the tolerance with the estimate's factor as a margin: ``ESTIMATE_FACTOR`` times each
estimate, a bound on the true error, meets it.
The peak's location is reported, not held to the tolerance: where two sections carry
nearly the same peak it may jump between them with no error in the peak itself.

The reactions an equilibrium reports (each closure's and contact's force and moment on its
first point, a contact's normal force) are held to the tolerance too, each error relative
to the structure's force scale :math:`F_{ref}` (:func:`force_scale`), a moment's to
:math:`F_{ref} L_c`, not to the reaction itself, so that a reaction near zero is held to
the loads it carries (:func:`reaction_errors`):

.. math::

    e_{R,F} = \frac{|F_{R,n} - F_{R,n+2}|}{F_{ref}}, \qquad
    e_{R,M} = \frac{|M_{R,n} - M_{R,n+2}|}{F_{ref}\,L_c}, \qquad
    e_{R,N} = \frac{|N_{n} - N_{n+2}|}{F_{ref}},

``max_reaction`` the largest of them over every reaction.

How close the estimate is to the true error (tests/test_loads_along_flexures.py and
tests/test_accuracy.py, against the exact elastica with loads along the strip,
:mod:`sc_casadi.reference.loaded_strip`): where the error falls spectrally the ratio
estimate / true error lies within ``[1/ESTIMATE_FACTOR, ESTIMATE_FACTOR]`` with
``ESTIMATE_FACTOR = 2``, for positions and for the peak stress, in every case the audit of
issue 24 looked at (a tip force F L^2/EI = 10, a force and a moment at mid-span, a tendon
guided along the strip, a kinked chain), from the n where the true error first exceeds
the reference's own accuracy.

The other flexure models. A discrete flexure (``segments = N`` rigid segments) is refined
by its own refinement, ``2N`` segments, in the same finer model
(:func:`~sc_casadi.model.flexure.finer_model`; the coarse answer's spring angles halved onto
twice the springs as its start). Its error falls algebraically, as :math:`1/N^p`: ``p = 2``
for its positions and angles, ``p = 1`` for its peak stress (the springs sample the curvature
half a segment from the clamp), so the change is :math:`(2^p - 1)/2^p` of the error, 3/4 and
1/2; with a discrete flexure in the mechanism every change is multiplied by
``SEGMENT_EXTRAPOLATION = 2`` (:func:`change_factor`), at least the error for every
``p >= 1``. Against the exact elastica (tests/test_model_error_estimate.py) the estimate is
then 1.50 times the tip position and angle errors and 1.01 to 1.05 times the peak stress's.
A discrete flexure of more than half ``MAX_SEGMENTS`` cannot double; a discrete flexure with
a point along it (a load, a tendon guide, a reported pose between its springs) converges
irregularly, its first-order error's coefficient set by where the point falls between the
springs, which doubling changes (the change was an eighth of a tip angle's error); and a
PRBM flexure has no refinement at all: for each no estimate is taken (``converged`` False,
never within the tolerance; :func:`unestimated`, the one rule of the single estimates, the
batch path and the designs). Only a mechanism without a flexure (rigid links and pins) is
exact: its estimate is zero.

Two terms, not one: one odd and one even polynomial, so both a symmetric and an antisymmetric
shape gain a term (an S-shaped, guided flexure gains nothing from an even one). Where the
error falls fast, :math:`e_{n+2} \ll e_n` and the difference is the error itself (tested
against the exact elastica: within a few per cent for a cantilever and a guided flexure);
where it falls algebraically (no longer the case for any load the model takes), it would be a
fair fraction of it. Each flexure also reports the change of its own tip in its own base
frame, and of its own peak stress, which say which flexure needs more terms.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
>>> from sc_casadi.analysis.accuracy import estimate_truncation
>>> chain = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
>>> est = estimate_truncation(solve_equilibrium(chain, [Force("tip", (0.0, 5.0))]))
>>> est.converged, f"{est.points['tip'].position:.1e}"          # true 1.8e-4
(True, '1.8e-04')
>>> f"{est.max_stress:.3f}", est.within_tolerance    # the peak stress is 1.2 % off at n = 3
('0.012', False)
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..cache import forget_structures
from ..errors import ModelError
from ..model.flexure import (
    MAX_SEGMENTS,
    SPLIT_TOL,
    finer_model,
    flexure_model,
    is_refinable,
    is_smooth_curvature,
    with_more_terms,
)
from ..model.loads import load_values
from ..solve.path import LoadPath
from ..solve.result import Outcome
from .defaults import DEFAULT_TOLERANCE, ESTIMATE_FACTOR, MAX_AUTO_TERMS, REFINE_BY

__all__ = ["PoseError", "FlexureAccuracy", "AccuracyEstimate", "estimate_truncation",
           "solve_to_tolerance", "refine_until", "prbm_warning", "peak_errors",
           "spatial_peak_errors", "spatial_yardsticks", "SPATIAL_CURVATURE_PEAKS",
           "SPATIAL_STRESS_PEAKS",
           "estimate_entries", "within_tolerance", "truncation_warning",
           "COVERED_POSES", "pose_errors", "planar_pose_error", "largest_pose_errors",
           "NO_TRUNCATION", "DEFAULT_TOLERANCE", "MAX_AUTO_TERMS",
           "REFINE_BY", "PEAK_FLOOR", "LOAD_FLOOR", "load_curvatures", "ESTIMATE_FACTOR",
           "ReactionError", "force_scale", "reaction_errors", "largest_reaction_error",
           "answer_reaction_errors",
           "REACTION_FLOOR", "resolution", "discrete_flexures", "change_factor",
           "scaled_pose_error",
           "SEGMENT_EXTRAPOLATION", "unrefined", "unrefined_message", "unestimated",
           "points_along_discrete", "PRBM_UNESTIMATED", "estimate_method", "SMOOTH_METHOD",
           "to_refine"]

# The relative stress error is taken against a flexure's own peak curvature, but at least
# this fraction of the mechanism's largest bend (max over flexures of |kappa|_max L, per its
# own length): a flexure the loads leave straight has a round-off-sized peak, and its
# relative change means nothing.
PEAK_FLOOR = 1e-9
# ... and at least this fraction of the curvature the loads would cause in the flexure
# (:func:`load_curvatures`): a mechanism with one flexure the loads leave straight (a
# column below buckling) has no bent flexure to set the floor above.
LOAD_FLOOR = 1e-6
# The force scale a reaction's error is relative to (:func:`force_scale`) is at least this
# fraction of the largest elastic force of a flexure, EI / L^2 (its own length): a mechanism
# with no loads and no preload has round-off reactions, whose change is no error.
REACTION_FLOOR = 1e-9


def _number(element, name):
    """``element.name`` where it is a number, else 0 (a link given by Denavit-Hartenberg
    numbers has no ``length``; an element without mass has ``None``)."""
    value = getattr(element, name, None)
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else 0.0


def load_curvatures(chain, loads, values=None, factor=1.0):
    r"""Each flexure's yardstick curvature :math:`\kappa_{load}`: the curvature the loads
    would cause in it (see the module docstring),

    .. math::

        \kappa_{load} = \frac{1}{EI}\Big(L \sum_{F,\,T} |F| + \sum_M |M|
        + L\,|g| \sum m\Big),

    forces and tendon tensions acting across the flexure's length :math:`L`, moments as
    they are, gravity on the mechanism's masses (links' ``mass``, flexures'
    ``mass_per_length`` times length); :math:`EI` the softest of a spatial flexure's
    ``EI_y``, ``EI_z``, ``GJ``. ``values``: the loads' stacked values (one row per case;
    default the loads' own), times ``factor`` (an equilibrium's load factor). Returns
    ``{flexure: array}`` (one entry per case).

    >>> from sc_casadi import Chain, Flexure, Force, Point
    >>> chain = Chain([Flexure("beam", 2.0, 4.0)], points={"tip": Point("beam")})
    >>> load_curvatures(chain, [Force("tip", (-3.0, 0.0))])["beam"].tolist()  # 3 * 2 / 4
    [1.5]
    """
    v = np.atleast_2d(np.asarray(load_values(loads) if values is None else values,
                                 dtype=float)) * abs(factor)
    lever, moment = np.zeros(len(v)), np.zeros(len(v))
    mass = sum(_number(e, "mass") + _number(e, "mass_per_length") * _number(e, "length")
               for e in chain.elements)
    i = 0
    for load in loads:
        size = len(load.values())
        part = np.linalg.norm(v[:, i:i + size], axis=1)
        if load.kind == "moment":
            moment += part
        else:
            lever += part * (mass if load.kind == "gravity" else 1.0)
        i += size
    out = {}
    for e in chain.elements:
        if e.kind != "flexure":
            continue
        ei = e.EI if hasattr(e, "EI") else min(e.EI_y, e.EI_z, e.GJ)
        out[e.name] = (lever * e.length + moment) / ei
    return out


def spatial_yardsticks(chain, loads, values=None, factor=1.0):
    r"""Each spatial flexure's ``(kappa_load, sigma_load)``: the curvature the loads would
    cause in it (:func:`load_curvatures`) and, with a section, the stress of that
    curvature at the section's edge, :math:`E\,\kappa_{load}\max(w, t)/2` (0 without one):
    the yardsticks of :func:`spatial_peak_errors`."""
    out = {}
    for name, kappa in load_curvatures(chain, loads, values, factor).items():
        e = chain.element(name)
        sized = e.E is not None and e.width is not None and e.thickness is not None
        out[name] = (kappa, kappa * e.E * max(e.width, e.thickness) / 2 if sized else 0.0 * kappa)
    return out



def _vector(value):
    """A reported force or moment (a number, a list) as an array."""
    return np.atleast_1d(np.asarray(value, dtype=float))


def force_scale(chain, loads, values=None, factor=1.0, reactions=()):
    r"""The structure's force scale :math:`F_{ref}`, the yardstick of a reaction's error
    (:func:`reaction_errors`): the largest of the applied forces' magnitudes and tendon
    tensions, the weight of the mechanism, the applied moments' magnitudes over the
    characteristic length :math:`L_c` (:meth:`characteristic_length`), the reactions'
    forces and moments over :math:`L_c` (the loads closures and contacts carry: a loop
    preloaded by its closure carries them with no load applied), at least
    ``REACTION_FLOOR`` times the largest elastic force of a flexure (its bending stiffness
    over its own length squared, the scale of its round-off):

    .. math::

        F_{ref} = \max\Big(\max_{F,\,T} |F|,\ |g| \sum m,\ \frac{\max_M |M|}{L_c},
        \ \max_R |F_R|,\ \frac{\max_R |M_R|}{L_c},
        \ \mathrm{REACTION\_FLOOR}\,\max_j \frac{EI_j}{L_j^2}\Big),

    :math:`EI_j` a flexure's bending stiffness (the largest of a spatial flexure's
    ``EI_y``, ``EI_z``, ``GJ``), :math:`L_j` its length. Dimensionally a force; positive
    wherever the mechanism has a flexure, so a mechanism with no loads (zero reactions,
    zero changes) reports zero errors. ``values``: the loads' stacked values (default
    their own; one row per case) times ``factor``; ``reactions``: the ``reactions`` tables
    the scale covers. Returns an array, one entry per case.

    >>> from sc_casadi import Chain, Flexure, Force, Moment, Point
    >>> chain = Chain([Flexure("beam", 2.0, 4.0)], points={"tip": Point("beam")})
    >>> force_scale(chain, [Force("tip", (3.0, 4.0)), Moment("tip", 20.0)]).tolist()  # 20 / 2
    [10.0]
    >>> force_scale(chain, []).tolist()          # 1e-9 EI / L^2: no loads, round-off only
    [1e-09]
    """
    v = np.atleast_2d(np.asarray(load_values(loads) if values is None else values,
                                 dtype=float)) * abs(factor)
    length = chain.characteristic_length()
    mass = sum(_number(e, "mass") + _number(e, "mass_per_length") * _number(e, "length")
               for e in chain.elements)
    stiff = max((max(_number(e, k) for k in ("EI", "EI_y", "EI_z", "GJ")) / e.length ** 2
                 for e in chain.elements if e.kind == "flexure" and _number(e, "length") > 0),
                default=0.0)
    scale = np.full(len(v), REACTION_FLOOR * stiff)
    i = 0
    for load in loads:
        size = len(load.values())
        part = np.linalg.norm(v[:, i:i + size], axis=1)
        scale = np.maximum(scale, part / length if load.kind == "moment" else
                           part * (mass if load.kind == "gravity" else 1.0))
        i += size
    for table in reactions:
        for r in table.values():
            scale = np.maximum(scale, max(np.linalg.norm(_vector(r["force"])),
                                          np.linalg.norm(_vector(r["moment"])) / length))
    return scale


@dataclass(frozen=True)
class ReactionError:
    """Estimated error of a reaction, relative to the force scale (:func:`reaction_errors`):
    its ``force``, its ``moment`` (over the scale times the characteristic length) and, of a
    contact, its ``normal_force`` (None otherwise)."""

    force: float
    moment: float
    normal_force: float | None = None

    def scaled(self, factor):
        """The same errors times ``factor`` (:func:`change_factor`)."""
        if factor == 1.0:
            return self
        return ReactionError(factor * self.force, factor * self.moment,
                             None if self.normal_force is None else factor * self.normal_force)

    def largest(self):
        """The largest of its errors."""
        return max(self.force, self.moment, self.normal_force or 0.0)

    def as_dict(self):
        """Its entry in results.json's ``accuracy.reactions``."""
        out = {"force": self.force, "moment": self.moment}
        if self.normal_force is not None:
            out["normal_force"] = self.normal_force
        return out


def reaction_errors(coarse, fine, scale, length):
    r"""The estimate's error of every reaction of the ``n``-term answer: ``coarse``,
    ``fine``: the ``reactions`` tables of the ``n``- and ``n + 2``-term answers (``{name:
    {"force": ..., "moment": ..., ["normal_force": ...]}}``, planar or spatial), ``scale``:
    the force scale :math:`F_{ref}` (:func:`force_scale`), ``length``: :math:`L_c`.
    Returns ``{name: ReactionError}``:

    .. math::

        e_F = \frac{|F_n - F_{n+2}|}{F_{ref}}, \qquad
        e_M = \frac{|M_n - M_{n+2}|}{F_{ref} L_c}, \qquad
        e_N = \frac{|N_n - N_{n+2}|}{F_{ref}},

    all zero where :math:`F_{ref} = 0` (no flexure, no load: nothing to be off). A reaction
    the finer answer lacks is not compared.

    >>> a = {"roller": {"force": [0.0, 1.00], "moment": 0.0}}
    >>> b = {"roller": {"force": [0.0, 1.02], "moment": 0.1}}
    >>> e = reaction_errors(a, b, 2.0, 0.5)["roller"]   # 0.02 / 2 and 0.1 / (2 * 0.5)
    >>> round(e.force, 12), round(e.moment, 12), e.normal_force
    (0.01, 0.1, None)
    """
    scale = float(np.max(scale))

    def rel(a, b, by):
        d = float(np.linalg.norm(_vector(a) - _vector(b)))
        return d / by if by > 0 else 0.0

    out = {}
    for name, r in coarse.items():
        f = fine.get(name)
        if f is None:
            continue
        normal = (rel(r["normal_force"], f["normal_force"], scale)
                  if "normal_force" in r and "normal_force" in f else None)
        out[name] = ReactionError(rel(r["force"], f["force"], scale),
                                  rel(r["moment"], f["moment"], scale * length), normal)
    return out


def answer_reaction_errors(result, fine):
    """:func:`reaction_errors` of the equilibrium ``result`` against its refined ``fine``
    (the force scale :func:`force_scale` of ``result``'s loads and ``fine``'s reactions)."""
    if not result.reactions:
        return {}
    chain = result.chain
    scale = force_scale(chain, result.loads, factor=result.load_factor,
                        reactions=(fine.reactions,))
    return reaction_errors(result.reactions, fine.reactions, scale,
                           chain.characteristic_length())


def largest_reaction_error(errors):
    """``(max_reaction, name)``: the largest error of ``errors`` (:func:`reaction_errors`)
    and the reaction it is of; ``(0.0, None)`` without one."""
    worst = max(errors.items(), key=lambda kv: kv[1].largest(), default=None)
    return (0.0, None) if worst is None else (worst[1].largest(), worst[0])


@dataclass(frozen=True)
class PoseError:
    """Estimated error of a pose: ``position`` [length] and ``angle`` [rad]."""

    position: float
    angle: float


@dataclass(frozen=True)
class FlexureAccuracy:
    """One refined flexure: its ``n`` (per stretch; a discrete one's segments), the estimated
    error of its own
    tip in its own base frame (``tip``), the relative error of its peak curvature, strain
    and stress (``max_stress``) and the change of the peak's arc length over its length
    (``at_s``)."""

    name: str
    n: int
    tip: PoseError
    max_stress: float = 0.0
    at_s: float = 0.0


@dataclass(frozen=True)
class AccuracyEstimate(Outcome):
    """The truncation estimate of one equilibrium (the result contract of
    :mod:`sc_casadi.solve.result`: ``converged`` is whether the refined solve succeeded).

    Attributes
    ----------
    flexures : mapping of str to FlexureAccuracy
    points : mapping of str to PoseError
        Every named point.
    max_position, max_angle : float
        The largest of ``points`` and ``frames`` [length], [rad]: every pose the
        equilibrium reports (:data:`COVERED_POSES`).
    tolerance : float
        Positions as a fraction of ``length``, angles in rad, stresses relative.
    within_tolerance : bool
        Positions, angles, stresses and reactions all within ``tolerance``.
    length : float
        The mechanism's characteristic length.
    refined : EquilibriumResult
        The equilibrium with ``n + 2`` terms (more accurate; what :func:`solve_to_tolerance`
        steps to).
    max_stress : float
        The largest relative error of a flexure's peak stress (``FlexureAccuracy.max_stress``).
    frames : mapping of str to PoseError
        Every element's distal frame (and the base): its own table, a point may share a
        frame's name.
    reactions : mapping of str to ReactionError
        Every reaction the equilibrium reports (closures, contacts), relative to the force
        scale (:func:`reaction_errors`).
    max_reaction : float
        The largest of them.
    method : str
        What was compared with what (:func:`estimate_method` of the chain): results.json's
        ``accuracy.method``.
    """

    converged: bool
    message: str
    flexures: MappingProxyType
    points: MappingProxyType
    max_position: float
    max_angle: float
    tolerance: float
    length: float
    refined: object = field(repr=False, default=None)
    max_stress: float = 0.0
    frames: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    reactions: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    max_reaction: float = 0.0
    method: str = ""

    @property
    def within_tolerance(self):
        return within_tolerance(self.converged, self.max_position, self.max_angle,
                                self.tolerance, self.length, self.max_stress,
                                self.max_reaction)

    @property
    def warning(self):
        """Empty within the tolerance; else a line that says what to do."""
        if not self.converged or self.within_tolerance:
            return ""
        return truncation_warning(self.max_position, self.max_angle, self.tolerance,
                                  self.length, [(f.name, f.n, f.tip.position, f.max_stress)
                                                for f in self.flexures.values()],
                                  self.max_stress, self.max_reaction,
                                  largest_reaction_error(self.reactions)[1],
                                  discrete_flexures(self.refined))

    def as_dict(self):
        """The ``accuracy`` entry of results.json."""
        flexures = {k: (v.n, [v.tip.position], [v.tip.angle], [v.max_stress], [v.at_s])
                    for k, v in self.flexures.items()}
        points, frames = ({k: ([v.position], [v.angle]) for k, v in table.items()}
                          for table in (self.points, self.frames))
        return estimate_entries([self.converged], [self.message], flexures, points,
                                [self.max_position], [self.max_angle], self.tolerance,
                                [self.length], [self.max_stress], frames,
                                [{k: v.as_dict() for k, v in self.reactions.items()}],
                                [self.max_reaction], method=self.method)[0]


#: The pose tables of an equilibrium a truncation estimate covers: every number the
#: equilibrium reports of a pose (``max_position``, ``max_angle`` are over all of them).
COVERED_POSES = ("points", "frames")


def pose_errors(coarse, fine, error):
    """The estimate's error of every pose it covers: ``coarse``, ``fine``: the ``n``- and
    ``n + 2``-term answers (equilibria, or mappings), their ``{name: pose}`` tables of
    :data:`COVERED_POSES` (the named points and every frame), ``error(a, b)``: ``(position
    error, angle error)`` of two poses (numbers, or arrays of cases). Returns ``{table:
    {name: PoseError}}``, the tables kept apart (a point may share a frame's name).

    >>> pose_errors({"points": {"tip": 1.0}, "frames": {"beam": 2.0}},
    ...             {"points": {"tip": 1.5}, "frames": {"beam": 1.0}},
    ...             lambda a, b: (abs(a - b), 0.0))["frames"]
    {'beam': PoseError(position=1.0, angle=0.0)}
    """
    def poses(answer, table):
        return answer[table] if isinstance(answer, Mapping) else getattr(answer, table)

    return {table: {n: PoseError(*error(p, poses(fine, table)[n]))
                    for n, p in poses(coarse, table).items()} for table in COVERED_POSES}


def planar_pose_error(a, b):
    """``(position error, angle error)`` of two planar poses (``x``, ``y``, ``angle``:
    numbers, or arrays of cases): :math:`|p_a - p_b|` and :math:`|\theta_a - \theta_b|`."""
    if np.ndim(a.x):
        return np.hypot(a.x - b.x, a.y - b.y), np.abs(a.angle - b.angle)
    return math.hypot(a.x - b.x, a.y - b.y), abs(a.angle - b.angle)


def largest_pose_errors(tables):
    """``(max_position, max_angle)`` over every pose of ``tables`` (:func:`pose_errors`):
    numbers, or lists of one per case where the errors are arrays of cases; 0 without a
    pose."""
    errors = [e for table in tables.values() for e in table.values()]
    if not errors:
        return 0.0, 0.0
    return tuple(np.max(np.asarray([getattr(e, k) for e in errors], dtype=float),
                        axis=0).tolist() for k in ("position", "angle"))


def within_tolerance(converged, max_position, max_angle, tolerance, length, max_stress=0.0,
                     max_reaction=0.0):
    """Whether an estimate is within ``tolerance`` (positions as a fraction of ``length``,
    angles in rad, the peak stresses and the reactions relative, :func:`reaction_errors`):
    the bound on the true error,
    ``ESTIMATE_FACTOR`` times each estimate, meets it, so that an answer said to be within
    its tolerance is (the estimate may be up to that factor below the true error); NaN
    errors (no estimate) are not."""
    f = ESTIMATE_FACTOR
    return bool(converged and f * max_position <= tolerance * length
                and f * max_angle <= tolerance and f * max_stress <= tolerance
                and f * max_reaction <= tolerance)


def truncation_warning(max_position, max_angle, tolerance, length, flexures=(),
                       max_stress=0.0, max_reaction=0.0, reaction=None, discrete=()):
    """The line of an estimate above its tolerance; ``flexures``: ``(name, n, tip position
    error[, relative stress error])`` of each refinable flexure (of the ``discrete`` ones,
    ``n`` their segments), the one furthest off named in the line (its tip against the
    mechanism's length, or its stress). The stress error is
    said relative to what it is divided by (:func:`peak_errors`): the flexure's peak or,
    where the loads leave it nearly straight (its peak below ``LOAD_FLOOR`` of the stress
    they would cause in it, :func:`load_curvatures`), that stress. Where a reaction's error
    (``max_reaction``, of the reaction named ``reaction``) is the largest of them, relative,
    the line names it."""
    def off(f):
        return max(f[2] / length, f[3] if len(f) > 3 else 0.0)

    worst = max(flexures, key=off, default=None)
    coarse = worst is not None and worst[0] in discrete
    which = "" if worst is None else (
        f" (most from discrete flexure {worst[0]!r}, {worst[1]} segments)" if coarse
        else f" (most from flexure {worst[0]!r}, n = {worst[1]})")
    react = ""
    if reaction is not None and max_reaction >= max(max_position / length, max_angle,
                                                    max_stress):
        react = (f", and by {max_reaction:.2g} in reaction {reaction!r} (the worst: relative "
                 f"to the mechanism's force scale)")
    return (f"truncation: the answer may be off by {max_position:.3g} in position "
            f"({max_position / length:.2g} of the mechanism's length), "
            f"{math.degrees(max_angle):.3g} deg and {max_stress:.2g} in the peak stress, "
            f"relative to the peak or, where the flexure is nearly straight, to the stress "
            f"the loads would cause in it{which}{react}, above the tolerance {tolerance:g}: "
            + ("give it more segments, or model smooth_curvature" if coarse
               else "raise n, or give n: auto"))


def peak_errors(coarse, fine, lengths, yardsticks=None):
    """The stress estimate from the peak curvatures of the ``n``- and ``n + 2``-term
    answers: ``coarse``, ``fine``: ``{flexure: (|kappa|_max, at_s)}`` of arrays (one entry
    per case), ``lengths``: ``{flexure: L}``, ``yardsticks``: ``{flexure: kappa_load}``
    (:func:`load_curvatures`; default none). Returns ``{flexure: (relative error of the
    peak, change of its arc length / L)}`` of arrays (the floors: ``PEAK_FLOOR``,
    ``LOAD_FLOOR``; the module docstring)."""
    if not coarse:
        return {}
    bend = np.max([np.asarray(fine[n][0], dtype=float) * lengths[n] for n in fine], axis=0)
    out = {}
    for name, (kc, sc) in coarse.items():
        kc, sc = np.asarray(kc, dtype=float), np.asarray(sc, dtype=float)
        kf, sf = (np.asarray(v, dtype=float) for v in fine[name])
        floor = PEAK_FLOOR * bend / lengths[name]
        if yardsticks is not None:
            floor = np.maximum(floor, LOAD_FLOOR * np.reshape(
                np.asarray(yardsticks[name], dtype=float), np.shape(floor)))
        scale = np.maximum(kf, floor)
        rel = np.divide(np.abs(kc - kf), scale, out=np.zeros_like(kf), where=scale > 0)
        out[name] = (rel, np.abs(sc - sf) / lengths[name])
    return out


# The peaks a spatial flexure reports (:class:`~sc_casadi.model.spatial.SpatialFlexureStress`):
# curvatures (1/length) and, with a section, stresses; the estimate covers every one.
SPATIAL_CURVATURE_PEAKS = ("max_curvature", "max_twist_rate")
SPATIAL_STRESS_PEAKS = ("max_normal_stress", "max_shear_stress", "max_stress")


def spatial_peak_errors(coarse, fine, lengths, yardsticks=None):
    r"""The stress estimate of spatial flexures from their peaks at ``n`` and ``n + 2``
    terms: ``coarse``, ``fine``: ``{flexure: SpatialFlexureStress}``, ``lengths``:
    ``{flexure: L}``. Returns ``{flexure: (relative error, change of the peaks' arc
    lengths / L)}``: the largest over every peak the flexure reports (bending curvature,
    twist rate and, with a section, normal, shear and equivalent stress) of

    .. math::

        \frac{|a_n - a_{n+2}|}{\max(a_{n+2},\ \mathrm{PEAK\_FLOOR}\cdot a_{max},
        \ \mathrm{LOAD\_FLOOR}\cdot a_{load})},

    :math:`a_{max}` the mechanism's largest peak of that kind (curvatures per the flexure's
    own length, as :func:`peak_errors`; stresses as they are), :math:`a_{load}` the
    flexure's yardstick of that kind (``yardsticks``: ``{flexure: (kappa_load,
    sigma_load)}``, :func:`spatial_yardsticks`; default none), so that a peak the loads
    leave at round-off reports no error (a straight strip loaded along its axis: against
    the curvature and stress the loads would cause) while a small but real one (the twist
    a bend couples in) is held to its own relative accuracy, as the equivalent stress is.

    >>> from sc_casadi.model.spatial import SpatialFlexureStress as S
    >>> a = {"b": S("b", 1.0, 0.0, 0.0, 2.0, 0.0, 2.0, None, False, 0.0)}
    >>> b = {"b": S("b", 1.01, 0.0, 0.0, 2.0, 0.0, 2.02, None, False, 0.0)}
    >>> rel, moved = spatial_peak_errors(a, b, {"b": 1.0})["b"]
    >>> f"{rel:.4f}", moved
    ('0.0099', 0.0)
    """
    if not coarse:
        return {}

    def peak(summary, key):
        v = getattr(summary, key)
        return 0.0 if v is None else float(v)

    bend = max(max(peak(f, k) for k in SPATIAL_CURVATURE_PEAKS) * lengths[n]
               for n, f in fine.items())
    stress = max(peak(f, k) for f in fine.values() for k in SPATIAL_STRESS_PEAKS)
    out = {}
    for name, c in coarse.items():
        f = fine[name]
        rel = 0.0
        yard = (0.0, 0.0) if yardsticks is None else (float(np.max(y))
                                                      for y in yardsticks[name])
        for keys, top, load in zip((SPATIAL_CURVATURE_PEAKS, SPATIAL_STRESS_PEAKS),
                                   (bend / lengths[name], stress), yard):
            for key in keys:
                scale = max(peak(f, key), PEAK_FLOOR * top, LOAD_FLOOR * load)
                if scale > 0:
                    rel = max(rel, abs(peak(c, key) - peak(f, key)) / scale)
        moved = max(abs(c.at_s - f.at_s), abs(peak(c, "at_s_stress") - peak(f, "at_s_stress")))
        out[name] = (rel, moved / lengths[name])
    return out


def estimate_entries(converged, messages, flexures, points, max_position, max_angle,
                     tolerance, length, max_stress=None, frames=None, reactions=None,
                     max_reaction=None, *, method):
    """The ``accuracy`` entries of results.json of many estimates, from columns (one entry
    per case; :meth:`AccuracyEstimate.as_dict` is the one-case call).

    ``converged``, ``messages``, ``max_position``, ``max_angle`` (rad), ``length``,
    ``max_stress`` (relative; default none): one per case; ``flexures``: ``{name: (n, tip
    positions, tip angles[, relative stress errors, at_s changes])}``; ``points``:
    ``{name: (positions, angles)}``, ``frames`` (default none) the same of every frame;
    ``reactions`` (default none): per case ``{name: {force, moment[, normal_force]}}``
    (:meth:`ReactionError.as_dict`), ``max_reaction`` their largest, one per case; a case
    that did not converge lists none of them; ``method``: what was compared
    (:func:`estimate_method` of the chain), every entry's ``method``.
    """
    cases = len(converged)
    stress = [0.0] * cases if max_stress is None else list(max_stress)
    react = [{}] * cases if reactions is None else list(reactions)
    worst = [0.0] * cases if max_reaction is None else list(max_reaction)
    # Per name, every case's inner dict; then a dict of names per case (fewer Python
    # operations per case than nested comprehensions: 10,000 cases in milliseconds).
    flex = []
    for n, pos, ang, *peak in flexures.values():
        rel, moved = peak if peak else ([0.0] * len(pos), [0.0] * len(pos))
        flex.append([{"n": n, "tip_position": p, "tip_angle_deg": a, "max_stress": r,
                      "at_s": m} for p, a, r, m in zip(
                          pos, np.degrees(ang).tolist(), np.asarray(rel, float).tolist(),
                          np.asarray(moved, float).tolist())])

    def poses(table):  # per case, {name: {position, angle_deg}}
        rows = [[{"position": p, "angle_deg": a} for p, a in zip(pos, np.degrees(ang).tolist())]
                for pos, ang in table.values()]
        return [dict(zip(table, row)) for row in zip(*rows)] if rows else [{}] * cases

    fnames = list(flexures)
    fl = [dict(zip(fnames, row)) for row in zip(*flex)] if flex else [{}] * cases
    pt, fr = poses(points), poses(frames or {})
    # (an empty mapping is shared where there are no names: copied below, as every entry's own)
    return [{"converged": ok, "method": method, "tolerance": tolerance,
             "within_tolerance": within_tolerance(ok, mp, ma, tolerance, ln, ms, mr),
             "max_position": mp, "max_angle_deg": ma_deg, "max_stress": ms,
             "max_reaction": mr, "flexures": f if ok and f else {},
             "points": q if ok and q else {}, "frames": r if ok and r else {},
             "reactions": dict(rc) if ok and rc else {}, "message": msg}
            for ok, msg, mp, ma, ma_deg, ln, f, q, r, ms, rc, mr in zip(
                converged, messages, max_position, max_angle,
                np.degrees(np.asarray(max_angle, dtype=float)).tolist(), length, fl, pt, fr,
                stress, react, worst)]


# The estimate's message for a mechanism without a flexure: rigid links and pins are exact.
NO_TRUNCATION = "no flexure: rigid links and pins have no model error to estimate"


def unrefined(chain, names):
    """The flexures ``names`` of ``chain`` whose estimate's finer model
    (:func:`~sc_casadi.model.flexure.finer_model`) is not a refinement of them: a
    smooth-curvature flexure that cannot have ``REFINE_BY`` more terms in every field (its
    ``n`` at or near ``MAX_TERMS``), a discrete one that cannot have twice its segments
    (more than half ``MAX_SEGMENTS``). Compared with themselves, or with too little more,
    their error would read as none, or as too little. Sorted; empty where every one refines.

    >>> from sc_casadi import Chain, Flexure
    >>> unrefined(Chain([Flexure("a", 1.0, 1.0, n=3), Flexure("b", 1.0, 1.0, n=39),
    ...                  Flexure("c", 1.0, 1.0, model="discrete", segments=300)]),
    ...           {"a", "b", "c"})
    ['b', 'c']
    """
    def short(e):
        if flexure_model(e) == "discrete":
            return e.finer().segments < 2 * e.segments
        return bool(np.any(np.atleast_1d(e.finer().n) < np.atleast_1d(e.n) + REFINE_BY))

    return sorted(n for n in names if short(chain.element(n)))


def unrefined_message(names, chain=None):
    """Why an estimate of a chain with the ``unrefined`` flexures ``names`` is not taken
    (``chain``, where given, tells a discrete flexure from a smooth one)."""
    def discrete(name):
        return chain is not None and flexure_model(chain.element(name)) == "discrete"

    smooth = [n for n in names if not discrete(n)]
    parts = []
    if smooth:
        parts.append(
            f"flexure{'s' if len(smooth) > 1 else ''} {', '.join(map(repr, smooth))} cannot "
            f"gain {REFINE_BY} terms in every field (at most MAX_TERMS), so n + {REFINE_BY} "
            f"would be compared with itself; give fewer terms (split the flexure at a point "
            f"along it, whose stretches each have n)")
    coarse = [n for n in names if discrete(n)]
    if coarse:
        parts.append(
            f"discrete flexure{'s' if len(coarse) > 1 else ''} {', '.join(map(repr, coarse))} "
            f"cannot be refined to twice {'their' if len(coarse) > 1 else 'its'} segments (at "
            f"most MAX_SEGMENTS = {MAX_SEGMENTS}); give at most {MAX_SEGMENTS // 2} segments, "
            f"or model smooth_curvature for a verified answer")
    return "no truncation estimate: " + "; ".join(parts)


#: Why a mechanism with a PRBM flexure has no estimate.
PRBM_UNESTIMATED = ("the PRBM model's error is not estimated (it has no refinement: no "
                    "finer PRBM to compare it with, its pivot and spring constants fixed)")


def unestimated(chain):
    """Why no estimate of the model's error is taken for ``chain`` (empty where one is):
    the one rule of the single estimates, the batch path and the designs. A PRBM flexure
    has no refinement, so its error is not estimated; a flexure whose finer model is not a
    refinement of it (:func:`unrefined`) would be compared with itself. A mechanism
    without a flexure (rigid links and pins) is exact: its estimate is taken, zero.

    >>> from sc_casadi import Chain, Flexure
    >>> unestimated(Chain([Flexure("a", 1.0, 1.0, n=3)]))
    ''
    >>> unestimated(Chain([Flexure("p", 1.0, 1.0, model="prbm")]))[:46]
    "no truncation estimate: flexure 'p': the PRBM "
    """
    prbm = [e.name for e in chain.elements if flexure_model(e) == "prbm"]
    if prbm:
        return (f"no truncation estimate: flexure{'s' if len(prbm) > 1 else ''} "
                f"{', '.join(map(repr, prbm))}: {PRBM_UNESTIMATED}; use model "
                f"smooth_curvature for a verified answer")
    along = points_along_discrete(chain)
    if along:
        name, points = next(iter(along.items()))
        return (f"no truncation estimate: discrete flexure {name!r} has "
                f"point{'s' if len(points) > 1 else ''} {', '.join(map(repr, points))} along "
                f"it: a load or a pose between its springs makes its error change irregularly "
                f"with the segments (twice the segments changed a tip angle by an eighth of "
                f"its error), so doubling them does not estimate it; use model "
                f"smooth_curvature (split at the point) for a verified answer")
    capped = unrefined(chain, [e.name for e in chain.elements if is_refinable(e)])
    return unrefined_message(capped, chain) if capped else ""


#: The ``method`` of an estimate of smooth-curvature flexures only.
SMOOTH_METHOD = f"n against n + {REFINE_BY}"


def estimate_method(chain):
    """What the estimate of ``chain`` compares, per flexure kind: results.json's
    ``accuracy.method``. Smooth-curvature flexures ``n`` against ``n + REFINE_BY`` terms,
    discrete ones ``N`` against ``2N`` segments with every change times
    ``SEGMENT_EXTRAPOLATION`` (:func:`change_factor`), a mixed mechanism both, naming
    which flexure is which; ``none`` where no estimate is taken (:func:`unestimated`: the
    message says why) or none is needed (no flexure).

    >>> from sc_casadi import Chain, Flexure
    >>> estimate_method(Chain([Flexure("a", 1.0, 1.0, n=3)]))
    'n against n + 2'
    >>> estimate_method(Chain([Flexure("d", 1.0, 1.0, model="discrete", segments=8)]))
    'N against 2N segments, every change times SEGMENT_EXTRAPOLATION = 2'
    """
    if unestimated(chain):
        return "none: the model's error is not estimated (the message says why)"
    smooth = [e.name for e in chain.elements if is_smooth_curvature(e)]
    discrete = discrete_flexures(chain)
    if not smooth and not discrete:
        return "none: no flexure (rigid links and pins are exact)"
    if not discrete:
        return SMOOTH_METHOD
    times = f"every change times SEGMENT_EXTRAPOLATION = {SEGMENT_EXTRAPOLATION:g}"
    if not smooth:
        return f"N against 2N segments, {times}"

    def named(names):
        return f"flexure{'s' if len(names) > 1 else ''} {', '.join(map(repr, names))}"

    return (f"n against n + {REFINE_BY} terms in smooth-curvature {named(smooth)} and N "
            f"against 2N segments in discrete {named(discrete)}, solved together, {times}")


def points_along_discrete(chain):
    """``{flexure: [point names]}``: the named points of ``chain`` strictly inside a
    discrete flexure (their ``s`` more than ``SPLIT_TOL`` of its length from either end).
    There the discrete model's error is of the first order with a coefficient that depends
    on where the point falls between the springs, which differs from ``N`` to ``2N``."""
    discrete = {e.name: e.length for e in chain.elements if flexure_model(e) == "discrete"}
    out = {}
    for name, point in getattr(chain, "points", {}).items():
        length = discrete.get(point.frame)
        s = getattr(point, "s", None)
        if length is not None and s is not None and \
                SPLIT_TOL * length < s < (1.0 - SPLIT_TOL) * length:
            out.setdefault(point.frame, []).append(name)
    return out


def discrete_flexures(chain):
    """The names of the discrete flexures of ``chain`` (an assembly, or an equilibrium's);
    none of None."""
    chain = getattr(chain, "chain", chain)
    return () if chain is None else tuple(
        e.name for e in chain.elements if flexure_model(e) == "discrete")


def resolution(flexure):
    """What a refinable flexure's estimate reports as its ``n``: a smooth-curvature
    flexure's ``n`` (per stretch), a discrete one's segments."""
    return flexure.segments if flexure_model(flexure) == "discrete" else flexure.n


# A discrete flexure's error falls as 1/N^p with p >= 1 (its positions and angles p = 2, its
# peak stress p = 1: sampled at springs half a segment from the clamp), so the N-segment
# answer's error, 2^p / (2^p - 1) times its change to 2N, is at most this times the change.
SEGMENT_EXTRAPOLATION = 2.0


def change_factor(chain):
    """What the estimate multiplies each change from the coarse to the finer model by to
    have the coarse answer's error: 1 where every flexure is smooth curvature (its error
    falls spectrally: the change is the error), ``SEGMENT_EXTRAPOLATION`` where a discrete
    flexure is (the change from N to 2N segments is 3/4 of the error of positions and
    angles, 1/2 of the peak stress's; the factor for every entry, a discrete flexure's
    error moving the whole mechanism's)."""
    return SEGMENT_EXTRAPOLATION if discrete_flexures(chain) else 1.0


def scaled_pose_error(error, factor):
    """The pose error function ``error(a, b)`` (:func:`planar_pose_error`) times ``factor``."""
    if factor == 1.0:
        return error
    return lambda a, b: tuple(factor * v for v in error(a, b))


def _padded(result, fine):
    """The coordinates of ``result`` for the refined assembly: new terms (of each stretch of
    a split flexure) start at zero."""
    chain = result.chain
    return fine.split(chain.padded(chain.stack(result.q), fine))


def _local_tips(result):
    """Each refinable flexure's tip pose in its own base frame ``(x, y, angle)``."""
    chain, frames = result.chain, result.frames
    out = {}
    for e, prox in zip(chain.elements, chain.proximal_frames()):
        if is_refinable(e):
            b, t = frames[prox], frames[e.name]
            c, s = math.cos(b.angle), math.sin(b.angle)
            dx, dy = t.x - b.x, t.y - b.y
            out[e.name] = (c * dx + s * dy, -s * dx + c * dy, t.angle - b.angle)
    return out


def _resolve(result, names, by, options=None, formulation="auto", finer=False):
    """``result``'s equilibrium with the flexures ``names`` refined by ``by`` terms
    (``finer``: the estimate's :func:`~sc_casadi.model.flexure.finer_model`)."""
    fine = (finer_model(result.chain, names) if finer
            else with_more_terms(result.chain, by, names))
    path = LoadPath(fine, result.loads, options, formulation=formulation)
    return path.solve(initial=_padded(result, fine), load_factor=result.load_factor)


def estimate_truncation(result, *, tolerance=DEFAULT_TOLERANCE, options=None,
                        formulation="auto"):
    """The truncation estimate of an equilibrium (see the module docstring).

    Parameters
    ----------
    result : EquilibriumResult
        A converged equilibrium.
    tolerance : float
        Positions as a fraction of the mechanism's length, angles in rad.

    Returns
    -------
    AccuracyEstimate
    """
    length = result.chain.characteristic_length()
    smooth = [e.name for e in result.chain.elements if is_refinable(e)]
    method = estimate_method(result.chain)
    empty = MappingProxyType({})
    if not result.converged:
        return AccuracyEstimate(False, "the equilibrium did not converge: nothing to estimate",
                                empty, empty, math.nan, math.nan, tolerance, length,
                                max_stress=math.nan, method=method)
    why = unestimated(result.chain)
    if why:
        return AccuracyEstimate(False, why, empty, empty, math.nan, math.nan, tolerance,
                                length, max_stress=math.nan, method=method)
    if not smooth:
        zero = pose_errors(result, result, lambda a, b: (0.0, 0.0))
        return AccuracyEstimate(True, NO_TRUNCATION, empty, MappingProxyType(zero["points"]),
                                0.0, 0.0, tolerance, length, result,
                                frames=MappingProxyType(zero["frames"]), method=method)
    fine = _resolve(result, set(smooth), REFINE_BY, options, formulation, finer=True)
    if not fine.converged:
        return AccuracyEstimate(False, f"the refined solve (n + {REFINE_BY}) did not "
                                       f"converge: {fine.message}", empty, empty, math.nan,
                                math.nan, tolerance, length, fine, max_stress=math.nan,
                                method=method)
    k = change_factor(result.chain)
    coarse_tips, fine_tips = _local_tips(result), _local_tips(fine)
    peaks = peak_errors(
        {n: result.chain.element(n).peak_curvature(result.q[n]) for n in smooth},
        {n: fine.chain.element(n).peak_curvature(fine.q[n]) for n in smooth},
        {n: result.chain.element(n).length for n in smooth},
        load_curvatures(result.chain, result.loads, factor=result.load_factor))
    flexures = {}
    for name in smooth:
        a, b = coarse_tips[name], fine_tips[name]
        rel, moved = peaks[name]
        flexures[name] = FlexureAccuracy(name, resolution(result.chain.element(name)), PoseError(
            k * math.hypot(a[0] - b[0], a[1] - b[1]), k * abs(a[2] - b[2])), k * float(rel),
            float(moved))
    poses = pose_errors(result, fine, scaled_pose_error(planar_pose_error, k))
    reactions = {n: e.scaled(k) for n, e in answer_reaction_errors(result, fine).items()}
    return AccuracyEstimate(
        True, "", MappingProxyType(flexures), MappingProxyType(poses["points"]),
        *largest_pose_errors(poses), tolerance, length, fine,
        max((f.max_stress for f in flexures.values()), default=0.0),
        MappingProxyType(poses["frames"]), MappingProxyType(reactions),
        largest_reaction_error(reactions)[0], method)


def solve_to_tolerance(result, names=None, *, tolerance=DEFAULT_TOLERANCE,
                       max_terms=MAX_AUTO_TERMS, options=None, formulation="auto"):
    """Raise ``n`` of the flexures ``names`` (default: every smooth one) by two terms at a
    time until the truncation estimate meets ``tolerance`` (or ``max_terms``).

    Starts from ``result`` (the branch it is on is kept: each step starts from the last
    answer padded with zeros). A flexure is refined while its own estimate exceeds the
    tolerance (its tip position against its length, its tip angle in rad; once every tip
    is within, its peak stress relative, the flexures within a factor of ten of the worst),
    or, when the mechanism's estimate does and no single flexure is to blame, together
    with the others. No flexure goes beyond ``max_terms`` (per stretch): a flexure
    at ``n`` is raised only while ``n + 2 <= max_terms``. Where the steps end above the
    tolerance (``max_terms`` reached, or a refined solve failed) the estimate returned says
    so: ``within_tolerance`` is false and its ``warning`` gives the numbers.

    Returns
    -------
    (EquilibriumResult, AccuracyEstimate)
        The answer with the final ``n`` per flexure and its estimate.
    """
    if not result.converged:
        raise ModelError("solve_to_tolerance needs a converged equilibrium to start from")
    smooth = {e.name for e in result.chain.elements if is_smooth_curvature(e)}
    coarse = {e.name for e in result.chain.elements if is_refinable(e)} - smooth  # discrete
    auto = {n for n in smooth if names is None or n in names}

    def choose(result, est):
        chain = result.chain
        room = {n for n in auto if chain.element(n).n + REFINE_BY <= max_terms}
        # where a discrete flexure is off, terms do not help
        grow = to_refine(est, chain, tolerance, room, fixed=coarse)
        # The estimate already solved every smooth flexure at n + 2: reuse it when that is
        # the step to take (not where it also doubled a discrete flexure's segments).
        whole = not coarse and grow == smooth and all(
            chain.element(n).n + REFINE_BY <= max_terms for n in grow)
        return grow, whole

    return refine_until(
        result, lambda r: estimate_truncation(r, tolerance=tolerance, options=options,
                                              formulation=formulation),
        choose, lambda r, grow: _resolve(r, grow, REFINE_BY, options, formulation))


def to_refine(est, chain, tolerance, room, fixed=()):
    """The flexures of ``room`` to refine where the estimate ``est`` of an answer of
    ``chain`` is above ``tolerance``: the one rule of ``n: auto``
    (:func:`solve_to_tolerance`) and the designs' refinement
    (:func:`~sc_casadi.analysis.design.refine.refine_until_accurate`). A flexure whose own
    tip is off first; then those whose stress is, within a factor of ten of the worst (a
    flexure's peak stress also moves with the loads the others pass on, its tip in its own
    frame much less); then, where no flexure is to blame, every one of ``room`` -- unless a
    flexure of ``fixed`` (refinable, but not by this refinement) is off: refining the
    others does not reduce its error. Empty where nothing is to refine.

    >>> from sc_casadi import Chain, Flexure
    >>> chain = Chain([Flexure("a", 1.0, 1.0), Flexure("b", 1.0, 1.0)])
    >>> est = AccuracyEstimate(True, "", {"a": FlexureAccuracy("a", 3, PoseError(1e-2, 0.0)),
    ...                                  "b": FlexureAccuracy("b", 3, PoseError(1e-6, 0.0))},
    ...                        {}, 1e-2, 0.0, 1e-3, 2.0)
    >>> to_refine(est, chain, 1e-3, {"a", "b"})
    {'a'}
    """
    def off(name, stress=True):
        f = est.flexures[name]
        return not within_tolerance(True, f.tip.position, f.tip.angle, tolerance,
                                    chain.element(name).length, f.max_stress if stress else 0.0)

    room = {n for n in room if n in est.flexures}
    grow = {n for n in room if off(n, stress=False)}
    worst = max((est.flexures[n].max_stress for n in room), default=0.0)
    grow = grow or {n for n in room if ESTIMATE_FACTOR * est.flexures[n].max_stress
                    > tolerance and est.flexures[n].max_stress >= worst / 10}
    if not grow and not any(off(n) for n in fixed if n in est.flexures):
        grow = set(room)  # no flexure to blame: all together
    return grow


def refine_until(result, estimate, choose, resolve):
    """The refinement of :func:`solve_to_tolerance` (planar) and
    :func:`~sc_casadi.analysis.spatial.spatial_to_tolerance`: from ``result`` and its
    ``estimate(result)``, while the estimate is converged and above its tolerance, refine
    the flexures ``choose(result, est)`` names (with whether the estimate's own refined
    solve is that step; an empty set stops) by ``resolve(result, names)``, until a refined
    solve fails. Returns the last ``(result, estimate)``.

    The structures it leaves behind are forgotten as it goes
    (:func:`~sc_casadi.cache.forget_structures`): every one it solved but the start's,
    the current answer's and its estimate's refined one, so its memory is that of the
    three it still uses, not the sum of every ``n`` it went through (a spatial flexure's
    models grow with ``n`` and its Magnus steps: at n = 12 and 132 steps some 1.4 GB
    each)."""
    start = result.chain.structure()
    seen = set()

    def live(result, est):
        kept = {start, result.chain.structure()}
        if est.refined is not None:
            kept.add(est.refined.chain.structure())
        seen.update(kept)
        forget_structures(seen - kept)
        seen.intersection_update(kept)

    est = estimate(result)
    live(result, est)
    while est.converged and not est.within_tolerance:
        grow, reuse = choose(result, est)
        if not grow:
            break
        nxt = est.refined if reuse else resolve(result, grow)
        if not nxt.converged:
            seen.add(nxt.chain.structure())
            break
        result = nxt
        est = estimate(result)
        live(result, est)
    live(result, est)
    return result, est


def prbm_warning(chain, loads):
    """A warning when a pseudo-rigid-body (PRBM) flexure carries a moment: its constants
    (gamma 0.85, K_theta 2.65, c_theta 1.24) are Howell's for a tip force; under a moment the
    pivot sits elsewhere and the spring differs, so the answer is off by more than its ~1 %
    of L. Empty otherwise."""
    prbm = [e.name for e in chain.elements if e.kind == "flexure" and e.model == "prbm"]
    moments = [ld for ld in loads if ld.kind == "moment" and ld.value != 0]
    if not prbm or not moments:
        return ""
    return (f"PRBM flexure{'s' if len(prbm) > 1 else ''} {', '.join(map(repr, prbm))} under "
            f"a moment: the PRBM constants are calibrated for tip forces (gamma 0.85, K_theta "
            f"2.65, c_theta 1.24), not moments; use model smooth_curvature for this loading")
