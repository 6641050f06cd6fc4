r"""Tangent stiffness of a mechanism in contact along its flexures, at a contact equilibrium.

A contact equilibrium (:func:`~sc_casadi.solve.contact.solve_contact`) is an ordinary
constrained equilibrium of the *split* mechanism: each contacted strip cut at its contact
boundaries into free pieces (each its own Legendre series) and contact pieces lying on the
surface, held there by equalities (a piece from the clamp is fixed to it; an anchored piece
is on the surface and tangent to it, free to slide along it; a point contact -- a corner, a
touch -- keeps its section on the surface, free to slide past it). Its tangent stiffness is
the Hessian of the Lagrangian on the null space :math:`Z` of those active constraints

.. math::

    K = Z^T \nabla^2_q \bigl(V - \nu \cdot c\bigr) Z, \qquad
    C = J Z K^{-1} Z^T J^T

(:func:`~sc_casadi.analysis.stiffness.tangent_stiffness` of the split equilibrium): the
stiffness **with the contact layout held** -- every region end and point contact fixed in
arc length.

How it compares with the stiffness **with the region moving** -- the derivative of the
contact solve's load-displacement, where the region ends and point contacts are solved anew
at every load (what the tests take by central differences of two contact solves):

* **At the ends of a contact region** the two are equal for the exact strip. With
  :math:`b` a region end and :math:`\delta` the displacement, the moving-region stiffness is
  the Schur complement :math:`\Pi_{\delta\delta} - \Pi_{\delta b}\Pi_{bb}^{-1}\Pi_{b\delta}`
  of the potential minimised over :math:`b` (the free-boundary condition, curvature
  continuous where the strip leaves the surface, is :math:`\Pi_b = 0`), and
  :math:`\Pi_{\delta b} = 0`: the strip leaves the surface with its curvature, so a strip
  lying :math:`db` further along it differs from the answer by :math:`O(db^2)` and the
  forces do not change to first order. The series do not represent that exactly: the
  difference is the truncation error's, measured on the mandrel (:math:`s^* = 0.42 L`) at
  2e-4 (n = 4), 4.5e-6 (n = 6), 3.8e-9 (n = 8) of the largest compliance.
* **At a point contact** (a polygon's corner, a touch on a disc) the held section keeps the
  vertex on the strip's tangent there, a constraint that is the sliding contact's to first
  order but not to second: its curvature term :math:`\nu\, g_{qs} g_{ss}^{-1} g_{sq}` (with
  :math:`g(q, s)` the gap at section :math:`s` and :math:`\nu` the contact force) is missing,
  so the held stiffness differs from the sliding one at first order, by 6.0e-5 of the
  largest compliance at the wedge of the tests, for every n.

Where a contact opens or closes at this load (a contact force about to vanish, a strip
about to touch) the load-displacement has a corner and this is the stiffness of the side on
which the layout holds. The joint stiffness is in the split mechanism's coordinates (the
free pieces', named ``flexure~k``); the Cartesian stiffness at a point or frame of the
mechanism given is the one to read.

Examples
--------
A strip clamped tangent to a mandrel of radius 0.8 L, pushed down at its tip by
:math:`3 EI/L^2`, lies on it to :math:`s^* = 0.42 L`; its lateral tip compliance there is
a fourteenth of the unloaded cantilever's :math:`L^3/3EI`:

>>> from sc_casadi import Chain, Flexure, Point, Force
>>> from sc_casadi.model.constraints import Circle
>>> from sc_casadi.model.contact_along import StripContact
>>> from sc_casadi.solve.contact import solve_contact
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
>>> res = solve_contact(chain, [Force("tip", (0.0, -3.0))],
...                     {"mandrel": StripContact("beam", Circle((0.0, -0.8), 0.8))})
>>> st = contact_stiffness(res, at="tip")
>>> round(float(st.cartesian_compliance[1, 1]), 4)
0.0238
"""

from dataclasses import replace

from ..errors import ModelError
from ..model.checks import point_or_frame
from .stiffness import StiffnessResult, tangent_stiffness

__all__ = ["contact_stiffness", "HELD_LAYOUT"]

HELD_LAYOUT = ("the contact layout held (region ends and point contacts fixed in arc length; "
               "at a region end the stiffness with the region moving, to the truncation "
               "error)")


def contact_stiffness(result, at=None) -> StiffnessResult:
    r"""Tangent stiffness at a contact equilibrium, with the active contact held.

    Parameters
    ----------
    result : ContactResult
        A contact equilibrium (:func:`~sc_casadi.solve.contact.solve_contact`).
    at : str, optional
        A point or frame of the mechanism given. Default: its last frame.

    Returns
    -------
    StiffnessResult
        ``joint_stiffness`` :math:`Z^T H Z` of the split mechanism (its pieces'
        coordinates) and, at ``at``, the compliance :math:`C = J Z K^{-1} Z^T J^T` and the
        Cartesian stiffness: the stiffness with the layout held, equal to first order to the
        one with the regions moving (module docstring). ``message`` says where it is the
        stations' stiffness (a plain answer) or the equilibrium did not converge.

    Raises
    ------
    ModelError
        ``result`` is not a contact equilibrium, or ``at`` names no point or frame of the
        mechanism given (or both).
    """
    for attr in ("equilibrium", "layouts", "names", "frame_names"):
        if not hasattr(result, attr):
            raise ModelError(f"contact_stiffness needs a ContactResult (from solve_contact); "
                             f"got a {type(result).__name__} without {attr!r}")
    points = {n: None for n in result.names}
    frames = tuple(result.frame_names)
    if at is None:
        at = frames[-1]
    elif not isinstance(at, str):
        raise ModelError(f"stiffness 'at' must be a point or frame name, got {at!r}")
    point_or_frame(at, points, frames, "stiffness at")
    st = tangent_stiffness(result.equilibrium, at)
    notes = [st.message] if st.message else []
    if result.method != "split":
        notes.append("the contact answer is the plain stations' (the split layout did not "
                     "converge): this is the stiffness with those stations held")
    converged = st.converged and bool(result.converged)
    if not result.converged:
        notes.append(f"the contact equilibrium did not converge: "
                     f"{result.message or 'no reason given'}")
    return replace(st, message="; ".join(notes), converged=converged,
                   stable=converged and bool(result.stable) and st.stable)
