r"""Design with contact along flexures: one number of the model or the loads chosen so that
a contact equilibrium (:func:`~sc_casadi.solve.contact.solve_contact`) meets a goal -- a strip
that wraps an object over a target length or angle, leaves it at a target arc length, presses
it with a target force -- the other goals (a tip pose, a stress bound) held at the answer.

The contact layout (where the strip touches, solved for by the contact solver) is not a
smooth function of the design inside one NLP, so this path of :func:`optimize_design` solves
the design in the reduced space: each evaluation of the goal :math:`g(d)` is a contact
equilibrium of the mechanism with design value :math:`d`, started from the last one's layout,
and the design solves

.. math::

    g(d) = g^*, \qquad d_{lo} \le d \le d_{hi},

by regula falsi with the Illinois weighting, kept inside the bracket the bounds give (the
quantity at the two bounds must bracket the goal: a wrap that grows or shrinks with a strip's
stiffness, a tendon's tension). The goal is met to a hundredth of its allowed change (below).

**Quantities** (:data:`CONTACT_QUANTITIES`, the results' key paths of the contact, as
results.json writes them per contact): for the contact ``NAME``

* ``contacts.NAME.separation``: the arc length :math:`s^*` where the strip leaves the surface
  for good (the end of its last region; 0 without contact) [length];
* ``contacts.NAME.contact_length``: :math:`\sum_i (b_i - a_i)` over its regions [length];
* ``contacts.NAME.wrap_angle``: the angle the strip turns on the surface,
  :math:`\sum_i |\kappa_s| (b_i - a_i)` (a circle of radius :math:`R`: the contact length over
  :math:`R`) [rad], and ``contacts.NAME.wrap_angle_deg`` the same in degrees (as a scenario
  file writes angles);
* ``contacts.NAME.resultant``: the magnitude of the surface's resultant on the strip [force];
* ``contacts.NAME.peak_force``: the largest concentrated force (where the strip leaves or
  lands on the surface, a point contact) [force];

and the poses and stresses of the equilibrium: ``points.P.x``, ``.y``, ``.angle_deg``,
``frames.F.x`` ..., ``flexures.F.max_stress`` (a bound), ``.max_curvature``, ``.max_strain``.

**Verification, the one way.** The answer is ``verified`` only if the contact equilibrium at
the design is converged and stable (the contact solver's own verdict: no penetration on dense
samples, no pull), every goal is met there (the equality within its allowed change, each
bound held), and the design's truncation check holds: the mechanism solved again with two
more terms in every smooth-curvature flexure gives every goal's quantity within its allowed
change (:func:`~sc_casadi.analysis.design.refine.allowed_change`: a length ``tolerance``
times the mechanism's characteristic length, an angle ``tolerance`` rad, anything else
``tolerance`` of its size). Where it does not, every smooth flexure gets two terms more and
the design is solved again, up to ``max_terms`` -- as any design is: a design never
certifies its model's own error.

Examples
--------
The stiffness that lays a strip on a large mandrel (radius 20 L, tip force 0.1 EI0/L^2) up to
half its length; the small-deflection closed form :math:`s^* = L - EI/(FR)` asks
:math:`EI = (L - s^*) F R = 1`:

>>> from sc_casadi import Chain, Flexure, Force, Point, Target, optimize_design
>>> from sc_casadi.model.constraints import Circle
>>> from sc_casadi.model.contact_along import StripContact
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
>>> res = optimize_design(chain, [Force("tip", (0.0, -0.1))], {"elements.beam.EI": (0.9, 1.1)},
...                       [Target.equal("contacts.mandrel.separation", 0.5)],
...                       contacts={"mandrel": StripContact("beam", Circle((0, -20.0), 20.0))})
>>> res.verified, round(res.values["elements.beam.EI"], 2)
(True, 1.0)
"""

import math
from dataclasses import replace
from types import MappingProxyType

from ...errors import ModelError
from ...model.assembly import Assembly
from ...model.flexure import MAX_TERMS, is_smooth_curvature, with_more_terms
from ...model.loads import check_loads, load_values
from ...solve.contact import solve_contact
from ..defaults import REFINE_BY
from .goals import DesignResult, Target, TargetReport, as_variables, goal_of, target_miss
from .names import (
    check_distinct,
    check_domain,
    model_name,
    resolve_variable,
    stressed_flexure,
    with_design,
)
from .refine import allowed_change

__all__ = ["CONTACT_QUANTITIES", "contact_value", "check_contact_quantity",
           "run_contact_design", "solve_contact_goal", "MAX_CONTACT_SOLVES"]

#: The goals of one contact, ``contacts.NAME.<goal>`` (module docstring).
CONTACT_QUANTITIES = ("separation", "contact_length", "wrap_angle", "wrap_angle_deg",
                      "resultant", "peak_force")
#: Contact solves one root find may spend.
MAX_CONTACT_SOLVES = 40
X_TOL = 1e-12  # the bracket, relative to the bounds' span
_POSE_FIELDS = ("x", "y", "angle_deg")
_FLEXURE_FIELDS = ("max_stress", "max_curvature", "max_strain")


def _quantity_parts(quantity):
    if not isinstance(quantity, str):
        raise ModelError(f"a design with contacts takes quantities by name (results key paths), "
                         f"got {quantity!r}")
    return quantity.split(".")


def check_contact_quantity(assembly, contacts, quantity):
    """A ModelError, naming the quantities a design with contacts takes, if ``quantity`` is
    not one of them (module docstring) for ``assembly`` and ``contacts``."""
    parts = _quantity_parts(quantity)
    known = {"contacts": (tuple(contacts), CONTACT_QUANTITIES),
             "points": (tuple(assembly.points), _POSE_FIELDS),
             "frames": (tuple(assembly.frame_names), _POSE_FIELDS),
             "flexures": (tuple(e.name for e in assembly.elements if e.kind == "flexure"),
                          _FLEXURE_FIELDS)}
    if len(parts) == 3 and parts[0] in known:
        names, fields = known[parts[0]]
        if parts[1] not in names:
            raise ModelError(f"{quantity!r}: no {parts[0][:-1]} {parts[1]!r}; the "
                             f"{parts[0]} are {', '.join(names) or '(none)'}")
        if parts[2] not in fields:
            raise ModelError(f"{quantity!r}: a design with contacts targets {parts[0]}.NAME."
                             f"{'|'.join(fields)}")
        if parts[0] == "flexures" and parts[2] != "max_curvature":
            e = assembly.element(parts[1])
            if e.E is None or e.c is None:
                raise ModelError(f"{quantity!r}: flexure {parts[1]!r} has no section (E and "
                                 "c, or E, width and thickness), so no strain or stress; "
                                 "target its max_curvature or give it a section")
        return
    raise ModelError(f"{quantity!r} is not a quantity a design with contacts targets: give "
                     f"contacts.NAME.{'|'.join(CONTACT_QUANTITIES)}, points.P.x|y|angle_deg, "
                     f"frames.F.x|y|angle_deg or flexures.F.max_stress|max_curvature|"
                     "max_strain")


def contact_value(result, quantity):
    """``quantity`` (module docstring) of a converged :class:`ContactResult`."""
    kind, name, what = _quantity_parts(quantity)
    if kind == "contacts":
        entry = result.contacts[name]
        if what == "separation":
            return float(max((r["to_s"] for r in entry["regions"]), default=0.0))
        if what == "resultant":
            return float(math.hypot(*entry["force"]))
        if what == "peak_force":
            return float(max((math.hypot(*f["force"]) for f in entry["forces"]
                              if f["kind"] == "concentrated"), default=0.0))
        if what == "contact_length":
            return float(sum(r["to_s"] - r["from_s"] for r in entry["regions"]))
        # a link's contacts are points: it turns on no surface
        layout = result.layouts.get(result.aliases.get(name, name))
        pieces = [] if layout is None else [pc for pc in layout.pieces if pc.kind == "contact"]
        wrap = float(sum(abs(pc.curvature) * pc.length for pc in pieces))
        return math.degrees(wrap) if what == "wrap_angle_deg" else wrap
    if kind == "flexures":
        value = result.as_dict()["flexures"][name].get(what)
        if value is None:
            raise ModelError(f"{quantity!r}: flexure {name!r} has no section (E, width, "
                             "thickness), so no strain or stress")
        return float(value)
    pose = (result.points if kind == "points" else result.frames)[name].as_dict()
    return float(pose[what])


class _Failed(Exception):
    def __init__(self, x, res):
        super().__init__(x)
        self.x, self.res = x, res


def _root(evaluate, lower, upper, goal, tol):
    """Regula falsi (Illinois) for ``evaluate(x)[0] = goal`` on ``[lower, upper]``:
    ``((x, value - goal, result) or None, bracketed, (value at lower, value at upper))``;
    a :class:`_Failed` propagates."""
    f_lo, r_lo = evaluate(lower)
    f_hi, r_hi = evaluate(upper)
    f_lo, f_hi = f_lo - goal, f_hi - goal
    if f_lo == 0.0 or f_hi == 0.0:
        return (lower, f_lo, r_lo) if f_lo == 0.0 else (upper, f_hi, r_hi), True, \
            (f_lo + goal, f_hi + goal)
    if (f_lo > 0) == (f_hi > 0):
        return None, False, (f_lo + goal, f_hi + goal)
    a, fa, b, fb = lower, f_lo, upper, f_hi
    x, fx, res = (a, fa, r_lo) if abs(fa) < abs(fb) else (b, fb, r_hi)
    side, solves = 0, 2
    while solves < MAX_CONTACT_SOLVES and abs(b - a) > X_TOL * (upper - lower) \
            and abs(fx) > tol:
        x = b - fb * (b - a) / (fb - fa)
        if not a < x < b:
            x = 0.5 * (a + b)
        fx, res = evaluate(x)
        fx -= goal
        solves += 1
        if (fx > 0) == (fb > 0):
            b, fb = x, fx
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a, fa = x, fx
            if side == -1:
                fb *= 0.5
            side = -1
    return (x, fx, res), True, (f_lo + goal, f_hi + goal)


def _check(mechanism, loads, variables, targets, contacts, objective, cases):
    if not isinstance(mechanism, Assembly):
        raise ModelError(f"a design needs a Chain or Mechanism, got "
                         f"{type(mechanism).__name__}")
    if cases is not None and len(cases) != 1:
        raise ModelError("a design with contacts along flexures takes one load case (a "
                         f"contact solve per evaluation), got {len(cases)}; give one")
    if cases is not None:
        c = cases[0]
        loads = tuple(loads) if isinstance(c, (int, float)) else tuple(c)
        factor = float(c) if isinstance(c, (int, float)) else 1.0
    else:
        loads, factor = tuple(loads or ()), 1.0
    check_loads(loads, mechanism)
    if objective:
        raise ModelError("a design with contacts along flexures solves one variable for one "
                         "goal (value); it takes no minimize: remove it, or the contacts")
    variables = as_variables(variables)
    if len(variables) != 1:
        raise ModelError(f"a design with contacts along flexures solves one variable for one "
                         f"goal (the contact layout is the contact solver's, not inside the "
                         f"design's NLP), got {len(variables)} variables; give one")
    var = variables[0]
    named = replace(var, name=model_name(var.name, mechanism, loads),
                    tied=tuple(model_name(n, mechanism, loads) for n in var.tied))
    if not (math.isfinite(named.lower) and math.isfinite(named.upper)
            and named.lower < named.upper):
        raise ModelError(f"variable {var.name!r}: a design with contacts needs finite bounds "
                         f"with min < max (they must bracket the goal), got "
                         f"[{named.lower:.6g}, {named.upper:.6g}]")
    check_domain(named, mechanism)
    resolved = [(named,) + resolve_variable(named, mechanism, [loads], [load_values(loads)])]
    check_distinct(mechanism, resolved)
    # the caller's Target objects kept where the name is the model's (reports find them)
    targets = [replace(t, quantity=model_name(t.quantity, mechanism, loads),
                       label=t.label or t.name)
               if isinstance(t, Target) and model_name(t.quantity, mechanism, loads)
               != t.quantity else t for t in targets or ()]
    for t in targets:
        if not isinstance(t, Target):
            raise ModelError(f"targets are Target objects (Target.equal, .bound); got {t!r}")
        if t.kind == "fit":
            raise ModelError(f"{t.name!r}: a design with contacts takes value and min/max "
                             "goals, not fit")
        check_contact_quantity(mechanism, contacts, t.quantity)
    for t in targets:
        goal = [g for g in (t.value, t.lower, t.upper) if g is not None]
        if not all(math.isfinite(g) for g in goal):
            raise ModelError(f"{t.name!r}: its goal must be finite, got {goal_of(t)!r}")
    equal = [t for t in targets if t.kind == "equal"]
    if len(equal) != 1:
        raise ModelError(f"a design with contacts along flexures solves its variable for one "
                         f"goal with a value (the others min/max, checked at the answer); got "
                         f"{len(equal)}")
    return loads, factor, var, named, resolved[0][2], targets, equal[0]


def run_contact_design(mechanism, loads, variables, targets, contacts, *, objective=(),
                       cases=None, tolerance, refine=True, max_terms=MAX_TERMS, options=None):
    """The design with contacts (module docstring): one variable solved for the one equality
    goal, verified at ``n`` and ``n + 2``, ``n`` raised while not accurate; a
    :class:`DesignResult` (``equilibria`` and ``resolved`` the contact equilibria at the
    answer, ``iterations`` the contact solves)."""
    loads, factor, var, named, start_value, targets, goal_t = _check(
        mechanism, loads, variables, targets, contacts, objective, cases)

    def build(x, rounds):
        return with_design(with_more_terms(mechanism, REFINE_BY * rounds),
                           loads, {n: x for n in named.names})

    return solve_contact_goal(build, var.name, (named.lower, named.upper), targets, goal_t,
                              contacts, start=named.initial if named.initial is not None
                              else start_value, factor=factor, tolerance=tolerance,
                              refine=refine, max_terms=max_terms, options=options)


def solve_contact_goal(build, name, bounds, targets, goal, contacts, *, start=math.nan,
                       factor=1.0, tolerance, refine=True, max_terms=MAX_TERMS, options=None):
    """The engine of :func:`run_contact_design`: ``build(x, rounds)`` -> ``(assembly,
    loads)`` at design value ``x`` with ``REFINE_BY * rounds`` more terms in every smooth
    flexure; the variable ``name`` in ``bounds`` solved for the equality target ``goal``
    (one of ``targets``, every one reported and checked at ``n`` and ``n + 2``); a
    :class:`DesignResult`."""
    lower, upper = (float(b) for b in bounds)
    length = build(lower, 0)[0].characteristic_length()
    solves, rounds = [0], 0

    def solve(x, r, warm=None):
        a, ls = build(x, r)
        solves[0] += 1
        return solve_contact(a, ls, contacts, options=options, load_factor=factor,
                             start=warm), a, ls

    def answer(res, fine, assembly, loads, solved, reachable, message, x=math.nan):
        return _answer(name, start, targets, res, fine, loads, assembly, solves[0], rounds,
                       tolerance, length, solved, reachable, message, x=x, factor=factor)

    while True:
        last = {}

        def evaluate(x, r=rounds, last=last):
            res, _, _ = solve(x, r, last.get("res"))
            if not res.converged:
                raise _Failed(x, res)
            last["res"] = res
            return contact_value(res, goal.quantity), res

        allowed = allowed_change(goal.quantity, (goal.value,), tolerance, length)
        here, loads_here = build(lower, rounds)
        try:
            found, bracketed, ends = _root(evaluate, lower, upper, goal.value, 0.01 * allowed)
        except _Failed as exc:
            return answer(None, None, here, loads_here, False, True,
                          f"the contact solve at {name} = {exc.x:.9g} failed: "
                          f"{exc.res.message or 'no reason given'}")
        if not bracketed:
            return answer(None, None, here, loads_here, False, False,
                          f"the bounds do not bracket the goal: {goal.name} is {ends[0]:.6g} "
                          f"at {name} = {lower:.6g} and {ends[1]:.6g} at {upper:.6g}, the "
                          f"goal {goal.value:.6g}; widen the bounds (or move them so that "
                          "the goal lies between)")
        x, _, res = found
        fine, _, _ = solve(x, rounds + 1)  # from rest: n + 2 has other coordinates
        design_assembly, design_loads = build(x, rounds)
        out = answer(res, fine, design_assembly, design_loads, True, True, "", x=x)
        grow = [e for e in design_assembly.elements if is_smooth_curvature(e)
                and e.n + REFINE_BY <= max_terms]
        if out.accuracy["within_tolerance"] or not refine or not grow or not (
                res.converged and res.stable):
            return out
        rounds += 1


def _answer(name, start, targets, res, fine, loads, assembly, solves, rounds,
            tolerance, length, solved, reachable, message, x=math.nan, factor=1.0):
    """The :class:`DesignResult` of a contact design: every goal reported at ``res`` (``n``)
    and its change to ``fine`` (``n + 2``), the verdict and its words."""
    notes = [message] if message else []
    reports, rows, ok = [], [], solved
    for t in targets:
        a = contact_value(res, t.quantity) if res is not None and res.converged else math.nan
        b = contact_value(fine, t.quantity) if fine is not None and fine.converged else math.nan
        goal = [g for g in (t.value, t.lower, t.upper) if g is not None]
        allowed = allowed_change(t.quantity, [v for v in (a, b, *goal) if math.isfinite(v)],
                                 tolerance, length)
        miss = target_miss(t, [a]) if math.isfinite(a) else math.nan
        met = miss <= (allowed if t.kind == "equal" else 0.0)
        if stressed_flexure(t.quantity) is not None and math.isfinite(a):
            met = abs(a) <= t.upper
        change = abs(b - a)
        rows.append({"quantity": t.quantity, "cases": [0], "estimate": [change], "refined": [b],
                     "allowed": [allowed], "within_tolerance": bool(change <= allowed)})
        active = t.kind == "equal" or any(
            bnd is not None and abs(a - bnd) <= 1e-6 * max(1.0, abs(bnd))
            for bnd in (t.lower, t.upper))
        reports.append(TargetReport(t.name, t.kind, goal_of(t), (0,), (a,), None, bool(active),
                                    miss, t))
        if solved and not met:
            ok = False
            notes.append(f"a target is not met: {t.name} is {a:.9g}, goal "
                         f"{_bound_text(t)} "
                         f"(missed by {miss:.3g})")
        if solved and not change <= allowed:
            ok = False
            notes.append(f"{t.name}: {a:.9g} at the design's n changes by {change:.3g} with "
                         f"two terms more, above the {allowed:.3g} the tolerance "
                         f"{tolerance:g} allows")
    stable = bool(res is not None and res.converged and res.stable)
    if solved and not stable:
        ok = False
        notes.append("the contact equilibrium at the design is not a stable contact "
                     f"equilibrium: {res.message}")
    if solved and fine is not None and not fine.converged:
        ok = False
        notes.append(f"the check with two terms more did not converge: {fine.message}")
    within = bool(solved and all(r["within_tolerance"] for r in rows)
                  and fine is not None and fine.converged)
    n = {e.name: e.n for e in assembly.elements if is_smooth_curvature(e)}
    acc = {"tolerance": tolerance, "within_tolerance": within, "n": n, "refinements": rounds,
           "targets": rows, "method": "each goal again with n + 2 terms in every "
                                     "smooth-curvature flexure, solved from rest"}
    ok = ok and within
    if solved and not within and rounds:
        notes.append(f"not accurate at its n (n raised {rounds} time"
                     f"{'s' if rounds != 1 else ''})")
    value = float(x)
    equilibria = (res,) if res is not None else ()
    return DesignResult(
        values=MappingProxyType({name: value}), assembly=assembly, loads=(tuple(loads),),
        equilibria=equilibria, resolved=equilibria, objective=0.0, targets=tuple(reports),
        ipopt_status="contact root find" if solved else "not solved", iterations=solves,
        history=MappingProxyType({"objective": (), "infeasibility": (),
                                  "dual_infeasibility": ()}),
        solved=solved, verified=ok, converged=ok, stable=stable, message="; ".join(notes),
        reachable=reachable, load_factors=(factor,),
        start_values=MappingProxyType({name: float(start)}),
        accuracy=MappingProxyType(acc))


def _bound_text(t):
    if t.kind == "equal":
        return f"= {t.value:.9g}"
    if t.lower is None:
        return f"<= {t.upper:.9g}"
    return f">= {t.lower:.9g}" if t.upper is None else f"in [{t.lower:.9g}, {t.upper:.9g}]"

