r"""The closest design to equality targets that cannot all be met: least squares.

Where IPOPT cannot meet the equality targets together (infeasible within the bounds), the
design is solved again with each a least-squares term, the bounds still hard,

.. math::

    \min_d \; \sum_j w_j \left(\frac{y_j - y_j^*}{s_j}\right)^2
    + 10^{-8} \sum_i \left(\frac{d_i}{s_i}\right)^2, \qquad s_j = |y_j^*|
    \;(1 \text{ for a goal of } 0),

the small effort term picking one among equal compromises; the answer is not ``verified``
and ``reachable`` is False when a target is missed.
"""

from dataclasses import replace

from .driver import run_design
from .goals import Target, TargetReport, target_miss
from .names import case_prefix

__all__ = ["least_squares", "design_or_closest"]

def least_squares(mechanism, case_spec, variables, targets, failed, *, stability_margin,
                  options):
    r"""The closest the design comes to equality targets it cannot meet together.

    ``failed`` is the equality form's result (IPOPT did not solve it). The problem is solved
    again with every equality target a least-squares term,
    :math:`\min \sum_j w_j\,((y_j - y_j^*) / s_j)^2` (:math:`s_j = |y_j^*|`, or 1 for a goal
    of 0; a fit's weight and scaling, :meth:`Target.fit`) plus a small effort term
    :math:`10^{-8} \sum_i (d_i / s_i)^2` that picks one among equal compromises; bounds (a
    stress, a tension limit) stay hard. The result reports each equality target with its
    ``miss``; ``reachable`` is False when one is missed, and ``message`` names each target,
    its goal, the value reached and the miss.
    """
    ncases = len(case_spec[0])
    original = {}
    lsq = []
    for t in targets:
        if t.kind != "equal":
            lsq.append(t)
            continue
        fit = Target.fit(t.quantity if t.case is None or not isinstance(t.quantity, str)
                         else f"cases.{t.case}.{t.quantity}", [t.value] * ncases,
                         weight=t.weight, label=t.name)
        original[id(fit)] = t
        lsq.append(fit)
    closest = run_design(mechanism, case_spec, variables, lsq, [("effort", 1e-8)],
                         stability_margin=stability_margin, options=options)
    reports, misses = [], []
    for r in closest.targets:
        t = original.get(id(r.target))
        if t is None:
            reports.append(r)
            continue
        one = case_prefix(t.quantity, ncases)[0] if isinstance(t.quantity, str) else None
        one = t.case if one is None else one
        cases_t = r.cases if one is None else (one,)
        achieved = r.achieved if one is None else (r.achieved[one],)
        miss = target_miss(t, achieved)
        met = miss <= 1e-6 * max(abs(t.value), *(abs(a) for a in achieved))
        reports.append(TargetReport(t.name, "equal", t.value, tuple(cases_t), tuple(achieved),
                                    None, met, miss, t))
        if not met:
            got = ", ".join(f"{a:.6g}" for a in achieved)
            misses.append(f"{t.name} = {t.value:.6g} missed by {miss:.3g} (reached {got})")
    status = failed.ipopt_status
    if not misses:
        message = (f"the equality form failed ({status}); the targets were met by least "
                   "squares")
        reachable = True
    else:
        at = ", ".join(f"{n} = {v:.6g}" for n, v in closest.values.items())
        message = (f"the targets cannot all be met (IPOPT on the equalities: {status}); "
                   f"least squares, the bounds held: {'; '.join(misses)} (at {at})")
        reachable = False
    if closest.message:
        message += "; " + closest.message
    # verified means every target met: a compromise between targets is not
    verified = closest.verified and reachable
    return replace(closest, targets=tuple(reports), reachable=reachable, message=message,
                   verified=verified, converged=verified)


def design_or_closest(assembly, variables, *, case_spec, targets, objective, fallback,
                      stability_margin, options):
    """The design (:func:`~sc_casadi.analysis.design.driver.run_design`); where IPOPT did not
    solve it and ``fallback`` (equality targets and no objective of the caller's), the
    closest design in least squares instead (:func:`least_squares`)."""
    res = run_design(assembly, case_spec, variables, targets, objective,
                     stability_margin=stability_margin, options=options)
    if res.solved or not fallback:
        return res
    return least_squares(assembly, case_spec, variables, targets, res,
                         stability_margin=stability_margin, options=options)
