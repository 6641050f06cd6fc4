r"""A design accurate at its ``n``: the optimum's truncation estimate, and ``n`` raised until
it is met.

The optimum is accurate when each re-solved case's truncation estimate
(:func:`~sc_casadi.analysis.accuracy.estimate_truncation`, stress included) meets the
``tolerance`` and every target quantity :math:`y` changes from ``n`` to ``n + 2`` terms by
no more than it allows,

.. math::

    |y_{n+2} - y_n| \le \begin{cases} \mathrm{tol}\;L & \text{a position} \\
    \mathrm{tol} \text{ rad} & \text{an angle} \\
    \mathrm{tol} & \text{an entry of a rotation matrix or quaternion} \\
    \mathrm{tol}\,\max(|y_n|, |y_{n+2}|) & \text{any other quantity}, \end{cases}

with :math:`L` the mechanism's characteristic length. Where it is not, the flexures to
blame are refined, each by its own refinement, and the design is optimised again from the
last optimum (:func:`refine_until_accurate`): the flexures whose estimate is above the
tolerance (:func:`~sc_casadi.analysis.accuracy.to_refine`, the rule of ``n: auto``), or
every refinable one where only a target's change is; a smooth-curvature flexure two terms
more, up to ``max_terms``, a discrete one twice its segments, while its estimate can
still double them (at most a quarter of ``MAX_SEGMENTS`` before the step). Where no
refinement is possible (a PRBM flexure, an estimate that cannot be taken, the flexure to
blame at its most) it stops and says why; what stays inaccurate is reported (``verified``
False, the reason in ``message``).
"""

import math
from dataclasses import replace
from types import MappingProxyType

from ...errors import ModelError
from ...model.flexure import (
    MAX_SEGMENTS,
    flexure_model,
    is_refinable,
    is_smooth_curvature,
    refined_step,
)
from ..accuracy import discrete_flexures, estimate_truncation, to_refine, unestimated
from ..defaults import REFINE_BY
from ..spatial import spatial_truncation
from .goals import TINY, as_variables
from .names import case_prefix, is_spatial, plain_quantity
from .quantities import value_at

__all__ = ["refine_until_accurate", "allowed_change"]

def allowed_change(quantity, values, tolerance, length):
    """What the quantity may change from ``n`` to ``n + 2`` within ``tolerance``: a position
    (a contact's ``separation`` or ``contact_length`` too) ``tolerance`` times the
    mechanism's length, an angle (degrees: a pose's ``angle_deg``, a spatial pose's
    ``angle_x_deg``, ``rotation_angle_deg``, ``body_angle_x_deg`` ..., also relative to
    another; a contact's ``wrap_angle`` in rad, its ``wrap_angle_deg``) ``tolerance`` rad,
    an entry of a spatial pose's ``rotation`` or ``quaternion`` ``tolerance`` (a rotation
    by ``tolerance`` rad moves each by at most that), anything else ``tolerance`` of its
    size.

    >>> [round(allowed_change(q, (1.0,), 1e-3, 500.0), 6) for q in (
    ...     "points.tip.x", "points.tip.body_angle_x_deg", "points.tip.quaternion[1]")]
    [0.5, 0.057296, 0.001]
    """
    parts = quantity.split(".") if isinstance(quantity, str) else ()
    if parts and parts[0] in ("points", "frames"):
        if parts[-1].endswith("_deg"):
            return math.degrees(tolerance)
        if parts[-1].startswith(("rotation[", "quaternion[")):
            return tolerance
        return tolerance * length
    if parts and parts[0] == "contacts" and parts[-1] in ("separation", "contact_length"):
        return tolerance * length
    if parts and parts[0] == "contacts" and parts[-1] == "wrap_angle":
        return tolerance
    if parts and parts[0] == "contacts" and parts[-1] == "wrap_angle_deg":
        return math.degrees(tolerance)
    return tolerance * max(max((abs(a) for a in values), default=0.0), TINY)


def _design_accuracy(res, tolerance):
    """``(within, accuracy, estimates, notes)`` of a design result: every re-solved case's
    truncation estimate and every target quantity at ``n`` against ``n + 2`` (the
    estimate's refined equilibrium)."""
    estimates, notes, ok = [], [], True
    truncation = spatial_truncation if is_spatial(res.assembly) else estimate_truncation
    for k, eq in enumerate(res.resolved):
        est = truncation(eq, tolerance=tolerance) if eq.converged else None
        estimates.append(est)
        if est is None:
            ok = False
            continue
        if not est.converged:
            ok = False
            notes.append(f"case {k}: no truncation estimate ({est.message})")
        elif not est.within_tolerance:
            ok = False
            notes.append(f"case {k}: {est.warning}")
    assembly = res.assembly
    length = assembly.characteristic_length()
    more = " (twice a discrete flexure's segments)" if discrete_flexures(assembly) else ""
    rows = []
    for r in res.targets:
        t = r.target
        quantity = t.quantity if t is not None else r.name
        if isinstance(quantity, str):
            quantity = case_prefix(quantity, len(res.resolved))[1]
        row = {"quantity": quantity if isinstance(quantity, str)
               else getattr(quantity, "__name__", "callable"),
               "cases": list(r.cases), "estimate": [], "allowed": [], "within_tolerance": True}
        rows.append(row)
        if plain_quantity(quantity, assembly):
            row["estimate"] = [0.0] * len(r.cases)
            row["allowed"] = [0.0] * len(r.cases)
            continue
        if callable(quantity):  # a function of one n's coordinates: the pose estimate only
            row["estimate"] = row["allowed"] = None
            continue
        for k in r.cases:
            est = estimates[k]
            if est is None or not est.converged or est.refined is None:
                row["within_tolerance"] = False
                row["estimate"].append(math.nan)
                row["allowed"].append(math.nan)
                continue
            a, b = value_at(res.resolved[k], quantity), value_at(est.refined, quantity)
            change, allowed = abs(a - b), allowed_change(quantity, (a, b), tolerance, length)
            row["estimate"].append(change)
            row["allowed"].append(allowed)
            if not change <= allowed:
                row["within_tolerance"] = False
                notes.append(f"{r.name}: {a:.6g} at the design's n changes by {change:.3g} "
                             f"with two terms more{more} (case {k}), above the {allowed:.3g} "
                             f"the tolerance {tolerance:g} allows")
        ok = ok and row["within_tolerance"]
    n = {e.name: e.n for e in assembly.elements if is_smooth_curvature(e)}
    acc = {"tolerance": tolerance, "within_tolerance": bool(ok), "n": n, "refinements": 0,
           "targets": rows}
    segments = {e.name: e.segments for e in assembly.elements
                if flexure_model(e) == "discrete"}
    if segments:
        acc["segments"] = segments
    return ok, acc, tuple(estimates), notes


def _most(n):
    """A flexure's largest count of terms (a spatial flexure's ``n`` is one per field)."""
    return max(n) if isinstance(n, tuple) else n


def _can_refine(element, max_terms):
    """Whether the designs' refinement can take ``element`` one step (:func:`refined_step`)
    and still estimate it: a smooth-curvature flexure two terms more within ``max_terms``
    (its largest field), a discrete one twice its segments, which its estimate doubles
    again within ``MAX_SEGMENTS``; the PRBM has no refinement."""
    if is_smooth_curvature(element):
        return _most(element.n) + REFINE_BY <= max_terms
    return flexure_model(element) == "discrete" and 4 * element.segments <= MAX_SEGMENTS


def _at_most(element, max_terms):
    """Why ``element`` is not refined further (:func:`_can_refine` false)."""
    if flexure_model(element) == "discrete":
        return (f"discrete flexure {element.name!r} at {element.segments} segments (twice "
                f"them, doubled again by their estimate, would pass MAX_SEGMENTS = "
                f"{MAX_SEGMENTS}; model smooth_curvature for more accuracy)")
    return f"flexure {element.name!r} at n = {element.n} (at most {max_terms})"


def _to_refine(res, estimates, tolerance, max_terms):
    """``(names, why)``: the flexures the next round refines and, where none, why not. Each
    case's estimate above the tolerance names its flexures to blame
    (:func:`~sc_casadi.analysis.accuracy.to_refine`: the one rule, of ``n: auto`` too, over
    the flexures that can be refined; one at its most that is off stops it); where every
    estimate is within it (a target's change is not), every flexure that can be refined. A
    mechanism whose estimate cannot be taken (:func:`unestimated`: a PRBM flexure ...) has
    no refinement that makes it accurate."""
    assembly = res.assembly
    why = unestimated(assembly)
    if why:
        return set(), why
    flex = [e for e in assembly.elements if is_refinable(e)]
    room = {e.name for e in flex if _can_refine(e, max_terms)}
    fixed = {e.name for e in flex} - room
    over = [(eq, est) for eq, est in zip(res.resolved, estimates)
            if est is not None and est.converged and not est.within_tolerance]
    grow = set().union(*(to_refine(est, eq.chain, tolerance, room, fixed) for eq, est in over)
                       ) if over else room
    if grow:
        return grow, ""
    blocked = [e for e in flex if e.name in fixed] or flex
    return set(), "; ".join(_at_most(e, max_terms) for e in blocked) or "no refinable flexure"


def refine_until_accurate(solve, mechanism, variables, *, tolerance, refine, max_terms):
    """``solve(assembly, variables)`` (a design), then, while its optimum is not accurate at
    its ``n`` (:func:`_design_accuracy`) and ``refine``, the flexures to blame refined, each
    by its own refinement (:func:`_to_refine`, :func:`refined_step`: a smooth-curvature one
    two terms more, up to ``max_terms``, a discrete one twice its segments), and the design
    optimised again from the last optimum. The result is ``verified`` only if its last
    optimum is accurate; otherwise ``message`` says why, and where no refinement was
    possible, why not.

    Only an optimum verified at its ``n`` is refined: one that fails for another reason
    (loading from rest reaches another branch, unstable, a stability margin or a target
    missed) stays so with more terms, and the next round starts each case from rest at the
    optimum's values, where such an optimum's branch is not (a post-buckled optimum came
    back on the other branch, its target infeasible)."""
    variables = as_variables(variables)
    first = res = solve(mechanism, variables)
    assembly, rounds, stopped = mechanism, 0, ""
    while True:
        ok, acc, estimates, notes = _design_accuracy(res, tolerance)
        if ok or not refine or not res.verified:
            break
        grow, why = _to_refine(res, estimates, tolerance, max_terms)
        if not grow:
            stopped = f"not refined further: {why}"
            break
        start = [replace(var, initial=min(max(res.values[var.name], var.lower), var.upper))
                 for var in variables]
        finer = refined_step(assembly, grow)
        try:
            nxt = solve(finer, start)
        except ModelError as exc:  # the refined design too large to build
            stopped = f"not refined further: {exc}"
            break
        assembly, res, rounds = finer, nxt, rounds + 1
    if stopped:
        notes.append(stopped)
    acc["refinements"] = rounds
    message = res.message
    verified = res.verified
    if not ok:
        verified = False
        why = "; ".join(notes) or "the truncation estimate could not be taken"
        times = f"{rounds} time{'s' if rounds != 1 else ''}"
        limit = "" if not (refine and rounds) else (
            f" (refined {times}: n to at most {max_terms}, a discrete flexure's segments "
            f"doubled)" if discrete_flexures(assembly) else
            f" (n raised {times}, to at most {max_terms})")
        message = "; ".join(m for m in (message, f"not accurate at its n{limit}: {why}") if m)
    return replace(res, accuracy=MappingProxyType(acc), estimates=estimates,
                   verified=verified, converged=verified and res.solved,
                   message=message, start_values=first.start_values, initial=first.initial)
