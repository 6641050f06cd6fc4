"""``stiffness_curve`` on mechanisms with closures: the reduced Hessian of the Lagrangian on
the motions the closures allow (the constrained stiffness), against the closed-form critical
loads of columns (clamped-clamped 4 pi^2 EI/L^2, pinned-pinned pi^2 EI/L^2), and against the
stiffness buckling_path reports along the (straight) loaded path."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sc_casadi import Chain, Closure, Flexure, Force, Mechanism, Pin, Point, buckling_path
from sc_casadi.analysis.buckling import buckling_loads, stiffness_curve
from sc_casadi.errors import ModelError
from sc_casadi.model.constraints import Circle, Contact

CLAMPED = 4 * math.pi ** 2     # P L^2 / EI, clamped-clamped
PINNED = math.pi ** 2          # pinned-pinned
PUSH = [Force("tip", (-1.0, 0.0))]


def column(kind, n, pinned_base=False, mid=False, axis=(1.0, 0.0)):
    """A unit flexure (L = EI = 1; behind a free pin where ``pinned_base``) whose tip is held
    by a closure of ``kind`` to the ground point ``axis``: ``"guide"`` (slides along
    the axis, angle held: clamped-clamped), ``"slider"`` (a roller: pinned at the tip).
    ``mid``: a point at mid-span, which splits the strip (two stretches of n terms)."""
    pts = {"tip": Point("beam")}
    if mid:
        pts["mid"] = Point("beam", s=0.5)
    elements = ([Pin("base_pin")] if pinned_base else []) + [Flexure("beam", 1.0, 1.0, n=n)]
    return Mechanism({"column": Chain(elements, points=pts)},
                     points={"axis": Point("base", axis)},
                     constraints={"end": Closure("tip", "axis", kind=kind)})


def zero_of_stiffness(mech, exact):
    """The load factor where the constrained stiffness's determinant vanishes near ``exact``
    (brentq on ``stiffness_curve``'s determinant, bracketed +-30 %: no other root there), with
    the smallest eigenvalue checked to change sign there."""
    def det(lam):
        return stiffness_curve(mech, PUSH, [lam])[2][0]
    root = brentq(det, 0.7 * exact, 1.3 * exact, xtol=1e-14 * exact, rtol=1e-15)
    _, mins, _ = stiffness_curve(mech, PUSH, [root * (1 - 1e-7), root * (1 + 1e-7)])
    assert mins[0] > 0 > mins[1]
    return root


def test_constrained_stiffness_of_a_clamped_clamped_column_vanishes_at_four_pi_squared():
    """The zero converges to 4 pi^2 from above (Rayleigh-Ritz: a constrained series is an
    upper bound) by more than 100 per two terms; split at mid-span, n = 8 per stretch meets
    it to 1e-9."""
    errs = [zero_of_stiffness(column("guide", n), CLAMPED) / CLAMPED - 1 for n in (4, 6, 8)]
    assert all(e > 0 for e in errs)
    assert all(a > 100 * b for a, b in zip(errs, errs[1:])) and errs[-1] < 2e-6
    split = zero_of_stiffness(column("guide", 8, mid=True), CLAMPED)
    assert abs(split / CLAMPED - 1) < 1e-9


def test_constrained_stiffness_of_a_pinned_pinned_column_vanishes_at_pi_squared():
    """A free pin at the base and a roller at the tip: the zero converges to pi^2 from above,
    n = 8 meets it to 1e-10."""
    errs = [zero_of_stiffness(column("slider", n, pinned_base=True), PINNED) / PINNED - 1
            for n in (4, 6, 8)]
    assert all(e > 0 for e in errs)
    assert all(a > 100 * b for a, b in zip(errs, errs[1:])) and errs[-1] < 1e-10


def test_constrained_stiffness_is_the_one_buckling_path_reports_along_the_straight_column():
    """Rest carries the axial load, so it is the loaded path: the smallest eigenvalue of the
    reduced Hessian equals buckling_path's at every factor of its grid (the straight branch
    followed by Newton on the KKT system), past the bifurcation too."""
    mech = column("guide", 6)
    path = buckling_path(mech, PUSH, max_factor=1.5 * CLAMPED, num=7, perturbation=0)
    _, mins, _ = stiffness_curve(mech, PUSH, path.load_factors)
    np.testing.assert_allclose(mins, path.min_eigenvalues, rtol=1e-9,
                               atol=1e-12 * abs(path.min_eigenvalues[0]))
    assert mins[0] > 0 > mins[-1]


def test_constrained_determinant_is_the_product_over_the_constrained_roots():
    """det K(lam) / det K_el = prod (1 - lam / lam_i) over every root of the constrained
    pencil (buckling_loads'): 1 at rest, zero at each critical load."""
    mech = column("guide", 4)
    res = buckling_loads(mech, PUSH, count=50)
    roots = np.r_[res.load_factors, res.negative_load_factors]
    lam = np.linspace(-20.0, 1.2 * res.load_factors[1], 9)
    _, _, dets = stiffness_curve(mech, PUSH, lam)
    np.testing.assert_allclose(dets, [np.prod(1 - x / roots) for x in lam], rtol=1e-8,
                               atol=1e-12)
    assert dets[0] > 1.0 and stiffness_curve(mech, PUSH, [0.0])[2][0] == 1.0


def test_stiffness_curve_refuses_a_contact_naming_it():
    beam = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam")})
    mech = Mechanism({"c": beam},
                     constraints={"stop": Contact("tip", Circle((1.0, 0.5), 0.2))})
    with pytest.raises(ModelError, match=r"closures .*contacts \(stop\)"):
        stiffness_curve(mech, PUSH, [0.0, 1.0])


def test_stiffness_curve_refuses_closures_rest_does_not_meet():
    """The tip's guide runs along y = 0.1 while the unloaded tip is on y = 0: stressed at
    assembly."""
    with pytest.raises(ModelError, match="violates its closures by 0.1 .*stressed at assembly"):
        stiffness_curve(column("guide", 4, axis=(1.0, 0.1)), PUSH, [0.0])
