r"""Static equilibrium: the minimum of total potential energy, verified.

Equilibrium is a stationary point of the total potential (see :mod:`sc_casadi.model.loads`)

.. math::

    \nabla_q V(q; \lambda) = \nabla U(q) - J(q)^T f\,\lambda - \ldots = 0 ,

and a *stable* one is a local minimum, :math:`\nabla^2_q V \succ 0`. The problem is built
once per structure (:func:`~sc_casadi.solve.formulation.problem_for`), the answer is the
branch reached by loading the mechanism from rest (:class:`~sc_casadi.solve.path.LoadPath`),
and every answer is verified (:func:`~sc_casadi.solve.verify.verdict`): IPOPT's status, the
gradient per coordinate relative to its own stiffness, and the eigenvalues of the Hessian
(``stable``). With ``initial`` the solver starts from that guess at full load, which selects
another stable branch.

Examples
--------
>>> from sc_casadi import Chain, Flexure, Point, Force, solve_equilibrium
>>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=3)],
...               points={"tip": Point("beam", (0.0, 0.0))})
>>> res = solve_equilibrium(chain, [Force("tip", (0.0, 1e-3))])
>>> res.converged, res.stable, round(res.points["tip"].y / (1e-3 / 3), 4)
(True, True, 1.0)
"""

from collections.abc import Callable, Iterable, Mapping, Sequence

from ..errors import ModelError
from ..model.assembly import Assembly
from ..model.protocols import Load
from ..solve.path import LoadPath
from ..solve.result import EquilibriumResult, SolverReport, SweepResult

__all__ = ["solve_equilibrium", "sweep_equilibrium", "EquilibriumResult", "SolverReport",
           "SweepResult"]


def solve_equilibrium(chain: Assembly, loads: Sequence[Load] = (), *,
                      initial: Mapping[str, Sequence[float]] | None = None,
                      load_steps: int | None = None, load_factor: float = 1.0,
                      options: Mapping[str, object] | None = None,
                      formulation: str = "auto", method: str = "auto") -> EquilibriumResult:
    """Find the stable equilibrium of ``chain`` under ``loads``.

    Parameters
    ----------
    chain : Chain
    loads : sequence of Force, Moment, Tendon
    initial : mapping of str to sequence, optional
        Start guess per joint name (missing joints start at rest). With ``initial`` and no
        ``load_steps`` the solver starts there at full load.
    load_steps : int, optional
        Fixed number of equal load increments (instead of the adaptive default).
    load_factor : float, default 1
        Multiplies every load value.
    options : dict, optional
        IPOPT options (without the ``ipopt.`` prefix), e.g. ``{"max_iter": 50}``;
        ``max_iter`` also bounds the iterations of each Newton try.
    formulation : {"auto", "nested", "sparse"}
        ``"nested"``: frame poses as functions of ``q`` (dense Hessian, best for short
        chains); ``"sparse"``: poses as variables with joint constraints (banded KKT,
        linear cost in chain length, see :mod:`sc_casadi.solve.sparse`). ``"auto"`` picks sparse
        for chains of more than 24 elements, or more than 64 coordinates in several joints.
    method : {"auto", "ipopt"}
        ``"auto"``: each load step is tried first by a compiled, damped Newton method on the
        exact gradient and Hessian (:mod:`sc_casadi.solve.newton`; the KKT system for
        closures), with IPOPT as the fallback; ``"ipopt"``: IPOPT alone. The answer is the
        same branch and passes the same verification either way; ``solver.method`` says
        which answered.

    Returns
    -------
    EquilibriumResult
        Check ``converged`` and ``stable``; ``message`` says what went wrong, if anything.

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Moment, solve_equilibrium
    >>> import math
    >>> chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=1)])
    >>> res = solve_equilibrium(chain, [Moment("beam", math.pi / 2)])
    >>> round(res.frames["beam"].angle_deg, 6)
    90.0
    """
    path = LoadPath(chain, loads, options, formulation=formulation, method=method)
    return path.solve(initial=initial, load_steps=load_steps, load_factor=load_factor)


def sweep_equilibrium(chain: Assembly, loads: Sequence[Load], load_factors: Iterable[float], *,
                      initial: Mapping[str, Sequence[float]] | None = None,
                      options: Mapping[str, object] | None = None, formulation: str = "auto",
                      progress: Callable[[int, EquilibriumResult], object] | None = None,
                      method: str = "auto") -> SweepResult:
    """Equilibria at a sequence of load factors, following the branch from one to the next.

    The path starts from rest (or from ``initial`` at the first factor) and each case is
    reached from the previous one by adaptive load steps, so a sweep traces the
    force-deflection curve a user sees when loading the mechanism slowly.

    ``progress``, if given, is called as ``progress(index, case)`` after each case (a
    progress bar, a log line, a cancel check that raises). ``method`` as for
    :func:`solve_equilibrium`.

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> from sc_casadi import Chain, Flexure, Point, Force, sweep_equilibrium
    >>> chain = Chain([Flexure("beam", length=1.0, EI=1.0)],
    ...               points={"tip": Point("beam", (0.0, 0.0))})
    >>> sw = sweep_equilibrium(chain, [Force("tip", (0.0, 1.0))], [0.0, 0.5, 1.0])
    >>> [round(c.points["tip"].y, 4) for c in sw.cases]
    [0.0, 0.1621, 0.3017]
    """
    factors = [float(f) for f in load_factors]
    if not factors:
        raise ModelError("a sweep needs at least one load factor")
    path = LoadPath(chain, loads, options, formulation=formulation, method=method)
    if initial is not None:
        path.start(chain.stack(initial), factors[0])
    return SweepResult(tuple(factors), tuple(path.sweep(factors, progress=progress)))
