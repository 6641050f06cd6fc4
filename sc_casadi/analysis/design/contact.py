r"""Design with contact along flexures: one number of the model or the loads chosen so that
a contact equilibrium (:func:`~sc_casadi.solve.contact.solve_contact`) meets a goal -- a strip
that wraps an object over a target length or angle, leaves it at a target arc length, presses
it with a target force -- the other goals (a tip pose, a stress bound) held at the answer.

The contact layout (where the strip touches, solved for by the contact solver) is not a
smooth function of the design inside one NLP, so this path of :func:`optimize_design` solves
the design in the reduced space: each evaluation of the goals :math:`g(d)` is a contact
equilibrium of the mechanism with design :math:`d` in every load case, started from the last
one's layout (an answer the contact solver checks at its own geometry, and solves again from
rest where the last layout does not fit it: every evaluation is the fresh equilibrium at
:math:`d`, or a failure), and the design solves

.. math::

    g_i(d) = g_i^*, \qquad d_{lo} \le d \le d_{hi},

for every goal with a value in every load case it holds in (its ``case``, or every case).

* **One variable, one goal, one case**: regula falsi with the Illinois weighting, kept
  inside the bracket the bounds give (the quantity at the two bounds must bracket the goal:
  a wrap that grows or shrinks with a strip's stiffness, a tendon's tension).
* **Otherwise** (several variables, several goals, several load cases): a bounded
  Levenberg-Marquardt iteration on the misses scaled by their allowed changes,
  :math:`r_i = (g_i(d) - g_i^*) / a_i`, in the variables scaled to :math:`[0, 1]` by their
  bounds (:func:`_gauss_newton`). The layout is piecewise smooth in the design: the
  Jacobian is by forward differences (step :data:`FD_STEP` of the span), each a contact
  solve started from the point's layout, taken on the other side where the step changes the
  contact pattern (a region or a concentrated force more or less), so that each column is
  the derivative where the layout is fixed. A variable at a bound whose gradient points
  outside stays there.

**Convergence test** (both methods): every goal's miss within a hundredth of its allowed
change (below). The least-squares iteration stops without it when no step lowers the sum of
squared scaled misses by more than :data:`STALL` of it (its damping above 1e8, or a step
below 1e-12 of the span) or after
:data:`MAX_GN_ITERATIONS`: the answer is then the closest design within the bounds,
``reachable`` False, the message naming the worst miss.

**Load cases**: ``cases`` as for any design (load factors on ``loads`` or load lists); a
variable ``cases.K.loads.I.fx`` sets case ``K``'s load only. ``contacts`` may also be one
mapping per case (the same names): an object of another size in each case.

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

**Verification, the one way.** The answer is ``verified`` only if the contact equilibrium of
every case at the design is converged and stable (the contact solver's own verdict: no
penetration on dense samples, no pull, every region end settled at its own geometry), every
goal is met there (the equality within its allowed change, each bound held), and the
design's truncation check holds: the mechanism solved again with two more terms in every
smooth-curvature flexure gives every goal's quantity within its allowed change
(:func:`~sc_casadi.analysis.design.refine.allowed_change`: a length ``tolerance`` times the
mechanism's characteristic length, an angle ``tolerance`` rad, anything else ``tolerance``
of its size). Where it does not, every smooth flexure gets two terms more and the design is
solved again, up to ``max_terms`` -- as any design is: a design never certifies its model's
own error.

Examples
--------
The stiffness that lays a strip on a large mandrel (radius 20 L, tip force 0.1 EI0/L^2) up to
half its length; the small-deflection closed form :math:`s^* = L - EI/(FR)` asks
:math:`EI = (L - s^*) F R = 1`:

>>> from sc_casadi import (Chain, Circle, Flexure, Force, Point, StripContact, Target,
...                        optimize_design)
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
>>> res = optimize_design(chain, [Force("tip", (0.0, -0.1))], {"elements.beam.EI": (0.9, 1.1)},
...                       [Target.equal("contacts.mandrel.separation", 0.5)],
...                       contacts={"mandrel": StripContact("beam", Circle((0, -20.0), 20.0))})
>>> res.verified, round(res.values["elements.beam.EI"], 2)
(True, 1.0)
"""

import math
from collections.abc import Mapping
from dataclasses import replace
from types import MappingProxyType

import numpy as np

from ...errors import ModelError
from ...model.assembly import Assembly
from ...model.flexure import MAX_TERMS, is_smooth_curvature, with_more_terms
from ...model.loads import check_loads, load_values
from ...solve.contact import solve_contact
from ..contact_accuracy import unrefined_here
from ..defaults import REFINE_BY
from .goals import DesignResult, Target, TargetReport, as_variables, goal_of, target_miss
from .names import (
    case_prefix,
    check_distinct,
    check_domain,
    model_name,
    resolve_variable,
    stressed_flexure,
    with_design,
)
from .refine import allowed_change

__all__ = ["CONTACT_QUANTITIES", "contact_value", "check_contact_quantity",
           "run_contact_design", "solve_contact_goal", "solve_contact_design",
           "MAX_CONTACT_SOLVES", "FD_STEP", "MAX_GN_ITERATIONS", "STALL"]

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


def _case_loads(loads, cases):
    """``(per case its loads, per case its load factor)``: ``cases`` None (the one case
    ``loads``), or per case a load factor on ``loads`` or a load list."""
    if cases is None:
        return (tuple(loads or ()),), (1.0,)
    if isinstance(cases, (str, bytes)) or not len(cases):
        raise ModelError(f"cases must be a non-empty sequence of load factors or load lists, "
                         f"got {cases!r}")
    per, factors = [], []
    for c in cases:
        number = isinstance(c, (int, float)) and not isinstance(c, bool)
        per.append(tuple(loads or ()) if number else tuple(c))
        factors.append(float(c) if number else 1.0)
    return tuple(per), tuple(factors)


def _case_contacts(contacts, ncases):
    """One mapping of contacts per load case: ``contacts`` a mapping (every case) or a
    sequence of mappings with the same names (one per case: an object of another size in
    each case)."""
    if isinstance(contacts, Mapping):
        return (contacts,) * ncases
    per = tuple(contacts)
    if len(per) != ncases or not all(isinstance(c, Mapping) for c in per):
        raise ModelError(f"contacts is a mapping of contacts, or one mapping per load case "
                         f"({ncases}); got {len(per)} item(s)")
    names = set(per[0])
    for k, c in enumerate(per):
        if set(c) != names:
            raise ModelError(f"the contacts of case {k} are {', '.join(sorted(c))}, case 0's "
                             f"{', '.join(sorted(names))}: every case names the same contacts")
    return per


def _with_case(t, ncases):
    """A target written ``cases.K.QUANTITY`` as the target of ``QUANTITY`` in case ``K``."""
    case, rest = case_prefix(t.quantity, ncases)
    if case is None:
        if t.case is not None and not 0 <= t.case < ncases:
            raise ModelError(f"{t.name!r}: case {t.case} is not a load case; there are "
                             f"{ncases} (0 to {ncases - 1})")
        return t
    if t.case is not None and t.case != case:
        raise ModelError(f"{t.name!r}: the quantity names case {case}, the target case "
                         f"{t.case}; give one")
    return replace(t, quantity=rest, case=case, label=t.label or t.name)


def _check(mechanism, loads, variables, targets, contacts, objective, cases):
    if not isinstance(mechanism, Assembly):
        raise ModelError(f"a design needs a Chain or Mechanism, got "
                         f"{type(mechanism).__name__}")
    per_loads, factors = _case_loads(loads, cases)
    for ls in per_loads:
        check_loads(ls, mechanism)
    per_contacts = _case_contacts(contacts, len(per_loads))
    if objective:
        raise ModelError("a design with contacts along flexures meets its goals (values, "
                         "min/max) on contact equilibria; it takes no minimize: remove it, or "
                         "the contacts")
    variables = as_variables(variables)
    if not variables:
        raise ModelError("a design with contacts along flexures needs a variable")
    bases = [load_values(ls) for ls in per_loads]
    named, resolved = [], []
    for var in variables:
        n = replace(var, name=model_name(var.name, mechanism, per_loads[0]),
                    tied=tuple(model_name(t, mechanism, per_loads[0]) for t in var.tied))
        if not (math.isfinite(n.lower) and math.isfinite(n.upper) and n.lower < n.upper):
            raise ModelError(f"variable {var.name!r}: a design with contacts needs finite "
                             f"bounds with min < max (its steps stay between them), got "
                             f"[{n.lower:.6g}, {n.upper:.6g}]")
        check_domain(n, mechanism)
        resolved.append((n,) + resolve_variable(n, mechanism, list(per_loads), bases))
        named.append(n)
    check_distinct(mechanism, resolved)
    checked = []
    for t in targets or ():
        if not isinstance(t, Target):
            raise ModelError(f"targets are Target objects (Target.equal, .bound); got {t!r}")
        t = _with_case(t, len(per_loads))
        quantity = model_name(t.quantity, mechanism, per_loads[0])
        if quantity != t.quantity:  # the caller's name kept for the reports
            t = replace(t, quantity=quantity, label=t.label or t.name)
        if t.kind == "fit":
            raise ModelError(f"{t.name!r}: a design with contacts takes value and min/max "
                             "goals, not fit")
        check_contact_quantity(mechanism, per_contacts[0], t.quantity)
        goal = [g for g in (t.value, t.lower, t.upper) if g is not None]
        if not all(math.isfinite(g) for g in goal):
            raise ModelError(f"{t.name!r}: its goal must be finite, got {goal_of(t)!r}")
        checked.append(t)
    if not any(t.kind == "equal" for t in checked):
        raise ModelError("a design with contacts along flexures needs at least one goal with "
                         "a value (the others min/max, checked at the answer); got none")
    starts = [n.initial if n.initial is not None else min(max(start, n.lower), n.upper)
              for (n, _, start) in resolved]
    return per_loads, factors, per_contacts, variables, named, starts, checked


def run_contact_design(mechanism, loads, variables, targets, contacts, *, objective=(),
                       cases=None, tolerance, refine=True, max_terms=MAX_TERMS, options=None):
    """The design with contacts (module docstring): the variables solved for the goals with
    a value in every load case they hold in, verified at ``n`` and ``n + 2``, ``n`` raised
    while not accurate; a :class:`DesignResult` (``equilibria`` and ``resolved`` the contact
    equilibria of every case at the answer, ``iterations`` the contact solves).

    ``cases`` (optional) are load factors on ``loads`` or load lists; ``contacts`` is one
    mapping for every case or one per case (the same names)."""
    per_loads, factors, per_contacts, variables, named, starts, targets = _check(
        mechanism, loads, variables, targets, contacts, objective, cases)
    ncases = len(per_loads)

    def build(values, rounds, k):
        mine = {}
        for var, n in zip(variables, named):
            for name in n.names:
                case, rest = case_prefix(name, ncases)
                if case is None or case == k:
                    mine[rest] = values[var.name]
        return with_design(with_more_terms(mechanism, REFINE_BY * rounds), per_loads[k],
                           mine)

    spec = [(var.name, n.lower, n.upper, x) for var, n, x in zip(variables, named, starts)]
    return solve_contact_design(build, spec, targets, per_contacts, factors=factors,
                                tolerance=tolerance, refine=refine, max_terms=max_terms,
                                options=options)


def solve_contact_goal(build, name, bounds, targets, goal, contacts, *, start=math.nan,
                       factor=1.0, tolerance, refine=True, max_terms=MAX_TERMS, options=None):
    """One variable ``name`` in ``bounds`` solved for the equality target ``goal`` (one of
    ``targets``, the only one with a value) in one load case: :func:`solve_contact_design`
    with ``build(x, rounds)`` -> ``(assembly, loads)`` at design value ``x``; a
    :class:`DesignResult`."""
    if [t for t in targets if t.kind == "equal"] != [goal]:
        raise ModelError(f"solve_contact_goal solves for its goal {goal.name!r}, the one "
                         "target with a value among targets")
    lower, upper = (float(b) for b in bounds)
    return solve_contact_design(lambda values, rounds, k: build(values[name], rounds),
                                [(name, lower, upper, start)], targets, (contacts,),
                                factors=(float(factor),), tolerance=tolerance, refine=refine,
                                max_terms=max_terms, options=options)


def _rows(targets, ncases):
    """The goals with a value, per case they hold in: ``[(target, case), ...]``."""
    return [(t, k) for t in targets if t.kind == "equal"
            for k in ((t.case,) if t.case is not None else range(ncases))]


def _layout(results):
    """The contact pattern of every case: per contact its count of regions and of
    concentrated forces (the design is smooth where it does not change)."""
    return tuple(tuple((len(e["regions"]), sum(f["kind"] == "concentrated" for f in e["forces"]))
                       for e in r.contacts.values()) for r in results)


def solve_contact_design(build, variables, targets, contacts, *, factors=(1.0,), tolerance,
                         refine=True, max_terms=MAX_TERMS, options=None):
    r"""The engine of every design with contacts along flexures (module docstring).

    Parameters
    ----------
    build : callable
        ``build(values, rounds, k)`` -> ``(assembly, loads)`` of load case ``k`` with the
        design ``values`` (``{name: value}``) and ``REFINE_BY * rounds`` more terms in every
        smooth-curvature flexure.
    variables : sequence of (name, lower, upper, start)
        Finite bounds; a NaN start is the middle of the bounds.
    targets : sequence of Target
        Goals with a value (solved for) and bounds (checked at the answer), each in every
        case or in its ``case``.
    contacts : sequence of mappings
        The contacts of each case.
    factors : sequence of float
        Each case's load factor.

    Returns
    -------
    DesignResult
    """
    ncases = len(factors)
    names = tuple(v[0] for v in variables)
    lower = [float(v[1]) for v in variables]
    upper = [float(v[2]) for v in variables]
    start = {v[0]: (0.5 * (v[1] + v[2]) if not math.isfinite(v[3]) else float(v[3]))
             for v in variables}
    rows = _rows(targets, ncases)
    first = build(start, 0, 0)[0]
    length = first.characteristic_length()
    # a flexure the check with n + 2 does not refine (discrete, PRBM) is compared with
    # itself: its error is not estimated, and the design is never verified within it
    unrefined = unrefined_here(first)
    allowed = [allowed_change(t.quantity, (t.value,), tolerance, length) for t, _ in rows]
    solves, rounds = [0], 0

    def solve(values, r, k, warm=None):
        a, ls = build(values, r, k)
        solves[0] += 1
        return solve_contact(a, ls, contacts[k], options=options, load_factor=factors[k],
                             start=warm)  # a start not of these strips is refused there

    def solve_all(values, r, warm=None):
        out = []
        for k in range(ncases):
            res = solve(values, r, k, None if warm is None else warm[k])
            if not res.converged:
                raise _Failed(values, res)
            out.append(res)
        return out

    while True:
        try:
            if len(variables) == 1 and len(rows) == 1:
                found = _bracketed(solve_all, names[0], lower[0], upper[0], rows[0],
                                   0.01 * allowed[0], rounds)
            else:
                found = _gauss_newton(solve_all, names, lower, upper, start, rows, allowed,
                                      rounds)
        except _Failed as exc:
            where = ", ".join(f"{n} = {exc.x[n]:.9g}" for n in names)
            return _answer(names, start, targets, None, None, build, {n: math.nan
                                                                      for n in names},
                           factors, solves[0], rounds, tolerance, length, False, True,
                           f"the contact solve at {where} failed: "
                           f"{exc.res.message or 'no reason given'}")
        values, results, solved, reachable, message, method = found
        if results is None:
            return _answer(names, start, targets, None, None, build, values, factors,
                           solves[0], rounds, tolerance, length, solved, reachable, message)
        fine = []  # from rest: n + 2 has other coordinates
        for k in range(ncases):
            fine.append(solve(values, rounds + 1, k))
        out = _answer(names, start, targets, results, fine, build, values, factors, solves[0],
                      rounds, tolerance, length, solved, reachable, message, method=method)
        if unrefined:
            acc = dict(out.accuracy, within_tolerance=False)
            return replace(out, accuracy=MappingProxyType(acc), verified=False,
                           converged=False, message="; ".join(
                               m for m in (out.message, f"not accurate at its n: {unrefined}")
                               if m))
        grow = [e for e in out.assembly.elements if is_smooth_curvature(e)
                and e.n + REFINE_BY <= max_terms]
        if out.accuracy["within_tolerance"] or not refine or not grow or not all(
                r.converged and r.stable for r in results):
            return out
        rounds += 1
        start = dict(values)


def _bracketed(solve_all, name, lower, upper, row, tol, rounds):
    """One variable for one goal in one case: regula falsi inside the bounds."""
    t, k = row
    last = {}

    def evaluate(x):
        results = solve_all({name: x}, rounds, last.get("res"))
        last["res"] = results
        return contact_value(results[k], t.quantity), results

    found, bracketed, ends = _root(evaluate, lower, upper, t.value, tol)
    method = "contact root find"
    if not bracketed:
        return ({name: math.nan}, None, False, False,
                f"the bounds do not bracket the goal: {t.name} is {ends[0]:.6g} at {name} = "
                f"{lower:.6g} and {ends[1]:.6g} at {upper:.6g}, the goal {t.value:.6g}; widen "
                "the bounds (or move them so that the goal lies between)", method)
    x, _, results = found
    return {name: x}, results, True, True, "", method


#: The scaled step of a forward difference (of the span between the bounds).
FD_STEP = 1e-6
#: Gauss-Newton iterations one design may spend.
MAX_GN_ITERATIONS = 40
#: An accepted step that lowers the sum of squared misses by less than this share of it ends
#: the iteration (the closest design: no step makes progress).
STALL = 1e-8


def _gauss_newton(solve_all, names, lower, upper, start, rows, allowed, rounds):
    r"""The variables for the goals with a value: a bounded Levenberg-Marquardt iteration on
    the scaled misses :math:`r_i = (g_i(d) - g_i^*) / a_i` (:math:`a_i` a goal's allowed
    change) in the variables scaled to :math:`u \in [0, 1]^m` by their bounds. Each
    evaluation is a contact solve of every case, started from the last accepted one's layout.
    The Jacobian is by forward differences of step ``FD_STEP`` (toward the inside of the
    bounds), each a contact solve started from the point's layout; a column whose step
    changes the contact pattern (a region or a concentrated force more or less: where the
    design is not smooth) is taken on the other side. A variable at a bound whose gradient
    points outside is held there (the step is the free variables'). The goals are met when
    every :math:`|r_i| \le 0.01`; the iteration stops without them when no step lowers
    :math:`\|r\|^2` by more than :data:`STALL` of it (a damping above 1e8, or a step below
    1e-12): the closest the bounds allow, in least squares."""
    m = len(names)
    span = np.array(upper) - np.array(lower)

    def values_of(u):
        return {n: float(lo + ui * s) for n, lo, ui, s in zip(names, lower, u, span)}

    def misses(results):
        return np.array([(contact_value(results[k], t.quantity) - t.value) / a
                         for (t, k), a in zip(rows, allowed)])

    u = np.clip((np.array([start[n] for n in names]) - np.array(lower)) / span, 0.0, 1.0)
    results = solve_all(values_of(u), rounds)
    r = misses(results)
    mu, method = 1e-3, "contact least squares"
    for _ in range(MAX_GN_ITERATIONS):
        if np.max(np.abs(r)) <= 0.01:
            return values_of(u), results, True, True, "", method
        pattern, jac = _layout(results), np.zeros((len(rows), m))  # a column no step
        # reaches (both sides' contact solves failed) stays zero: that variable rests
        for j in range(m):
            for side in ((1.0, -1.0) if u[j] + FD_STEP <= 1.0 else (-1.0, 1.0)):
                du = np.zeros(m)
                du[j] = side * FD_STEP
                if not 0.0 <= u[j] + du[j] <= 1.0:
                    continue
                try:
                    stepped = solve_all(values_of(u + du), rounds, results)
                except _Failed:
                    continue
                jac[:, j] = (misses(stepped) - r) / du[j]
                if _layout(stepped) == pattern:
                    break
        grad = jac.T @ r
        free = ~(((u <= 0.0) & (grad > 0)) | ((u >= 1.0) & (grad < 0)))
        moved = stalled = False
        while mu <= 1e8:
            step = np.zeros(m)
            if free.any():
                jf = jac[:, free]
                h = jf.T @ jf
                step[free] = np.linalg.solve(h + mu * np.diag(np.maximum(np.diag(h), 1e-12)),
                                             -jf.T @ r)
            trial = np.clip(u + step, 0.0, 1.0)
            if np.max(np.abs(trial - u)) < 1e-12:
                break
            try:
                res_t = solve_all(values_of(trial), rounds, results)
                r_t = misses(res_t)
            except _Failed:
                mu *= 10.0
                continue
            if r_t @ r_t < r @ r:
                stalled = r @ r - r_t @ r_t <= STALL * (r @ r)
                u, results, r, mu, moved = trial, res_t, r_t, max(mu / 3.0, 1e-9), True
                break
            mu *= 10.0
        if not moved or stalled:
            break
    if np.max(np.abs(r)) <= 0.01:
        return values_of(u), results, True, True, "", method
    worst = int(np.argmax(np.abs(r)))
    t, k = rows[worst]
    return (values_of(u), results, True, False,
            f"the goals cannot all be met within the bounds: the closest design (least squares "
            f"of the misses over their allowed changes) misses {t.name} in case {k} by "
            f"{abs(r[worst]) * allowed[worst]:.3g}", method)


def _answer(names, start, targets, results, fines, build, values, factors, solves, rounds,
            tolerance, length, solved, reachable, message, method=""):
    """The :class:`DesignResult` of a contact design: every goal reported in every case it
    holds in at ``results`` (``n``) and its change to ``fines`` (``n + 2``), the verdict and
    its words."""
    ncases = len(factors)
    notes = [message] if message else []
    reports, rows, ok = [], [], solved

    def value(res, t):
        return contact_value(res, t.quantity) if res is not None and res.converged \
            else math.nan

    for t in targets:
        cases = (t.case,) if t.case is not None else tuple(range(ncases))
        a = [value(None if results is None else results[k], t) for k in cases]
        b = [value(None if fines is None else fines[k], t) for k in cases]
        goal = [g for g in (t.value, t.lower, t.upper) if g is not None]
        allowed = [allowed_change(t.quantity, [v for v in (ak, bk, *goal) if math.isfinite(v)],
                                  tolerance, length) for ak, bk in zip(a, b)]
        finite = all(math.isfinite(v) for v in a)
        miss = target_miss(t, a) if finite else math.nan
        met = miss <= (min(allowed) if t.kind == "equal" else 0.0)
        if stressed_flexure(t.quantity) is not None and finite:
            met = max(abs(v) for v in a) <= t.upper
        change = [abs(bk - ak) for ak, bk in zip(a, b)]
        rows.append({"quantity": t.quantity, "cases": list(cases), "estimate": change,
                     "refined": b, "allowed": allowed,
                     "within_tolerance": bool(all(c <= al for c, al in zip(change, allowed)))})
        active = t.kind == "equal" or any(
            bnd is not None and abs(v - bnd) <= 1e-6 * max(1.0, abs(bnd))
            for bnd in (t.lower, t.upper) for v in a)
        reports.append(TargetReport(t.name, t.kind, goal_of(t), cases, tuple(a), None,
                                    bool(active), miss, t))
        if solved and not met:
            ok = False
            notes.append(f"a target is not met: {t.name} is "
                         f"{', '.join(f'{v:.9g}' for v in a)}, goal {_bound_text(t)} "
                         f"(missed by {miss:.3g})")
        if solved and not rows[-1]["within_tolerance"]:
            ok = False
            notes.append(f"{t.name}: {', '.join(f'{v:.9g}' for v in a)} at the design's n "
                         f"changes by {max(change):.3g} with two terms more, above the "
                         f"{min(allowed):.3g} the tolerance {tolerance:g} allows")
    stable = bool(results is not None and all(r.converged and r.stable for r in results))
    if solved and not stable:
        ok = False
        bad = [r.message for r in results or () if not (r.converged and r.stable)]
        notes.append("the contact equilibrium at the design is not a stable contact "
                     f"equilibrium: {'; '.join(bad)}")
    fine_ok = fines is not None and all(f.converged and f.stable for f in fines)
    if solved and fines is not None and not fine_ok:
        ok = False
        notes.append("the check with two terms more is not a stable contact equilibrium: "
                     + "; ".join(f.message or "unstable" for f in fines
                                 if not (f.converged and f.stable)))
    within = bool(solved and all(r["within_tolerance"] for r in rows) and fine_ok)
    design = {n: (v if math.isfinite(v) else start[n]) for n, v in values.items()}
    built = [build(design, rounds, k) for k in range(ncases)]
    assembly = built[0][0]
    n = {e.name: e.n for e in assembly.elements if is_smooth_curvature(e)}
    acc = {"tolerance": tolerance, "within_tolerance": within, "n": n, "refinements": rounds,
           "targets": rows, "method": "each goal again with n + 2 terms in every "
                                     "smooth-curvature flexure, solved from rest"}
    ok = ok and within
    if solved and not within and rounds:
        notes.append(f"not accurate at its n (n raised {rounds} time"
                     f"{'s' if rounds != 1 else ''})")
    equilibria = tuple(results) if results is not None else ()
    return DesignResult(
        values=MappingProxyType({k: float(v) for k, v in values.items()}), assembly=assembly,
        loads=tuple(tuple(ls) for _, ls in built), equilibria=equilibria, resolved=equilibria,
        objective=0.0, targets=tuple(reports),
        ipopt_status=method if solved else "not solved",
        iterations=solves,
        history=MappingProxyType({"objective": (), "infeasibility": (),
                                  "dual_infeasibility": ()}),
        solved=solved, verified=ok, converged=ok, stable=stable, message="; ".join(notes),
        reachable=reachable, load_factors=tuple(factors),
        start_values=MappingProxyType({k: float(v) for k, v in start.items()}),
        accuracy=MappingProxyType(acc))


def _bound_text(t):
    if t.kind == "equal":
        return f"= {t.value:.9g}"
    if t.lower is None:
        return f"<= {t.upper:.9g}"
    return f">= {t.lower:.9g}" if t.upper is None else f"in [{t.lower:.9g}, {t.upper:.9g}]"
