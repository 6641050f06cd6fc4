r"""The truncation estimate of a contact answer: the ``n``-term answer against the one with
``n + 2`` terms in every smooth-curvature flexure, its region ends solved anew
(``solve_contact(..., truncation=True)`` solves both:
:class:`~sc_casadi.solve.contact.RefinedAnswer`).

The comparison is the one of :mod:`sc_casadi.analysis.accuracy`, in every number a contact
answer reports: the largest change of a frame or named point (``max_position``, over the
mechanism's length; ``max_angle`` in rad), of a region end (``max_boundary``, over its
flexure's length, each end taken at its root of :math:`h` in both answers), of a contact
resultant (``max_force``, over the largest) and of a flexure's peak curvature, strain and
stress (``max_stress``: :func:`~sc_casadi.analysis.accuracy.peak_errors`, relative, with its
floors ``PEAK_FLOOR`` and ``LOAD_FLOOR`` times the loads' yardstick curvature) and of every
reaction the answer reports (``reactions``, ``max_reaction``: the closures' and point
contacts', :func:`~sc_casadi.analysis.accuracy.reaction_errors`, relative to the force scale
with the contact resultants among its loads). The verdict is the one
:func:`~sc_casadi.analysis.accuracy.within_tolerance`: ``ESTIMATE_FACTOR`` times each
estimate within the tolerance, a region end held like a position and a resultant like a
stress.

An estimate is a measurement only where the refined solve moved from its start (the
coarse answer padded with zero terms): where it returns its start unchanged, nothing is
measured and the estimate says so (NaN values, ``within_tolerance`` false, a ``message``).

Examples
--------
>>> from sc_casadi import (Chain, Circle, Flexure, Force, Point, StripContact,
...                        contact_truncation, solve_contact)
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
>>> res = solve_contact(chain, [Force("tip", (0.0, -3.0))],
...                     {"mandrel": StripContact("beam", Circle((0.0, -0.8), 0.8))},
...                     truncation=True)
>>> est = contact_truncation(res)
>>> est["converged"], f"{est['max_boundary']:.0e}"   # s* is 4e-6 L off at n = 6
(True, '4e-06')
"""

import math

from ..model.flexure import is_smooth_curvature
from .accuracy import (
    discrete_flexures,
    force_scale,
    largest_reaction_error,
    load_curvatures,
    peak_errors,
    reaction_errors,
    unestimated,
    within_tolerance,
)
from .defaults import DEFAULT_TOLERANCE

__all__ = ["contact_truncation", "NOT_MEASURED", "unrefined_here"]

NOT_MEASURED = ("the refined solve (n + 2) returned its start unchanged: the estimate is not "
                "measured, and the answer is not verified by it")
METHOD = "n + 2 terms in every smooth-curvature flexure, ends solved anew"


def contact_truncation(result, tolerance=DEFAULT_TOLERANCE):
    """The truncation estimate of a :class:`~sc_casadi.solve.contact.ContactResult` solved
    with ``truncation=True`` (see the module docstring), or None where it was not.

    Returns
    -------
    dict or None
        ``converged``, ``method``, ``max_position``, ``max_angle`` (rad), ``max_boundary``,
        ``max_force``, ``max_stress``, ``max_reaction``, ``reactions`` (per reaction its
        relative errors), ``tolerance``, ``within_tolerance``; ``message`` where the refined
        solve failed or measured nothing.
    """
    refined = result.refined
    if refined is None:
        return None
    why = unrefined_here(result.assembly)
    if why:
        return {"converged": False, "method": "none: the model's error is not estimated "
                "(the message says why)", "message": why, "tolerance": tolerance,
                "within_tolerance": False}
    if not refined.converged:
        return {"converged": False, "message": refined.message, "tolerance": tolerance,
                "within_tolerance": False}
    nan = math.nan
    if not refined.moved:
        return {"converged": True, "method": METHOD, "max_position": nan, "max_angle": nan,
                "max_boundary": nan, "max_force": nan, "max_stress": nan, "max_reaction": nan,
                "reactions": {}, "tolerance": tolerance, "within_tolerance": False,
                "message": NOT_MEASURED}
    fine = refined.result
    a, b = result.as_dict(), fine.as_dict()
    length = result.assembly.characteristic_length()
    poses = [(a[k][n], b[k][n]) for k in ("frames", "points") for n in a[k] if n in b[k]]
    dpos = max((math.hypot(pb["x"] - pa["x"], pb["y"] - pa["y"]) for pa, pb in poses),
               default=0.0) / length
    dang = max((abs(math.radians((pb["angle_deg"] - pa["angle_deg"] + 180.0) % 360.0 - 180.0))
                for pa, pb in poses), default=0.0)
    dend = _boundary_change(result, fine, refined.ends)
    top = max((math.hypot(*e["force"]) for e in a["contacts"].values()), default=0.0)
    dforce = max((math.hypot(b["contacts"][n]["force"][0] - c["force"][0],
                             b["contacts"][n]["force"][1] - c["force"][1])
                  for n, c in a["contacts"].items() if n in b["contacts"]),
                 default=0.0) / (top if top > 0 else 1.0)
    lengths = {e.name: e.length for e in result.assembly.elements if is_smooth_curvature(e)}
    names = [n for n in lengths if n in a.get("flexures", {}) and n in b.get("flexures", {})]
    peaks = peak_errors({n: (a["flexures"][n]["max_curvature"], a["flexures"][n]["at_s"])
                         for n in names},
                        {n: (b["flexures"][n]["max_curvature"], b["flexures"][n]["at_s"])
                         for n in names}, lengths,
                        load_curvatures(result.assembly, result.equilibrium.loads,
                                        factor=result.equilibrium.load_factor))
    dstress = max((float(rel) for rel, _ in peaks.values()), default=0.0)
    ra, rb = a.get("reactions") or {}, b.get("reactions") or {}
    resultants = {n: {"force": c["force"], "moment": 0.0} for n, c in b["contacts"].items()}
    scale = force_scale(result.assembly, result.equilibrium.loads,
                        factor=result.equilibrium.load_factor, reactions=(rb, resultants))
    reactions = reaction_errors(ra, rb, scale, length)
    dreact = largest_reaction_error(reactions)[0]
    return {"converged": True, "method": METHOD, "max_position": dpos, "max_angle": dang,
            "max_boundary": dend, "max_force": dforce, "max_stress": dstress,
            "max_reaction": dreact, "reactions": {k: v.as_dict() for k, v in reactions.items()},
            "tolerance": tolerance,
            # a region end is a position along its flexure, a contact resultant a number
            # reported like a stress (relative)
            "within_tolerance": within_tolerance(True, max(dpos, dend), dang, tolerance, 1.0,
                                                 max(dstress, dforce), dreact)}


def unrefined_here(assembly):
    """Why a contact answer of ``assembly`` has no estimate (empty where it has one): the
    single estimates' rule (:func:`~sc_casadi.analysis.accuracy.unestimated`: a PRBM
    flexure ...) and, as the refined contact solve gives only the smooth-curvature
    flexures two terms more, a discrete flexure, which it would compare with itself."""
    why = unestimated(assembly)
    discrete = discrete_flexures(assembly)
    if why or not discrete:
        return why
    return (f"no truncation estimate: discrete flexure{'s' if len(discrete) > 1 else ''} "
            f"{', '.join(map(repr, discrete))}: the refined contact solve has n + 2 terms in "
            f"every smooth-curvature flexure and would compare a discrete one with itself; "
            f"use model smooth_curvature for a verified answer")


def _boundary_change(coarse, fine, roots):
    """The largest change of a region end over its flexure's length: the ends found by the
    root of :math:`h` at their roots in both answers (``roots``), the others (point
    contacts, region starts at the clamp) as solved; infinite where the layouts differ."""
    out = 0.0
    for name, lay in coarse.layouts.items():
        ell = coarse.assembly.element(coarse.descriptions[name].flexure).length
        other = fine.layouts[name]
        if len(lay.pieces) != len(other.pieces):
            return math.inf
        # boundary i is where piece i ends and piece i + 1 starts
        at_root = {(k if end else k - 1): (x, y) for k, end, x, y in roots.get(name, ())}
        for i, (pa, pb) in enumerate(zip(lay.pieces[:-1], other.pieces[:-1])):
            x, y = at_root.get(i, (pa.end, pb.end))
            out = max(out, abs(x - y) / ell)
    return out
