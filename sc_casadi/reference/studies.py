r"""The paper's validation studies, as functions that tests, scenarios and plots share.

Nondimensional form throughout: :math:`L = 1`, :math:`EI = 1` (forces are
:math:`PL^2/EI`, moments :math:`ML/EI`, lengths :math:`/L`).

**Tip deflection (paper III.B).** The tip angle is held at 90 deg; the force points at
:math:`90^\circ + \theta` in the base frame (``theta`` measured from the bent tip's tangent):

* case A: the pure moment :math:`M = \pi/2` (an arc, exact for every ``n``);
* case B: a pure force whose magnitude bends the tip to 90 deg;
* case C: the moment of case A reversed plus the force that still brings the tip to 90 deg.

The exact elastica (:mod:`sc_casadi.reference.elastica`) gives the load; the same load is applied
to the model, solved at full load from the Legendre projection of the exact curvature, as the
paper compares the configuration with the 90 deg tip (large loads have several minima).

Examples
--------
>>> from sc_casadi.reference.studies import compare_tip_case
>>> c = compare_tip_case("B", 60.0, n=3)
>>> c.position_error < 0.01, c.angle_error_deg < 1.0
(True, True)
"""

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.equilibrium import solve_equilibrium
from ..model.assembly import Chain, Point
from ..model.constraints import Closure
from ..model.flexure import Flexure
from ..model.loads import Force, Moment
from ..model.mechanism import Mechanism
from ..model.se2 import Pose
from ..model.spatial import SpatialChain, SpatialFlexure, SpatialPoint
from .elastica import ElasticaError, solve_elastica, solve_elastica_for_tip_angle

__all__ = [
    "TIP_CASES",
    "TipComparison",
    "paper_tip_load",
    "compare_tip_case",
    "tip_error_study",
    "parallel_stage",
    "StageElastica",
    "parallel_stage_elastica",
    "constrained_column",
    "spatial_cantilever",
]

TIP_CASES = ("A", "B", "C")


def cantilever(n=3, model="smooth_curvature", segments=16, length=1.0, EI=1.0):
    """A clamped-free flexure named ``beam`` with the point ``tip`` at its tip."""
    beam = Flexure("beam", length=length, EI=EI, n=n, model=model, segments=segments)
    return Chain([beam], points={"tip": Point("beam", (0.0, 0.0))})


def spatial_cantilever(n=4, length=1.0, GJ=1.0, EI_y=1.0, EI_z=1.0):
    """A clamped-free spatial flexure named ``beam`` with the point ``tip`` at its tip: the
    spatial twin of :func:`cantilever` (``n`` terms in each of its three fields).

    >>> spatial_cantilever().nq
    12
    """
    beam = SpatialFlexure("beam", length, GJ, EI_y, EI_z, n=n)
    return SpatialChain([beam], points={"tip": SpatialPoint("beam")})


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


# -- mechanisms with constraints ------------------------------------------------------------

def parallel_stage(n=6, length=1.0, gap=0.3, EI=1.0):
    """A parallel-guiding stage: two flexures clamped ``gap`` apart, their tips welded to a
    rigid stage; points ``stage_lower`` (the weld), ``stage_mid`` (the stage's middle) and
    ``upper_tip``."""
    lower = Chain([Flexure("lower", length, EI, n=n)],
                  points={"stage_lower": Point("lower", (0.0, gap)),
                          "stage_mid": Point("lower", (0.0, gap / 2))})
    upper = Chain([Flexure("upper", length, EI, n=n)], points={"upper_tip": Point("upper")},
                  base=Pose(0.0, gap, 0.0))
    return Mechanism({"lower_chain": lower, "upper_chain": upper},
                     constraints={"stage": Closure("stage_lower", "upper_tip", kind="weld")})


@dataclass(frozen=True)
class StageElastica:
    """The parallel-guiding stage under a force at its middle, by the exact elastica.

    Attributes
    ----------
    x, y : float
        The stage's middle (where the force acts).
    rotation : float
        The stage's rotation (rad).
    axial, shear : float
        The tip force ``(N, V)`` on the lower flexure; the upper carries
        ``(Fx - N, Fy - V)``.
    moments : tuple of float
        The tip moments on the lower and the upper flexure.
    """

    x: float
    y: float
    rotation: float
    axial: float
    shear: float
    moments: tuple


def parallel_stage_elastica(force, length=1.0, gap=0.3, EI=1.0, guess=None):
    r"""The stage of :func:`parallel_stage` under ``force`` at its middle (a lateral force
    ``F``, or ``(Fx, Fy)``), with each flexure an exact elastica
    (:func:`~sc_casadi.reference.elastica.solve_elastica`), independent of the smooth
    curvature model and of the constraint solver.

    Each flexure is a cantilever under the tip wrench the stage applies, ``(N, V, M1)`` on
    the lower and ``(Fx - N, Fy - V, M2)`` on the upper one; with the stage rotation
    :math:`\phi` these five unknowns meet five conditions: both tip angles equal
    :math:`\phi`, the upper tip lies where the rigid stage puts it (two), and the stage's
    moments balance. Solved by ``scipy.optimize.fsolve`` from ``guess`` ``(N, V, M1, M2,
    phi)``, by default the linear solution of a lateral force (past buckling the equilibria
    are several: the guess picks one; the root is exact whatever the guess).

    Examples
    --------
    >>> ref = parallel_stage_elastica(1e-3)     # small force: y = F L^3 / (24 EI)
    >>> round((ref.y - 0.15) * 24 / 1e-3, 6), abs(ref.rotation) < 1e-9
    (1.0, True)
    >>> round((parallel_stage_elastica((0.0, 1e-3)).y - 0.15) * 24 / 1e-3, 6)
    1.0
    """
    from scipy.optimize import fsolve

    fx, fy = (0.0, float(force)) if np.ndim(force) == 0 else (float(f) for f in force)

    def tips(u):
        n, v, m1, m2, phi = u
        # The tip angles are near phi: Newton from there (no load continuation).
        lo = solve_elastica((n, v), m1, length=length, EI=EI, tip_angle_guess=phi)
        up = solve_elastica((fx - n, fy - v), m2, length=length, EI=EI, tip_angle_guess=phi)
        return lo, up

    def residual(u):
        n, v, m1, m2, phi = u
        lo, up = tips(u)
        arm = (-math.sin(phi) * gap, math.cos(phi) * gap)  # lower tip to upper tip
        # Stage: minus the flexures' tip wrenches, plus the load at its middle, balance.
        moment = (-m1 - m2 + 0.5 * (arm[0] * fy - arm[1] * fx)
                  - (arm[0] * (fy - v) - arm[1] * (fx - n)))
        return [lo.tip_angle - phi, up.tip_angle - phi,
                up.tip_x - (lo.tip_x + arm[0]), gap + up.tip_y - (lo.tip_y + arm[1]), moment]

    u0 = [0.0, fy / 2, -fy * length / 4, -fy * length / 4, 0.0] if guess is None else \
        list(guess)
    # full_output: fsolve's own progress note is not the judge; the residual below is.
    u = fsolve(residual, u0, xtol=1e-13, full_output=True)[0]
    worst = max(abs(r) for r in residual(u))
    if not worst < 1e-10:
        raise ElasticaError(f"the coupled stage elastica did not converge (residual "
                            f"{worst:.3g}) at force {force!r}")
    lo, _ = tips(u)
    phi = float(u[4])
    return StageElastica(lo.tip_x - math.sin(phi) * gap / 2,
                         lo.tip_y + math.cos(phi) * gap / 2, phi, float(u[0]), float(u[1]),
                         (float(u[2]), float(u[3])))


def constrained_column(kind, n, length=1.0, EI=1.0):
    """A flexure clamped at the base with its tip point ``tip`` held by a closure to the
    ground point ``axis`` at ``(length, 0)``: ``"slider"`` (on a roller along the axis:
    clamped-pinned) or ``"angle"`` (at zero angle: clamped-guided)."""
    beam = Chain([Flexure("beam", length, EI, n=n)], points={"tip": Point("beam")})
    return Mechanism({"column": beam}, points={"axis": Point("base", (length, 0.0))},
                     constraints={"end": Closure("tip", "axis", kind=kind)})
