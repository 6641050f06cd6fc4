r"""How wrong is n here? Truncation estimates of the smooth curvature model, and n chosen to
meet a tolerance.

The smooth curvature model is exact for curvatures in the span of its ``n`` Legendre terms and
converges as terms are added: spectrally for smooth loadings (a tip force: each pair of terms
divides the error by a large factor), algebraically where a load along the strip kinks or
breaks the curvature. The estimate solves the same equilibrium once more with every
smooth-curvature flexure refined from ``n`` to ``n + 2`` terms, started from the ``n``-term
answer padded with zeros at full load (so it stays on the same branch), and takes the
difference as the error of the ``n``-term answer:

.. math::

    e_{pos} \approx |p_{n}(s) - p_{n+2}(s)|, \qquad e_{ang} \approx |\theta_n - \theta_{n+2}| .

Two terms, not one: one odd and one even polynomial, so both a symmetric and an antisymmetric
shape gain a term (an S-shaped, guided flexure gains nothing from an even one). Where the
error falls fast, :math:`e_{n+2} \ll e_n` and the difference is the error itself (tested
against the exact elastica: within a few per cent for a cantilever and a guided flexure);
where it falls algebraically, it is a fair fraction of it. Each flexure also reports the
change of its own tip in its own base frame, which says which flexure needs more terms.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
>>> from sc_casadi.analysis.accuracy import estimate_truncation
>>> chain = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
>>> est = estimate_truncation(solve_equilibrium(chain, [Force("tip", (0.0, 5.0))]))
>>> est.converged, f"{est.points['tip'].position:.1e}", est.within_tolerance  # true 1.8e-4
(True, '1.8e-04', True)
"""

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..errors import ModelError
from ..model.flexure import MAX_TERMS
from ..solve.path import LoadPath
from ..solve.result import Outcome
from .defaults import DEFAULT_TOLERANCE, MAX_AUTO_TERMS, REFINE_BY

__all__ = ["PoseError", "FlexureAccuracy", "AccuracyEstimate", "estimate_truncation",
           "solve_to_tolerance", "prbm_warning", "truncation_note", "refined",
           "estimate_entries", "within_tolerance", "truncation_warning",
           "NO_TRUNCATION", "DEFAULT_TOLERANCE", "MAX_AUTO_TERMS",
           "REFINE_BY"]



@dataclass(frozen=True)
class PoseError:
    """Estimated error of a pose: ``position`` [length] and ``angle`` [rad]."""

    position: float
    angle: float


@dataclass(frozen=True)
class FlexureAccuracy:
    """One smooth-curvature flexure: its ``n`` and the estimated error of its own tip in its
    own base frame (``tip``)."""

    name: str
    n: int
    tip: PoseError


@dataclass(frozen=True)
class AccuracyEstimate(Outcome):
    """The truncation estimate of one equilibrium (the result contract of
    :mod:`sc_casadi.solve.result`: ``converged`` is whether the refined solve succeeded).

    Attributes
    ----------
    flexures : mapping of str to FlexureAccuracy
    points : mapping of str to PoseError
        Every named point (every frame if there are none).
    max_position, max_angle : float
        The largest of ``points`` [length], [rad].
    tolerance : float
        Positions as a fraction of ``length``, angles in rad.
    within_tolerance : bool
    length : float
        The mechanism's characteristic length.
    refined : EquilibriumResult
        The equilibrium with ``n + 2`` terms (more accurate; what :func:`solve_to_tolerance`
        steps to).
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

    @property
    def within_tolerance(self):
        return within_tolerance(self.converged, self.max_position, self.max_angle,
                                self.tolerance, self.length)

    @property
    def warning(self):
        """Empty within the tolerance; else a line that says what to do."""
        if not self.converged or self.within_tolerance:
            return ""
        return truncation_warning(self.max_position, self.max_angle, self.tolerance,
                                  self.length, [(f.name, f.n, f.tip.position)
                                                for f in self.flexures.values()])

    def as_dict(self):
        """The ``accuracy`` entry of results.json."""
        flexures = {k: (v.n, [v.tip.position], [v.tip.angle]) for k, v in self.flexures.items()}
        points = {k: ([v.position], [v.angle]) for k, v in self.points.items()}
        return estimate_entries([self.converged], [self.message], flexures, points,
                                [self.max_position], [self.max_angle], self.tolerance,
                                [self.length])[0]


def within_tolerance(converged, max_position, max_angle, tolerance, length):
    """Whether an estimate is within ``tolerance`` (positions as a fraction of ``length``,
    angles in rad); NaN errors (no estimate) are not."""
    return bool(converged and max_position <= tolerance * length and max_angle <= tolerance)


def truncation_warning(max_position, max_angle, tolerance, length, flexures=()):
    """The line of an estimate above its tolerance; ``flexures``: ``(name, n, tip position
    error)`` of each smooth flexure, the one whose tip moved most named in the line."""
    worst = max(flexures, key=lambda f: f[2], default=None)
    which = f" (most from flexure {worst[0]!r}, n = {worst[1]})" if worst else ""
    return (f"truncation: the answer may be off by {max_position:.3g} in position "
            f"({max_position / length:.2g} of the mechanism's length) and "
            f"{math.degrees(max_angle):.3g} deg{which}, above the tolerance "
            f"{tolerance:g}: raise n, or give n: auto")


def estimate_entries(converged, messages, flexures, points, max_position, max_angle,
                     tolerance, length):
    """The ``accuracy`` entries of results.json of many estimates, from columns (one entry
    per case; :meth:`AccuracyEstimate.as_dict` is the one-case call).

    ``converged``, ``messages``, ``max_position``, ``max_angle`` (rad), ``length``: one per
    case; ``flexures``: ``{name: (n, tip positions, tip angles)}``; ``points``:
    ``{name: (positions, angles)}``; a case that did not converge lists neither.
    """
    method = f"n against n + {REFINE_BY}"
    cases = len(converged)
    # Per name, every case's inner dict; then a dict of names per case (fewer Python
    # operations per case than nested comprehensions: 10,000 cases in milliseconds).
    flex = [[{"n": n, "tip_position": p, "tip_angle_deg": a}
             for p, a in zip(pos, np.degrees(ang).tolist())]
            for n, pos, ang in flexures.values()]
    pts = [[{"position": p, "angle_deg": a} for p, a in zip(pos, np.degrees(ang).tolist())]
           for pos, ang in points.values()]
    fnames, pnames = list(flexures), list(points)
    fl = [dict(zip(fnames, row)) for row in zip(*flex)] if flex else [{}] * cases
    pt = [dict(zip(pnames, row)) for row in zip(*pts)] if pts else [{}] * cases
    # (an empty mapping is shared where there are no names: copied below, as every entry's own)
    return [{"converged": ok, "method": method, "tolerance": tolerance,
             "within_tolerance": within_tolerance(ok, mp, ma, tolerance, ln),
             "max_position": mp, "max_angle_deg": ma_deg,
             "flexures": f if ok and f else {}, "points": q if ok and q else {},
             "message": msg}
            for ok, msg, mp, ma, ma_deg, ln, f, q in zip(
                converged, messages, max_position, max_angle,
                np.degrees(np.asarray(max_angle, dtype=float)).tolist(), length, fl, pt)]


def _smooth(e):
    return e.kind == "flexure" and e.model == "smooth_curvature"


# The estimate's message for a mechanism without a smooth-curvature flexure.
NO_TRUNCATION = ("no smooth-curvature flexure: the model has no truncation in n (discrete and "
                 "PRBM models converge in their own way)")


def refined(assembly, names, by=REFINE_BY):
    """``assembly`` with the smooth-curvature flexures ``names`` given ``by`` more terms."""
    return assembly.with_elements(
        lambda e: dataclasses.replace(e, n=min(e.n + by, MAX_TERMS))
        if _smooth(e) and e.name in names else e)


def _padded(result, fine):
    """The coordinates of ``result`` for the refined assembly: new terms (of each stretch of
    a split flexure) start at zero."""
    chain = result.chain
    return fine.split(chain.padded(chain.stack(result.q), fine))


def _local_tips(result):
    """Each smooth flexure's tip pose in its own base frame ``(x, y, angle)``."""
    chain, frames = result.chain, result.frames
    out = {}
    for e, prox in zip(chain.elements, chain.proximal_frames()):
        if _smooth(e):
            b, t = frames[prox], frames[e.name]
            c, s = math.cos(b.angle), math.sin(b.angle)
            dx, dy = t.x - b.x, t.y - b.y
            out[e.name] = (c * dx + s * dy, -s * dx + c * dy, t.angle - b.angle)
    return out


def _resolve(result, names, by, options=None, formulation="auto"):
    """``result``'s equilibrium with the flexures ``names`` refined by ``by`` terms."""
    fine = refined(result.chain, names, by)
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
    smooth = [e.name for e in result.chain.elements if _smooth(e)]
    empty = MappingProxyType({})
    if not result.converged:
        return AccuracyEstimate(False, "the equilibrium did not converge: nothing to estimate",
                                empty, empty, math.nan, math.nan, tolerance, length)
    if not smooth:
        zero = {n: PoseError(0.0, 0.0) for n in (result.points or result.frames)}
        return AccuracyEstimate(True, NO_TRUNCATION, empty, MappingProxyType(zero), 0.0,
                                0.0, tolerance, length, result)
    fine = _resolve(result, set(smooth), REFINE_BY, options, formulation)
    if not fine.converged:
        return AccuracyEstimate(False, f"the refined solve (n + {REFINE_BY}) did not "
                                       f"converge: {fine.message}", empty, empty, math.nan,
                                math.nan, tolerance, length, fine)
    coarse_tips, fine_tips = _local_tips(result), _local_tips(fine)
    flexures = {}
    for name in smooth:
        a, b = coarse_tips[name], fine_tips[name]
        flexures[name] = FlexureAccuracy(name, result.chain.element(name).n, PoseError(
            math.hypot(a[0] - b[0], a[1] - b[1]), abs(a[2] - b[2])))
    poses, refined = (result.points, fine.points) if result.points else (result.frames,
                                                                         fine.frames)
    points = {n: PoseError(math.hypot(p.x - refined[n].x, p.y - refined[n].y),
                           abs(p.angle - refined[n].angle)) for n, p in poses.items()}
    return AccuracyEstimate(
        True, truncation_note(result.chain, result.loads), MappingProxyType(flexures),
        MappingProxyType(points),
        max((p.position for p in points.values()), default=0.0),
        max((p.angle for p in points.values()), default=0.0), tolerance, length, fine)


def truncation_note(chain, loads):
    """Why the estimate may be too small: loads (forces, moments, tendon guides) at points
    along a smooth flexure make its curvature jump or kink there, which a Legendre series
    approaches only algebraically, and n against n + 2 then understates the error (up to
    several times, tests/test_accuracy.py). Empty when no load acts along one."""
    used = {name for load in loads for name in load.points_used}
    along = sorted({chain.points[n].frame for n in used if n in chain.points
                    and chain.points[n].s is not None
                    and 0.0 < chain.points[n].s < chain.element(chain.points[n].frame).length
                    and _smooth(chain.element(chain.points[n].frame))})
    if not along:
        return ""
    return (f"loads act along flexure{'s' if len(along) > 1 else ''} "
            f"{', '.join(map(repr, along))}: the curvature jumps or kinks at those points, "
            "the series converges slowly there and this estimate may be several times too "
            "small; split the flexure at the load points for an exact representation")


def solve_to_tolerance(result, names=None, *, tolerance=DEFAULT_TOLERANCE,
                       max_terms=MAX_AUTO_TERMS, options=None, formulation="auto"):
    """Raise ``n`` of the flexures ``names`` (default: every smooth one) by two terms at a
    time until the truncation estimate meets ``tolerance`` (or ``max_terms``).

    Starts from ``result`` (the branch it is on is kept: each step starts from the last
    answer padded with zeros). A flexure is refined while its own tip estimate exceeds the
    tolerance (its tip position against its length, its tip angle in rad), or, when the
    mechanism's estimate does and no single flexure is to blame, together with the others.

    Returns
    -------
    (EquilibriumResult, AccuracyEstimate)
        The answer with the final ``n`` per flexure and its estimate.
    """
    if not result.converged:
        raise ModelError("solve_to_tolerance needs a converged equilibrium to start from")
    smooth = {e.name for e in result.chain.elements if _smooth(e)}
    auto = {n for n in smooth if names is None or n in names}
    est = estimate_truncation(result, tolerance=tolerance, options=options,
                              formulation=formulation)
    while est.converged and not est.within_tolerance:
        chain = result.chain
        grow = {n for n in auto if chain.element(n).n < max_terms
                and (est.flexures[n].tip.position > tolerance * chain.element(n).length
                     or est.flexures[n].tip.angle > tolerance)}
        if not grow:
            grow = {n for n in auto if chain.element(n).n < max_terms}
        if not grow:
            break
        # The estimate already solved every smooth flexure at n + 2: reuse it when that is
        # the step to take.
        whole = grow == smooth and all(chain.element(n).n + REFINE_BY <= max_terms
                                       for n in grow)
        nxt = est.refined if whole else _resolve(result, grow, REFINE_BY, options,
                                                 formulation)
        if not nxt.converged:
            break
        result = nxt
        est = estimate_truncation(result, tolerance=tolerance, options=options,
                                  formulation=formulation)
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
