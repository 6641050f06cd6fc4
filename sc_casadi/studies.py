r"""The paper's validation studies, as functions that tests, scenarios and plots share.

Nondimensional form throughout: :math:`L = 1`, :math:`EI = 1` (forces are
:math:`PL^2/EI`, moments :math:`ML/EI`, lengths :math:`/L`).

**Tip deflection (paper III.B).** The tip angle is held at 90 deg; the force points at
:math:`90^\circ + \theta` in the base frame (``theta`` measured from the bent tip's tangent):

* case A: the pure moment :math:`M = \pi/2` (an arc, exact for every ``n``);
* case B: a pure force whose magnitude bends the tip to 90 deg;
* case C: the moment of case A reversed plus the force that still brings the tip to 90 deg.

The exact elastica (:mod:`sc_casadi.elastica`) gives the load; the same load is applied
to the model, solved at full load from the Legendre projection of the exact curvature, as the
paper compares the configuration with the 90 deg tip (large loads have several minima).

Examples
--------
>>> from sc_casadi.studies import compare_tip_case
>>> c = compare_tip_case("B", 60.0, n=3)
>>> c.position_error < 0.01, c.angle_error_deg < 1.0
(True, True)
"""

import math
from dataclasses import dataclass

import numpy as np

from .chain import Chain, Point
from .elastica import solve_elastica, solve_elastica_for_tip_angle
from .equilibrium import solve_equilibrium
from .flexure import Flexure
from .loads import Force, Moment

__all__ = [
    "TIP_CASES",
    "TipComparison",
    "paper_tip_load",
    "compare_tip_case",
    "tip_error_study",
]

TIP_CASES = ("A", "B", "C")


def cantilever(n=3, model="smooth_curvature", segments=16, length=1.0, EI=1.0):
    """A clamped-free flexure named ``beam`` with the point ``tip`` at its tip."""
    beam = Flexure("beam", length=length, EI=EI, n=n, model=model, segments=segments)
    return Chain([beam], points={"tip": Point("beam", (0.0, 0.0))})


def paper_tip_load(case, theta_deg):
    """The exact elastica of a paper case: its solution holds the force and moment.

    Returns
    -------
    ElasticaSolution
        ``force`` (fx, fy) and ``moment`` are the load to apply; ``tip_x``, ``tip_y``,
        ``tip_angle`` (= pi/2) the reference tip pose.
    """
    if case not in TIP_CASES:
        raise ValueError(f"case must be one of {', '.join(TIP_CASES)}, got {case!r}")
    direction = math.radians(90.0 + theta_deg)
    if case == "A":
        return solve_elastica((0.0, 0.0), math.pi / 2)
    moment = 0.0 if case == "B" else -math.pi / 2
    return solve_elastica_for_tip_angle(math.pi / 2, direction, moment)


@dataclass(frozen=True)
class TipComparison:
    """A model's tip against the exact elastica under the same load.

    Attributes
    ----------
    position_error : float
        Distance between the tips, as a fraction of ``L``.
    angle_error_deg : float
        Tip angle difference in degrees (absolute value).
    """

    case: str
    theta_deg: float
    n: int
    model: str
    force: tuple
    moment: float
    tip: tuple
    reference_tip: tuple
    position_error: float
    angle_error_deg: float
    converged: bool
    stable: bool


def compare_tip_case(case, theta_deg, n=3, model="smooth_curvature", segments=16,
                     reference=None):
    """Solve paper case ``case`` at ``theta_deg`` with an ``n``-term model; compare tips."""
    ref = reference or paper_tip_load(case, theta_deg)
    chain = cantilever(n=n, model=model, segments=segments)
    loads = [Force("tip", ref.force), Moment("beam", ref.moment)]
    if model == "smooth_curvature":
        guess = ref.legendre_coefficients(n)
    elif model == "discrete":
        s = (np.arange(segments) + 0.5) / segments  # joint stations: segment midpoints
        guess = np.interp(s, *_curvature(ref)) / segments
    else:
        guess = np.array([ref.tip_angle / 1.24])
    res = solve_equilibrium(chain, loads, initial={"beam": guess})
    tip = res.points["tip"]
    err = math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y)
    return TipComparison(
        case=case, theta_deg=float(theta_deg), n=n, model=model, force=tuple(ref.force),
        moment=float(ref.moment), tip=(tip.x, tip.y, tip.angle),
        reference_tip=(ref.tip_x, ref.tip_y, ref.tip_angle), position_error=err,
        angle_error_deg=abs(math.degrees(tip.angle - ref.tip_angle)),
        converged=res.converged, stable=res.stable,
    )


def _curvature(ref):
    sample = ref.sample(401)
    return sample["s"] / ref.length, sample["kappa"]


def tip_error_study(force=(0.0, 5.0), moment=0.0, ns=range(1, 9), segments=()):
    """Tip position error against the exact elastica for SC ``n`` and discrete ``N``.

    The load (default a large transverse tip force ``P L^2/EI = 5``) is applied from rest.

    Returns
    -------
    dict
        ``{"sc": [(n, error), ...], "discrete": [(N, error), ...], "reference": ElasticaSolution}``
    """
    ref = solve_elastica(force, moment)
    out = {"sc": [], "discrete": [], "reference": ref}
    loads = [Force("tip", force), Moment("beam", moment)]
    for n in ns:
        tip = solve_equilibrium(cantilever(n=n), loads).points["tip"]
        out["sc"].append((n, math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y)))
    for N in segments:
        tip = solve_equilibrium(cantilever(model="discrete", segments=N), loads).points["tip"]
        out["discrete"].append((N, math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y)))
    return out
