"""The one place that picks the formulation of a problem: nested, sparse or constrained.

Every analysis (equilibrium, sweeps, stiffness, buckling, the batch kernel) asks
:func:`problem_for` for its compiled problem, so a long chain solved sparse is also
verified, stiffened and buckled sparse. Each formulation offers the same interface:
``minimise``, ``verify`` (a :class:`~sc_casadi.solve.verify.Verification`), ``projection``
(the reduced Hessian and the allowed motions), ``potential``, ``gradient``, ``model`` and
``reactions``.

Examples
--------
>>> from sc_casadi import Chain, Flexure
>>> from sc_casadi.solve.formulation import problem_for
>>> short = Chain([Flexure("beam", length=1.0, EI=1.0)])
>>> long = Chain([Flexure(f"f{i}", length=0.1, EI=1.0) for i in range(30)])
>>> type(problem_for(short, [])).__name__, type(problem_for(long, [])).__name__
('EquilibriumProblem', 'SparseEquilibriumProblem')
"""

from ..errors import ModelError
from .constrained import ConstrainedProblem
from .nested import EquilibriumProblem
from .sparse import SparseEquilibriumProblem

__all__ = ["problem_for", "is_long", "FORMULATIONS", "SPARSE_ABOVE", "SPARSE_ABOVE_NQ"]

FORMULATIONS = ("auto", "nested", "sparse")
# Above this many elements or coordinates "auto" picks the sparse formulation (measured
# crossover, benchmarks/scaling.py): nested Hessians of long chains are dense.
SPARSE_ABOVE = 24
SPARSE_ABOVE_NQ = 64


def is_long(chain):
    """Whether ``formulation="auto"`` takes the sparse formulation for ``chain``: many
    elements, or many coordinates spread over several joints (one joint's own Hessian is
    dense in either formulation, so a single finely divided flexure stays nested). Only
    serial chains have a sparse formulation."""
    if not chain.serial:
        return False
    return len(chain.elements) > SPARSE_ABOVE or (chain.nq > SPARSE_ABOVE_NQ
                                                  and len(chain.joints) > 1)


def problem_for(chain, loads, options=None, formulation="auto"):
    """The compiled problem of ``chain`` and ``loads`` in the chosen formulation."""
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation must be one of {', '.join(FORMULATIONS)}, "
                         f"got {formulation!r}")
    gravity = any(getattr(load, "kind", "") == "gravity" for load in loads)
    if formulation == "auto":
        formulation = "sparse" if is_long(chain) and not gravity else "nested"
    if formulation == "sparse":
        if not chain.serial:
            raise ModelError("the sparse formulation takes a serial Chain; a Mechanism (tree, "
                             "springs, constraints) is solved nested: use formulation='auto'")
        if gravity:
            raise ModelError("the sparse formulation has no gravity yet; use "
                             "formulation='nested' (or 'auto') with a Gravity load")
        return SparseEquilibriumProblem.of(chain, loads, options)
    if chain.constraints:
        return ConstrainedProblem.of(chain, loads, options)
    return EquilibriumProblem.of(chain, loads, options)
