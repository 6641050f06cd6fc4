r"""Exact post-buckled columns held by closures: independent references for the buckling path
of mechanisms (:func:`sc_casadi.buckling_path` on a :class:`~sc_casadi.model.mechanism.Mechanism`).

**Columns by symmetry (elliptic integrals).** An inextensible elastica under an axial end load
:math:`P` in its first buckled mode is made of :math:`N` equal stretches, each a clamped-free
column of length :math:`\ell = L/N` (Euler's elastica): with :math:`k = \sin(\alpha/2)`,
:math:`\alpha` the largest slope, :math:`\sqrt{P\ell^2/EI} = K(k)`, the end-to-end distance
:math:`L\,(2E(k)/K(k) - 1)` and the largest deflection :math:`k L / K(k)` (elliptic integrals
of the first and second kind, parameter :math:`m = k^2`). Clamped-clamped (one end slides
along the axis with its angle held): :math:`N = 4`, critical load :math:`4\pi^2 EI/L^2`, the
largest slope at the quarter points; pinned-pinned: :math:`N = 2`, :math:`\pi^2 EI/L^2`, the
largest slope at the ends.

The parallel-guiding stage under any force at its middle (past its sway buckling too) is
:func:`~sc_casadi.reference.studies.parallel_stage_elastica`, from a guess.

Examples
--------
>>> import math
>>> ref = column_elastica("clamped-clamped", 1.1 * 4 * math.pi ** 2)
>>> round(ref.deflection, 4), ref.end_distance < 1.0
(0.2543, True)
"""

import math
from dataclasses import dataclass

from ..errors import ScCasadiError
from ..model.spatial import SpatialBase, SpatialChain, SpatialFlexure, SpatialPoint
from ..model.spatial_constraints import SpatialClosure
from ..model.spatial_mechanism import SpatialMechanism
from .elastica import ElasticaError

__all__ = ["ColumnElastica", "column_elastica", "COLUMN_STRETCHES", "spatial_parallel_stage"]

# End conditions -> the number of equal Euler stretches of the first buckled mode.
COLUMN_STRETCHES = {"clamped-clamped": 4, "pinned-pinned": 2}


@dataclass(frozen=True)
class ColumnElastica:
    """The exact first post-buckled shape of a column (see the module docstring).

    Attributes
    ----------
    end_distance : float
        The distance between the column's ends along the load.
    deflection : float
        The largest deflection (at the middle), positive.
    slope : float
        The largest slope angle :math:`\\alpha` (rad): at the quarter points of a
        clamped-clamped column, at the ends of a pinned-pinned one.
    critical_load : float
        The critical load of the end conditions, :math:`N^2 \\pi^2 EI / (4 L^2)`.
    """

    end_distance: float
    deflection: float
    slope: float
    critical_load: float


def column_elastica(ends, load, length=1.0, EI=1.0):
    r"""The exact first post-buckled column under the axial ``load`` (above critical).

    Parameters
    ----------
    ends : {"clamped-clamped", "pinned-pinned"}
    load : float
        The compressive end load :math:`P`, above the critical load.
    length, EI : float

    Returns
    -------
    ColumnElastica

    Examples
    --------
    >>> import math
    >>> ref = column_elastica("pinned-pinned", 2 * math.pi ** 2)   # twice critical
    >>> round(math.degrees(ref.slope), 2)
    124.55
    """
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    if ends not in COLUMN_STRETCHES:
        raise ScCasadiError(f"ends must be one of {', '.join(COLUMN_STRETCHES)}, got {ends!r}")
    parts = COLUMN_STRETCHES[ends]
    critical = (parts * math.pi / 2) ** 2 * EI / length ** 2
    if not load > critical:
        raise ElasticaError(f"load {load!r} is not above the critical load {critical:.6g}: "
                            "the column is straight")
    root = math.sqrt(load * (length / parts) ** 2 / EI)
    m = brentq(lambda m: ellipk(m) - root, 0.0, 1.0 - 1e-16, xtol=1e-15, rtol=1e-15)
    k, kk = math.sqrt(m), float(ellipk(m))
    return ColumnElastica(length * (2 * float(ellipe(m)) / kk - 1), k * length / kk,
                          2 * math.asin(k), critical)


def spatial_parallel_stage(n=(1, 2, 6), length=1.0, gap=0.3, GJ=1.5, EIy=400.0, EIz=1.0,
                           kind="weld"):
    """The parallel-guiding stage in space: two spatial flexures (``n`` terms of twist,
    y- and z-bending) clamped ``gap`` apart along y, their tips joined by a closure of
    ``kind``; points ``stage_lower`` (the closure), ``stage_mid`` (the stage's middle) and
    ``upper_tip``. In its plane (bending about z) it is
    :func:`~sc_casadi.reference.studies.parallel_stage` with ``EI = EIz``."""
    pts = {"stage_lower": SpatialPoint("lower", (0.0, gap, 0.0)),
           "stage_mid": SpatialPoint("lower", (0.0, gap / 2, 0.0))}
    lower = SpatialChain([SpatialFlexure("lower", length, GJ, EIy, EIz, n=n)], points=pts)
    upper = SpatialChain([SpatialFlexure("upper", length, GJ, EIy, EIz, n=n)],
                         points={"upper_tip": SpatialPoint("upper")},
                         base=SpatialBase(y=gap))
    return SpatialMechanism({"lower_chain": lower, "upper_chain": upper},
                            constraints={"stage": SpatialClosure("stage_lower", "upper_tip",
                                                                 kind)})
