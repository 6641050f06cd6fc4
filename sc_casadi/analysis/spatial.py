r"""Analyses particular to spatial chains: the truncation estimate in SE(3).

The estimate is the planar one's (:mod:`~sc_casadi.analysis.accuracy`): the equilibrium
solved again with ``n + 2`` terms in every field of every spatial flexure (from the answer,
the new terms at zero), and the difference reported per flexure (its tip in its own base
frame) and per pose, every named point and every frame (the poses an equilibrium
reports, :data:`~sc_casadi.analysis.accuracy.COVERED_POSES`): the distance between the
positions and the angle of the relative rotation :math:`R_a^T R_b` (:func:`axis_angle`,
by atan2, :func:`spatial_pose_error`); and per flexure the relative
change of every peak it reports (bending curvature, twist rate and, with a section, the
normal, shear and equivalent stress, :func:`~sc_casadi.analysis.accuracy.spatial_peak_errors`),
held to the tolerance as the planar stress estimate is (``max_stress``); and every reaction
(closures', contacts' world force and moment), relative to the force scale, as the planar
estimate's (:func:`~sc_casadi.analysis.accuracy.reaction_errors`, ``max_reaction``).

It also gives how far a pose has turned from its rest pose, or relative to another body
(:func:`rotation_change_angles`: the angle of the rotation and its angles about the pose's
own axes, :func:`axis_angle` and :func:`body_angle` of :func:`rotation_change`), the
numbers a design's rotation-change targets take.

Examples
--------
>>> from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint
>>> from sc_casadi import solve_equilibrium
>>> from sc_casadi.analysis.spatial import spatial_truncation
>>> chain = SpatialChain([SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, n=2)],
...                      points={"tip": SpatialPoint("b")})
>>> est = spatial_truncation(solve_equilibrium(chain, [SpatialForce("tip", (0, 1.0, 0))]))
>>> est.converged, f"{est.max_position:.2e}"   # the true error (against n = 8): 9.40e-05
(True, '9.39e-05')
"""

import math
from dataclasses import replace
from types import MappingProxyType

import casadi as ca
import numpy as np

from ..errors import ModelError
from ..model.checks import point_or_frame
from ..model.flexure import finer_model, with_more_terms
from ..model.spatial import MAX_STEPS, steps_for
from ..solve.path import LoadPath
from .accuracy import (
    AccuracyEstimate,
    FlexureAccuracy,
    PoseError,
    answer_reaction_errors,
    estimate_method,
    largest_pose_errors,
    largest_reaction_error,
    pose_errors,
    refine_until,
    spatial_peak_errors,
    spatial_yardsticks,
    unrefined,
    unrefined_message,
    within_tolerance,
)
from .defaults import DEFAULT_TOLERANCE, ESTIMATE_FACTOR, MAX_AUTO_TERMS, REFINE_BY

# n: auto raises a stalled flexure's Magnus steps (those of its n + 2) by at least this
# factor (the pose error falls as steps^-6: 2 is a factor 64)
STEPS_RAISE = 2.0

__all__ = ["spatial_truncation", "spatial_to_tolerance", "spatial_pose_error", "rotation_angle",
           "axis_angle", "body_angle", "rotation_change", "change_angle", "rotation_change_angles",
           "CHANGE_ANGLES", "BODY_AXES"]


def rotation_angle(ra, rb):
    r"""The angle (rad) of the rotation from ``ra`` to ``rb`` (3 x 3 arrays):
    :func:`axis_angle` of :math:`M = R_a^T R_b`.

    >>> r = np.array([[1.0, -1e-9, 0.0], [1e-9, 1.0, 0.0], [0.0, 0.0, 1.0]])
    >>> f"{rotation_angle(np.eye(3), r):.3e}"
    '1.000e-09'
    """
    return axis_angle(np.asarray(ra).T @ np.asarray(rb))


def _symbolic(m):
    return isinstance(m, (ca.SX, ca.MX))


def axis_angle(m):
    r"""The angle (rad, in :math:`[0, \pi]`) of the rotation ``m`` (3 x 3: an array, or
    CasADi SX): the magnitude of its axis-angle (rotation) vector,

    .. math::

        \theta = \operatorname{atan2}\big(\tfrac12|\mathrm{vee}(M - M^T)|,\;
        \tfrac12(\mathrm{tr} M - 1)\big),

    accurate to round-off at every angle (:math:`\arccos` of the cosine alone loses half
    the digits of a small angle, all of them below 1e-8 rad). Not differentiable at
    :math:`\theta = 0` (a cone there, as every magnitude): on SX its derivative there is
    taken as 0, so a design may start at rest.

    >>> c, s = math.cos(0.3), math.sin(0.3)
    >>> round(axis_angle(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])), 15)
    0.3
    """
    d = (m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1])
    if _symbolic(m):  # at no rotation its derivative is taken as 0 (not NaN): a start at rest
        s2 = d[0] ** 2 + d[1] ** 2 + d[2] ** 2
        sin2 = ca.if_else(s2 > 0, ca.sqrt(ca.if_else(s2 > 0, s2, 1.0)), 0.0)
        return ca.atan2(sin2 / 2.0, (m[0, 0] + m[1, 1] + m[2, 2] - 1.0) / 2.0)
    return math.atan2(math.hypot(*d) / 2.0, (np.trace(m) - 1.0) / 2.0)


#: The body axis of ``body_angle_x_deg`` ... (0, 1, 2) and the two others, cyclic.
BODY_AXES = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}


def body_angle(m, axis):
    r"""The angle (rad, in :math:`(-\pi, \pi)`) of the rotation ``m`` about its body's own
    axis ``axis`` (``"x"``, ``"y"`` or ``"z"``; ``m`` an array or SX): the *twist* of the
    swing-twist decomposition :math:`M = S\,T_a(\varphi)` (:math:`S` about an axis normal
    to :math:`a`), :math:`\varphi = 2\operatorname{atan2}(q_a, q_w)` of the unit quaternion
    of :math:`M`, which with :math:`q_a = (M_{cb} - M_{bc})/(4 q_w)`,
    :math:`4 q_w^2 = 1 + \mathrm{tr} M` is

    .. math::

        \varphi_a = 2\operatorname{atan2}(M_{cb} - M_{bc},\; 1 + \mathrm{tr} M)

    (:math:`b, c` the other axes in cyclic order): no square root, smooth but at a half
    turn, a small angle kept to its last digits; exact for a rotation about :math:`a`, and
    for one about :math:`a` after (or before) one about any axis normal to it: a blade
    bent sideways and twisted about its own axis, :math:`R_z(\theta) R_x(\varphi)`, has
    :math:`\varphi_x = \varphi`.

    >>> c, s = math.cos(0.5), math.sin(0.5)
    >>> bend = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    >>> twist = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    >>> round(body_angle(bend @ twist, "x"), 15), round(body_angle(bend @ twist, "z"), 15)
    (0.5, 0.5)
    """
    b, c = BODY_AXES[axis]
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    return 2.0 * (ca.atan2 if _symbolic(m) else math.atan2)(m[c, b] - m[b, c], 1.0 + trace)


def rotation_change(rotation, rest, frame=None, frame_rest=None):
    r"""The change of a body's rotation from its rest, in the body's own (rest) axes:
    :math:`D = R_0^T R` (``rotation`` :math:`R`, ``rest`` :math:`R_0`); relative to another
    body (``frame`` :math:`R_F`, ``frame_rest`` :math:`R_{F0}`) the change of the relative
    rotation :math:`Q = R_F^T R`, :math:`D = Q_0^T Q` (the relative rotation from rest,
    with the base as ``frame`` the first). Arrays or SX (3 x 3).

    >>> c, s = math.cos(0.2), math.sin(0.2)
    >>> yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    >>> twist = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    >>> np.allclose(rotation_change(yaw @ twist, yaw), twist)
    True
    """
    mul = ca.mtimes if _symbolic(rotation) else np.matmul
    if frame is not None:
        rotation, rest = mul(frame.T, rotation), mul(frame_rest.T, rest)
    return mul(rest.T, rotation)


#: The rotation-change quantities of a spatial pose (:func:`rotation_change_angles`), deg.
CHANGE_ANGLES = ("rotation_angle_deg", "body_angle_x_deg", "body_angle_y_deg",
                 "body_angle_z_deg")


def change_angle(m, what):
    """:data:`CHANGE_ANGLES` entry ``what`` (degrees) of the rotation change ``m``
    (:func:`rotation_change`): :func:`axis_angle` or :func:`body_angle`."""
    angle = axis_angle(m) if what == "rotation_angle_deg" else body_angle(m, what[-5])
    return angle * (180.0 / math.pi)


def rotation_change_angles(result, name, relative_to=None):
    r"""How far point or frame ``name`` of the spatial equilibrium ``result`` has turned
    from its rest pose, or relative to point or frame ``relative_to`` from their rest
    (:func:`rotation_change`), in degrees: ``{"rotation_angle_deg": ...,
    "body_angle_x_deg": ..., "body_angle_y_deg": ..., "body_angle_z_deg": ...}``, the
    :func:`axis_angle` and the :func:`body_angle` about its own x, y, z. The same numbers
    as a design's targets ``points.N.rotation_angle_deg``,
    ``points.N.relative_to.M.body_angle_x_deg`` (:mod:`~sc_casadi.analysis.design.quantities`).

    Examples
    --------
    >>> from sc_casadi import SpatialChain, SpatialFlexure, SpatialMoment, SpatialPoint
    >>> from sc_casadi import solve_equilibrium
    >>> chain = SpatialChain([SpatialFlexure("b", 1.0, 2.0, 1.0, 1.0, n=2)],
    ...                      points={"tip": SpatialPoint("b")})
    >>> res = solve_equilibrium(chain, [SpatialMoment("tip", (0.5, 0.0, 0.0))])
    >>> out = rotation_change_angles(res, "tip")   # T L / GJ = 0.25 rad
    >>> round(math.radians(out["body_angle_x_deg"]), 12), round(out["body_angle_z_deg"], 12)
    (0.25, 0.0)
    """
    chain = result.chain
    names = [name] + ([] if relative_to is None else [relative_to])
    at_rest = chain.model().evaluate(chain.rest(), chain.parameters())  # every joint at rest
    rot, rest = [], []
    for n in names:
        where = point_or_frame(n, chain.points, chain.frame_names, "a rotation change of")
        if where is None:
            raise ModelError(f"{n!r} is neither a point nor a frame; points are "
                             f"{', '.join(chain.points) or '(none)'}, frames "
                             f"{', '.join(chain.frame_names)}")
        k = 0 if where == "frame" else 1
        rot.append(np.asarray((result.frames, result.points)[k][n].rotation, dtype=float))
        rest.append(np.asarray(at_rest[k][n].rotation, dtype=float))
    m = rotation_change(rot[0], rest[0], *(rot[1:] + rest[1:]))
    return {what: change_angle(m, what) for what in CHANGE_ANGLES}


def _local(frames, prox, name):
    b, t = frames[prox], frames[name]
    return b.rotation.T @ (t.position - b.position), b.rotation.T @ t.rotation


def spatial_truncation(result, *, tolerance=DEFAULT_TOLERANCE, options=None,
                       formulation="auto"):
    """The truncation estimate (:class:`~sc_casadi.analysis.accuracy.AccuracyEstimate`) of
    a spatial equilibrium ``result``."""
    chain = result.chain
    length = chain.characteristic_length()
    empty = MappingProxyType({})
    method = estimate_method(chain)
    if not result.converged:
        return AccuracyEstimate(False, "the equilibrium did not converge: nothing to estimate",
                                empty, empty, math.nan, math.nan, tolerance, length,
                                method=method)
    flex = {e.name for e in chain.elements if e.kind == "flexure"}
    capped = unrefined(chain, flex)
    if capped:
        return AccuracyEstimate(False, unrefined_message(capped), empty, empty, math.nan,
                                math.nan, tolerance, length, method=method)
    # against the finer model (n + 2 on twice the Magnus steps): the coarse answer's pose
    # error is in the difference too
    fine = _refined_solve(result, flex, options, formulation, finer=True)
    if not fine.converged:
        return AccuracyEstimate(False, f"the refined solve (n + {REFINE_BY}) did not "
                                       f"converge: {fine.message}", empty, empty, math.nan,
                                math.nan, tolerance, length, fine, method=method)
    per = {}
    names = [e.name for e in chain.elements if e.kind == "flexure"]
    peaks = spatial_peak_errors({n: result.flexures[n] for n in names},
                                {n: fine.flexures[n] for n in names},
                                {n: chain.element(n).length for n in names},
                                spatial_yardsticks(chain, result.loads,
                                                   factor=result.load_factor))
    for e, prox in zip(chain.elements, chain.proximal_frames()):
        if e.kind == "flexure":
            pa, ra = _local(result.frames, prox, e.name)
            pb, rb = _local(fine.frames, prox, e.name)
            # n as "twist/y/z" terms (the report's one text for the three counts)
            per[e.name] = FlexureAccuracy(e.name, "/".join(map(str, e.n)), PoseError(
                float(np.linalg.norm(pa - pb)), rotation_angle(ra, rb)), *peaks[e.name])
    poses = pose_errors(result, fine, spatial_pose_error)
    reactions = answer_reaction_errors(result, fine)
    return AccuracyEstimate(
        True, "", MappingProxyType(per), MappingProxyType(poses["points"]),
        *largest_pose_errors(poses), tolerance, length, fine,
        max((f.max_stress for f in per.values()), default=0.0),
        MappingProxyType(poses["frames"]), MappingProxyType(reactions),
        largest_reaction_error(reactions)[0], method)


def spatial_pose_error(a, b):
    """``(position error, angle error)`` of two spatial poses (``position``, ``rotation``):
    the distance of the positions and the angle of the relative rotation
    (:func:`rotation_angle`), the error :func:`spatial_truncation` reports per pose."""
    return (float(np.linalg.norm(np.asarray(a.position) - np.asarray(b.position))),
            rotation_angle(a.rotation, b.rotation))


def _refined_solve(result, names, options, formulation, by=REFINE_BY, finer=False):
    """``result``'s equilibrium again with ``by`` more terms in every field of the flexures
    ``names`` (``finer``: the estimate's :func:`~sc_casadi.model.flexure.finer_model`,
    finer Magnus steps too), from its answer (the new terms at zero)."""
    chain = result.chain
    fine_chain = finer_model(chain, names) if finer else with_more_terms(chain, by, names)
    initial = {name: (fine_chain.element(name).padded(q, chain.element(name))
                      if chain.element(name).kind == "flexure" else q)
               for name, q in result.q.items()}
    return LoadPath(fine_chain, result.loads, options, formulation=formulation).solve(
        initial=initial, load_factor=result.load_factor)


def spatial_to_tolerance(result, names=None, *, tolerance=DEFAULT_TOLERANCE,
                         max_terms=MAX_AUTO_TERMS, options=None, formulation="auto"):
    r"""``n: auto`` on a spatial chain: raise every field of the flexures ``names`` (default:
    all) by two terms at a time until :func:`spatial_truncation` meets ``tolerance`` (as
    :func:`~sc_casadi.analysis.accuracy.solve_to_tolerance` does on a planar one).

    A flexure is refined while its own tip estimate (position against its length, angle in
    rad, in its base frame) is above the tolerance; when none is but the points' estimate
    is, all of them together. A flexure whose largest field would pass ``max_terms`` stays.
    Each step starts from the last answer (new terms at zero), so the branch is kept. A
    flexure whose estimate did not halve with its last step may be at the Magnus steps'
    floor (the pose error, :math:`\propto \mathrm{steps}^{-6}`, grows with ``n`` at fixed
    steps): it gets ``max(STEPS_RAISE, (2 e / tolerance)^(1/6))`` times the steps its
    ``n + 2`` needs instead of more terms. The floor is only where neither reduced the
    estimate: a terms step that did not reduce it at all followed by a steps raise that did
    not halve it (or, at ``MAX_STEPS``, a terms step that did not reduce it); there the
    refinement stops and the estimate's ``message`` names the floor and the fix. Where the
    terms step did reduce it, only by less than half, and the steps raise did not halve it,
    the series is slower than halving per two terms, not at a floor: it gets more terms
    (without a steps raise again while they reduce it). Where the steps end above the
    tolerance the estimate returned says so (``within_tolerance`` false).

    Returns
    -------
    (EquilibriumResult, AccuracyEstimate)

    Examples
    --------
    >>> from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint
    >>> from sc_casadi import solve_equilibrium
    >>> chain = SpatialChain([SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, n=2)],
    ...                      points={"tip": SpatialPoint("b")})
    >>> res, est = spatial_to_tolerance(solve_equilibrium(
    ...     chain, [SpatialForce("tip", (0, 1.0, 0))]), tolerance=1e-3)
    >>> res.chain.element("b").n, est.within_tolerance  # n = 4: the peak curvature 8.8e-4 off
    ((6, 6, 6), True)
    """
    if not result.converged:
        raise ModelError("spatial_to_tolerance needs a converged equilibrium to start from")
    flex = {e.name for e in result.chain.elements if e.kind == "flexure"}
    auto = {n for n in flex if names is None or n in names}

    def choose(result, est):
        chain = result.chain
        room = {n for n in auto if max(chain.element(n).n) + REFINE_BY <= max_terms}
        grow = {n for n in room if not within_tolerance(
            True, est.flexures[n].tip.position, est.flexures[n].tip.angle, tolerance,
            chain.element(n).length)}
        # then those whose peaks (curvature, twist, stress) are off, within a factor of ten
        # of the worst (as the planar n: auto); then all together
        worst = max((est.flexures[n].max_stress for n in room), default=0.0)
        grow = grow or {n for n in room if ESTIMATE_FACTOR * est.flexures[n].max_stress
                        > tolerance and est.flexures[n].max_stress >= worst / 10} or room
        # a flexure whose estimate did not halve with its last step may be at the Magnus
        # steps' floor (the pose error, ~ steps^-6, not the series'): more steps. A floor
        # only where neither a terms step nor a steps step reduced it (a series slower
        # than halving per two terms keeps falling with n: more terms, not a stop)
        now = {n: _flexure_error(est.flexures[n], chain.element(n).length) for n in grow}
        floors.clear()
        raise_steps.clear()
        fell_before = {}
        for n in grow:
            if n not in last or now[n] <= last[n][0] / 2:
                continue
            e, (before, stepped, terms_fell) = chain.element(n), last[n]
            fell = now[n] < before
            if stepped:
                if terms_fell:
                    slow.add(n)          # the steps were not the floor: the series is slow
                else:
                    floors[n] = (now[n], e.steps)   # neither terms nor steps reduced it
            elif not fell and e.steps >= MAX_STEPS:
                floors[n] = (now[n], e.steps)
            elif not fell or (n not in slow and e.steps < MAX_STEPS):
                fell_before[n] = fell
        if floors:
            return set(), False
        for n in fell_before:
            e = chain.element(n)
            # both the answer's and its estimate's (n + 2) steps: the estimate's own pose
            # error is its floor
            base = max(e.steps, steps_for(tuple(k + REFINE_BY for k in e.n)))
            factor = max(STEPS_RAISE, (ESTIMATE_FACTOR * now[n] / tolerance) ** (1 / 6))
            raise_steps[n] = min(MAX_STEPS, math.ceil(base * factor))
        last.clear()
        last.update({n: (now[n], n in raise_steps, fell_before.get(n, False)) for n in grow})
        # the estimate's refined answer is the next step only where it is what
        # with_more_terms gives (its finer Magnus steps would otherwise double every round)
        same = est.refined is not None and all(
            est.refined.chain.element(n) == chain.element(n).with_terms(REFINE_BY)
            for n in flex)
        return grow, grow == flex and not raise_steps and same

    def resolve(r, grow):
        if not raise_steps:
            return _refined_solve(r, grow, options, formulation)
        chain = r.chain.with_elements(lambda e: replace(e, steps=raise_steps[e.name])
                                      if e.name in raise_steps else e)
        stepped = replace(r, chain=chain)
        return _refined_solve(stepped, grow - set(raise_steps), options, formulation)

    last, raise_steps, floors, slow = {}, {}, {}, set()
    result, est = refine_until(
        result, lambda r: spatial_truncation(r, tolerance=tolerance, options=options,
                                             formulation=formulation),
        choose, resolve)
    if floors and not est.within_tolerance:
        est = replace(est, message=_floor_message(floors, tolerance))
    return result, est


def _flexure_error(acc, length):
    """A flexure's estimated error, its tip's (position per ``length``, angle in rad) or
    its peaks' (relative), whichever is larger."""
    return max(acc.tip.position / length, acc.tip.angle, acc.max_stress)


def _floor_message(floors, tolerance):
    """Why ``n: auto`` stopped above ``tolerance``: ``floors`` ``{flexure: (estimated
    error, Magnus steps)}`` whose estimate fell neither with more terms nor more steps."""
    parts = ", ".join(f"flexure {n!r} (its estimated error {err:.3g} at {steps} Magnus "
                      f"steps)" for n, (err, steps) in sorted(floors.items()))
    return (f"n: auto stopped: {parts} fell neither with more terms nor with more Magnus "
            f"steps, a floor above the tolerance {tolerance:g} (the solver's or the pose "
            f"integration's accuracy); set the flexure's steps higher (up to {MAX_STEPS}) or "
            f"ask for a tolerance above the floor")
