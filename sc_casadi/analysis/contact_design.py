r"""Design with contact along a flexure: one design variable chosen so that a strip wraps an
object as asked -- its contact region reaches a target length, or it wraps to a target angle,
under the given loads.

The quantity :math:`g(x)` of a contact equilibrium
(:func:`~sc_casadi.solve.contact.solve_contact`) of the mechanism ``make(x)``:

* ``"separation"``: the arc length :math:`s^*` where the strip leaves the surface for good
  (the end of its last contact region, a point contact's arc length; 0 without contact);
* ``"contact_length"``: the arc length of the contact's regions, :math:`\sum (b_i - a_i)`
  (:math:`s^*` again for a strip lying on the surface from its clamp);
* ``"wrap_angle"``: the angle the strip turns while on the surface,
  :math:`\sum |\kappa_s| (b_i - a_i)` (on a circle of radius :math:`R`, the contact length
  over :math:`R`) [rad].

The design solves :math:`g(x) = g^*` for :math:`x` in ``[lower, upper]``: the two bounds must
bracket the target (a wrap that grows or shrinks with :math:`x`, as it does with a strip's
stiffness), then secant steps kept inside the bracket (bisection where they leave it), each a
contact solve started from the last answer's layout. Like every design it is verified at
``n`` and ``n + 2`` terms: the optimum's quantity again with two more terms per free piece
must meet the target within ``tolerance`` (of the contact's flexure length for a length, in
radians for an angle); ``verified`` says so, with the equilibrium converged and stable.

The small-deflection mandrel gives the closed form to test it by: a strip of length
:math:`L` clamped tangent to a mandrel of radius :math:`R \gg L` under a tip force
:math:`F` leaves it at :math:`s^* = L - EI/(FR)`, so the stiffness that lays it on the
mandrel over :math:`s^*` is :math:`EI = (L - s^*) F R`.

Examples
--------
A strip of length 1 under a tip force 0.1 on a mandrel of radius 20, to leave it at half its
length: the closed form asks :math:`EI = (1 - 0.5)\,0.1 \cdot 20 = 1` (the large-deflection
answer is within 1e-3 of it):

>>> from sc_casadi import Chain, Flexure, Point, Force
>>> from sc_casadi.model.constraints import Circle
>>> from sc_casadi.model.contact_along import StripContact
>>> def make(ei):
...     return Chain([Flexure("beam", length=1.0, EI=ei, n=6)], points={"tip": Point("beam")})
>>> d = design_wrap(make, [Force("tip", (0.0, -0.1))],
...                 {"mandrel": StripContact("beam", Circle((0.0, -20.0), 20.0))}, "mandrel",
...                 "separation", 0.5, (0.9, 1.1))
>>> d.verified, round(d.value, 2)
(True, 1.0)
"""

import math
from dataclasses import dataclass, replace

from ..errors import ModelError
from ..solve.contact import solve_contact
from .defaults import DEFAULT_TOLERANCE

__all__ = ["design_wrap", "WrapDesign", "WRAP_QUANTITIES", "contact_quantity"]

WRAP_QUANTITIES = ("separation", "contact_length", "wrap_angle")
X_TOL = 1e-12  # the bracket, relative to the bounds' span
MAX_SOLVES = 40


@dataclass(frozen=True)
class WrapDesign:
    """The design variable that makes a strip wrap as asked.

    Attributes
    ----------
    value : float
        The design variable found (NaN where the bounds do not bracket the target).
    achieved : float
        The quantity at ``value`` with the flexure's ``n`` terms.
    achieved_n2 : float
        The quantity at ``value`` with ``n + 2`` terms (the verification).
    target : float
    verified : bool
        The equilibrium at ``value`` converged and is stable, and ``achieved`` and
        ``achieved_n2`` meet the target within ``tolerance``.
    reachable : bool
        The bounds bracket the target.
    result : ContactResult or None
        The contact equilibrium at ``value`` (``n`` terms).
    solves : int
        Contact solves spent.
    message : str
        Why not verified or not reachable; empty otherwise.
    """

    value: float
    achieved: float
    achieved_n2: float
    target: float
    verified: bool
    reachable: bool
    result: object
    solves: int
    message: str = ""


def contact_quantity(result, contact, quantity):
    """``quantity`` (:data:`WRAP_QUANTITIES`) of contact ``contact`` in a ContactResult:
    from its solved layout's contact pieces (and point contacts: no length)."""
    if quantity not in WRAP_QUANTITIES:
        raise ModelError(f"quantity must be one of {', '.join(WRAP_QUANTITIES)}, got "
                         f"{quantity!r}")
    pieces = [pc for pc in result.layouts[contact].pieces if pc.kind == "contact"]
    if quantity == "separation":
        return float(max((r["to_s"] for r in result.contacts[contact]["regions"]),
                         default=0.0))
    if quantity == "contact_length":
        return float(sum(pc.length for pc in pieces))
    return float(sum(abs(pc.curvature) * pc.length for pc in pieces))


def _with_more_terms(assembly, flexure, extra):
    return assembly.with_elements(
        lambda e: replace(e, n=e.n + extra, quadrature_nodes=None) if e.name == flexure else e)


def design_wrap(make, loads, contacts, contact, quantity, target, bounds, *,
                tolerance=DEFAULT_TOLERANCE, options=None):
    r"""The design variable :math:`x` in ``bounds`` at which the strip of ``contact`` wraps
    to ``target``: :math:`g(x) = g^*` (module docstring).

    Parameters
    ----------
    make : callable
        ``make(x)`` -> the Chain or Mechanism with design value ``x`` (a thickness, an EI, a
        rest curvature, ...); its structure must not depend on ``x``.
    loads : sequence of loads
    contacts : mapping of str to StripContact
    contact : str
        The contact whose wrap is the target.
    quantity : {"separation", "contact_length", "wrap_angle"}
    target : float
        [length] or [rad].
    bounds : (float, float)
        The design variable's range; the quantity at the two ends must bracket ``target``.
    tolerance : float
        Verification: ``achieved`` and ``achieved_n2`` within ``tolerance`` of the target
        (times the flexure's length for a length). Default the accuracy tolerance
        (:data:`~sc_casadi.analysis.defaults.DEFAULT_TOLERANCE`). The root is solved to a
        hundredth of it.
    options : dict, optional
        IPOPT options of the contact solves.

    Returns
    -------
    WrapDesign
    """
    lower, upper = (float(b) for b in bounds)
    if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
        raise ModelError(f"design_wrap bounds must be finite with lower < upper, got {bounds!r}")
    if contact not in contacts:
        raise ModelError(f"design_wrap: no contact {contact!r}; contacts are "
                         f"{', '.join(contacts)}")
    if quantity not in WRAP_QUANTITIES:
        raise ModelError(f"quantity must be one of {', '.join(WRAP_QUANTITIES)}, got "
                         f"{quantity!r}")
    flexure = contacts[contact].flexure
    solves = [0]
    last = {}

    def solve(x, n_extra=0, start=None):
        assembly = make(x)
        if n_extra:
            assembly = _with_more_terms(assembly, flexure, n_extra)
        solves[0] += 1
        return solve_contact(assembly, loads, contacts, options=options, start=start)

    def g(x):
        res = solve(x, start=last.get("res"))
        if not res.converged:
            raise _Failed(x, res)
        last["res"] = res
        return contact_quantity(res, contact, quantity) - target, res

    scale = make(lower).element(flexure).length if quantity != "wrap_angle" else 1.0
    try:
        f_lo, r_lo = g(lower)
        f_hi, r_hi = g(upper)
    except _Failed as exc:
        return WrapDesign(math.nan, math.nan, math.nan, target, False, False, exc.res,
                          solves[0], f"the contact solve at {exc.x:g} failed: "
                                     f"{exc.res.message or 'no reason given'}")
    if f_lo == 0.0 or f_hi == 0.0:
        x, fx, res = (lower, f_lo, r_lo) if f_lo == 0.0 else (upper, f_hi, r_hi)
    elif (f_lo > 0) == (f_hi > 0):
        return WrapDesign(math.nan, math.nan, math.nan, target, False, False, None, solves[0],
                          f"the bounds do not bracket the target: {quantity} is "
                          f"{f_lo + target:.6g} at {lower:g} and {f_hi + target:.6g} at "
                          f"{upper:g}, the target {target:.6g}; widen the bounds")
    else:
        a, fa, b, fb = lower, f_lo, upper, f_hi
        x, fx, res = (a, fa, r_lo) if abs(fa) < abs(fb) else (b, fb, r_hi)
        side = 0
        while solves[0] < MAX_SOLVES and abs(b - a) > X_TOL * (upper - lower) \
                and abs(fx) > 0.01 * tolerance * scale:
            # regula falsi with the Illinois weighting: kept inside the bracket
            x = b - fb * (b - a) / (fb - fa)
            if not a < x < b:
                x = 0.5 * (a + b)
            try:
                fx, res = g(x)
            except _Failed as exc:
                return WrapDesign(x, math.nan, math.nan, target, False, True, exc.res,
                                  solves[0], f"the contact solve at {x:g} failed: "
                                             f"{exc.res.message or 'no reason given'}")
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
    achieved = fx + target
    more = solve(x, 2)  # from rest: the start's coordinates have n terms
    achieved_n2 = contact_quantity(more, contact, quantity) if more.converged else math.nan
    notes = []
    if not (res.converged and res.stable):
        notes.append(f"the equilibrium at the design is not a stable contact equilibrium: "
                     f"{res.message}")
    if not more.converged:
        notes.append(f"the check with n + 2 terms did not converge: {more.message}")
    for label, value in (("n", achieved), ("n + 2", achieved_n2)):
        if not abs(value - target) <= tolerance * scale:
            notes.append(f"with {label} terms {quantity} is {value:.9g}, {abs(value - target):.3g} "
                         f"from the target {target:.9g} (tolerance {tolerance * scale:.3g})")
    return WrapDesign(float(x), float(achieved), float(achieved_n2), float(target), not notes,
                      True, res, solves[0], "; ".join(notes))


class _Failed(Exception):
    def __init__(self, x, res):
        super().__init__(x)
        self.x, self.res = x, res
