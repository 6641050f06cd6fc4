r"""The two entry points: :func:`optimize_design` (targets at a minimum objective) and
:func:`solve_inverse` (the loads that reach target poses at least effort).

Each is one design (:func:`~sc_casadi.analysis.design.driver.run_design`), its least-squares
fallback where equality targets cannot all be met
(:mod:`~sc_casadi.analysis.design.least_squares`), made accurate at its ``n``
(:func:`~sc_casadi.analysis.design.refine.refine_until_accurate`). Inverse statics minimises
the effort :math:`\sum_i (u_i / s_i)^2` of the free load values among those that reach the
targets.
"""

from collections.abc import Mapping, Sequence
from functools import partial

from ...errors import ModelError
from ...model.assembly import Assembly
from ..defaults import DEFAULT_TOLERANCE, MAX_AUTO_TERMS
from .contact import run_contact_design
from .driver import cases_of
from .goals import DesignResult, Target, as_variables, objective_terms
from .least_squares import design_or_closest
from .names import case_prefix
from .refine import refine_until_accurate

__all__ = ["optimize_design", "solve_inverse"]

def optimize_design(mechanism: Assembly, loads: Sequence = (), variables=(),
                    targets: Sequence[Target] = (), minimize=None, *,
                    cases: Sequence[Sequence] | None = None, stability_margin: float = 0.0,
                    options: Mapping[str, object] | None = None,
                    tolerance: float = DEFAULT_TOLERANCE, refine: bool = True,
                    max_terms: int = MAX_AUTO_TERMS,
                    contacts: Mapping | None = None) -> DesignResult:
    r"""Choose numbers of a mechanism and its loads to meet targets at a minimum objective.

    Parameters
    ----------
    mechanism : Chain or Mechanism
        The design at its start values (closures allowed; point contacts not, contacts
        along flexures through ``contacts``); also a spatial chain or mechanism
        (``elements.F.EI_y``, ``.EI_z``, ``.GJ``, a section's ``.thickness`` / ``.width``
        setting all three, a link's ``.a`` ``.d`` ``.theta`` ``.alpha``, a pin's
        ``.stiffness``, ``springs.S.stiffness``, ``base.x`` ... ``base.yaw``,
        ``points.N.at_z``, ``loads.I.fz``; the quantities of
        :mod:`~sc_casadi.analysis.design.quantities`: rotations, and a bound on the
        equivalent stress held at fixed sections,
        :mod:`~sc_casadi.analysis.design.stress_bound`).
    loads : sequence of Load
        The one load case (or give ``cases``).
    variables : mapping of str to (lower, upper[, initial]), or sequence of Variable
        The numbers to choose, by name (:mod:`sc_casadi.model.parameters`: ``elements.F.EI``,
        ``elements.F.length``, ``points.N.at_y``, ``springs.S.stiffness``,
        ``loads.I.tension``, ``cases.K.loads.I.fx``; ``elements.F.thickness`` / ``.width``
        for a rectangular section, :math:`EI = E w t^3 / 12`, :math:`c = t/2`), or by the
        scenario file's key path (``model.chain[2].flexure.thickness``,
        ``model.points.t1.at[1]``, ``loads[0].tendon.tension``: :func:`model_name`), the
        result's ``values`` keyed as given. A load value without a ``cases.K.`` prefix is
        the same in every case.
    targets : sequence of Target
        Equalities, bounds and fits on quantities (:mod:`~sc_casadi.analysis.design.quantities`).
    minimize : str, callable or sequence of (quantity, weight), optional
        The objective: a quantity (a per-case one summed over the cases, or ``cases.K.``
        for one), a callable ``(q, p, v) -> SX`` summed over cases, or a weighted sum of
        them. Without one (and without fits) the problem is a feasibility problem: the
        equality targets are met together, or, when IPOPT cannot meet them (infeasible
        within the bounds), in least squares -- :math:`\min \sum_j w_j ((y_j - y_j^*) /
        s_j)^2` with :math:`s_j = |y_j^*|` (1 for a goal of 0), the bounds still hard --
        with ``reachable`` False, each equality target's ``miss`` in ``targets``, and a
        ``message`` that names each missed target, its goal, the value reached and the miss.
    cases : sequence of load lists, optional
        Several load cases (all with the same assembly); each gets its own ``q``.
    stability_margin : float, default 0
        Required smallest eigenvalue :math:`m` of :math:`D^{-1/2} K D^{-1/2}` (each
        coordinate's share of its own elastic stiffness that is left) in every case. Without
        closures it is a constraint of the NLP -- the pivots of the factorisation
        :math:`D^{-1/2} K D^{-1/2} - m I = L\,\mathrm{diag}(\delta)\,L^T`, all
        :math:`\delta_i \ge 0`, smooth where the matrix is positive definite --; with
        closures (a reduced Hessian) it is checked at verification only.
    options : dict, optional
        IPOPT options (default :data:`DESIGN_IPOPT_OPTIONS`).
    tolerance : float, default 1e-3
        The accuracy the optimum must have at its ``n`` (positions as a fraction of the
        mechanism's length, angles in rad, any other target quantity as a fraction of its
        size): every case's truncation estimate
        (:func:`~sc_casadi.analysis.accuracy.estimate_truncation`) and every target
        quantity's change from ``n`` to ``n + 2`` within it.
    refine : bool, default True
        Where the optimum is not accurate, give every smooth-curvature flexure two terms more
        and optimise again from the last optimum, until it is (or ``max_terms``); without,
        an inaccurate optimum is only reported (``verified`` False, the reason in
        ``message``).
    max_terms : int, default 24
        The most terms a flexure gets by ``refine``.
    contacts : mapping of str to StripContact, optional
        Contacts along flexures (:mod:`sc_casadi.model.contact_along`): the design is solved
        on contact equilibria (:mod:`~sc_casadi.analysis.design.contact`): variables with
        finite bounds solved for the equality targets (``contacts.NAME.separation``,
        ``.contact_length``, ``.wrap_angle``, ``.resultant``, ``.peak_force``, or a pose)
        in every case they hold in -- one variable for one goal in one case by regula
        falsi, otherwise by bounded least squares over contact solves --, bounds (a
        stress) held at the answer, no objective; one mapping for every case or one per
        case; verified at ``n`` and ``n + 2`` like any design.

    Returns
    -------
    DesignResult
        ``values``, ``equilibria``, ``targets`` (each achieved value and multiplier),
        ``objective``, ``ipopt_status``, ``history``, ``solved``, ``verified``,
        ``converged``; ``message`` says what failed.

    Examples
    --------
    The thinnest strip that carries a tip force within a stress limit (the root stress of
    a cantilever, :math:`6 P x_{tip} / (w t^2) = \sigma` with the deflected tip's lever
    arm :math:`x_{tip}`):

    >>> from sc_casadi import Chain, Flexure, Force, Point, Target, optimize_design
    >>> beam = Flexure.from_section("beam", length=0.05, E=2e11, width=0.01, thickness=1e-3,
    ...                             n=8)
    >>> chain = Chain([beam], points={"tip": Point("beam")})
    >>> res = optimize_design(chain, [Force("tip", (0.0, 1.0))],
    ...                       {"elements.beam.thickness": (1e-4, 2e-3)},
    ...                       [Target.bound("flexures.beam.max_stress", upper=3e8)],
    ...                       minimize="elements.beam.thickness")
    >>> t = res.values["elements.beam.thickness"]
    >>> x_tip = res.equilibria[0].points["tip"].x
    >>> res.converged, res.targets[0].active, round(6 * 1.0 * x_tip / (0.01 * t**2) / 3e8, 6)
    (True, True, 1.0)
    """
    if contacts:
        return run_contact_design(mechanism, loads, variables, targets, contacts,
                                  objective=objective_terms(minimize), cases=cases,
                                  tolerance=tolerance, refine=refine, max_terms=max_terms,
                                  options=options)
    fallback = minimize is None and any(isinstance(t, Target) and t.kind == "equal"
                                        for t in targets)
    solve = partial(design_or_closest, case_spec=cases_of(loads, cases), targets=targets,
                    objective=objective_terms(minimize), fallback=fallback,
                    stability_margin=stability_margin, options=options)
    return refine_until_accurate(solve, mechanism, variables, tolerance=tolerance,
                                 refine=refine, max_terms=max_terms)


def solve_inverse(mechanism: Assembly, loads: Sequence = (), free=(), targets=(), *,
                  cases: Sequence[Sequence] | None = None, stability_margin: float = 0.0,
                  options: Mapping[str, object] | None = None,
                  tolerance: float = DEFAULT_TOLERANCE, refine: bool = True,
                  max_terms: int = MAX_AUTO_TERMS) -> DesignResult:
    r"""Inverse statics: the load magnitudes that bring the mechanism to target poses.

    The free load values (tendon tensions, force components, moments: ``loads.I.FIELD``
    with bounds) are the variables; the targets are equalities. Among the loads that reach
    them the answer has the least effort :math:`\sum_i (u_i / s_i)^2` (:math:`s_i` each
    value's yardstick: its largest finite bound, else its start value, else 1). If IPOPT
    finds the targets unreachable within the bounds, the problem is solved again in least
    squares, :math:`\min \sum_j ((y_j - y_j^*) / s_j)^2` plus a small effort term (the
    fallback of :func:`optimize_design` without an objective), and the result has
    ``reachable`` False and a message naming each target, its goal, the closest reachable
    value and the miss.

    Parameters
    ----------
    mechanism : Chain or Mechanism
    loads : sequence of Load
        The loads, at their start values.
    free : mapping of str to (lower, upper[, initial]), or sequence of Variable
    targets : mapping of quantity to value, or sequence of Target
        E.g. ``{"points.pad.angle_deg": 120.0}``.

    Returns
    -------
    DesignResult

    Examples
    --------
    The tip force that bends a cantilever tip to a given height, and an unreachable one:

    >>> from sc_casadi import Force, solve_inverse
    >>> from sc_casadi.reference.studies import cantilever
    >>> res = solve_inverse(cantilever(), [Force("tip", (0.0, 0.1))],
    ...                     {"loads.0.fy": (0.0, 1.0)}, {"points.tip.y": 0.1621})
    >>> res.converged, res.reachable, round(res.values["loads.0.fy"], 3)
    (True, True, 0.5)
    >>> far = solve_inverse(cantilever(), [Force("tip", (0.0, 0.1))],
    ...                     {"loads.0.fy": (0.0, 1.0)}, {"points.tip.y": 0.9})
    >>> far.reachable, round(far.values["loads.0.fy"], 6), round(far.targets[0].achieved[0], 4)
    (False, 1.0, 0.3017)
    """
    if isinstance(targets, Mapping):
        targets = [Target.equal(q, v) for q, v in targets.items()]
    targets = list(targets)
    for t in targets:
        if not isinstance(t, Target) or t.kind != "equal":
            raise ModelError("solve_inverse takes equality targets ({quantity: value}); use "
                             "optimize_design for bounds and fits")
    cases = cases_of(loads, cases)
    ncases = len(cases[0])
    for var in as_variables(free):
        if not case_prefix(var.name, ncases)[1].startswith("loads."):
            raise ModelError(f"solve_inverse frees load values (loads.I.FIELD); {var.name!r} "
                             "is not one: use optimize_design")
    solve = partial(design_or_closest, case_spec=cases, targets=targets,
                    objective=[("effort", 1.0)], fallback=True,
                    stability_margin=stability_margin, options=options)
    return refine_until_accurate(solve, mechanism, free, tolerance=tolerance, refine=refine,
                                 max_terms=max_terms)
