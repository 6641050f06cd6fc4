r"""Exact elastica of a tip-loaded planar cantilever, the reference for the smooth curvature model.

A planar, inextensible Euler-Bernoulli strip of length :math:`L` and bending stiffness
:math:`EI` is clamped at the origin with its base tangent along :math:`+x`. Its tip carries a
force :math:`(f_x, f_y)` of fixed direction in the base frame and a moment :math:`M`
(counter-clockwise positive). With arc length :math:`s \in [0, L]` from the base,

.. math::

    \varphi' = \kappa, \qquad
    EI\,\kappa' = f_x \sin\varphi - f_y \cos\varphi = P \sin(\varphi - \alpha), \qquad
    x' = \cos\varphi, \qquad y' = \sin\varphi,

    \varphi(0) = 0, \qquad \kappa(L) = M / EI, \qquad x(0) = y(0) = 0,

where :math:`f_x = P\cos\alpha`, :math:`f_y = P\sin\alpha`. Integrating from the tip to the base
with the tip angle :math:`\varphi(L)` as the unknown turns the boundary value problem into the
scalar shooting equation :math:`\varphi(0; \varphi(L)) = 0`.

The ODE is a CasADi ``cvodes`` integrator (built once per process and cached; absolute and
relative tolerance ``1e-12`` for every returned solution, looser along a continuation path)
in the nondimensional arc length measured from the tip,
:math:`\tau = 1 - s/L`, with the nondimensional loads :math:`f L^2/EI` and :math:`M L/EI`. The
shooting equation is solved by :func:`casadi.rootfinder` (Newton), by a load continuation from
rest, or by a bracketed safeguarded Newton search over the integrator where a bracket is needed.
Shapes come from integrators with an output grid (cached per grid).

Notes
-----
Branches: :func:`solve_elastica` returns the equilibrium reached by loading from rest unless a
tip angle guess selects another one; :func:`solve_elastica_for_tip_angle` returns the smallest
force magnitude that gives the prescribed tip angle, whatever branch that lies on (it need not
be the one reached from rest, nor stable).

Accuracy: single shooting from tip to base amplifies integration errors by about
:math:`e^{\sqrt{|f| L^2/EI}}`. Up to :math:`|f| L^2/EI \approx 100` tip positions and angles are
accurate to about :math:`10^{-10} L` (:math:`10^{-11}` in the paper's range, below 10); the
accuracy then degrades, and beyond a few hundred the shooting fails with
:class:`ElasticaError` (a solution is rejected when its base angle misses zero by more than
:math:`10^{-8}` rad).

Examples
--------
>>> import numpy as np
>>> from sc_casadi.reference.elastica import solve_elastica
>>> sol = solve_elastica(moment=np.pi / 2)          # a quarter circle
>>> round(sol.tip_angle, 9), round(sol.tip_x, 9), round(sol.tip_y, 9)
(1.570796327, 0.636619772, 0.636619772)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np
from numpy.polynomial import legendre as _npleg

from ..cache import memoized
from ..errors import ScCasadiError
from ..model.checks import check_finite, check_positive
from ..solve.result import Outcome

__all__ = [
    "ElasticaError",
    "ElasticaSolution",
    "solve_elastica",
    "solve_elastica_for_tip_angle",
]

# Integrator settings: Adams (the problem is smooth and not stiff) at tight tolerances.
_TOL = 1e-12  # cvodes absolute and relative tolerance of every returned solution
_COARSE_TOL = 1e-8  # along the continuation path
_INTEGRATOR_OPTIONS = {
    "linear_multistep_method": "adams",
    "max_num_steps": 20_000,
    "disable_internal_warnings": True,
}
_NEWTON_ABSTOL = 1e-12  # on the residual phi(0), radians
_NEWTON_MAX_ITER = 30
_NEWTON_ACCEPT = 1e-10  # |phi(0)| accepted from a Newton run
_NEWTON_ACCEPT_ILL = 1e-7  # ... when Newton reports success (large d phi(0) / d phi(L))
_ACCEPT_RESIDUAL = 1e-8  # a solution whose base angle |phi(0)| exceeds this is rejected
_CONTINUATION_FIRST_STEP = 0.25
_CONTINUATION_MAX_STEP = 2.0  # largest arclength step in the (tip angle, mu) plane
_CONTINUATION_MAX_CORRECTION = 0.2  # largest Newton correction of a continuation step
_CONTINUATION_TARGET_CORRECTION = 0.08  # sets the next continuation step
_CONTINUATION_MIN_STEP = 1e-6  # smallest arclength step before giving up
_CONTINUATION_NEWTON_MAX_ITER = 8
_CONTINUATION_MAX_STEPS = 2000
_UNIQUE_FORCE = math.pi**2 / 4  # |f| L^2/EI below which the equilibrium is unique
_GUESS_WINDOW = 0.5  # rad, Newton from a guess must land this close, else bracket search
_GUESS_SCAN_STEP = 0.05  # rad
_GUESS_SCAN_POINTS = 64  # each side of the guess
_FORCE_SCAN_STEP = 0.125  # step in sqrt(P L^2/EI) of the paper-mode scan
_FORCE_SCAN_CHUNK = 32
_DEFAULT_MAX_FORCE = 400.0  # in EI/L^2


class ElasticaError(ScCasadiError, ValueError):
    """The elastica could not be solved (no convergence, no bracket, or bad input).

    Examples
    --------
    >>> from sc_casadi.reference.elastica import ElasticaError, solve_elastica_for_tip_angle
    >>> import math
    >>> try:   # bending the tip to 90 deg with a force at 150 deg needs P = 3.42 EI/L^2
    ...     solve_elastica_for_tip_angle(math.pi / 2, math.radians(150), max_force=1.0)
    ... except ElasticaError as err:
    ...     print(isinstance(err, ValueError))
    True
    """


# ----------------------------------------------------------------------------------------------
# CasADi building blocks, built once per process and cached


def _ode() -> dict:
    r"""The elastica ODE from tip to base in :math:`\tau = 1 - s/L`, state
    ``[phi, kappa L, (x - x_tip)/L, (y - y_tip)/L]``, parameters ``[fx, fy] L^2/EI``."""
    state = ca.SX.sym("state", 4)
    load = ca.SX.sym("load", 2)
    phi, kap = state[0], state[1]
    rhs = ca.vertcat(
        -kap,
        -(load[0] * ca.sin(phi) - load[1] * ca.cos(phi)),
        -ca.cos(phi),
        -ca.sin(phi),
    )
    return {"x": state, "p": load, "ode": rhs}


@memoized("elastica.integrator", max_entries=64)
def _integrator(tout: tuple[float, ...], tol: float = _TOL) -> ca.Function:
    """A cvodes integrator from the tip (tau = 0) with outputs at ``tout`` (in [0, 1])."""
    name = "elastica_tip_to_base" if tout == (1.0,) else f"elastica_grid{len(tout)}"
    if tol != _TOL:
        name += "_coarse"
    opts = dict(_INTEGRATOR_OPTIONS, abstol=tol, reltol=tol)
    return ca.integrator(name, "cvodes", _ode(), 0.0, list(tout), opts)


class _Shooting(NamedTuple):
    base_state: ca.Function  # (phiL, p) -> state at the base, 4x1
    residual: ca.Function  # (phiL, p) -> phi(0)
    residual_jac: ca.Function  # (phiL, p, dp) -> phi(0), d phi(0)/d phiL, d phi(0)/dp . dp
    newton: ca.Function  # rootfinder on residual, (phiL guess, p) -> phiL
    arclength_newton: ca.Function  # rootfinder, ([phiL, mu], [p, S, z_pred, t]) -> [phiL, mu]


@memoized("elastica.shooting", max_entries=8)
def _shooting(tol: float = _TOL) -> _Shooting:
    """Shooting functions at integrator tolerance ``tol``; ``p = [fx, fy] L^2/EI, M L/EI``.

    The continuation follows the path with a coarse tolerance (the path only has to be
    followed, not computed exactly); every returned solution is converged at ``_TOL``.
    """
    abstol = _NEWTON_ABSTOL * tol / _TOL
    tip_angle = ca.MX.sym("tip_angle")
    p = ca.MX.sym("p", 3)
    dp = ca.MX.sym("dp", 3)
    integ = _integrator((1.0,), tol)
    xf = integ(x0=ca.vertcat(tip_angle, p[2], 0, 0), p=p[:2])["xf"]
    r = xf[0]
    base_state = ca.Function("elastica_base_state", [tip_angle, p], [xf])
    residual = ca.Function("elastica_residual", [tip_angle, p], [r])
    residual_jac = ca.Function(
        "elastica_residual_jac",
        [tip_angle, p, dp],
        [r, ca.jacobian(r, tip_angle), ca.jtimes(r, p, dp)],
    )
    newton = ca.rootfinder(
        "elastica_newton",
        "newton",
        residual,
        {
            "abstol": abstol,
            "abstolStep": 1e-14,
            "max_iter": _NEWTON_MAX_ITER,
            "line_search": True,
            "error_on_fail": False,
        },
    )
    # Pseudo-arclength corrector of the load continuation: z = [phiL, mu] with the load
    # factor lam = (mu / S)^2, on the residual curve r(phiL, lam * p) = 0 and on the line
    # through z_pred normal to t.
    z = ca.MX.sym("z", 2)
    par = ca.MX.sym("par", 8)  # [p (3), S, z_pred (2), t (2)]
    curve = ca.vertcat(
        residual(z[0], (z[1] / par[3]) ** 2 * par[0:3]),
        ca.dot(par[6:8], z - par[4:6]),
    )
    arclength_newton = ca.rootfinder(
        "elastica_arclength_newton",
        "newton",
        ca.Function("elastica_arclength_residual", [z, par], [curve]),
        {
            "abstol": abstol,
            "abstolStep": 1e-14,
            "max_iter": _CONTINUATION_NEWTON_MAX_ITER,
            "line_search": True,
            "error_on_fail": False,
        },
    )
    return _Shooting(base_state, residual, residual_jac, newton, arclength_newton)


@memoized("elastica.residual_map", max_entries=8)
def _mapped_residual(n: int) -> ca.Function:
    """The residual evaluated on ``n`` (tip angle, load) columns in one call."""
    return _shooting().residual.map(n)


def _eval_many(tip_angles, loads) -> np.ndarray:
    """Residuals for tip angles (scalar or length-n) and loads (3 x n), chunked through map."""
    loads = np.asarray(loads, dtype=float)
    n = loads.shape[1]
    tip = np.broadcast_to(np.asarray(tip_angles, dtype=float), (n,))
    out = np.empty(n)
    for start in range(0, n, _FORCE_SCAN_CHUNK):
        stop = min(n, start + _FORCE_SCAN_CHUNK)
        chunk = _mapped_residual(stop - start)
        out[start:stop] = np.asarray(chunk(tip[start:stop][None, :], loads[:, start:stop])).ravel()
    return out


# ----------------------------------------------------------------------------------------------
# Scalar solvers


def _converged(sh: _Shooting, rootfinder: ca.Function, residual: float, tol: float) -> bool:
    """Whether a rootfinder run converged: a small residual, or (when ``dr/dphiL`` is so large
    that rounding of the tip angle alone leaves a residual above that) reported success with
    a residual that is still small."""
    if abs(residual) <= _NEWTON_ACCEPT * tol / _TOL:
        return True
    return bool(rootfinder.stats().get("success", False)) and abs(residual) <= _NEWTON_ACCEPT_ILL


def _newton(guess: float, p: np.ndarray, tol: float = _TOL) -> float | None:
    """casadi.rootfinder Newton on the shooting residual; None when it fails."""
    sh = _shooting(tol)
    try:
        root = float(sh.newton(guess, p))
        if not math.isfinite(root):
            return None
        if not _converged(sh, sh.newton, float(sh.residual(root, p)), tol):
            return None
    except RuntimeError:  # cvodes gave up on a wild iterate
        return None
    return root


def _arclength_newton(guess: np.ndarray, par: np.ndarray, tol: float) -> np.ndarray | None:
    """casadi.rootfinder Newton of the pseudo-arclength corrector; None when it fails."""
    sh = _shooting(tol)
    try:
        z = np.asarray(sh.arclength_newton(guess, par)).ravel()
        if not np.all(np.isfinite(z)):
            return None
        res = float(sh.residual(z[0], (z[1] / par[3]) ** 2 * par[0:3]))
        if not _converged(sh, sh.arclength_newton, res, tol):
            return None
    except RuntimeError:
        return None
    return z


def _safeguarded_newton(fun, a: float, b: float, fa: float, fb: float, xtol: float) -> float:
    """Root of ``fun`` (returning value and derivative) in the bracket [a, b], fa*fb <= 0.

    Newton steps that stay inside the shrinking bracket, bisection otherwise.
    """
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    lo, hi = (a, b) if fa < 0.0 else (b, a)  # fun(lo) < 0 < fun(hi)
    x = 0.5 * (a + b)
    for _ in range(200):
        fx, dfx = fun(x)
        if fx == 0.0 or abs(fx) <= 1e-14:
            return x
        if fx < 0.0:
            lo = x
        else:
            hi = x
        width = abs(hi - lo)
        newton_ok = dfx != 0.0 and math.isfinite(dfx)
        x_new = x - fx / dfx if newton_ok else None
        if x_new is None or not (min(lo, hi) < x_new < max(lo, hi)):
            x_new = 0.5 * (lo + hi)
        if width <= xtol or abs(x_new - x) <= 0.1 * xtol:
            return x_new
        x = x_new
    return x


def _solve_near(guess: float, p: np.ndarray) -> float:
    """The tip angle near ``guess`` at full load: Newton, else the nearest bracketed root."""
    root = _newton(guess, p)
    if root is not None and abs(root - guess) <= _GUESS_WINDOW:
        return root
    offsets = _GUESS_SCAN_STEP * np.arange(-_GUESS_SCAN_POINTS, _GUESS_SCAN_POINTS + 1)
    grid = guess + offsets
    try:
        values = _eval_many(grid, np.repeat(p[:, None], grid.size, axis=1))
    except RuntimeError as err:
        raise ElasticaError(f"integration failed while bracketing near {guess!r}: {err}") from err
    brackets = [
        i for i in range(grid.size - 1) if values[i] == 0.0 or values[i] * values[i + 1] < 0.0
    ]
    if not brackets:
        if root is not None:
            return root
        raise ElasticaError(
            f"no tip angle solves the elastica within +-{offsets[-1]:.2f} rad of the guess "
            f"{guess!r} (Newton from the guess did not converge either)"
        )
    i = min(brackets, key=lambda j: abs(0.5 * (grid[j] + grid[j + 1]) - guess))
    sh = _shooting()

    def fun(t):
        r, dr, _ = sh.residual_jac(t, p, np.zeros(3))
        return float(r), float(dr)

    return _safeguarded_newton(fun, grid[i], grid[i + 1], values[i], values[i + 1], 1e-14)


def _continuation(p_full: np.ndarray, steps: int) -> float:
    """Tip angle of the branch reached by loading from rest (load factor 0 -> 1).

    Pseudo-arclength continuation of the curve ``r(phiL, lam) = phi(0) = 0`` from ``(0, 0)``
    in the plane of the tip angle and ``mu = S sqrt(lam)`` (``S = sqrt(|f| L^2/EI) +
    |M| L/EI``, which spreads the response of the elastica evenly): tangent predictor,
    casadi.rootfinder Newton corrector on the curve and the line through the prediction
    normal to the tangent, step size from the size of the correction. A step is halved when
    the prediction is visibly far from the curve, when Newton fails or corrects by more than
    ``_CONTINUATION_MAX_CORRECTION``, or when ``dr/dphiL`` turns non-positive: it is 1 at rest
    and stays positive along the stable path until a limit point, so this keeps the path off
    unstable branches. The load factor increment is at most ``1/steps``; the last step lands
    on ``lam = 1`` with the scalar Newton.
    """
    if p_full[1] == 0.0 and p_full[2] == 0.0:
        return 0.0  # axial load only: the straight state, for tension and compression alike
    root_force = math.sqrt(math.hypot(p_full[0], p_full[1]))
    scale = root_force + abs(p_full[2])
    # errors grow like exp(sqrt(|f| L^2/EI)) from tip to base: tighten the path tolerance
    tol = min(_COARSE_TOL, max(_TOL, 10.0 ** math.floor(-4.0 - root_force / math.log(10.0))))
    sh = _shooting(tol)

    def gradient(z):
        lam = (z[1] / scale) ** 2
        _, r_phi, r_lam = sh.residual_jac(z[0], lam * p_full, p_full)
        return np.array([float(r_phi), float(r_lam) * 2.0 * z[1] / scale**2])

    def stalled(z):
        return ElasticaError(
            f"load continuation from rest cannot get past load factor {(z[1] / scale) ** 2:.6g} "
            f"(tip angle {z[0]:.6g} rad): the loading path has a limit point there (the "
            "cantilever would snap to another equilibrium) or the load is too large; pass "
            "tip_angle_guess to solve at full load"
        )

    z = np.zeros(2)
    grad = gradient(z)  # [1, 0] at rest
    t = np.array([0.0, 1.0])
    ds = _CONTINUATION_FIRST_STEP
    accepted = 0
    while True:
        if t[1] <= 0.0:
            raise stalled(z)
        # cap the load factor increment at 1/steps
        mu_cap = scale * math.sqrt(min(1.0, (z[1] / scale) ** 2 + 1.0 / steps))
        ds = min(ds, _CONTINUATION_MAX_STEP, (mu_cap - z[1]) / t[1] + 1e-15)
        gnorm = float(np.linalg.norm(grad))
        while True:
            if ds < _CONTINUATION_MIN_STEP:
                raise stalled(z)
            last = z[1] + ds * t[1] >= scale
            pred = z + ((scale - z[1]) / t[1] if last else ds) * t
            new = None
            lam_pred = (pred[1] / scale) ** 2
            far = abs(float(sh.residual(pred[0], lam_pred * p_full))) > 2.0 * (
                _CONTINUATION_MAX_CORRECTION * gnorm
            )
            if not far and last:  # land on the full load
                root = _newton(float(pred[0]), p_full, tol)
                if root is not None:
                    new = np.array([root, scale])
            elif not far:
                new = _arclength_newton(pred, np.concatenate([p_full, [scale], pred, t]), tol)
                if new is not None and new[1] >= scale:  # overshot: land on the full load
                    last = True
                    guess = z[0] + (new[0] - z[0]) * (scale - z[1]) / (new[1] - z[1])
                    root = _newton(float(guess), p_full, tol)
                    new = None if root is None else np.array([root, scale])
            if new is not None:
                correction = float(np.linalg.norm(new - pred))
                if correction <= _CONTINUATION_MAX_CORRECTION and new[1] > z[1]:
                    grad_new = gradient(new)
                    if grad_new[0] > 0.0:
                        break
            ds *= 0.5
        if last:  # polish at the tight tolerance
            root = _newton(float(new[0]), p_full)
            if root is None or abs(root - new[0]) > 1e-3:
                raise ElasticaError(
                    f"Newton at full load did not converge at the tight tolerance from the tip "
                    f"angle {new[0]:.6g} rad reached by continuation (the load is too large "
                    "for accurate shooting)"
                )
            return root
        accepted += 1
        if accepted > _CONTINUATION_MAX_STEPS:
            raise stalled(z)
        factor = 0.9 * math.sqrt(_CONTINUATION_TARGET_CORRECTION / max(correction, 1e-12))
        ds *= min(2.0, max(0.5, factor))
        t_new = np.array([-grad_new[1], grad_new[0]]) / np.linalg.norm(grad_new)
        t = t_new if t_new @ t >= 0.0 else -t_new
        z, grad = new, grad_new


# ----------------------------------------------------------------------------------------------
# Public API


@dataclass(frozen=True)
class ElasticaSolution(Outcome):
    r"""An equilibrium of the tip-loaded elastica cantilever.

    The shape solves :math:`\varphi' = \kappa`,
    :math:`EI\kappa' = f_x\sin\varphi - f_y\cos\varphi`, :math:`x' = \cos\varphi`,
    :math:`y' = \sin\varphi` with :math:`\varphi(0) = 0`, :math:`\kappa(L) = M/EI`.

    Attributes
    ----------
    length, EI : float
        Length :math:`L` and bending stiffness :math:`EI` (any consistent units).
    force : tuple of float
        Tip force ``(fx, fy)`` in the base frame.
    moment : float
        Tip moment, counter-clockwise positive.
    tip_x, tip_y : float
        Tip position in the base frame.
    tip_angle : float
        Tip tangent angle :math:`\varphi(L)`, radians.
    base_curvature : float
        :math:`\kappa(0)`, so the base bending moment is ``EI * base_curvature``.
    converged, status, message
        The result contract (:mod:`sc_casadi.solve.result`): always True, ``"ok"`` and
        empty, because a shooting residual above ``1e-8`` rad raises :class:`ElasticaError`
        instead of returning a solution (the branch's stability is not checked).

    Examples
    --------
    >>> from sc_casadi.reference.elastica import solve_elastica
    >>> sol = solve_elastica(force=(0.0, 1e-6))       # linear beam: y = P L^3 / (3 EI)
    >>> round(sol.tip_y * 3e6, 6), round(sol.base_curvature * 1e6, 6)
    (1.0, 1.0)
    """

    length: float
    EI: float
    force: tuple[float, float]
    moment: float
    tip_x: float
    tip_y: float
    tip_angle: float
    base_curvature: float

    @property
    def converged(self) -> bool:
        """Every solution returned met the shooting residual (failures raise)."""
        return True

    @property
    def message(self) -> str:
        return ""

    @property
    def force_magnitude(self) -> float:
        """Magnitude :math:`P = \\sqrt{f_x^2 + f_y^2}` of the tip force.

        Examples
        --------
        >>> import numpy as np
        >>> from sc_casadi.reference.elastica import solve_elastica_for_tip_angle
        >>> sol = solve_elastica_for_tip_angle(np.pi / 2, np.pi)   # force along -x
        >>> round(sol.force_magnitude, 6)        # Euler elastica: K(sin(pi/4))^2
        3.437593
        """
        return math.hypot(self.force[0], self.force[1])

    def _nondim_load(self) -> np.ndarray:
        L, EI = self.length, self.EI
        return np.array(
            [self.force[0] * L**2 / EI, self.force[1] * L**2 / EI, self.moment * L / EI]
        )

    def _states_at(self, tau: np.ndarray) -> np.ndarray:
        """Nondimensional states (4 x m) at increasing tau = 1 - s/L (tau[-1] may be < 1)."""
        p = self._nondim_load()
        integ = _integrator(tuple(float(t) for t in tau))
        out = integ(x0=[self.tip_angle, p[2], 0.0, 0.0], p=p[:2])["xf"]
        return np.asarray(out).reshape(4, -1)

    def sample(self, num: int = 201) -> dict[str, np.ndarray]:
        """The shape at ``num`` equally spaced arc lengths from base to tip.

        Integrates the elastica ODE from the tip (known state) to the base on an output grid.

        Parameters
        ----------
        num : int
            Number of samples, at least 2.

        Returns
        -------
        dict
            ``'s'``, ``'x'``, ``'y'``, ``'phi'`` (radians), ``'kappa'``, arrays of length
            ``num`` ordered from base (``s = 0``) to tip (``s = L``). ``x`` and ``y`` are in the
            base frame (the base sits at the origin).

        Examples
        --------
        >>> import numpy as np
        >>> from sc_casadi.reference.elastica import solve_elastica
        >>> shape = solve_elastica(moment=np.pi).sample(5)      # a half circle
        >>> shape['phi'].round(6)
        array([0.      , 0.785398, 1.570796, 2.356194, 3.141593])
        >>> round(float(shape['y'][-1]), 6)
        0.63662
        """
        if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or num < 2:
            raise ValueError(f"num must be a whole number >= 2, got {num!r}")
        tau = np.linspace(0.0, 1.0, int(num))
        st = self._states_at(tau)[:, ::-1]  # base to tip
        L = self.length
        return {
            "s": L * (1.0 - tau[::-1]),
            "x": L * (st[2] - st[2, 0]),
            "y": L * (st[3] - st[3, 0]),
            "phi": st[0].copy(),
            "kappa": st[1] / L,
        }

    def legendre_coefficients(self, n: int, *, nodes: int | None = None) -> np.ndarray:
        r"""Projection of the curvature on the shifted Legendre polynomials.

        .. math::

            q_k = (2k + 1) \int_0^L \kappa(s)\, P_k(2s/L - 1)\, ds, \qquad k = 0, \dots, n-1,

        so that :math:`\kappa(s) \approx \frac1L \sum_k q_k P_k(2s/L - 1)` (the smooth curvature
        model's coordinates) and :math:`q_0 = \varphi(L)`. Computed by Gauss-Legendre quadrature
        of the curvature, sampled by the integrator on the Gauss nodes.

        Parameters
        ----------
        n : int
            Number of coefficients.
        nodes : int, optional
            Number of Gauss nodes; the default grows with ``n`` and with the load so the
            quadrature error stays near machine precision.

        Returns
        -------
        numpy.ndarray
            ``q``, shape ``(n,)``, dimensionless.

        Examples
        --------
        >>> import numpy as np
        >>> from sc_casadi.reference.elastica import solve_elastica
        >>> q = solve_elastica(moment=1.0).legendre_coefficients(3)   # an arc: q = (1, 0, 0)
        >>> bool(np.abs(q - [1.0, 0.0, 0.0]).max() < 1e-12)
        True
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be a whole number >= 1, got {n!r}")
        n = int(n)
        if nodes is None:
            p = self._nondim_load()
            scale = math.sqrt(math.hypot(p[0], p[1])) + abs(p[2]) + abs(self.tip_angle)
            nodes = 16 * math.ceil((n + 32 + 2 * scale) / 16)
        elif isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or nodes < 1:
            raise ValueError(f"nodes must be a whole number >= 1, got {nodes!r}")
        xi, w = _npleg.leggauss(int(nodes))  # on [-1, 1], ascending
        # tau = 1 - s/L = (1 - xi)/2 increases as xi decreases
        tau = (1.0 - xi[::-1]) / 2.0
        kappa_L = self._states_at(tau)[1][::-1]  # kappa * L at ascending xi
        vander = _npleg.legvander(xi, n - 1)  # P_k(xi), nodes x n
        # integral_0^L kappa P_k ds = (1/2) sum_j w_j (kappa L)(xi_j) P_k(xi_j)
        return (2.0 * np.arange(n) + 1.0) * 0.5 * (vander.T @ (w * kappa_L))


def _checked_inputs(force, moment, length, EI):
    length = check_positive(length, "length", ElasticaError)
    EI = check_positive(EI, "EI", ElasticaError)
    try:
        fx, fy = force
    except (TypeError, ValueError) as err:
        raise ElasticaError(f"force must be a pair (fx, fy), got {force!r}") from err
    fx = check_finite(fx, "force[0]", ElasticaError)
    fy = check_finite(fy, "force[1]", ElasticaError)
    moment = check_finite(moment, "moment", ElasticaError)
    return (fx, fy), moment, length, EI


def _make_solution(tip_angle, p, force, moment, length, EI) -> ElasticaSolution:
    state = np.asarray(_shooting().base_state(tip_angle, p)).ravel()
    if not abs(state[0]) <= _ACCEPT_RESIDUAL:
        raise ElasticaError(
            f"the shooting residual phi(0) = {state[0]:.3g} rad did not converge to zero"
        )
    return ElasticaSolution(
        length=length,
        EI=EI,
        force=(float(force[0]), float(force[1])),
        moment=float(moment),
        tip_x=float(-state[2] * length),
        tip_y=float(-state[3] * length),
        tip_angle=float(tip_angle),
        base_curvature=float(state[1] / length),
    )


def solve_elastica(
    force: tuple[float, float] = (0.0, 0.0),
    moment: float = 0.0,
    *,
    length: float = 1.0,
    EI: float = 1.0,
    tip_angle_guess: float | None = None,
    steps: int | None = None,
) -> ElasticaSolution:
    r"""Equilibrium of a cantilever with a tip force of fixed direction and a tip moment.

    Solves :math:`\varphi' = \kappa`, :math:`EI\kappa' = f_x\sin\varphi - f_y\cos\varphi`,
    :math:`x' = \cos\varphi`, :math:`y' = \sin\varphi` with :math:`\varphi(0) = 0` (clamped
    along :math:`+x`) and :math:`\kappa(L) = M/EI`, by shooting on the tip angle from tip to
    base.

    Parameters
    ----------
    force : pair of float
        Tip force ``(fx, fy)`` in the base frame.
    moment : float
        Tip moment, counter-clockwise positive.
    length, EI : float
        Length and bending stiffness, both > 0 (any consistent units).
    tip_angle_guess : float, optional
        Without it, the branch reached by loading from rest is returned. Below the buckling
        load, ``|f| < pi^2/4 EI/L^2``, the equilibrium is unique and Newton from the
        linear-theory tip angle finds it; otherwise, or if that fails, the load factor grows
        from zero by pseudo-arclength continuation (tangent predictor,
        :func:`casadi.rootfinder` Newton corrector, step halving when a step fails, jumps, or
        lands on an unstable branch), and a limit point on the way (a snap) is an
        :class:`ElasticaError`. A purely axial force (``fy = 0``, ``M = 0``) keeps the straight
        shape, also beyond buckling. With a guess, the root near this tip angle (radians) at
        full load is returned: Newton from the guess, and if that fails or lands more than
        0.5 rad away, the bracketed root nearest the guess (scanned within +-3.2 rad). Use it
        to select another branch, e.g. the post-buckled shape of an axially compressed
        cantilever; the branch found is not checked for stability.
    steps : int, optional
        Minimum number of load increments of the continuation: each increases the load factor
        by at most ``1/steps`` (default 1: the increments adapt freely).

    Returns
    -------
    ElasticaSolution

    Raises
    ------
    ElasticaError
        If the inputs are invalid or the shooting equation cannot be solved (for example a
        limit point on the loading path from rest).

    Examples
    --------
    >>> import math
    >>> from sc_casadi.reference.elastica import solve_elastica
    >>> sol = solve_elastica(force=(0.0, -1.0))          # PL^2/EI = 1, downwards
    >>> round(sol.tip_x, 6), round(sol.tip_y, 6), round(math.degrees(sol.tip_angle), 4)
    (0.943567, -0.301721, -26.4335)
    >>> solve_elastica(force=(-3.0, 0.0)).tip_angle      # axial: straight from rest
    0.0
    >>> buckled = solve_elastica(force=(-3.0, 0.0), tip_angle_guess=1.0)   # post-buckled
    >>> round(buckled.tip_angle, 6)
    1.224524
    """
    force, moment, length, EI = _checked_inputs(force, moment, length, EI)
    p = np.array([force[0] * length**2 / EI, force[1] * length**2 / EI, moment * length / EI])
    if tip_angle_guess is not None:
        guess = check_finite(tip_angle_guess, "tip_angle_guess", ElasticaError)
        tip = _solve_near(guess, p)
    else:
        if steps is None:
            steps = 1
        elif isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
            raise ElasticaError(f"steps must be a whole number >= 1, got {steps!r}")
        tip = None
        if math.hypot(p[0], p[1]) < _UNIQUE_FORCE:
            # below the buckling load the energy is strictly convex: one equilibrium only
            tip = _newton(p[2] + 0.5 * p[1], p)
        if tip is None:
            tip = _continuation(p, int(steps))
    return _make_solution(tip, p, force, moment, length, EI)


def solve_elastica_for_tip_angle(
    tip_angle: float,
    force_direction: float,
    moment: float = 0.0,
    *,
    length: float = 1.0,
    EI: float = 1.0,
    max_force: float | None = None,
) -> ElasticaSolution:
    r"""The smallest tip force of a given direction that, with a tip moment, gives a tip angle.

    The paper's reference mode: the tip angle :math:`\varphi(L)`, the force direction
    :math:`\alpha` (angle of the force vector in the base frame) and the tip moment :math:`M` are
    given; the magnitude :math:`P \ge 0` is found such that integrating
    :math:`\varphi' = \kappa`, :math:`EI\kappa' = P\sin(\varphi - \alpha)` from the tip
    (:math:`\varphi(L)` given, :math:`\kappa(L) = M/EI`) to the base gives :math:`\varphi(0) = 0`.
    The residual is scanned upwards on a grid uniform in :math:`\sqrt{P L^2/EI}` (step 1/8) to
    bracket its first sign change, then refined by a safeguarded Newton search, so the smallest
    such :math:`P` is returned (two roots closer than one grid step may be missed).

    Parameters
    ----------
    tip_angle : float
        Tip angle, radians.
    force_direction : float
        Direction of the force in the base frame, radians (``fx = P cos``, ``fy = P sin``).
    moment : float
        Tip moment, counter-clockwise positive.
    length, EI : float
        Length and bending stiffness, both > 0.
    max_force : float, optional
        Largest magnitude searched, default ``400 EI/L^2`` (beyond a few hundred the
        shooting loses accuracy, see the module notes).

    Returns
    -------
    ElasticaSolution
        With ``force = P (cos(direction), sin(direction))``; ``force_magnitude`` is ``P``.

    Raises
    ------
    ElasticaError
        If no ``P`` in ``[0, max_force]`` gives the tip angle, or on invalid input.

    Examples
    --------
    >>> import numpy as np
    >>> from sc_casadi.reference.elastica import solve_elastica_for_tip_angle
    >>> sol = solve_elastica_for_tip_angle(np.pi / 2, np.radians(90 + 60))   # paper, case B
    >>> round(sol.force_magnitude, 6), round(sol.tip_x, 6), round(sol.tip_y, 6)
    (3.420578, 0.434009, 0.781387)
    """
    tip_angle = check_finite(tip_angle, "tip_angle", ElasticaError)
    direction = check_finite(force_direction, "force_direction", ElasticaError)
    _, moment, length, EI = _checked_inputs((0.0, 0.0), moment, length, EI)
    scale = EI / length**2
    if max_force is None:
        p_max = _DEFAULT_MAX_FORCE
    else:
        p_max = check_positive(max_force, "max_force", ElasticaError) / scale
    c, s = math.cos(direction), math.sin(direction)
    m = moment * length / EI
    direction_vec = np.array([c, s, 0.0])

    def loads(P):
        P = np.atleast_1d(P)
        return np.vstack([P * c, P * s, np.full(P.shape, m)])

    sh = _shooting()
    try:
        g0 = float(sh.residual(tip_angle, loads(0.0)))
    except RuntimeError as err:
        raise ElasticaError(f"integration failed at zero force: {err}") from err
    if abs(g0) <= 1e-11:
        P = 0.0
    else:
        sigma_max = math.sqrt(p_max)
        nsteps = max(1, math.ceil(sigma_max / _FORCE_SCAN_STEP))
        sig = np.minimum(_FORCE_SCAN_STEP * np.arange(1, nsteps + 1), sigma_max)
        P_prev, g_prev = 0.0, g0
        bracket = None
        for start in range(0, sig.size, _FORCE_SCAN_CHUNK):
            Ps = sig[start : start + _FORCE_SCAN_CHUNK] ** 2
            try:
                gs = _eval_many(tip_angle, loads(Ps))
            except RuntimeError as err:
                raise ElasticaError(
                    f"integration failed while scanning P up to {Ps[-1] * scale:.6g}: {err}"
                ) from err
            for P_i, g_i in zip(Ps, gs, strict=True):
                if g_i == 0.0 or g_i * g_prev < 0.0:
                    bracket = (P_prev, P_i, g_prev, g_i)
                    break
                P_prev, g_prev = P_i, g_i
            if bracket is not None:
                break
        if bracket is None:
            raise ElasticaError(
                f"no force magnitude in [0, {p_max * scale:.6g}] with direction "
                f"{direction!r} rad and moment {moment!r} gives the tip angle {tip_angle!r} rad"
            )

        def fun(P):
            r, _, dr_dP = sh.residual_jac(tip_angle, loads(P), direction_vec)
            return float(r), float(dr_dP)

        a, b, ga, gb = bracket
        P = _safeguarded_newton(fun, a, b, ga, gb, 1e-13 * max(1.0, b))
    p = loads(P).ravel()
    return _make_solution(tip_angle, p, (P * c * scale, P * s * scale), moment, length, EI)
